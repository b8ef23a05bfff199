"""Case 1 of issue 3: steady Bagnold flow with the FEM solver, against the exact profile.

Writes results/bagnold_steady/: the case-1 run (fields, profile.csv, summary.json), then
convergence.csv (nz = 4..64, quadrilaterals and triangles), regularisation.csv (ε = δ from
1e-1 to 1e-8 at nz = 16 and 64), theta_sweep.csv (7 slopes across the admissible range of each
law) and the figures profile.png, convergence.png, regularisation.png, theta_sweep.png.
About 2 minutes on 2 cores (compilation cached).

    python validation/bagnold_steady.py [--quick]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from continuum.cases import BagnoldCase
from continuum.fem.layer import BagnoldLayer, run_steady
from continuum.io import fem_figures as figs
from continuum.io.results import prepare, write_summary, write_table
from continuum.physics.rheology import SEED_FITS

COMM = MPI.COMM_WORLD


def say(*a):
    if COMM.rank == 0:
        print(*a, flush=True)


def fit_rate(nz, err):
    return float(np.polyfit(np.log(1.0 / np.asarray(nz, float)), np.log(err), 1)[0])


def main(quick=False):
    out = prepare(Path("results/bagnold_steady"), COMM)
    case = BagnoldCase()
    s = run_steady(case, out, COMM)
    e = s["errors"]
    say(f"case 1 (nz=16): profile rel L2 {e['profile_rel_L2']:.3e}, alpha {e['alpha']:.7f}, "
        f"p {e['pressure_rel_L2']:.1e}, w {e['w_rel_L2']:.1e}, du/dx {e['dudx_rel_L2']:.1e}, "
        f"Newton {s['newton']['iterations']} its, solve {s['wall_times']['solve']:.3f} s")
    prof = np.genfromtxt(out / "profile.csv", delimiter=",", names=True)
    if COMM.rank == 0:
        zf = np.linspace(0, case.h, 400)
        figs.profile_figure(out / "profile.png", prof["z"], prof["u"], zf, case.exact_velocity(zf),
                            "Case 1: θ = 27°, fractional μ(I), h/d = 25, 64×16 Q2–Q1")

    # ---- convergence
    nzs = (4, 8, 16, 32) if quick else (4, 8, 16, 32, 64)
    rows = {"cell": [], "nz": [], "dofs": [], "profile_rel_L2": [], "alpha_minus_5_4": [],
            "pressure_rel_L2": [], "w_rel_L2": [], "dudx_rel_L2": [], "newton_its": []}
    series, rates = {}, {}
    for cell in ("quadrilateral", "triangle"):
        errs = []
        for nz in nzs:
            lay = BagnoldLayer(dataclasses.replace(case, nz=nz, cell=cell), COMM)
            rep = lay.solve_steady()
            er = lay.errors()
            errs.append(er["profile_rel_L2"])
            for k, v in (("cell", cell), ("nz", nz), ("dofs", lay.ndofs),
                         ("newton_its", rep["iterations"])):
                rows[k].append(v)
            for k in ("profile_rel_L2", "alpha_minus_5_4", "pressure_rel_L2", "w_rel_L2",
                      "dudx_rel_L2"):
                rows[k].append(er[k])
            say(f"  {cell:13s} nz={nz:3d} dofs={lay.ndofs:7d} err={er['profile_rel_L2']:.3e} "
                f"alpha-5/4={er['alpha_minus_5_4']:+.2e} p={er['pressure_rel_L2']:.1e} "
                f"w={er['w_rel_L2']:.1e}")
        rates[cell] = {"all": fit_rate(nzs, errs), "finest3": fit_rate(nzs[-3:], errs[-3:])}
        series["Q2-Q1 quadrilaterals" if cell == "quadrilateral" else "P2-P1 triangles"] = \
            (1.0 / np.asarray(nzs), errs)
    say(f"  fitted rates: {json.dumps(rates)}")
    write_table(out / "convergence.csv", rows, COMM)
    if COMM.rank == 0:
        figs.convergence_figure(out / "convergence.png", series, "cell size / h",
                                "relative L2 error of u(z) at mid-length",
                                "Bagnold profile: convergence")

    # ---- regularisation: error → discretisation error as ε, δ → 0
    epss = [1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 1e-6, 1e-8]
    reg = {"nz": [], "eps_gamma": [], "delta_p": [], "profile_rel_L2": [], "newton_its": []}
    reg_series = {}
    for nz in ((16,) if quick else (16, 64)):
        lay = BagnoldLayer(dataclasses.replace(case, nz=nz), COMM)
        errs = []
        for eps in epss:
            lay.set_case(dataclasses.replace(case, nz=nz, eps_gamma=eps, delta_p=eps))
            rep = lay.solve_steady()
            errs.append(lay.errors()["profile_rel_L2"])
            for k, v in (("nz", nz), ("eps_gamma", eps), ("delta_p", eps),
                         ("profile_rel_L2", errs[-1]), ("newton_its", rep["iterations"])):
                reg[k].append(v)
        reg_series[f"nz = {nz}"] = (epss, errs)
        say(f"  regularisation nz={nz}: " + ", ".join(f"{a:.0e}:{b:.3e}" for a, b in
                                                      zip(epss, errs)))
    write_table(out / "regularisation.csv", reg, COMM)
    if COMM.rank == 0:
        figs.semilogx_figure(out / "regularisation.png", reg_series, "ε = δ (nondimensional)",
                             "relative L2 error of u(z)", "Regularisation → discretisation error")

    # ---- θ sweep across the admissible range of each law (nz = 16)
    sw = {"law": [], "theta_deg": [], "I_theta": [], "profile_rel_L2": [], "alpha": [],
          "pressure_rel_L2": [], "newton_its": [], "solve_s": []}
    sweep_series = {}
    for law in ("fractional", "exponential", "linear"):
        r = SEED_FITS[law] if law != "fractional" else case.rheo
        lo, hi = r.theta_range_deg()
        hi = min(hi, 60.0)
        thetas = lo + (hi - lo) * np.array([0.03, 0.1, 0.25, 0.5, 0.75, 0.9, 0.97])
        lay, errs = None, []
        for th in thetas:
            c = dataclasses.replace(case, rheology=law, theta_deg=float(th), mu0=r.mu0,
                                    delta_mu=r.delta_mu if law != "linear" else 0.35, I0=r.I0)
            if lay is None:
                lay = BagnoldLayer(c, COMM)
            else:
                lay.set_case(c)
            rep = lay.solve_steady()
            er = lay.errors()
            errs.append(er["profile_rel_L2"])
            for k, v in (("law", law), ("theta_deg", float(th)), ("I_theta", c.I_theta),
                         ("profile_rel_L2", er["profile_rel_L2"]), ("alpha", er["alpha"]),
                         ("pressure_rel_L2", er["pressure_rel_L2"]),
                         ("newton_its", rep["iterations"]), ("solve_s", rep["time_total"])):
                sw[k].append(v)
        sweep_series[law] = (thetas, errs)
        say(f"  θ sweep {law:11s}: " + ", ".join(f"{t:.2f}°:{e_:.2e}" for t, e_ in
                                                 zip(thetas, errs)))
    write_table(out / "theta_sweep.csv", sw, COMM)
    if COMM.rank == 0:
        figs.semilogx_figure(out / "theta_sweep.png", sweep_series, "θ (degrees)",
                             "relative L2 error of u(z), nz = 16",
                             "θ across the admissible range of each law", logy=True)
    write_summary(out / "validation.json", {"case1": s["errors"], "rates": rates,
                                            "convergence": rows, "regularisation": reg,
                                            "theta_sweep": sw}, COMM)
    say(f"wrote {out}/")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarser meshes only")
    t0 = time.perf_counter()
    main(ap.parse_args().quick)
    say(f"total {time.perf_counter() - t0:.1f} s")
