"""Case 2 of issue 3: start from rest to the steady Bagnold flow (BDF2), against case 1.

The layer of case 1 (θ = 27°, fractional μ(I), h/d = 25, 64×16 Q2–Q1) starts from rest with
the lithostatic pressure. Variable-step BDF2 (first step backward Euler), dt from 0.05 growing
by 5 % per step up to 2 (units sqrt(h/g)), with the case's ε = 1e-6 throughout (the start-up
regularisation of `BagnoldLayer.run_transient`, `eps_start`, is not needed with these steps;
with dt0 = 0.02, growth 3 % Newton stalled near yield, docs/numerics.md). The run stops
when ||U^{n+1} - U^n|| / (dt ||U||) < 1e-10. Writes results/bagnold_transient/: history.csv
(t, u_s(t)/u_s exact, distance to the steady solve), approach.png, the final fields,
profile.csv and summary.json (the time to reach 1 %, 1e-3, 1e-6 of the steady state, and the
final distance to case 1). About 2 minutes.

    python validation/bagnold_transient.py [--nz 16]
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from continuum.cases import BagnoldCase
from continuum.fem.layer import BagnoldLayer, summary_header, write_outputs
from continuum.io import fem_figures as figs
from continuum.io.results import prepare, write_table

COMM = MPI.COMM_WORLD


def say(*a):
    if COMM.rank == 0:
        print(*a, flush=True)


def run(nz=16, dt=0.05, growth=1.05, dt_max=2.0, t_end=1500.0, eps_start=None,
        eps_time=10.0, steady_tol=1e-10, scheme="bdf2", outdir=None, comm=COMM):
    case = dataclasses.replace(BagnoldCase(), nz=nz)
    lay = BagnoldLayer(case, comm)
    rep_ss = lay.solve_steady()                       # case 1 on the same mesh
    U_ss = lay.U.x.array.copy()
    err_ss = lay.errors()
    us_ex = float(lay.exact_u(1.0))
    zs = np.linspace(0.0, 1.0, 4 * nz + 1)
    rec = {"t": [], "surface_ratio": [], "distance_to_steady": [], "eps_gamma": []}
    snaps, marks = {}, [1, 5, 20, 50, 100, 200]

    def cb(t, L):
        u, _, _ = L.profile(zs)
        d = math.sqrt(L.norm2(L.U.x.array - U_ss) / L.norm2(U_ss))
        rec["t"].append(t)
        rec["surface_ratio"].append(u[-1] / us_ex)
        rec["distance_to_steady"].append(d)
        rec["eps_gamma"].append(float(L.k.eps_gamma.value))
        for m in marks:
            if m not in snaps and t >= m:
                snaps[m] = (zs, u)

    t0 = time.perf_counter()
    hist = lay.run_transient(t_end, dt, scheme, dt_max=dt_max, growth=growth,
                             steady_tol=steady_tol, callback=cb, eps_start=eps_start,
                             eps_time=eps_time)
    wall = time.perf_counter() - t0
    u_fin, _, _ = lay.profile(zs)
    snaps[rec["t"][-1]] = (zs, u_fin)
    t = np.array(rec["t"])
    d = np.array(rec["distance_to_steady"])

    def reach(level):
        below = np.flatnonzero(d < level)
        # first time after which the distance stays below the level
        for i in below:
            if np.all(d[i:] < level):
                return float(t[i])
        return None
    summary = summary_header(lay)
    err_fin = lay.errors()
    summary.update({
        "converged": bool(hist["reached_steady"]),
        "transient": {"scheme": scheme, "dt0": dt, "growth": growth, "dt_max": dt_max,
                      "eps_start": eps_start, "eps_time": eps_time, "steady_tol": steady_tol,
                      "steps": hist["steps"], "t_final": float(t[-1]),
                      "newton_iterations_total": int(sum(hist["newton_iterations"])),
                      "newton_iterations_max": int(max(hist["newton_iterations"])),
                      "step_retries": hist["retries"], "wall_time": wall,
                      "time_to_1e-2": reach(1e-2), "time_to_1e-3": reach(1e-3),
                      "time_to_1e-6": reach(1e-6),
                      "final_distance_to_case1": float(d[-1]),
                      "final_surface_ratio": float(rec["surface_ratio"][-1])},
        "errors_case1": err_ss, "errors": err_fin, "newton_case1": rep_ss,
        "time_scale_s": case.scales["time"]})
    if outdir is not None:
        out = prepare(outdir, comm)
        write_table(out / "history.csv", rec, comm)
        write_outputs(lay, out, summary)
        if comm.rank == 0:
            figs.transient_figure(out / "approach.png", t, rec["surface_ratio"],
                                  np.maximum(d, 1e-16), snaps,
                                  f"Start from rest (BDF2, {case.n_x}×{nz} Q2–Q1): approach "
                                  f"to the steady Bagnold flow")
    return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nz", type=int, default=16)
    ap.add_argument("--scheme", default="bdf2", choices=["bdf2", "be"])
    a = ap.parse_args()
    s = run(nz=a.nz, scheme=a.scheme, outdir=Path("results/bagnold_transient"))
    tr = s["transient"]
    say(f"reached steady: {s['converged']} at t = {tr['t_final']:.1f} sqrt(h/g) "
        f"({tr['t_final'] * s['time_scale_s']:.2f} s) in {tr['steps']} steps, "
        f"{tr['newton_iterations_total']} Newton its (max {tr['newton_iterations_max']}), "
        f"{tr['step_retries']} retries, wall {tr['wall_time']:.1f} s")
    say(f"time to 1e-2 / 1e-3 / 1e-6 of steady: {tr['time_to_1e-2']}, {tr['time_to_1e-3']}, "
        f"{tr['time_to_1e-6']}; final distance to case 1: {tr['final_distance_to_case1']:.2e}; "
        f"profile error vs exact: {s['errors']['profile_rel_L2']:.3e} "
        f"(case 1: {s['errors_case1']['profile_rel_L2']:.3e})")


if __name__ == "__main__":
    main()
