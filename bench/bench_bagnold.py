"""Benchmark the steady Bagnold solve against the number of DOFs (issue 3, "Performance").

For each mesh (L = 4h, square Q2–Q1 cells, nz = 16 ... 80 by default) the script builds the
problem once (form compilation: a JIT-cache hit after the first run), then solves the steady
case ``--repeat`` times from the same Poiseuille guess and reports medians of: total solve,
residual assembly, Jacobian assembly, linear solves (total minus assembly), Newton iterations.
Run it serially and under ``mpirun -n 2`` (the table is printed by rank 0); ``--linear
iterative`` switches MUMPS for FGMRES + Schur field split (BoomerAMG on the velocity block,
the PCD Schur approximation, `continuum.fem.solver.SchurApproximation`); the "Krylov" column
is then the FGMRES iterations per Newton step.

    python bench/bench_bagnold.py [--nz 16 32 48 64 80] [--repeat 3] [--linear mumps]
    mpirun -n 2 python bench/bench_bagnold.py --nz 80 [--linear iterative]
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from mpi4py import MPI

from continuum.cases import BagnoldCase
from continuum.fem.layer import BagnoldLayer
from continuum.fem.solver import SolverOptions


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nz", type=int, nargs="+", default=[16, 32, 48, 64, 80])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--linear", default="mumps", choices=["mumps", "iterative"])
    a = ap.parse_args()
    comm = MPI.COMM_WORLD
    rows = []
    for nz in a.nz:
        t0 = time.perf_counter()
        lay = BagnoldLayer(BagnoldCase(nz=nz), comm, SolverOptions(linear=a.linear))
        setup = time.perf_counter() - t0
        reps = []
        for _ in range(a.repeat):
            comm.barrier()
            reps.append(lay.solve_steady())
        med = {k: statistics.median(r[k] for r in reps) for k in
               ("time_total", "time_residual_assembly", "time_jacobian_assembly",
                "time_linear_solve", "iterations")}
        err = lay.errors()["profile_rel_L2"]
        its = reps[len(reps) // 2]["linear_iterations"][1:]  # per Newton step, one run
        rows.append((nz, lay.case.n_x, lay.ndofs, lay.timings["compile"], setup, med, err, its))
        lay.solver.destroy()
    if comm.rank == 0:
        print(f"steady Bagnold solve, {comm.size} rank(s), linear solver {a.linear}, "
              f"median of {a.repeat}")
        print(f"{'mesh':>9s} {'dofs':>8s} {'compile':>8s} {'setup':>7s} {'solve':>7s} "
              f"{'F asm':>7s} {'J asm':>7s} {'linear':>7s} {'Newton':>6s} {'s/dof/it':>9s} "
              f"{'error':>9s}  Krylov")
        for nz, nx, nd, comp, setup, m, err, its in rows:
            print(f"{nx:4d}x{nz:<4d} {nd:8d} {comp:8.2f} {setup:7.2f} {m['time_total']:7.3f} "
                  f"{m['time_residual_assembly']:7.3f} {m['time_jacobian_assembly']:7.3f} "
                  f"{m['time_linear_solve']:7.3f} {m['iterations']:6.0f} "
                  f"{m['time_total'] / nd / m['iterations']:9.2e} {err:9.2e}  "
                  f"{','.join(map(str, its)) if a.linear == 'iterative' else '-'}")
        if len(rows) >= 3:
            nd = np.array([r[2] for r in rows], float)
            ts = np.array([r[5]["time_total"] for r in rows])
            print(f"fitted growth: solve time ~ N^{np.polyfit(np.log(nd), np.log(ts), 1)[0]:.2f}"
                  f" over {int(nd[0])}..{int(nd[-1])} dofs")


if __name__ == "__main__":
    main()
