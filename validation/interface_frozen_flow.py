"""The conservative interface under a frozen flow whose streamline is known: what the contour's
crossing u·n is worth as a steady-state criterion (`continuum.fem.frozen_flow`).

The flow is prescribed, divergence-free, with the boundary of a capsule a streamline (its top at
z = 1 coming in through the inflow and moving at the front's speed c towards its end, a half
disc of radius R = 0.4 h∞ at ξ = 2, its bottom at z = 0.2 going back out): the exact interface
is steady and nothing crosses it. The scheme's ψ = 1/2 contour is marched from the exact
capsule to t_end at each resolution (the fronts' ε, cells, time step), and measured: its largest
pointwise |u·n|/c and its largest 1 h∞ bin mean (top and bottom apart; both away from the
inflow's first h∞, where the sharp inflow value relaxes), its offset from the exact
boundary, its speed, the grain volume, and the column budget's grain flux (zero for the exact
solution: the floor of the fronts' column-flux criterion). Writes results/interface_frozen_flow/:
- crossing.csv: one row per nz;
- contour_nz<N>.csv: the last contour (xi, z, un_over_c, ds, offset);
- wedge.csv: the contact point under a frozen front-like flow whose contact point is a
  stagnation point (`FrozenWedge`): its own speed per nz;
- interface_frozen_flow.png: u·n/c along the contour (top and bottom) per nz, the measures
  against the cell size, and the wedge's contact point against time;
- summary.json: the rows, the observed orders between successive resolutions, the settings.

Run:  python validation/interface_frozen_flow.py [--nz 10,20,40] [--t-end 40] [--dt 0.05]
      [--cls-eps 0.5 | --cls-eps-abs EPS] [--short] [--no-wedge] [--wedge-t-end 10]
      [--out results/interface_frozen_flow]        (nz 40 takes ~9 min serial; mpirun works)
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))


def parse(argv):
    ap = argparse.ArgumentParser(prog="interface_frozen_flow", description=__doc__.splitlines()[0])
    ap.add_argument("--nz", default="10,20,40", help="resolutions (rows per h_inf), comma-separated")
    ap.add_argument("--t-end", type=float, default=40.0)
    ap.add_argument("--dt", type=float, default=0.05)
    ap.add_argument("--wedge-t-end", type=float, default=10.0, help="the wedge's run (the contact point's speed)")
    ap.add_argument("--cls-eps", type=float, default=0.5, help="epsilon of the compression in cells along n")
    ap.add_argument("--cls-eps-abs", type=float, default=None,
                    help="one epsilon in h_inf everywhere instead (the profile resolved better as the cells shrink)")
    ap.add_argument("--short", action="store_true",
                    help="a short domain (3 + 3 h_inf, the end at xi = 1): the same contour, sooner")
    ap.add_argument("--no-wedge", action="store_true", help="the capsule only")
    ap.add_argument("--out", default="results/interface_frozen_flow")
    a = ap.parse_args(argv)
    try:
        a.nz_list = [int(v) for v in a.nz.split(",")]
    except ValueError:
        ap.exit(2, f"interface_frozen_flow: error: nz = {a.nz!r}: valid range is comma-separated integers >= 4\n")
    return ap, a


def figure(path, results, wedges, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(16, 4.2), gridspec_kw={"width_ratios": [1.6, 1, 1]})
    zc = summary["settings"]["zc"]
    for r in results:
        P = r["profile"]
        for part, keep, ls in (("top", P[:, 1] > zc, "-"), ("bottom", P[:, 1] <= zc, ":")):
            ax.plot(P[keep, 0], P[keep, 2], ls, lw=0.8, label=f"nz {r['nz']} {part}")
    ax.set_xlabel("ξ / h∞")
    ax.set_ylabel("u·n / c on the ψ = 1/2 contour")
    ax.set_title("frozen flow: the exact interface is a streamline (u·n = 0)")
    ax.legend(fontsize=7, ncol=2)
    h = np.array([1.0 / r["nz"] for r in results])
    for key, lab in (("un_max", "max |u·n|/c"), ("binned_max", "max |1 h∞ bin mean| / c"),
                     ("offset_mean", "mean offset / h∞"), ("offset_max", "max offset / h∞"),
                     ("column_flux_max", "max |column flux| / (c h∞)")):
        bx.loglog(h, [r[key] for r in results], "o-", label=lab)
    bx.loglog(h, 1e-3 * np.ones_like(h), "k--", lw=0.8, label="the issue's 1e-3")
    bx.set_xlabel("row height 1/nz (h∞)")
    bx.set_xticks(h, minor=False)
    bx.set_xticks([], minor=True)
    bx.set_xticklabels([f"1/{r['nz']}" for r in results])
    bx.invert_xaxis()
    bx.legend(fontsize=7)
    if not wedges:
        cx.axis("off")
    for w in wedges:
        H = w["history"]
        cx.plot(H[:, 0], H[:, 1], label=f"nz {w['nz']}: {w['contact_speed']:.3f} c")
    if wedges:
        cx.axhline(wedges[0]["contact_start"], color="k", ls="--", lw=0.8, label="exact (at rest)")
        cx.set_xlabel("t")
        cx.set_ylabel("contact point ξ / h∞")
        cx.set_title("wedge: the contact point a stagnation point")
        cx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap, a = parse(argv)
    from mpi4py import MPI

    from continuum.errors import ParameterError
    from continuum.fem.frozen_flow import FrozenCapsule, FrozenWedge, rates, run, run_wedge
    from continuum.io.results import prepare, write_summary, write_table
    from continuum.physics.twophase import capsule_distance
    comm = MPI.COMM_WORLD
    try:
        geo = dict(length_up=3.0, length_down=3.0, x2=1.0) if a.short else {}
        params = [FrozenCapsule(nz=n, t_end=a.t_end, dt=a.dt, cls_eps=a.cls_eps, cls_eps_abs=a.cls_eps_abs, **geo)
                  for n in a.nz_list]
        wparams = [] if a.no_wedge else [FrozenWedge(nz=n, t_end=a.wedge_t_end, dt=a.dt, cls_eps=a.cls_eps,
                                                     cls_eps_abs=a.cls_eps_abs) for n in a.nz_list]
    except ParameterError as e:
        ap.exit(2, f"interface_frozen_flow: error: {e}\n")
    out = prepare(a.out, comm)
    say = print if comm.rank == 0 else (lambda *_: None)
    results = []
    for p in params:
        t0 = time.perf_counter()
        r = run(p, comm, log=lambda s: say(s, flush=True))
        r["wall_time_s"] = time.perf_counter() - t0
        results.append(r)
        P = r["profile"]
        geo = p.geometry
        write_table(out / f"contour_nz{p.nz}.csv",
                    {"xi": P[:, 0], "z": P[:, 1], "un_over_c": P[:, 2], "ds": P[:, 3],
                     "offset": capsule_distance(P[:, 0], P[:, 1], *geo)}, comm)
    wedges = []
    for p in wparams:
        t0 = time.perf_counter()
        w = run_wedge(p, comm, log=lambda s: say(s, flush=True))
        w["wall_time_s"] = time.perf_counter() - t0
        wedges.append(w)
    wkeys = ("nz", "dx", "dz", "contact_speed", "contact_start", "contact_end", "volume_defect", "wall_time_s")
    if wedges:
        write_table(out / "wedge.csv", {k: [w[k] for w in wedges] for k in wkeys}, comm)
    keys = ("nz", "dx", "dz", "eps", "psi_dofs", "steps", "t", "un_max", "un_xi", "un_z", "un_max_all", "binned_max",
            "binned_xi", "binned_part", "offset_mean", "offset_max", "column_flux_max", "column_flux_xi",
            "column_budget_closure", "contour_speed", "volume_defect",
            "wall_time_s")
    rows = [{k: r[k] for k in keys} for r in results]
    write_table(out / "crossing.csv", {k: [row[k] for row in rows] for k in keys}, comm)
    p0 = params[0]
    summary = {"case": "interface_frozen_flow", "rows": rows,
               "wedge": [{k: w[k] for k in wkeys} for w in wedges],
               "wedge_settings": {"length": FrozenWedge().length, "xc": FrozenWedge().xc, "t_end": a.wedge_t_end}, "orders": rates(results) if len(results) > 1 else {},
               "settings": {"x1": p0.geometry[0], "x2": p0.x2, "zc": p0.zc, "R": p0.R, "speed_over_c": 1.0,
                            "t_end": a.t_end, "dt": a.dt, "bin_width": p0.bin_width, "inflow_skip": p0.inflow_skip, "length_up": p0.length_up,
                            "length_down": p0.length_down, "cls_eps_cells": p0.cls_eps,
                            "dx_cells": p0.dx_cells, "cls_eps_abs": p0.cls_eps_abs, "ranks": comm.size},
               "units": "lengths h_inf, velocities c (the Fr 0.5 case's), times h_inf/sqrt(g h_inf)"}
    write_summary(out / "summary.json", summary, comm)
    if comm.rank == 0:
        figure(out / "interface_frozen_flow.png", results, wedges, summary)
        for row in rows:
            print(f"nz {row['nz']:3d}  max|u.n|/c {row['un_max']:.3e}  binned {row['binned_max']:.3e} "
                  f"({row['binned_part']} {row['binned_xi']:.1f})  offset mean {row['offset_mean']:.2e} "
                  f"max {row['offset_max']:.2e}  column flux {row['column_flux_max']:.2e} c h  speed {row['contour_speed']:.2e}  dV {row['volume_defect']:.1e} "
                  f"({row['wall_time_s']:.0f} s)")
        for w in wedges:
            print(f"wedge nz {w['nz']:3d}  the contact point moves at {w['contact_speed']:.4f} c "
                  f"({w['contact_start']:.3f} -> {w['contact_end']:.3f})  dV {w['volume_defect']:.1e}")
        if summary["orders"]:
            print("orders:", {k: [round(v, 2) for v in vs] for k, vs in summary["orders"].items()})
        print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
