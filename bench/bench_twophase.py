"""Benchmark of the two-phase (level-set) front at the seed's Fr = 2 (the issue's performance item).

The Fr = 2 front sits on a layer unstable to roll waves (docs/theory.md §11), so there is no
steady state to time. This times a fixed stretch of the march instead: `--steps` BDF2 steps at
dt = 0.05 after `--warm` steps from the seed's front, with the default settings of
validation/front_twophase.py (dx 0.25, nz 10, bed rows halved, slip zone `--slip-zone`).
It prints, as medians of `--repeat` runs: DOFs, set-up time, wall time per step and per unit
time, Newton iterations per step, and the split of a step between the Jacobian assembly,
residual assembly, linear solves (MUMPS) and the rest (level-set advection, re-initialisation,
volume correction, diagnostics).

Two Newton settings are timed (`--solvers`): "exact" (a new MUMPS LU every iteration, relative
tolerance 1e-10, the setting before session 7) and "fast" (the default of the validation
script: relative tolerance 1e-6, a new LU every 5 iterations and GMRES on the last one in
between, `SolverOptions.lag`); the ratio of their times per unit time is printed.
`--interfaces levelset,conservative` times the two interfaces (the conservative one adds a
transport and a compression solve and one distance per step, and drops the volume correction).
`--pressures discontinuous,continuous` times the default Q2-P1disc against Taylor-Hood Q2-Q1
(more pressure DOFs, the same velocity). `--line-searches bt,l2,cp,basic` times PETSc's line
searches (backtracking is the default). `--eps` sets the shear-rate regularisation ε_γ (1e-3, the
validation script's default; the main job uses 1e-2). Every (solver, interface, pressure, line search) tuple is
timed; ratios are against the first.

Run:  python bench/bench_twophase.py [--repeat 3] [--steps 40] [--warm 20] [--slip-zone 0.0625]
          [--solvers exact,fast] [--interfaces levelset] [--pressures discontinuous]
          [--line-searches bt] [--eps 1e-3]
"""
import argparse
import statistics
import time

import numpy as np
from mpi4py import MPI

from continuum.errors import SolveError
from continuum.fem.solver import SolverOptions
from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
from continuum.front_case import FrontCase


SOLVERS = {"exact": dict(rtol=1e-10, lag=1), "fast": dict(rtol=1e-6, lag=5)}
LINE_SEARCHES = ("bt", "l2", "cp", "basic")


def one_run(a, comm, solver, interface="levelset", pressure="discontinuous", line_search="bt"):
    t0 = time.perf_counter()
    case = FrontCase(froude=a.froude, eps_gamma=a.eps, delta_p=1e-3)
    # the defaults of validation/front_twophase.py (27 648 DOFs at dx 0.25, nz 10)
    s = TwoPhaseSettings(length_up=40.0, length_down=25.0, dx_front=a.dx, nz=a.nz, dx_max=1.5,
                         slip_zone=a.slip_zone, interface=interface, pressure=pressure)
    tp = TwoPhaseFront(case, s, comm=comm,
                       options=SolverOptions(max_it=40, line_search=line_search, **SOLVERS[solver]))
    tp.initial_state()
    setup = time.perf_counter() - t0
    dt, dt_prev, n = 0.005, None, 0
    try:
        while n < a.warm:                      # the start-up ramp of validation/front_twophase.py
            n += 1
            dt = min(dt * 1.2, 0.05) if n > 1 else dt
            tp.step(dt, dt_prev, "bdf2" if n > 1 else "be")
            tp.accept(dt, n)
            dt_prev = dt
        return _timed(a, tp, n, dt, dt_prev, setup)
    except SolveError as e:     # a setting that fails is reported, the others still run
        return {"failed": f"t = {tp.t:.3f}: {str(e)[:160]}"}


def _timed(a, tp, n, dt, dt_prev, setup):
    tot = {"newton": 0, "jac": 0.0, "res": 0.0, "lin": 0.0, "solve": 0.0}
    t1 = time.perf_counter()
    t_start = tp.t
    for _ in range(a.steps):
        n += 1
        dt = min(dt * 1.2, 0.05)
        rep = tp.step(dt, dt_prev, "bdf2")
        tp.accept(dt, n)
        dt_prev = dt
        tot["newton"] += rep["iterations"]
        tot["jac"] += rep["time_jacobian_assembly"]
        tot["res"] += rep["time_residual_assembly"]
        tot["lin"] += rep["time_linear_solve"]
        tot["solve"] += rep["time_total"]
    wall = time.perf_counter() - t1
    dofs = tp.W.dofmap.index_map.size_global * tp.W.dofmap.index_map_bs
    return {"dofs": dofs, "setup": setup, "per_step": wall / a.steps,
            "per_unit_time": wall / (tp.t - t_start), "newton_per_step": tot["newton"] / a.steps,
            "jacobian": tot["jac"] / wall, "residual": tot["res"] / wall, "linear": tot["lin"] / wall,
            "other": 1.0 - tot["solve"] / wall}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--warm", type=int, default=20)
    ap.add_argument("--froude", type=float, default=2.0)
    ap.add_argument("--dx", type=float, default=0.25)
    ap.add_argument("--nz", type=int, default=10)
    ap.add_argument("--slip-zone", type=float, default=0.0625)
    ap.add_argument("--solvers", default="exact,fast")
    ap.add_argument("--interfaces", default="levelset")
    ap.add_argument("--pressures", default="discontinuous")
    ap.add_argument("--line-searches", default="bt")
    ap.add_argument("--eps", type=float, default=1e-3, help="ε_γ, the shear-rate regularisation")
    a = ap.parse_args()
    comm = MPI.COMM_WORLD
    solvers, ifaces, pressures = a.solvers.split(","), a.interfaces.split(","), a.pressures.split(",")
    searches = a.line_searches.split(",")
    bad = [n for n in solvers if n not in SOLVERS]
    if bad:
        raise SystemExit(f"bench_twophase: error: solvers = {bad[0]}: valid are {sorted(SOLVERS)}")
    bad = [n for n in ifaces if n not in ("levelset", "conservative")]
    if bad:
        raise SystemExit(f"bench_twophase: error: interfaces = {bad[0]}: valid are levelset, conservative")
    bad = [n for n in pressures if n not in ("discontinuous", "continuous")]
    if bad:
        raise SystemExit(f"bench_twophase: error: pressures = {bad[0]}: valid are discontinuous, continuous")
    bad = [n for n in searches if n not in LINE_SEARCHES]
    if bad:
        raise SystemExit(f"bench_twophase: error: line-searches = {bad[0]}: valid are {', '.join(LINE_SEARCHES)}")
    if not (a.eps >= 0.0 and np.isfinite(a.eps)):
        raise SystemExit(f"bench_twophase: error: eps = {a.eps:g}: valid range is [0, inf)")
    names = [(s, i, p, ls) for s in solvers for i in ifaces for p in pressures for ls in searches]
    # interleaved repeats, so that a slow spell of the machine hits every setting alike
    runs = {n: [] for n in names}
    for _ in range(a.repeat):
        for n in names:
            runs[n].append(one_run(a, comm, *n))
    per_unit = {}
    for n in names:
        per_unit[n] = report(a, comm, n, runs[n])
    if comm.rank == 0 and len(names) > 1:
        for n in names[1:]:
            print(f"time per unit time, {'/'.join(names[0])} over {'/'.join(n)}: "
                  f"{per_unit[names[0]] / per_unit[n]:.2f}")


def report(a, comm, key, runs):
    name, iface, pressure, search = key
    failed = [r["failed"] for r in runs if "failed" in r]
    if failed:
        if comm.rank == 0:
            print(f"Newton '{name}', interface {iface}, pressure {pressure}, line search {search}: "
                  f"failed at {failed[0]}")
        return float("nan")
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    if comm.rank == 0:
        print(f"two-phase front, Fr = {a.froude:g}, dx {a.dx:g}, nz {a.nz}, ε_γ {a.eps:g}, {comm.size} rank(s), "
              f"Newton '{name}' {SOLVERS[name]}, interface {iface}, pressure {pressure}, line search {search}, median of {a.repeat} ({a.steps} steps after "
              f"{a.warm}):")
        print(f"  DOFs {med['dofs']:.0f}, set-up {med['setup']:.1f} s, {med['per_step']:.3f} s per step, "
              f"{med['per_unit_time']:.1f} s per unit time h_inf/sqrt(g h_inf), "
              f"{med['newton_per_step']:.2f} Newton iterations per step")
        print(f"  of a step: Jacobian assembly {med['jacobian']:.0%}, residual assembly {med['residual']:.0%}, "
              f"linear solves {med['linear']:.0%}, interface and diagnostics {med['other']:.0%}")
        spread = np.ptp([r["per_step"] for r in runs]) / med["per_step"]
        print(f"  spread of the per-step time over the repeats: {spread:.0%}")
    return med["per_unit_time"]


if __name__ == "__main__":
    main()
