"""Two-phase (level-set) front in the seed's regime: Fr = 2 over a dry rough bed (the driver of
validation/front_twophase.py and of `continuum simulate` for a case file with a [twophase]
table).

    python validation/front_twophase.py [--froude 2] [--t-end 100] [--nz 10] [--dx 0.25]
        [--bed-refine 2] [--slip-zone 0.125] [--slip-friction MU_B] [--no-volume-correction]
        [--length-up 40] [--length-down 25] [--eta-air 1e-3] [--rho-air 1e-2] [--contact-slip 0]
        [--out results/front_twophase] [--reuse]
    python validation/front_twophase.py --resume DIR [--t-end T]   (the run's own settings: continues the
        run in DIR from its checkpoint, written every --checkpoint-every 50 steps, at the end
        and on SIGTERM/SIGINT, to the same result as an uninterrupted run)
    python validation/front_twophase.py --compare DIR_A DIR_B
    python validation/front_twophase.py --average DIR T_MIN
    python validation/front_twophase.py --settling DIR   (snapshot-to-snapshot max |ΔH|, body and head;
        the speeds of the H = 0.8, 1/2, 0.2 points and of the tip over the last 10 snapshots)

Defaults: the slip zone at the contact line (the bed is free-slip within 0.125 h∞ = 5 d of the
interface; `--slip-friction MU_B` makes the grains there slide with Coulomb friction),
the bed rows below 0.3 h∞ halved, the global volume correction on (docs/front.md).

Marches `continuum.fem.twophase.TwoPhaseFront` from the seed's α = 1 front; writes snapshots
(snapshots.png: lab-frame u, interface, front-frame streamlines), the history (history.csv,
with `eta_s`, the wall time left), h(ξ), α(ξ), the column's Ī and local Fr (front_profile.csv),
lab-frame u(z) at stations (profiles.csv), the fields for ParaView (fields.xdmf, fields.pvd:
u, p, ψ, I, η; written first, so a failed run keeps them) and their pictures (`continuum
inspect`: front_I_streamlines.png; `--no-pictures` skips them and snapshots.png, tip.png), the comparison with the seed's
fronts (front_comparison.png), α, Ī and Fr along ξ (front_alpha.png), u(z) at the stations
(front_profiles.png), the front rheometry (front_rheometry.png: case 3), u·n/c
along the interface's contour, n out of the grains (contour_un.csv), the
flow's cell-mean divergence (summary.json's ``divergence``: `TwoPhaseFront.cell_divergence`)
and summary.json with the steady-state criteria of the
moving-layer issue, read for a diffuse interface: the interface's own speed (the kinematic
residual) below 1e-3 c, the column flux uniform to 1e-3 c h∞ (the scheme's exact column budget),
the volume conserved to 0.1%; `steady` is false unless all hold. The issue's pointwise
max |u·n|/c < 1e-3 on the surface is reported (`criteria["normal_velocity"]`, `steady_literal`)
but is not part of `steady`: on the diffuse ψ = 1/2 contour it measures the interface scheme's
discretisation, not the state's motion, and an exact steady streamline is crossed by the scheme's
stationary contour at 0.22 c pointwise and 3.7e-3 c per 1 h∞ bin at nz 10
(`continuum.fem.frozen_flow`; docs/front.md, "The verdict on `steady`"). For a sharp surface the
two coincide (u·n is the surface's speed), as on the moving-layer fronts
(`continuum.fem.front`, whose "stationary" criterion is the same reading). An unsteady end state
is labelled so: "at rest" with the criteria it fails when the interface has stopped, else
"transient".
"""
from __future__ import annotations

import argparse
import functools
import json
import math
import os
import signal
import sys
import time

import numpy as np
from mpi4py import MPI

from continuum.errors import SolveError
from continuum.fem.probes import Probe
from continuum.fem.solver import SolverOptions, solve_with_halving
from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
from continuum.front_case import PHYSICS_FLAGS, FrontCase, add_physics_arguments
from continuum.physics.twophase import (front_tip, grid_mode_amplitude, profile_differences,
                                        windowed_normal_flux)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="front_twophase", description=__doc__.splitlines()[0])
    ap.add_argument("--froude", type=float, default=2.0,
                    help="the Froude number of the uniform flow (sets h_inf unless --h-inf)")
    # the physics (FrontCase's defaults: the seed's θ = 27°, fractional law 0.41/0.35/0.38,
    # φ = 0.6, d = 0.2 mm)
    add_physics_arguments(ap, "upstream depth (m); sets the Froude number")
    ap.add_argument("--t-end", type=float, default=100.0)
    ap.add_argument("--nz", type=int, default=10)
    ap.add_argument("--dx", type=float, default=0.25)
    ap.add_argument("--dt-max", type=float, default=0.05)
    ap.add_argument("--length-up", type=float, default=40.0)
    ap.add_argument("--length-down", type=float, default=25.0)
    ap.add_argument("--eta-air", type=float, default=1e-3)
    ap.add_argument("--rho-air", type=float, default=1e-2)
    ap.add_argument("--eps", type=float, default=1e-3)
    ap.add_argument("--snap", type=str, default="1,5,10,20,40,60,90,120,150")
    # 0.5: on cells of 1.5 h∞ upstream the Fr = 2 body grows a grid-scale mode after t ≈ 40
    # (docs/front.md, "The fronts by Froude number"); 1.5 was the default before session 7
    ap.add_argument("--dx-max", type=float, default=0.5)
    ap.add_argument("--out", default="results/front_twophase")
    ap.add_argument("--max-speed", type=float, default=5.0, help="stop when the interface moves faster (units c)")
    ap.add_argument("--contact-slip", type=float, default=0.0,
                    help="level-set-only slip below this many bed rows (the earlier contact line)")
    ap.add_argument("--slip-zone", type=float, default=0.125,
                    help="sliding bed within this distance of the interface (h_inf; 0: no slip)")
    ap.add_argument("--slip-friction", type=float, default=0.0,
                    help="Coulomb friction of the grains in the zone (0: free slip; "
                         "0.76 = mu0 + dmu holds thin sheets)")
    ap.add_argument("--slip-ramp", action="store_true",
                    help="prescribe the bed's speed: 0 in the light fluid and at the contact point, "
                         "-c from the zone's end on (instead of sliding; needs --slip-friction 0). "
                         "Measured at Fr 0.5: the contact point then runs ahead on the interface's "
                         "numerics (docs/front.md)")
    ap.add_argument("--air-escape", type=float, default=0.0,
                    help="rate at which light fluid under grains (below 0.3 h_inf) leaves (0: off)")
    ap.add_argument("--bed-refine", type=int, default=2)
    ap.add_argument("--refine-window", type=float, nargs=2, metavar=("XI_A", "XI_B"),
                    help="columns --dx-window wide over [XI_A, XI_B] (h_inf; the contact point's), "
                         "graded into --dx at 8%% per cell")
    ap.add_argument("--dx-window", type=float, default=0.0625)
    ap.add_argument("--bed-growth", type=float, default=None,
                    help="the rows above the bed's split rows grow by this factor per row (e.g. "
                         "1.1) instead of jumping to 1/nz")
    ap.add_argument("--height", type=float, default=1.5,
                    help="the domain's height Z (h_inf): the light fluid above the flow, open at the top")
    ap.add_argument("--top-growth", type=float, default=None,
                    help="the rows above z = 1.5 h_inf grow by this factor per row up to --height "
                         "(e.g. 1.2; default: uniform 1/nz rows)")
    ap.add_argument("--newton-rtol", type=float, default=1e-6,
                    help="Newton's relative residual tolerance per step (docs/front.md, 'Cost')")
    ap.add_argument("--lag", type=int, default=5,
                    help="a new LU every LAG Newton iterations, GMRES on the last one in between "
                         "(1 = exact Newton)")
    ap.add_argument("--interface", choices=("levelset", "conservative"), default="levelset",
                    help="levelset: φ re-initialised and volume-corrected; conservative: the grain "
                         "fraction ψ in conservation form, sharpened (Olsson-Kreiss)")
    ap.add_argument("--cls-eps", type=float, default=0.5, help="ε of the compression, in cells along n")
    ap.add_argument("--cls-eps-abs", type=float, default=None,
                    help="ε of the compression in h_inf, the same everywhere (instead of --cls-eps)")
    ap.add_argument("--inflow-psi", choices=("sharp", "tanh"), default="sharp",
                    help="grain fraction carried in upstream (the conservative transport's inflow value, the "
                         "level set's volume bookkeeping): sharp, 1 below z = h_inf and 0 above (the "
                         "Bagnold flux exactly); tanh, the interface's own profile")
    ap.add_argument("--pressure", choices=("continuous", "discontinuous"), default="discontinuous",
                    help="discontinuous: Q2-P1disc, the flow's mass kept cell by cell; continuous: "
                         "Taylor-Hood Q2-Q1 (the runs before the thirteenth session)")
    ap.add_argument("--grad-div", type=float, default=0.0,
                    help="γ of a grad-div term γ (div u)(div v) in the momentum equation (rho sqrt(g "
                         "h_inf^3)); 0: none")
    ap.add_argument("--cls-steps", type=int, default=1, help="compression steps per time step")
    ap.add_argument("--cls-rate", type=float, default=1.0,
                    help="compression pseudo-time per unit time (pseudo-step = rate x dt)")
    ap.add_argument("--cls-band", type=float, default=0.5,
                    help="the compression acts within this distance of the interface (h_inf)")
    ap.add_argument("--mist-return", action="store_true",
                    help="the conservative interface's mist (psi farther than 0.5 h_inf into the light "
                         "fluid) put back on the interface each step, volume for volume (at Fr 2 and 3 "
                         "it leaves by the top otherwise)")
    ap.add_argument("--mist-droplets", action="store_true",
                    help="with --mist-return: grains detached from the body (a patch of psi >= 1/2 touching "
                         "neither the inflow column nor the bed) are mist too")
    ap.add_argument("--mist-reach", type=float, default=None,
                    help="with --mist-return: the mist goes back to the interface within this distance "
                         "along xi of where it was (h_inf; default: the whole interface, uniformly)")
    ap.add_argument("--initial-alpha", type=float, default=1.0,
                    help="a run from scratch starts from the seed's front with this alpha (1: a finite tip)")
    ap.add_argument("--initial-cut", type=float, default=0.0,
                    help="the initial front cut to a dry bed where H is below this (0: the whole front; "
                         "an alpha > 1 front has a tail thinner than a cell)")
    ap.add_argument("--inflow-wave", default="", metavar="A:OMEGA[,A:OMEGA...]",
                    help="force the inflow: its lab-frame velocity times 1 + sum A sin(OMEGA t) (t in "
                         "h_inf/sqrt(g h_inf)), the depth kept (validation/forced_waves.py); default: steady")
    ap.add_argument("--cls-bed", type=float, default=0.0,
                    help="the compression fades out below this height (h_inf)")
    ap.add_argument("--reinit-every", type=int, default=5)
    ap.add_argument("--reinit-keep-contact", type=float, default=0.0,
                    help="leave the level set un-re-initialised within this distance (h_inf) of "
                         "the bed's contact points (0: off)")
    ap.add_argument("--no-volume-correction", dest="volume_correction", action="store_false",
                    help="do not shift the level set to the tracked grain volume at each "
                         "re-initialisation")
    ap.add_argument("--reuse", action="store_true", help="redo the comparison from --out's files")
    ap.add_argument("--no-pictures", dest="pictures", action="store_false",
                    help="do not render the fields' pictures at the end: pyvista's (`continuum inspect "
                         "DIR` makes them later) and snapshots.png, tip.png (matplotlib streamlines, "
                         "several seconds); the numbers and the other figures are written")
    ap.add_argument("--checkpoint-every", type=int, default=50,
                    help="write a checkpoint to --out every this many steps (0: only at the end)")
    ap.add_argument("--resume", metavar="DIR",
                    help="continue the run whose checkpoint is in DIR with its own settings (a flag given "
                         "must agree with them; --t-end and --snap may differ)")
    ap.add_argument("--start-from", metavar="DIR",
                    help="start from the state of DIR's checkpoint, with this run's settings (the "
                         "mesh and the interface must be the checkpoint's): a parameter's effect on "
                         "a settled front, written to --out")
    ap.add_argument("--extend-upstream", action="store_true",
                    help="with --remap: a longer --length-up than DIR's; the old inflow column's state "
                         "is continued upstream (the domain-length check on a settled front)")
    ap.add_argument("--remap", action="store_true",
                    help="with --start-from: the checkpoint may be of another mesh covering this "
                         "one (other --dx, --nz, --bed-refine, --refine-window): its fields are "
                         "interpolated, and the volume's bookkeeping restarts there")
    ap.add_argument("--compare", nargs=2, metavar=("DIR_A", "DIR_B"),
                    help="max |ΔH| (where H > 0.1) and Δξ_tip between two runs' transient profiles "
                         "at their common snapshot times; writes DIR_A/convergence.json (or --out's, if given). A run "
                         "directory is read from its transient_profiles.csv or, where that is older or "
                         "missing (a run still marching, a stored checkpoint), from checkpoint.json")
    ap.add_argument("--bins", type=float, metavar="W",
                    help="with --compare (not --mean): also max |ΔH| in bins of ξ of width W h_inf at "
                         "each common time (where along the layer the runs differ), in convergence.json")
    ap.add_argument("--last", action="store_true",
                    help="with --compare: each run's last snapshot, whatever their times")
    ap.add_argument("--align", action="store_true",
                    help="with --compare: B shifted so that its H = 1/2 point is A's (the shapes; a "
                         "settled front's position is set by its grain volume, its history)")
    ap.add_argument("--mean", nargs=2, type=float, metavar=("T_A", "T_B"),
                    help="with --compare: the two runs' time means (snapshots at t >= T_A, T_B), "
                         "aligned at H = 1/2, by bands of H; writes DIR_A/mean_comparison.json (or --out's)")
    ap.add_argument("--until", nargs=2, type=float, metavar=("T_A_END", "T_B_END"),
                    help="with --mean: the windows end there (two windows of one run: DIR_A = DIR_B, "
                         "the means' own scatter)")
    ap.add_argument("--average", nargs=2, metavar=("DIR", "T_MIN"),
                    help="the mean of a run's snapshots at t >= T_MIN against the seed's fronts "
                         "(a statistically steady front); writes DIR/average.json and "
                         "DIR/average_comparison.png (or into --out, if given); DIR may be a run "
                         "still marching or a stored checkpoint (its physics from checkpoint.json)")
    ap.add_argument("--settling", metavar="DIR",
                    help="how fast DIR's front still changes: max |ΔH| (where H > 0.1), its ξ and "
                         "|ΔH|/Δt between consecutive snapshots, in the body (ξ more than 2 h_inf "
                         "behind the last snapshot's H = 1/2 point) and the head, and the speeds "
                         "of the H = 0.8, 1/2, 0.2 points, the tip and the length over the last "
                         "10 snapshots; writes DIR/settling.json")
    ap.add_argument("--crossing", metavar="DIR",
                    help="the flow through the contour of DIR's checkpoint, measured again (the "
                         "pointwise max |u·n|/c and its means over bins of 0.5, 1 and 2 h_inf away "
                         "from the contact points); writes DIR/crossing.json")
    return ap


def crossing_of_checkpoint(path: str, widths=(0.5, 1.0, 2.0), radius: float = 0.5, comm=MPI.COMM_WORLD) -> dict:
    """The contour's crossing of a run's checkpointed state with the current measuring code
    (`contour_normal_velocity`, `windowed_normal_flux`): summaries written before the contour's
    segments were oriented (fifteenth session) mixed the normals' signs in the bins."""
    a = args_of_checkpoint(path)
    tp = TwoPhaseFront(make_case(a), settings_from_args(a), comm=comm)
    tp.load_checkpoint(path)
    tp.u_ls.interpolate(tp.U.sub(0))      # the advecting velocity of the next step (`advect`)
    tp.u_ls.x.scatter_forward()
    r = tp.contour_normal_velocity(profile=True)
    P = r.pop("profile")
    cps = tp.contact_points()
    bins = {}
    for w in widths:
        b = windowed_normal_flux(P[:, 0], P[:, 2], P[:, 3], width=w, exclude=cps, z=P[:, 1], radius=radius)
        bins[f"{w:g}"] = {"max": b["max"], "xi": b["xi"]}
    return {"t": tp.t, "pointwise": r, "binned": bins, "contact_points": cps.tolist(),
            "contact_radius": radius}


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    out_given = "out" in explicit_args(argv)

    def report_dir(d):
        # a report goes with the run it reads (DIR_A), or to --out when given: a stored
        # checkpoint under validation/ stays as it is
        r = a.out if out_given else d
        os.makedirs(r, exist_ok=True)
        return r

    if a.crossing:
        res = crossing_of_checkpoint(a.crossing)
        if MPI.COMM_WORLD.rank == 0:
            with open(os.path.join(a.crossing, "crossing.json"), "w") as f:
                json.dump(res, f, indent=1)
            print(json.dumps(res, indent=1))
        return 0
    if a.settling:
        res = settling_of_run(a.settling)
        with open(os.path.join(report_dir(a.settling), "settling.json"), "w") as f:
            json.dump(res, f, indent=1)
        for r in res["pairs"]:
            print(f"t {r['t_a']:g} -> {r['t_b']:g}: max |dH| {r['max_dH']:.3g} at xi {r['xi']:.3g} "
                  f"({r['rate']:.3g} per unit time); body {r['body']:.3g}, head {r['head']:.3g}")
        v = res["track_rates"]
        print(f"over t {v['t_first']:g}-{v['t_last']:g}, in h_inf per unit time: H = 0.8 at "
              f"{v['xi_0.8']:+.3g}, 1/2 at {v['xi_0.5']:+.3g}, 0.2 at {v['xi_0.2']:+.3g}, the tip at "
              f"{v['tip']:+.3g}; the length 0.2-0.8 {v['length']:+.3g}, the tip from H = 1/2 "
              f"{v['tip_from_half']:+.3g}")
        if "volume" in res:
            vt = res["volume"]
            print(f"grain volume {vt['volume'][0]:.7g} -> {vt['volume'][-1]:.7g} h_inf^2 (t {vt['t'][0]:g}-"
                  f"{vt['t'][-1]:g}): {vt['rate_all']:+.3g} per unit time, {vt['rate_last']:+.3g} over "
                  f"the last {TRACK_LAST} snapshots (no boundary but the inflow's may carry grains)")
        return 0
    if a.average:
        dest = report_dir(a.average[0])
        res = average_front(a.average[0], float(a.average[1]), dest)
        with open(os.path.join(dest, "average.json"), "w") as f:
            json.dump(res, f, indent=1)
        print(json.dumps(res, indent=1))
        return 0
    if a.mean and not a.compare:
        print(f"front_twophase: error: mean = {a.mean[0]:g} {a.mean[1]:g}: valid only with "
              f"--compare DIR_A DIR_B", file=sys.stderr)
        return 2
    if a.until and not a.mean:
        print(f"front_twophase: error: until = {a.until[0]:g} {a.until[1]:g}: valid only with "
              f"--compare DIR_A DIR_B --mean T_A T_B", file=sys.stderr)
        return 2
    if a.bins is not None and (a.mean or not a.compare):
        print(f"front_twophase: error: bins = {a.bins:g}: valid only with --compare DIR_A DIR_B "
              f"(the snapshots at common times, not --mean)", file=sys.stderr)
        return 2
    if a.compare and a.mean:
        ends = a.until if a.until else (math.inf, math.inf)
        for t0, t1 in zip(a.mean, ends):
            if not t1 > t0:
                print(f"front_twophase: error: until = {t1:g}: valid range is (T = {t0:g}, inf)", file=sys.stderr)
                return 2
        res = compare_means(a.compare[0], a.mean[0], a.compare[1], a.mean[1], *ends)
        with open(os.path.join(report_dir(a.compare[0]), "mean_comparison.json"), "w") as f:
            json.dump(res, f, indent=1)
        for k in ("a", "b"):
            r = res[k]
            print(f"{k} {r['dir']}: mean of {r['snapshots']} snapshots, t = {r['t'][0]:g}-{r['t'][1]:g}, "
                  f"max std H {r['max_std_H']:.3g}, length 0.2-0.8 {r['length_0.2_0.8']:.4g}, "
                  f"contact {r['contact']}")
        for k, v in res.items():
            if isinstance(v, dict) and "max_dH" in v:
                print(f"{k}: max |dH| {v['max_dH']:.3g} at xi {v['xi']:.3g} (H {v['H']:.3g} in A, "
                      f"{v['H_b']:.3g} in B), "
                      f"rms {v['rms_dH']:.3g} over {v['columns']} columns")
        return 0
    if a.compare:
        if a.bins is not None and not a.bins > 0:
            print(f"front_twophase: error: bins = {a.bins:g}: valid range is (0, inf) h_inf", file=sys.stderr)
            return 2
        res = compare_transients(*a.compare, last=a.last, align=a.align, bins=a.bins)
        with open(os.path.join(report_dir(a.compare[0]), "convergence.json"), "w") as f:
            json.dump(res, f, indent=1)
        for r in res:
            print(" ".join(f"{k} {v:.4g}" for k, v in r.items() if k != "bins"))
            if "bins" in r:
                print("  max |dH| by xi: " + ", ".join(f"[{lo:g}, {hi:g}) {m:.2g}" for lo, hi, m, _ in r["bins"]))
        return 0
    if a.reuse:
        summ = json.load(open(os.path.join(a.out, "summary.json")))
        case = case_from_summary(summ)
        summ["comparison"] = compare(a.out, case, state_suffix(summ))
        json.dump(summ, open(os.path.join(a.out, "summary.json"), "w"), indent=1, default=float)
        print(json.dumps(summ["comparison"], indent=1))
        return 0
    comm = MPI.COMM_WORLD
    rank0 = comm.rank == 0
    if a.resume:
        a.out = a.resume
        if not os.path.isfile(os.path.join(a.resume, "checkpoint.json")):
            if rank0:
                print(f"front_twophase: error: resume = {a.resume}: valid range is a directory with "
                      f"checkpoint.json (none there)", file=sys.stderr)
            return 2
        saved = json.load(open(os.path.join(a.resume, "checkpoint.json")))["settings"]
        saved = {**OLD_DEFAULTS, **saved}
        # the flags not given take the run's own settings; a flag given must agree with them
        given = explicit_args(argv)
        for k, v in saved.items():
            if k not in given and hasattr(a, k):
                setattr(a, k, v)
        mine = run_settings(a)
        diff = {k: (saved.get(k), v) for k, v in mine.items() if saved.get(k) != v}
        if diff:
            k, (was, now) = next(iter(diff.items()))
            if rank0:
                print(f"front_twophase: error: {k} = {now}: valid range is {was} (the checkpoint's; "
                      f"a resumed run keeps its settings)", file=sys.stderr)
            return 2
    if a.remap and not a.start_from:
        if rank0:
            print("front_twophase: error: remap: valid only with --start-from DIR", file=sys.stderr)
        return 2
    if a.start_from:
        err = start_from_error(a)
        if err:
            if rank0:
                print(f"front_twophase: error: {err}", file=sys.stderr)
            return 2
    check_march_args(a)
    case = make_case(a)
    s = settings_from_args(a)
    # the seed's α = 5/4 front at the inflow: below 0.99 the inflow's H = 1 shapes the front's
    # tail (the issue asks that a domain 1.5 times longer change H by < 1%)
    h_inflow = theory_H_at_inflow(case, a.length_up)
    if h_inflow < INFLOW_H_MIN and rank0:
        print(f"warning: length_up = {a.length_up:g} h_inf is shorter than the relaxation length: "
              f"the alpha = 5/4 front has H = {h_inflow:.3f} there (< {INFLOW_H_MIN:g}), the inflow "
              f"imposes 1", file=sys.stderr, flush=True)
    os.makedirs(a.out, exist_ok=True)
    tp = TwoPhaseFront(case, s, comm=comm,
                       options=SolverOptions(max_it=40, rtol=a.newton_rtol, lag=a.lag))
    tp.initial_state()
    dofs = tp.W.dofmap.index_map.size_global * tp.W.dofmap.index_map_bs
    xg = np.linspace(-20.0, a.length_down, 8 * int(a.length_down + 20) + 1)
    zg = np.linspace(0.0, s.height, int(round(40 * s.height)) + 1)     # 0.025 h_inf apart
    P = Probe(tp.msh, np.array([[x, z] for z in zg for x in xg]))
    snaps, hist, profiles, stress_rows = [], [], [], []
    times = sorted(float(t) for t in a.snap.split(",") if float(t) <= a.t_end)
    dt_nom, dt_prev, n, t0 = 0.005, None, 0, time.perf_counter()
    failure, halvings, burst_snapped = None, 0, False
    rep, rate = None, None     # the last accepted step's Newton report and interface speed
    if a.resume:
        meta = tp.load_checkpoint(a.resume)
        L = meta["loop"]
        n, dt_nom, dt_prev, halvings = L["n"], L["dt_nom"], L["dt_prev"], L["halvings"]
        burst_snapped, hist = L["burst_snapped"], L["hist"]
        profiles = [tuple(r) for r in L["profiles"]]
        # (in the loop of the eighteenth session's first checkpoints, since in snapshots.npz)
        stress_rows = [tuple(r) for r in L.get("stress", [])]
        t0 -= L["wall"]
        times = [t for t in times if t > tp.t + 1e-9]
        if os.path.isfile(os.path.join(a.resume, "snapshots.npz")):
            z = np.load(os.path.join(a.resume, "snapshots.npz"))
            snaps = [(float(t), uu, ph) for t, uu, ph in zip(z["t"], z["u"], z["phi"])]
            if "stress" in z.files:
                stress_rows = [tuple(r) for r in z["stress"]]
        if rank0:
            print(f"resumed at t = {tp.t:.4g}, step {n}", flush=True)
    elif a.start_from:
        # the state and the stepping (BDF2 levels, dt) of the checkpoint; this run's history
        z_old = checkpoint_settings(a.start_from)["height"]
        extend_top = a.remap and a.height > z_old
        L = tp.load_checkpoint(a.start_from, remap=a.remap, extend_upstream=a.extend_upstream,
                               extend_top=extend_top)["loop"]
        tp.restart_volume_count()      # this run's mass error, not the source run's
        n, dt_nom, dt_prev = L["n"], L["dt_nom"], L["dt_prev"]
        times = [t for t in times if t > tp.t + 1e-9]
        if rank0:
            how = (f", remapped (grain volume {tp.remap_volume_change:+.2e} relative)" if a.remap else "")
            if extend_top:
                how += f"; the light fluid continued from z = {z_old:g} to {a.height:g} h_inf"
            print(f"started from {a.start_from} at t = {tp.t:.4g}, step {n}{how}", flush=True)

    def snapshot(dt_last):
        uu = P(tp.U.sub(0).collapse())
        ph = P(tp.phi)
        snaps.append((tp.t, uu.reshape(len(zg), len(xg), 2), ph.reshape(len(zg), len(xg))))
        cs = tp.columns()    # for convergence checks of the transient at fixed t
        profiles.extend((tp.t, x, h, al) for x, h, al in zip(cs["xi"], cs["h"], cs["alpha"]))
        # case 3's balance at each snapshot, for its time mean (`--average`; collective)
        st = tp.stress_columns(dt=dt_last)
        stress_rows.extend(zip([tp.t] * len(cs["xi"]), cs["xi"], *(st[k] for k in STRESS_KEYS)))

    def checkpoint():
        loop = {"n": n, "dt_nom": dt_nom, "dt_prev": dt_prev, "halvings": halvings,
                "burst_snapped": burst_snapped, "hist": hist, "profiles": profiles,
                "wall": time.perf_counter() - t0}
        if rank0 and snaps:
            # the snapshots' column stresses here, not in checkpoint.json (~90 kB a snapshot as
            # JSON): a checkpoint kept without this file resumes without them, as without the
            # snapshots, and a time mean after it has them all (`mean_stress`)
            np.savez(os.path.join(a.out, "snapshots.tmp.npz"), t=np.array([q[0] for q in snaps]),
                     u=np.array([q[1] for q in snaps]), phi=np.array([q[2] for q in snaps]),
                     stress=np.array(stress_rows, dtype=float).reshape(-1, 2 + len(STRESS_KEYS)))
            os.replace(os.path.join(a.out, "snapshots.tmp.npz"), os.path.join(a.out, "snapshots.npz"))
        # with the snapshot times, which a resume takes when --snap is not given (before, it fell
        # back to the default times and left the continued run without snapshots: found on a
        # resumed nz 20 run, fifteenth session); a --snap given on resume overrides them
        tp.save_checkpoint(a.out, {"settings": {**run_settings(a), "snap": a.snap}, "loop": loop})
    # SIGTERM / SIGINT / SIGUSR1: finish the step, write everything, exit non-zero. Under
    # OpenMPI's mpirun, Ctrl-C (SIGINT to mpirun) reaches the ranks as SIGTERM followed by SIGKILL
    # after odls_base_sigkill_timeout (1 s), shorter than a step: SIGUSR1 to mpirun is forwarded
    # as it is, and OMPI_MCA_odls_base_sigkill_timeout=30 gives Ctrl-C the time (mpirun then
    # waits twice the timeout before it exits: measured)
    stop = []

    def _stop(signum, _frame):
        stop.append(signal.Signals(signum).name)
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGUSR1):
        signal.signal(sig, _stop)
    if rank0 and comm.size > 1:
        print("to stop with a checkpoint: kill -USR1 <mpirun's pid> (Open MPI 4: Ctrl-C needs "
              "OMPI_MCA_odls_base_sigkill_timeout=30 in mpirun's environment; Open MPI 5 kills at once)",
              flush=True)
    run_start = (tp.t, time.perf_counter() - t0)     # for the progress rows' eta_s
    while tp.t < a.t_end - 1e-12:
        n += 1
        dt_nom = min(dt_nom * 1.2, a.dt_max) if n > 1 else dt_nom
        dt = dt_nom
        if times and times[0] - tp.t > 1e-9:   # land on the snapshot times (comparisons)
            dt = min(dt, times[0] - tp.t)
        scheme = "bdf2" if n > 1 else "be"
        try:
            rep, dt, retries = solve_with_halving(lambda d: tp.step(d, dt_prev, scheme), dt, 6)
        except SolveError as e:
            failure = f"t = {tp.t:.3f}, step {n}, dt {dt:.2e} after 6 halvings: {e}"
            break
        halvings += retries
        if retries:
            dt_nom = dt
        rate = tp.accept(dt, n)
        dt_prev = dt
        if rate > a.max_speed:
            failure = (f"t = {tp.t:.3f}, step {n}: the interface moves at {rate:.3g} c "
                       f"(> {a.max_speed:g} c): the flow bursts")
        if n % 10 == 0:
            row = history_row(tp, n, dt, halvings, rep, rate, time.perf_counter() - t0, a.t_end, run_start)
            hist.append(row)
            if rank0:
                print(" ".join(f"{k} {v:.4g}" for k, v in row.items()), flush=True)
        burst = rate > 1.0 and not burst_snapped       # the interface faster than c: snap it
        if burst:
            burst_snapped = True
            X = tp.V0.tabulate_dof_coordinates()
            acc = np.abs(tp.U.sub(0).collapse().x.array - tp.U_nm1.sub(0).collapse().x.array).reshape(-1, 2)
            k = int(np.argmax(acc.max(axis=1)))
            if rank0:
                print(f"burst at t = {tp.t:.3f}: interface speed {rate:.3g} c; largest velocity change "
                      f"{acc[k].max():.3g} at ξ = {X[k, 0]:.3f}, z = {X[k, 1]:.3f} (rank 0's part)", flush=True)
        # collective: a signal forwarded to the ranks reaches them at different steps
        signalled = comm.allgather(stop[0] if stop else None)
        if any(signalled) and failure is None:
            failure = f"interrupted ({next(x for x in signalled if x)}) at t = {tp.t:.3f}, step {n}"
        # the end state is always a snapshot (a run started from another's state past every
        # --snap time had none, and --compare --last nothing to compare)
        last_step = (failure is None and tp.t >= a.t_end - 1e-12
                     and not (profiles and abs(profiles[-1][0] - tp.t) < 1e-9))
        if burst or failure or last_step or (times and tp.t >= times[0] - 1e-9):
            if times and tp.t >= times[0] - 1e-9 and not (burst or failure):
                times.pop(0)
            snapshot(dt_prev)
        if failure:
            break
        if a.checkpoint_every and n % a.checkpoint_every == 0:
            checkpoint()
    if failure is None or failure.startswith("interrupted"):
        checkpoint()      # a finished or interrupted run can be continued (--resume)
    # the fields for ParaView and `continuum inspect` (fields.xdmf and fields.pvd, SI by the
    # case's scales: `TwoPhaseFront.output_fields`), written first: a run that fails keeps its
    # last fields, and its summary says why
    from continuum.io import results
    results.write_fields(os.path.join(a.out, "fields.xdmf"), tp.msh, tp.output_fields(), case.scales,
                         t=tp.t * case.scales["time"], comm=comm)
    col = tp.columns()
    wet = col["h"] > 0.01
    # the depth-integrated stresses and the bed's (case 3's balance; collective)
    stress = tp.stress_columns(dt=dt_prev)    # dt_prev: the last accepted step (None: none)
    stress["contact"] = tp.contact_points()
    # lab-frame u(z) and ψ(z) over the whole height at columns along the front (profiles.csv)
    from continuum.physics.travelling import _crossing
    from continuum.physics.twophase import profile_stations
    stations = profile_stations(col["xi"], col["h"])
    prof = tp.profiles([col["xi"][i] for _, i in stations])
    from continuum.errors import ParameterError
    try:
        xi_half = _crossing(col["xi"], col["h"], 0.5)
    except ParameterError:      # no H = 1/2 crossing
        xi_half = None
    # the criteria of the final state (the history's rows are every 10 steps)
    last = hist[-1] if hist else {}
    if rep is not None and (not last or last["step"] != n) and (failure is None
                                                                or failure.startswith("interrupted")):
        last = history_row(tp, n, dt_prev, halvings, rep, rate, time.perf_counter() - t0, a.t_end, run_start)
    # the column flux: with the conservative interface the step's exact column budget (the
    # grains' flux across each column relative to the inflow's: `TwoPhaseFront.column_budget`)
    q_key = "flux_max" if tp.conservative else "q_max"
    mass_error = tp.mass_error()
    crit = {"interface_speed": last.get("interface_speed", np.inf) < 1e-3,
            "column_flux": last.get(q_key, np.inf) < 1e-3 * tp.c,
            # the grains kept over the run (not the transport's closure: a loss through the
            # top closes; docs/front.md, "Where the Fr 2 and Fr 3 fronts' grains go")
            "volume": abs(mass_error) < 1e-3,
            # the flow through the interface, |u·n|/c on the contour (the interface's own speed
            # can vanish while the compression holds the contour against the flow)
            "normal_velocity": last.get("un_max", np.inf) < 1e-3}
    summary = {
        "case": "front_twophase", "froude": case.froude_number, "c": tp.c * case.scales["velocity"],
        "physics": physics_of(case),
        "c_nondim": tp.c, "h_inf": case.h, "dofs": int(dofs), "t": tp.t, "steps": n,
        # the interface at rest, the column flux uniform, the grains kept. The contour's
        # crossing is not a criterion of the state: on an exact steady streamline the scheme's
        # own contour is crossed at 0.22 c pointwise and 3.7e-3 c per 1 h∞ bin at nz 10
        # (`continuum.fem.frozen_flow`), the size of the stationary fronts' crossing, so it
        # measures the discretisation (docs/front.md, "The verdict on `steady`")
        "failure": failure, "steady": bool(failure is None and crit["interface_speed"]
                                           and crit["column_flux"] and crit["volume"]),
        # the four criteria as written, the pointwise crossing included
        "steady_literal": bool(failure is None and all(crit.values())),
        "criteria": crit, "last": last, "settings": s.__dict__, "slip_friction": tp.slip_friction,
        "kinematic_residual": last.get("interface_speed"), "mass_error": mass_error,
        # the transport's closure against its own boundary fluxes (round-off), and the grain
        # volume that left by each boundary since `since_t` (in: the inflow's edge, the only
        # one grains may cross; before the twenty-second session's checkpoints not counted)
        "transport_closure": tp.volume_defect,
        "volume_start": tp.volume0,      # the grain volume (h∞², per unit width) mass_error is of
        "grain_outflow": ({"since_t": tp.V_out_since, **tp.V_out} if tp.conservative else None),
        # with --mist-return: the mist put back on the interface since since_t (what would have
        # risen with the light fluid and left by the top)
        "mist_returned": tp.mist_returned if tp.conservative else None,
        "droplets_returned": tp.droplets_returned if tp.conservative else None,
        "wall_time_s": time.perf_counter() - t0,
        "theory_H_at_inflow": h_inflow,
        # the H = 1/2 point (m, in the front's frame: `continuum inspect` centres its picture there)
        "xi_half_m": None if xi_half is None else xi_half * case.h,
        # profiles.csv's stations (its columns z_k, u_k, psi_k): the column and its ξ (m)
        "profile_stations": [{"name": nm, "k": k, "column": int(i), "xi_m": float(col["xi"][i]) * case.h}
                             for k, (nm, i) in enumerate(stations)],
        "started_from": a.start_from,
        "remap_volume_change": getattr(tp, "remap_volume_change", None),
        # where the grains enter and leave (with inflow_psi = "tanh" the light fluid's inflow
        # carries ψ's tail: docs/front.md, "An exact inflow")
        "boundary_budget": tp.boundary_budget() if tp.conservative else None,
        # the criterion's max |q| over the wet columns, and where the nose is left out
        "column_flux": {"max_abs": float(np.abs(col["q"][wet]).max()),
                        "spread_H_gt_0.1": float(np.ptp(col["q"][col["h"] > 0.1])),
                        "mean_H_gt_0.1": float(np.mean(col["q"][col["h"] > 0.1])),
                        "criterion": 1e-3 * tp.c},
    }
    # the flow through the contour segment by segment (contour_un.csv), and the flow's local
    # mass defect, which sets it in the body with Q2-Q1 (docs/front.md, "Mass cell by cell")
    un_profile = tp.contour_normal_velocity(profile=True)["profile"]
    summary["divergence"] = tp.cell_divergence()
    # the net crossing per unit length over bins of 1 h∞ away from the contact points: the
    # pointwise u·n alternates where the cell-by-cell contour steps across rows, the bin mean
    # keeps a net crossing (a diagnostic beside the criterion, which stays pointwise)
    width, radius = 1.0, 0.5
    win = windowed_normal_flux(un_profile[:, 0], un_profile[:, 2], un_profile[:, 3], width=width,
                               exclude=tp.contact_points(), z=un_profile[:, 1], radius=radius)
    summary["normal_velocity_binned"] = {"max_away": win["max"], "xi": win["xi"], "width": width,
                                         "contact_radius": radius}
    budget = tp.column_budget() if tp.budget_ready else None
    if budget is not None:
        summary["column_flux"]["budget"] = budget_summary(budget, col, tp.contact_points(), radius)
    if rank0:
        with open(os.path.join(a.out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=1, default=float)
        with open(os.path.join(a.out, "history.csv"), "w") as f:
            if hist:
                keys = list(hist[-1])     # rows of a run resumed from an older checkpoint may
                f.write(",".join(keys) + "\n")    # lack a later column: NaN there
                for r in hist:
                    f.write(",".join(f"{r.get(k, float('nan')):.8g}" for k in keys) + "\n")
        L = case.h
        with open(os.path.join(a.out, "transient_profiles.csv"), "w") as f:
            f.write("t,xi,h,alpha\n")     # nondimensional (h_inf, sqrt(g h_inf))
            for r in profiles:
                f.write(",".join(f"{v:.8g}" for v in r) + "\n")
        if stress_rows:
            with open(os.path.join(a.out, "transient_stress.csv"), "w") as f:
                f.write(",".join(("t", "xi") + STRESS_KEYS) + "\n")    # units ρ_b g h∞²
                for r in stress_rows:
                    f.write(",".join(f"{v:.10g}" for v in r) + "\n")
        with open(os.path.join(a.out, "front_profile.csv"), "w") as f:
            # xi, h in m; alpha, the column's mean inertial number and local Froude number
            # (`TwoPhaseFront.columns`) dimensionless; q front-frame, in h_inf sqrt(g h_inf)
            f.write("xi,h,alpha,q,I_mean,froude_local\n")
            for x, h, al, q, im, fr in zip(col["xi"], col["h"], col["alpha"], col["q"], col["I_mean"],
                                           col["froude_local"]):
                f.write(",".join(f"{v:.12g}" for v in (x * L, h * L, al, q, im, fr)) + "\n")
        # the moving layer's layout (z_k, u_k: m, m/s; `continuum.fem.front.run_front`) and psi_k
        results.write_table(os.path.join(a.out, "profiles.csv"),
                            {f"{name}_{k}": arr for k, (z, u, ps) in enumerate(prof.values())
                             for name, arr in (("z", z * L), ("u", u * case.scales["velocity"]),
                                               ("psi", ps))})
        if budget is not None:
            write_budget(os.path.join(a.out, "column_budget.csv"), budget, col)
        with open(os.path.join(a.out, "contour_un.csv"), "w") as f:
            f.write("xi,z,un_over_c,ds\n")   # h_inf; the segments' midpoints, u·n/c (n out of the grains), lengths
            for r in un_profile:
                f.write(",".join(f"{v:.8g}" for v in r) + "\n")
        suffix = state_suffix(summary)
        if a.pictures:
            _figure(os.path.join(a.out, "snapshots.png"), xg, zg, snaps, tp.c, suffix)
        profile_figures(a.out, col, prof, stations, case, suffix)
        summary["comparison"] = compare(a.out, case, suffix, stress=stress)
        with open(os.path.join(a.out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=1, default=float)
        pictures(a.out, a.pictures)
        print(json.dumps({k: summary[k] for k in ("steady", "failure", "t", "steps", "dofs", "wall_time_s")}))
    return 0 if failure is None else 1


def pictures(out, render: bool = True) -> None:
    """The fields' pictures by `continuum inspect` (velocity, p, I, and the front coloured by
    the grains' I with streamlines in the front's frame, front_I_streamlines.png), in a separate
    process as the moving layer's (VTK's renderer next to PETSc/MPI; pyvista is the optional
    [view] extra); a failure is reported, not raised. ``render`` False (--no-pictures): only says
    how to make them (~3 s)."""
    import subprocess
    if not render:
        print(f"pictures: by `continuum inspect {out}`", flush=True)
        return
    try:
        r = subprocess.run([sys.executable, "-m", "continuum", "inspect", str(out)], capture_output=True,
                           text=True, timeout=600)
        ok, why = r.returncode == 0, (r.stderr.strip().splitlines() or [""])[-1]
    except (OSError, subprocess.TimeoutExpired) as e:
        ok, why = False, str(e)
    print("pictures: written by continuum inspect" if ok else f"pictures: none (continuum inspect "
          f"failed: {why})", flush=True)


PHYSICS = PHYSICS_FLAGS       # command-line flag -> FrontCase field
RESUME_KEYS = ("froude", "nz", "dx", "dt_max", "length_up", "length_down", "eta_air", "rho_air", "eps",
               "dx_max", "max_speed", "contact_slip", "slip_zone", "slip_friction", "slip_ramp", "air_escape",
               "bed_refine", "bed_growth", "refine_window", "dx_window", "reinit_every",
               "reinit_keep_contact", "volume_correction", "newton_rtol", "lag", "interface", "cls_eps",
               "cls_eps_abs", "inflow_psi", "pressure", "grad_div", "cls_steps", "cls_rate", "cls_bed",
               "cls_band", "mist_return", "mist_droplets", "mist_reach", "height", "top_growth", "inflow_wave",
               "initial_alpha", "initial_cut", *PHYSICS)
# the columns of transient_stress.csv after t and ξ: `TwoPhaseFront.stress_columns` at each
# snapshot, with the time term T (units ρ_b g h∞²; I_bed dimensionless), for case 3's balance on
# the time-mean front (`average_front`)
STRESS_KEYS = ("h_grains", "S", "S_hydrostatic", "A", "T", "m1", "m2", "tau_b", "p_bed", "I_bed")
# the values of settings added later, in checkpoints written before them
OLD_DEFAULTS = {"bed_growth": None, "refine_window": None, "dx_window": 0.0625, "slip_ramp": False,
                "newton_rtol": 1e-10, "lag": 1, "interface": "levelset", "cls_eps": 0.5, "cls_eps_abs": None,
                "inflow_psi": "tanh", "pressure": "continuous", "grad_div": 0.0,
                "cls_steps": 1, "cls_rate": 1.0, "cls_bed": 0.0, "cls_band": 0.5, "mist_return": False,
                "height": 1.5, "top_growth": None, "mist_droplets": False, "mist_reach": None,
                "inflow_wave": "", "initial_alpha": 1.0, "initial_cut": 0.0,
                **{k: None for k in PHYSICS}}


def history_row(tp, n, dt, halvings, rep, rate, wall, t_end=None, start=None) -> dict:
    """One row of history.csv: the step, the interface speed, volume, column flux, tip and
    contact points, and the conservative interface's bounds, mist and column budget (collective).
    With ``t_end`` and ``start`` = (t, wall) where this process started marching: ``eta_s``, the
    estimated wall time (s) left to t_end at this process's wall time per unit simulated time."""
    col = tp.columns()
    cps = tp.contact_points()
    wet = col["h"] > 0.01
    row = {"t": tp.t, "step": n, "dt": dt, "halvings": halvings, "newton": rep["iterations"],
           "interface_speed": rate,
           "volume_defect": tp.volume_defect, "shift": tp.shift,
           "q_max": float(np.abs(col["q"][wet]).max()),
           "xi_tip": float(col["xi"][wet].max()),
           "xi_contact": float(cps[-1]) if len(cps) else float("nan"),
           "n_contacts": len(cps), "n_trapped": tp.n_trapped,
           "alpha_min": float(np.nanmin(np.where(col["h"] > 0.05, col["alpha"], np.nan))),
           # the body's grid-scale mode (20 h∞ behind the initial H = 1/2 point)
           "grid_mode": grid_mode_amplitude(col["xi"], col["h"], -20.0),
           "wall": wall}
    if t_end is not None and start is not None:
        row["eta_s"] = max(t_end - tp.t, 0.0) * (wall - start[1]) / max(tp.t - start[0], 1e-12)
    un = tp.contour_normal_velocity()
    row["un_max"], row["un_max_away"] = un["max"], un["max_away"]
    row["div_cut_max"] = tp.cell_divergence()["cut_max"]
    row["un_xi"], row["un_z"] = un["xi"], un["z"]
    row["un_xi_away"], row["un_z_away"] = un["xi_away"], un["z_away"]
    if tp.conservative:
        row["psi_min"], row["psi_max"] = tp.psi_bounds()
        row["mist"] = tp.mist()
        row["flow_volume_defect"] = tp.flow_volume() / tp.volume() - 1.0
        # the grain volume leaving Ω per unit time in the step, in all and by boundary (V_target's
        # and V_out's bookkeeping: a loss is located by them; docs/front.md, "Where the Fr 2 and
        # Fr 3 fronts' grains go")
        row["outflow"] = tp._pending_flux / dt
        row["mass_error"] = tp.mass_error()
        row["mist_returned"] = tp.mist_returned
        row["droplets_returned"] = tp.droplets_returned
        for name in ("in", "top", "down", "bed"):
            row[f"outflow_{name}"] = tp._pending_by.get(name, 0.0) / dt
        row.update(budget_row(tp.column_budget(), wet))
    return row


BUDGET_PIECES = ("advective", "supg", "compression", "storage", "boundary")


def budget_row(b: dict, wet) -> dict:
    """History columns of a column budget over the wet columns: the largest |grains' flux
    relative to the inflow| (the criterion's), |compression flux|, |SUPG flux|, and the closure
    of the discrete balance (round-off)."""
    return {"flux_max": float(np.abs(b["flux"][wet]).max()),
            "cmp_flux_max": float(np.abs(b["compression"][wet]).max()),
            "supg_flux_max": float(np.abs(b["supg"][wet]).max()),
            "budget_closure": float(np.abs(b["closure"]).max())}


def budget_summary(b: dict, col: dict, contact_points=(), radius: float = 0.5) -> dict:
    """The column budget where H > 0.1 and in the nose (0.01 < H <= 0.1), for summary.json; and
    its largest grain flux over the wet columns (H > 0.01) farther than ``radius`` from every
    contact point, where the diffuse contact point's own creep (0.14 c at nz 10 on a frozen
    stagnation point, docs/front.md) is not what the flow carries (a diagnostic: the criterion
    takes every wet column)."""
    out = {"closure": float(np.abs(b["closure"]).max())}
    far = col["h"] > 0.01
    for xc in contact_points:
        far &= np.abs(b["xi"] - xc) > radius
    if far.any():
        k = int(np.argmax(np.abs(b["flux"][far])))
        out["away_from_contact"] = {"flux_max_abs": float(abs(b["flux"][far][k])),
                                    "xi": float(b["xi"][far][k]), "radius": radius}
    for name, sel in (("H_gt_0.1", col["h"] > 0.1), ("nose", (col["h"] > 0.01) & (col["h"] <= 0.1))):
        if not sel.any():
            continue
        out[name] = {"flux_max_abs": float(np.abs(b["flux"][sel]).max()),
                     "flux_spread": float(np.ptp(b["flux"][sel])),
                     **{f"{k}_max_abs": float(np.abs(b[k][sel]).max())
                        for k in ("compression", "supg", "storage")}}
    return out


def write_budget(path, b: dict, col: dict) -> None:
    """column_budget.csv: per cell column (nondimensional: h∞, sqrt(g h∞)), the column depth of
    ψ, the midpoint ∫ψ u dz, the grains' flux relative to the inflow and the budget's pieces."""
    keys = ("flux",) + BUDGET_PIECES + (("mist_return",) if "mist_return" in b else ()) + ("closure",)
    with open(path, "w") as f:
        f.write("xi,h,q_midpoint," + ",".join(keys) + "\n")
        for r in range(len(b["xi"])):
            f.write(",".join(f"{v:.10g}" for v in (b["xi"][r], col["h"][r], col["q"][r],
                                                   *(b[k][r] for k in keys))) + "\n")


# what a run started from another's state (--start-from) must share with it: the mesh, the
# interface's fields
MESH_KEYS = ("froude", "nz", "dx", "length_up", "length_down", "dx_max", "bed_refine", "bed_growth",
             "refine_window", "dx_window", "interface", "pressure", "h_inf", "height", "top_growth")
# what --remap lets differ (the fields are interpolated; the domain must lie inside the old one)
REMAP_KEYS = ("nz", "dx", "length_up", "length_down", "dx_max", "bed_refine", "bed_growth", "refine_window",
              "dx_window", "pressure", "height", "top_growth")


def checkpoint_settings(path) -> dict:
    """The settings of the run whose checkpoint is in ``path``, with OLD_DEFAULTS for those added
    after it."""
    return {**OLD_DEFAULTS, **json.load(open(os.path.join(path, "checkpoint.json")))["settings"]}


def start_from_error(a) -> str | None:
    """The one-line reason why --start-from cannot start from its directory, or None."""
    path = os.path.join(a.start_from, "checkpoint.json")
    if a.resume:
        return "start_from: give --resume or --start-from, not both"
    if not os.path.isfile(path):
        return f"start_from = {a.start_from}: valid range is a directory with checkpoint.json (none there)"
    saved = checkpoint_settings(a.start_from)
    mine = run_settings(a)
    if a.extend_upstream and not a.remap:
        return "extend_upstream: valid only with --remap"
    if a.remap:
        for k in ("length_up", "length_down"):
            if k == "length_up" and a.extend_upstream:
                continue
            if mine[k] > saved[k]:
                return (f"{k} = {mine[k]}: valid range is (0, {saved[k]}] with --remap (the domain of "
                        f"{a.start_from}'s checkpoint)")
    for k in MESH_KEYS:
        if a.remap and k in REMAP_KEYS:
            continue
        if saved.get(k) != mine.get(k):
            return (f"{k} = {mine.get(k)}: valid range is {saved.get(k)} (the mesh and interface of "
                    f"{a.start_from}'s checkpoint)")
    return None


def settings_from_args(a) -> TwoPhaseSettings:
    """The solver's settings from the driver's parsed arguments (validated by TwoPhaseSettings)."""
    return TwoPhaseSettings(length_up=a.length_up, length_down=a.length_down, dx_front=a.dx, nz=a.nz,
                            dx_max=a.dx_max, contact_slip=a.contact_slip, bed_refine=a.bed_refine,
                            dx_window=a.dx_window, bed_growth=a.bed_growth,
                            refine_window=None if a.refine_window is None else tuple(a.refine_window),
                            slip_zone=a.slip_zone, slip_friction=a.slip_friction,
                            slip_ramp=a.slip_ramp, air_escape=a.air_escape,
                            volume_correction=a.volume_correction,
                            reinit_every=a.reinit_every, reinit_keep_contact=a.reinit_keep_contact,
                            eta_air=a.eta_air, rho_ratio=a.rho_air, interface=a.interface,
                            cls_eps=a.cls_eps, cls_eps_abs=a.cls_eps_abs,
                            inflow_psi=a.inflow_psi, pressure=a.pressure, grad_div=a.grad_div, cls_steps=a.cls_steps, cls_rate=a.cls_rate,
                            cls_bed=a.cls_bed, cls_band=a.cls_band, mist_return=a.mist_return,
                            mist_droplets=a.mist_droplets, mist_reach=a.mist_reach, height=a.height, top_growth=a.top_growth,
                            inflow_wave=parse_inflow_wave(a.inflow_wave),
                            initial_alpha=a.initial_alpha, initial_cut=a.initial_cut)


def parse_inflow_wave(text: str) -> tuple:
    """``"A:OMEGA,A:OMEGA"`` → ((A, OMEGA), ...) (TwoPhaseSettings checks the values)."""
    from continuum.errors import ParameterError
    pairs = []
    for tok in (t.strip() for t in (text or "").split(",") if t.strip()):
        try:
            a, w = (float(v) for v in tok.split(":"))
        except ValueError:
            raise ParameterError("inflow_wave", tok, "comma-separated A:OMEGA pairs of numbers") from None
        pairs.append((a, w))
    return tuple(pairs)


def explicit_args(argv=None) -> set:
    """The destinations of the flags given on the command line (``argv``, or sys.argv's)."""
    p = build_parser()
    for act in p._actions:
        act.default = argparse.SUPPRESS
    return set(vars(p.parse_args(argv)))


def args_of_checkpoint(path: str, overrides: dict | None = None):
    """The driver's arguments of the run whose checkpoint.json is in ``path`` (settings added
    later take their old defaults), with ``overrides`` (argument name → value) applied."""
    a = build_parser().parse_args([])
    saved = checkpoint_settings(path)
    for k, v in {**saved, **(overrides or {})}.items():
        setattr(a, k, v)
    return a


#: the seed's α = 5/4 front's H at the inflow below which the run warns that its domain is short
INFLOW_H_MIN = 0.99


def theory_H_at_inflow(case: FrontCase, length_up: float) -> float:
    """H of the seed's α = 5/4 front at the case's Fr, ``length_up`` h∞ behind its H = 1/2
    point: how much of the front's tail a domain of that length holds (the inflow imposes 1)."""
    th = case.theory(1.25)
    return float(th.H_of_X(-length_up * th.slope_excess + float(th.X(0.5))))


def check_march_args(a) -> None:
    """The march's own arguments (the solver's are TwoPhaseSettings'): a ParameterError naming
    the first bad one. A zero dt_max would never end, a non-positive max_speed would stop at the
    first step as a burst, a snapshot time that is not a number would fail after the set-up."""
    from continuum.errors import ParameterError, require_in, require_positive
    require_positive("t_end", a.t_end)
    require_positive("dt_max", a.dt_max)
    require_positive("max_speed", a.max_speed)
    require_in("newton_rtol", a.newton_rtol, 0.0, 1.0)
    if a.checkpoint_every < 0:
        raise ParameterError("checkpoint_every", a.checkpoint_every, "[0, inf) steps (0: none)")
    if a.lag < 1:
        raise ParameterError("lag", a.lag, "[1, inf) Newton iterations")
    for tok in a.snap.split(","):
        try:
            v = float(tok)
        except ValueError:
            raise ParameterError("snap", tok.strip(), "comma-separated times >= 0") from None
        if not v >= 0.0:
            raise ParameterError("snap", tok.strip(), "comma-separated times >= 0")


def make_case(a) -> FrontCase:
    """The run's physics: FrontCase's defaults, overridden by the flags given (None: default)."""
    kw = {f: getattr(a, k) for k, f in PHYSICS.items() if getattr(a, k) is not None}
    if "h_inf" not in kw:
        kw["froude"] = a.froude
    return FrontCase(eps_gamma=a.eps, delta_p=1e-3, **kw)


def physics_of(case: FrontCase) -> dict:
    """summary.json's "physics": the FrontCase fields of the physics flags, and h_inf."""
    return {k: getattr(case, k) for k in PHYSICS.values()} | {"h_inf": case.h}


def case_from_summary(summ: dict) -> FrontCase:
    """The FrontCase of a finished run (its physics and depth; the Froude number alone in runs
    written before the physics flags existed, which all had the default physics)."""
    if "physics" in summ:
        return FrontCase(eps_gamma=1e-3, delta_p=1e-3, **summ["physics"])
    return FrontCase(froude=summ["froude"], eps_gamma=1e-3, delta_p=1e-3)


def run_settings(a) -> dict:
    """The arguments a resumed run must share with the checkpoint's run."""
    return {k: getattr(a, k) for k in RESUME_KEYS}


def seed_comparisons(x, H, al, case: FrontCase) -> dict:
    """The simulated H(ξ/h∞) against the seed's fronts with α = 1 and 5/4 and against the
    front with the simulation's own α(H) (case 4, `travelling.VariableAlphaFront`), each
    tabulated and compared by `travelling.compare_with_profile`: RMS over 0.1 < H < 0.95 aligned
    at H = 1/2 and with the seed's inflection-tangent convention, and the 0.2-0.8 lengths."""
    from continuum.physics.travelling import (VariableAlphaFront, alpha_of_h_from_columns,
                                              compare_with_profile)
    res = {}
    Hg = np.linspace(0.01, 0.99, 600)
    for alpha in (1.0, 1.25):
        th = case.theory(alpha)
        X, Ht = th.profile(0.01 if th.has_tail else 0.0, 0.99, 2000)
        o = np.argsort(X)                  # compare_with_profile takes ξ increasing
        try:
            res[f"alpha_{alpha:g}"] = compare_with_profile(x, H, X[o] / th.slope_excess, Ht[o])
        except Exception as e:  # noqa: BLE001  (a transient profile may not cross H = 0.2)
            res[f"alpha_{alpha:g}"] = {"error": str(e)}
    try:
        a_of_h, da_of_h = alpha_of_h_from_columns(H, al, 0.05)
        vf = VariableAlphaFront(case.rheo, case.theta, case.froude_number, a_of_h, da_of_h)
        xv = vf.xi_over_h_grid(Hg)
        o = np.argsort(xv)
        res["alpha_measured"] = compare_with_profile(x, H, xv[o], Hg[o])
    except Exception as e:  # noqa: BLE001
        res["alpha_measured"] = {"error": str(e)}
    return res


def profile_figures(out, col: dict, prof: dict, stations: list, case: FrontCase, suffix: str = "") -> None:
    """front_alpha.png (α, the column's Ī and local Fr along ξ, `TwoPhaseFront.columns`) and
    front_profiles.png (lab-frame u(z)/ū against z/h at `physics.twophase.profile_stations`,
    h = ∫ψ dz and ū = ∫ψ u dz / h of the station's samples, with Bagnold's 5/3 (1 − (1 − ζ)^{3/2})),
    as the moving layer's (`front.write_front_figures`)."""
    from continuum.io import plots
    from continuum.physics.travelling import align_at_half
    x = align_at_half(col["xi"], col["h"])
    wet = (col["h"] > 0.02) & (x > -40)
    fig, axs = plots.new_figure(3, (12, 3.4))
    for ax, key, lab in zip(axs[0], ("alpha", "I_mean", "froude_local"),
                            ("α = h∫u²/(∫u)²", "column mean Ī", "local Fr = ū/√(g h cos θ)")):
        ax.plot(x[wet], col[key][wet], "k.-", ms=2)
        if key == "alpha":
            ax.axhline(1.25, color="C1", lw=0.8, label="Bagnold 5/4")
            ax.legend(fontsize=7)
        if key == "I_mean":
            ax.set_yscale("log")          # Ī ∝ h^(-3/2): from 0.15 in the body to 10-100 at the tip
        ax.set_xlabel("ξ / h∞ (H = 1/2 at 0)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axs[0][1].set_title(f"two-phase front, Fr = {case.froude_number:.2f}{suffix}", fontsize=9)
    plots.save(fig, os.path.join(out, "front_alpha.png"))
    fig, axs = plots.new_figure()
    ax = axs[0][0]
    for (name, i), (z, u, ps) in zip(stations, prof.values()):
        dz = np.diff(z)
        h = float(np.sum(0.5 * (ps[1:] + ps[:-1]) * dz))
        if h < 0.02:
            continue
        ubar = float(np.sum(0.5 * (ps[1:] * u[1:] + ps[:-1] * u[:-1]) * dz)) / h
        g = ps > 0.5
        ax.plot(u[g] / ubar, z[g] / h, label=f"{name}: ξ = {col['xi'][i]:.1f} h∞, H = {h:.2f}, "
                                            f"α = {col['alpha'][i]:.2f}")
    plots.finish_profiles(ax, os.path.join(out, "front_profiles.png"), "z / h (grains, ψ > 1/2)", 6)


def front_rheometry_of(x, H, al, case: FrontCase, band=(0.1, 0.95), stress: dict | None = None) -> dict:
    """Case 3 on a dry-bed front: the friction read off the front's shape H(ξ/h∞) with α = 1,
    5/4 and the front's own α(ξ) (`travelling.front_rheometry` with q = 0, the dry bed's
    front-frame flux, and c = ū of the uniform flow), against the law the simulation imposed,
    μ(Ī), over band[0] < H < band[1]. Returns, for each α, the RMS and largest |μ_read − μ(Ī)|,
    the mean signed error, the range of Ī, and the points (I, μ_read) for the figure.
    ``stress`` (`TwoPhaseFront.stress_columns`, on the same columns as x): where the reading
    with the local α goes wrong, from the exact depth-integrated balance
    A + S' = w h sin θ − τ_b (`TwoPhaseFront.stress_columns`; its residual reported; with the
    time term T where ``stress`` has it, a transient state's or a time mean's, A is T + A):
    μ_read − μ(Ī) = [A − (α h c²)' + c² h']/(w h cos θ) [the reading's inertia]
    + (S − S_hydrostatic)'/(w h cos θ) [the normal stress the depth average drops]
    + (τ_b/(w h cos θ) − μ(I_bed)) [the bed pressure's departure from hydrostatic]
    + (μ(I_bed) − μ(Ī)) [the Bagnold closure of the basal friction] − the balance's residual
    (reported with that sign, as `residual`), over the band, where H > 0.5 and in the toe, and
    (``stress["contact"]``, the contact points' ξ) the band and the toe without the columns
    within CONTACT_RADIUS of a contact point (`band_away`, `toe_away`)."""
    from continuum.physics.bagnold import mean_velocity
    from continuum.physics.travelling import front_rheometry
    x, H, al = (np.asarray(v, dtype=float) for v in (x, H, al))
    o = np.argsort(x)
    keep = np.isfinite(H[o]) & (H[o] > 0.0)
    x, H, al = x[o][keep], H[o][keep], al[o][keep]
    contact = np.zeros(0) if stress is None else np.atleast_1d(np.asarray(stress.get("contact", []), dtype=float))
    st = None if stress is None else {k: (np.asarray(v, dtype=float)[o][keep] if np.ndim(v) else v)
                                      for k, v in stress.items() if k != "contact"}
    c = mean_velocity(1.0, case.theta, case.d / case.h, case.rheo, case.phi, g=1.0)
    inner = (H[1:-1] > band[0]) & (H[1:-1] < band[1])
    res = {"band": list(band), "c_nondim": float(c)}
    for name, a in (("alpha_1", 1.0), ("alpha_1.25", 1.25), ("alpha_local", al)):
        I, mu = front_rheometry(x, H, a, 0.0, c, case.theta, case.d / case.h, case.phi)
        b = inner & np.isfinite(mu)
        if not b.any():
            res[name] = {"error": f"no columns with {band[0]} < H < {band[1]}"}
            continue
        err = mu[b] - case.rheo.mu(I[b])
        res[name] = {"rms_mu_error": float(np.sqrt(np.mean(err ** 2))),
                     "max_mu_error": float(np.max(np.abs(err))), "mean_mu_error": float(np.mean(err)),
                     "I_range": [float(I[b].min()), float(I[b].max())], "n": int(b.sum()),
                     "I": I[b].tolist(), "mu": mu[b].tolist()}
    if st is not None and "I" in res["alpha_local"]:
        # (I, mu): the loop's last reading, the local α's
        ct, sn = math.cos(case.theta) * st["weight"], math.sin(case.theta) * st["weight"]
        hg, cf = st["h_grains"], st["c"]
        g = lambda f: np.gradient(f, x)          # noqa: E731  (as front_rheometry's)
        inert_read = g(al * H * c * c) - c * c * g(H)
        inert = st["A"] + st.get("T", 0.0)     # T: a transient state's ρ ∂u/∂t, or its mean
        normal = g(st["S"] - st["S_hydrostatic"])
        # a column wet by the contour but without grains (h_grains = 0: light fluid under a
        # detached sheet) gives inf or NaN here, which the bands' isfinite mask leaves out
        with np.errstate(divide="ignore", invalid="ignore"):
            resid = (inert + g(st["S"]) - sn * hg + st["tau_b"]) / (ct * hg)
            # the convective term against its conservative form: the flow's crossing of ρ's contour
            crossing = (inert - g(st["m2"]) + cf * g(st["m1"])) / (ct * hg)
        inn = slice(1, -1)
        mu_tb = (st["tau_b"] / (H * ct))[inn]
        mu_bed = case.rheo.mu(np.maximum(st["I_bed"][inn], 0.0))
        mu_bar = case.rheo.mu(I)
        # signed so that the first five add up to μ_read − μ(Ī) (to h ≈ h_grains and w ≈ 1):
        # μ_read = τ_b/(w h cos θ) + [A − (α h c²)' + c² h']/(w h cos θ) + (S − S_hydrostatic)'/(w h cos θ)
        #          − residual
        parts = {"inertia": ((inert - inert_read) / (H * ct))[inn], "normal_stress": (normal / (H * ct))[inn],
                 "bed_pressure": mu_tb - mu_bed, "bagnold_closure": mu_bed - mu_bar,
                 "residual": -resid[inn], "convective_minus_conservative": crossing[inn]}
        if "T" in st:      # inside the inertia part: the time term's share of it
            parts["time_term"] = (st["T"] / (H * ct))[inn]
        res["balance"] = {"contact": contact.tolist(), "contact_radius": CONTACT_RADIUS}
        # the bed traction concentrates at a contact point (the Coulomb zone's and the
        # penalty's transition within a cell or two: a point force the column balance cannot
        # place, measured 3.3 in the contact column of the Fr 1 front, 1e-3 elsewhere), so the
        # bands are also given without the columns within CONTACT_RADIUS of one
        away = np.all(np.abs(x[inn][:, None] - contact[None, :]) >= CONTACT_RADIUS, axis=1)
        toe = (H[inn] > band[0]) & (H[inn] < 0.3)
        for name, sel in (("band", inner), ("H_gt_0.5", H[inn] > 0.5), ("toe", toe),
                          ("band_away", inner & away), ("toe_away", toe & away)):
            b = sel & np.all([np.isfinite(v) for v in parts.values()], axis=0)
            if b.any():
                parts["total"] = mu - mu_bar
                res["balance"][name] = {f"{m}_{k}": float(f(v[b])) for k, v in parts.items()
                                        for m, f in (("rms", lambda a: np.sqrt(np.mean(a ** 2))),
                                                     ("mean", np.mean))}
                res["balance"][name]["columns"] = int(b.sum())
    return res


CONTACT_RADIUS = 0.5    # h∞: as the column budget's and the binned crossing's


def rheometry_figure(path, rheo: dict, case: FrontCase, label: str) -> None:
    """μ read off the front against Ī, for α = 1, 5/4 and the local α, with the imposed μ(I)
    (the seed's Fig. rheology_front, on a simulated front)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    Is = [v for k in ("alpha_1", "alpha_1.25", "alpha_local") for v in rheo.get(k, {}).get("I", [])]
    if Is:
        Ig = np.geomspace(min(Is) / 1.2, max(Is) * 1.2, 200)
        ax.plot(Ig, case.rheo.mu(Ig), "k-", lw=2, label="imposed μ(I)")
    for k, st, lab in (("alpha_1", "bo", "α = 1"), ("alpha_1.25", "r^", "α = 5/4"),
                       ("alpha_local", "gs", "local α(ξ)")):
        r = rheo.get(k, {})
        if "I" in r:
            ax.plot(r["I"], r["mu"], st, ms=3, alpha=0.7,
                    label=f"{lab}: RMS {r['rms_mu_error']:.3g}")
    ax.set_xscale("log")
    ax.set_xlabel("Ī (Bagnold mean of the column)")
    ax.set_ylabel("μ read off the front")
    ax.set_title(f"front rheometry, Fr = {case.froude_number:.2f}, {rheo['band'][0]:g} < H < "
                 f"{rheo['band'][1]:g}\n{label}", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


PROFILE_COLUMNS = ("t", "xi", "h", "alpha")


def _checkpoint_loop(out) -> dict | None:
    path = os.path.join(out, "checkpoint.json")
    if not os.path.isfile(path):
        return None
    return _read_loop(path, os.stat(path).st_mtime_ns)


@functools.lru_cache(maxsize=4)
def _read_loop(path: str, mtime_ns: int) -> dict | None:
    # one read per checkpoint version: a comparison asks for a run's profiles and, twice, its
    # history (a stored checkpoint's JSON is a few MB)
    return json.load(open(path)).get("loop")


def run_profiles(out, option: str) -> np.ndarray:
    """A run directory's snapshot profiles (fields t, xi, h, alpha; units h∞, sqrt(g h∞)):
    transient_profiles.csv, written when a run stops, or the checkpoint's copy of the same rows
    (checkpoint.json's loop.profiles, rewritten at every checkpoint) where that one reaches a later
    snapshot: a run still marching, or a stored checkpoint with no outputs. Exits with an error
    naming ``option`` if the directory has neither."""
    path = os.path.join(out, "transient_profiles.csv")
    d = np.genfromtxt(path, delimiter=",", names=True, ndmin=1) if os.path.isfile(path) else None
    loop = _checkpoint_loop(out)
    rows = (loop or {}).get("profiles") or []
    if rows and (d is None or d.size == 0 or rows[-1][0] > float(d["t"].max()) + 1e-9):
        arr = np.asarray(rows, dtype=float)
        d = np.empty(arr.shape[0], dtype=[(k, float) for k in PROFILE_COLUMNS])
        for i, k in enumerate(PROFILE_COLUMNS):
            d[k] = arr[:, i]
    if d is None:
        raise SystemExit(f"error: {option}: no transient_profiles.csv in {out} (a run's --out) and "
                         f"no checkpoint.json with snapshot profiles")
    return d


def run_history(out) -> np.ndarray | None:
    """A run directory's history rows (history.csv, every 10 steps, or the checkpoint's copy
    where that reaches a later time, as `run_profiles`); None with neither. A key missing
    from an older row (a run resumed from an older checkpoint) is NaN there."""
    path = os.path.join(out, "history.csv")
    h = np.genfromtxt(path, delimiter=",", names=True, ndmin=1) if os.path.isfile(path) else None
    rows = (_checkpoint_loop(out) or {}).get("hist") or []
    if rows and (h is None or h.size == 0 or rows[-1]["t"] > float(h["t"].max()) + 1e-9):
        keys = list(rows[-1])
        h = np.empty(len(rows), dtype=[(k, float) for k in keys])
        for k in keys:
            h[k] = [float(r.get(k, math.nan)) for r in rows]
    return h


def average_front(out, t_min: float, dest=None) -> dict:
    """`physics.twophase.time_average` of out/transient_profiles.csv from t_min, compared with
    the seed's fronts at the run's Fr (`travelling.compare_with_theory`, RMS over 0.1 < H <
    0.95, lengths 0.2-0.8), with the largest standard deviation of H where H > 0.1; the
    figures go to ``dest`` (default: out)."""
    from continuum.physics.twophase import time_average
    d = run_profiles(out, "--average")
    if os.path.isfile(os.path.join(out, "summary.json")):
        summ = json.load(open(os.path.join(out, "summary.json")))
    else:   # a run still marching or a stored checkpoint: its physics from the checkpoint,
        # as the summary would give it (a run is steady only once its summary says so)
        summ = {"steady": False, "physics": physics_of(make_case(args_of_checkpoint(out)))}
    case = case_from_summary(summ)
    r = time_average(d["t"], d["xi"], d["h"], d["alpha"], t_min, align=True)
    H = r["h_mean"]
    grid = body_grid_mode(d, r["times"], r["xi_half"])
    res = {"times": r["times"].tolist(), "max_std_H": float(r["h_std"][H > 0.1].max()),
           "aligned_at_half": True, "xi_half": r["xi_half"].tolist(), "drift": r["drift"],
           "grid_mode_max": max(grid.values()), "grid_mode": grid,
           "alpha_mean_at": {f"{hq:g}": float(r["alpha_mean"][np.argmin(np.abs(H - hq))])
                             for hq in (0.9, 0.6, 0.4, 0.3, 0.2, 0.1)},
           "contact_motion": window_contact_motion(out, r)}
    times = r["times"]
    state = "steady run" if summ.get("steady") else "not a steady state"
    label = (f"two-phase μ(I), mean of {times.size} snapshots aligned at H = 1/2, "
             f"t = {times[0]:g}-{times[-1]:g} ({state})")
    x, al = r["xi"], r["alpha_mean"]      # transient_profiles.csv is in units of h_inf
    stress = mean_stress(out, r, summ)
    res["balance_snapshots"] = 0 if stress is None else stress.pop("snapshots")
    res.update(comparison_figure(os.path.join(dest or out, "average_comparison.png"), x, H,
                                 al, case, label, r["h_std"], stress=stress))
    return res


def mean_stress(out, avg: dict, summ: dict) -> dict | None:
    """The time mean of `TwoPhaseFront.stress_columns` over the snapshots of ``avg``
    (`physics.twophase.time_average(align=True)`'s result), each snapshot shifted by its own
    H = 1/2 crossing as the mean front is (`physics.twophase.aligned_mean`): the balance
    T + A + S' = w h sin θ − τ_b is linear in these, so it holds for the means, the time term's
    mean included; S_hydrostatic is the mean depth's, so that the fluctuations' normal stress
    and momentum flux fall in the split's normal-stress and inertia parts. μ(I_bed) is taken of
    the mean I_bed (the split's bed-pressure and closure parts
    share it, so their sum does not depend on that choice). None if the run has no
    transient_stress.csv (runs before the eighteenth session) or lacks a snapshot of ``avg``."""
    from continuum.physics.twophase import aligned_mean
    path = os.path.join(out, "transient_stress.csv")
    if not os.path.isfile(path):
        return None
    d = np.genfromtxt(path, delimiter=",", names=True)
    have = np.unique(d["t"])
    if not all(np.isclose(have, t).any() for t in avg["times"]):
        return None          # a resumed run from an older checkpoint: snapshots without stress
    res = {k: aligned_mean(d["t"], d["xi"], d[k], avg["times"], avg["xi_half"]) for k in STRESS_KEYS}
    res["weight"] = 1.0 - float(summ["settings"]["rho_ratio"])
    # the hydrostatic normal stress of the mean depth, which the reading off the mean front
    # takes: the mean of each snapshot's (its h² averaged) differs by the depth's variance, a
    # normal stress of the fluctuations that the depth average of the mean front drops too
    res["S_hydrostatic"] = (0.5 * res["weight"] * math.cos(case_from_summary(summ).theta)
                            * res["h_grains"] ** 2)
    res["c"] = float(summ["c_nondim"])
    res["snapshots"] = int(len(avg["times"]))
    # the bands without the columns near the contact points
    contact = window_contacts(out, avg)
    if contact is not None:
        res["contact"] = contact
    return res


def window_contacts(out, avg: dict) -> np.ndarray | None:
    """Where the contact point was over the window of ``avg`` (`time_average(align=True)`'s
    result): history.csv's first contact point (every 10 steps) in the aligned frame, each row
    shifted by the H = 1/2 crossing interpolated to its time, rounded to 0.01 and unique. None
    without history.csv."""
    hist = _window_contact_history(out, avg)
    if hist is None:
        return None
    t, xc = hist
    shift = np.interp(t, avg["times"], avg["xi_half"])
    return np.unique(np.round(xc - shift, 2))


def _window_contact_history(out, avg: dict):
    """history.csv's (t, first contact point) rows within the window of ``avg`` where there is
    a contact point, or None without history.csv."""
    h = run_history(out)
    if h is None or "xi_contact" not in h.dtype.names:
        return None
    t0, t1 = float(avg["times"][0]), float(avg["times"][-1])
    w = (h["t"] >= t0 - 1e-9) & (h["t"] <= t1 + 1e-9) & np.isfinite(h["xi_contact"])
    return h["t"][w], h["xi_contact"][w]


def window_contact_motion(out, avg: dict) -> dict | None:
    """How the first contact point moved over the window of ``avg`` (`time_average(align=True)`'s
    result), from history.csv (every 10 steps): its first and last position in the run's frame,
    its least-squares speed there (h∞ per unit time h∞/sqrt(g h∞); the frame moves at the
    flux-balance c, so a non-zero speed is the toe advancing or receding against c), and that
    speed less the H = 1/2 point's drift (the toe lengthening or shortening the front). None
    without history.csv or with fewer than two rows in the window."""
    hist = _window_contact_history(out, avg)
    if hist is None or hist[0].size < 2:
        return None
    t, xc = hist
    rate = float(np.polyfit(t, xc, 1)[0])
    return {"first": float(xc[0]), "last": float(xc[-1]), "rate": rate,
            "rate_aligned": rate - float(avg.get("drift", 0.0))}


def compare_means(dir_a, t_a: float, dir_b, t_b: float, end_a: float = math.inf,
                  end_b: float = math.inf) -> dict:
    """The time means of two runs (each `time_average(align=True)` of its snapshots at
    T ≤ t ≤ END, its own), compared as shapes (`physics.twophase.shape_differences`: B's mean aligned at A's
    H = 1/2 crossing, |ΔH| and its RMS per band). Each run's window, number of snapshots,
    largest std of H where H > 0.1, front length 0.2-0.8 and contact points over the window
    (in its mean's frame) come along: the issue's sensitivity checks above Fr_c, where the front
    is statistically steady only."""
    from continuum.physics.travelling import front_length
    from continuum.physics.twophase import shape_differences, time_average
    means, runs = [], {}
    for name, d, t_min, t_end in (("a", dir_a, t_a, end_a), ("b", dir_b, t_b, end_b)):
        p = run_profiles(d, "--compare --mean")
        p = p[p["t"] <= t_end + 1e-9]
        if p.size == 0 or not (p["t"] >= t_min - 1e-9).any():
            have = f"{p['t'].min():g}-{p['t'].max():g}" if p.size else "none"
            raise SystemExit(f"error: --compare --mean: T = {t_min:g} for {d}: valid range is up to "
                             f"its last snapshot (snapshots at t = {have})")
        r = time_average(p["t"], p["xi"], p["h"], p["alpha"], t_min, align=True)
        H = r["h_mean"]
        contact = window_contacts(d, r)
        runs[name] = {"dir": d, "t": [float(r["times"][0]), float(r["times"][-1])],
                      "snapshots": int(r["times"].size),
                      "max_std_H": float(r["h_std"][H > 0.1].max()),
                      "length_0.2_0.8": float(front_length(r["xi"], H)),
                      "contact": None if contact is None or contact.size == 0
                      else [float(contact.min()), float(contact.max())],
                      "contact_motion": window_contact_motion(d, r)}
        means.append((r["xi"], H))
    res = {**runs, **shape_differences(*means[0], *means[1])}
    return res


def settling_of_run(out, behind: float = 2.0) -> dict:
    """`physics.twophase.settling` of out/transient_profiles.csv, split into the body (columns
    more than ``behind`` h∞ behind the last snapshot's H = 1/2 point) and the head (the rest)."""
    from continuum.physics.travelling import _crossing
    from continuum.physics.twophase import front_track, settling, track_rates, volume_track
    d = run_profiles(out, "--settling")
    last = np.isclose(d["t"], d["t"].max())
    x_half = float(_crossing(d["xi"][last], d["h"][last], 0.5))
    split = x_half - behind
    try:
        pairs = settling(d["t"], d["xi"], d["h"], regions=[("body", -np.inf, split), ("head", split, np.inf)])
    except ValueError as e:
        raise SystemExit(f"error: --settling: {e}")
    track = front_track(d["t"], d["xi"], d["h"])
    out_ = {"xi_half": x_half, "split": split, "pairs": pairs, "track": track,
            "track_rates": track_rates(track, TRACK_LAST)}
    # the grain volume of each snapshot (the domain's first edge from the run's settings)
    for name in ("summary.json", "checkpoint.json"):
        p = os.path.join(out, name)
        if os.path.isfile(p):
            st = json.load(open(p))["settings"]
            out_["volume"] = volume_track(d["t"], d["xi"], d["h"], -float(st["length_up"]), TRACK_LAST)
            break
    return out_


#: `--settling`'s speeds of the H levels and of the tip are over the last 10 snapshots
TRACK_LAST = 10


GRID_MODE_TOL = 0.01


def body_grid_mode(d, times, x_half) -> dict:
    """t -> the grid-scale mode's amplitude in the body (columns more than 20 h∞ behind the
    H = 1/2 point, `physics.twophase.grid_mode_amplitude`) of each snapshot; warns on stderr
    when it exceeds GRID_MODE_TOL (the body is then carrying a numerical mode, docs/front.md)."""
    from continuum.physics.twophase import grid_mode_amplitude
    out = {}
    for t, xh in zip(times, x_half):
        m = np.isclose(d["t"], t)
        out[f"{t:g}"] = grid_mode_amplitude(d["xi"][m], d["h"][m], xh - 20.0)
    worst = max(out, key=out.get)
    if out[worst] > GRID_MODE_TOL:
        print(f"warning: the body carries a grid-scale mode of amplitude {out[worst]:.3g} at "
              f"t = {worst} (> {GRID_MODE_TOL:g}): the mean includes a numerical state",
              file=sys.stderr)
    return out


def compare_transients(dir_a, dir_b, last: bool = False, align: bool = False, bins: float | None = None) -> list:
    """Two runs (on the same ξ columns, or B interpolated onto A's), at each common snapshot time:
    `physics.twophase.profile_differences` (max |ΔH| where H > 0.1, |Δα| where H > 0.2, tips).
    ``last``: each run's last snapshot only, whatever their times (two settled fronts, e.g. a
    parameter changed by --start-from). ``align``: B's columns shifted by ``shift`` so that its
    H = 1/2 point (the crossing nearest the tip) is A's, then interpolated onto A's columns:
    the difference of the shapes. A settled front in the front's frame can stand anywhere (the
    frame's speed is the front's, and the grains' net inflow is zero): where is set by the grain
    volume the run started with (measured: the same front from scratch and through four meshes
    stands 0.5 h∞ apart, the same shape to 2e-4). ``bins``: also max |ΔH| in bins of ξ of that
    width on A's columns (`physics.twophase.binned_differences`), where along the layer the runs
    differ."""
    from continuum.physics.twophase import binned_differences
    from continuum.physics.travelling import _crossing
    out = []
    da, db = (run_profiles(d, "--compare") for d in (dir_a, dir_b))
    for d, r in ((dir_a, da), (dir_b, db)):
        if r.size == 0:
            raise SystemExit(f"error: --compare: {d}/transient_profiles.csv has no snapshot (a run "
                             "started past every --snap time, before the end state was always one)")
    for t in np.unique(np.round(da["t"], 6)):
        ia = np.isclose(da["t"], t, atol=1e-6)
        tb = db["t"][np.argmin(np.abs(db["t"] - t))]
        if last:
            if t < da["t"].max() - 1e-6:
                continue
            tb = db["t"].max()
        elif abs(tb - t) > 0.06:     # older runs snapped at the first step past the time
            continue
        ib = db["t"] == tb
        xa, ha, aa = da["xi"][ia], da["h"][ia], da["alpha"][ia]
        xb, hb, ab = db["xi"][ib], db["h"][ib], db["alpha"][ib]
        shift = 0.0
        if align:
            shift = _crossing(xa, ha, 0.5) - _crossing(xb, hb, 0.5)
            xb = xb + shift
        if len(xa) != len(xb) or np.max(np.abs(xa - xb)) > 1e-9:
            # other columns (a refined run): B interpolated linearly onto A's columns within
            # B's range (both are column integrals over cells: an O(Δξ²) difference); B's tip
            # from its own columns
            k = (xa >= xb.min()) & (xa <= xb.max())
            hbi = np.interp(xa[k], xb, hb)
            r = profile_differences(xa[k], ha[k], aa[k], hbi, np.interp(xa[k], xb, ab))
            r["tip_b"] = front_tip(xb - shift, hb)     # in its own frame
            xa, ha, hb = xa[k], ha[k], hbi
        else:
            r = profile_differences(xa, ha, aa, hb, ab)
        if bins is not None:
            r["bins"] = binned_differences(xa, ha, hb, bins)
        out.append({"t_a": float(t), "t_b": float(tb), **r, **({"shift": shift} if align else {})})
    return out


def state_suffix(summary: dict) -> str:
    """What the figures' titles say about the end state: nothing if it is steady; "at rest" with
    the criteria it fails if only the interface has stopped; "failed" for a run stopped by a
    failed solve or a burst (its last state); else "transient". (The contour's crossing is not
    a criterion of `steady`: module docstring.)"""
    if summary.get("steady"):
        return ""
    crit = summary.get("criteria") or {}
    failure = summary.get("failure")
    if failure is not None and not failure.startswith("interrupted"):
        return " (failed run's last state, not a steady state)"
    if failure is None and crit.get("interface_speed"):
        fails = [k.replace("_", " ") for k in ("column_flux", "volume") if not crit.get(k)]
        return " (at rest, not steady: " + ", ".join(fails) + ")"
    return " (transient, not a steady state)"


def compare(out, case: FrontCase, suffix: str, stress: dict | None = None) -> dict:
    """H(ξ/h∞) and α(ξ) of front_profile.csv against the seed's fronts (α = 1, 5/4) at the
    simulated Fr, aligned at H = 1/2: RMS over 0.1 < H < 0.95 and the 0.2-0.8 front lengths
    (`travelling.compare_with_theory`); writes front_comparison.png. ``suffix``: the end
    state's label (`state_suffix`)."""
    data = np.genfromtxt(os.path.join(out, "front_profile.csv"), delimiter=",", names=True)
    x, H, al = data["xi"] / case.h, data["h"] / case.h, data["alpha"]
    label = "two-phase μ(I)" + suffix
    return comparison_figure(os.path.join(out, "front_comparison.png"), x, H, al, case, label,
                             stress=stress)


def comparison_figure(path, x, H, al, case: FrontCase, label: str, H_std=None, stress=None) -> dict:
    """The figure of `compare` (and of `--average`, with the band H ± its standard deviation
    over the snapshots) and the comparisons it shows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from continuum.physics.travelling import align_at_half, compare_with_theory

    res, fig = {}, plt.figure(figsize=(9, 6))
    ax1, ax2 = fig.add_subplot(211), fig.add_subplot(212)
    xa = align_at_half(x, H)
    if H_std is not None:
        ax1.fill_between(xa, H - H_std, H + H_std, color="0.8", label="± standard deviation")
    ax1.plot(xa, H, "k-", lw=2, label=label)
    for alpha, style in ((1.0, "b--"), (1.25, "r:")):
        th = case.theory(alpha)
        try:
            res[f"alpha_{alpha:g}"] = compare_with_theory(x, H, th)
        except Exception as e:  # noqa: BLE001  (a transient profile may not cross H = 0.2)
            res[f"alpha_{alpha:g}"] = {"error": str(e)}
        X, Ht = th.profile(0.01 if th.has_tail else 0.0, 0.99, 800)
        ax1.plot(X / th.slope_excess - float(th.X(0.5)) / th.slope_excess, Ht, style,
                 label=f"depth-averaged, α = {alpha:g}")
    res["tabulated"] = seed_comparisons(x, H, al, case)
    # case 3: the friction read off this front with each α (a figure beside this one)
    rheo = front_rheometry_of(x, H, al, case, stress=stress)
    # front_comparison.png -> front_rheometry.png, average_comparison.png -> average_rheometry.png
    rpath = os.path.join(os.path.dirname(path), os.path.basename(path).replace("comparison", "rheometry"))
    rheometry_figure(rpath if rpath != path else path + ".rheometry.png", rheo, case, label)
    res["rheometry"] = {k: ({kk: vv for kk, vv in v.items() if kk not in ("I", "mu")}
                            if isinstance(v, dict) else v) for k, v in rheo.items()}
    ax1.set_xlim(-40, 25)
    ax1.set_ylabel("H = h / h∞")
    ax1.legend(fontsize=8, loc="lower left")
    ax1.set_title(f"Fr = {case.froude_number:.2f}, θ = {case.theta_deg:g}°, dry rough bed")
    ok = H > 0.05
    ax2.plot(xa[ok], al[ok], "k-")
    ax2.axhline(1.25, color="r", ls=":", label="Bagnold 5/4")
    ax2.set_xlim(-40, 25)
    ax2.set_xlabel("ξ / h∞ (H = 1/2 at 0)")
    ax2.set_ylabel("α = h∫u²/(∫u)²")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return res


def _figure(path, xg, zg, snaps, c, suffix):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if not snaps:
        return
    if len(snaps) > 6:      # many snapshots (for time averages): six of them, the last included
        snaps = [snaps[i] for i in np.unique(np.linspace(0, len(snaps) - 1, 6).round().astype(int))]
    fig, axs = plt.subplots(len(snaps), 1, figsize=(12, 2.4 * len(snaps)), squeeze=False)
    for ax, (t, u, ph) in zip(axs[:, 0], snaps):
        m = ax.pcolormesh(xg, zg, u[..., 0] + c, cmap="RdBu_r", vmin=-2 * c, vmax=2 * c, shading="auto")
        ax.contour(xg, zg, ph, [0.0], colors="k")
        ax.streamplot(xg, zg, u[..., 0], u[..., 1], density=1.0, color="0.3", linewidth=0.5)
        ax.set_title(f"t = {t:.1f} h∞/√(g h∞)" + suffix)
        ax.set_aspect(2.0)
        ax.set_ylabel("z / h∞")
        plt.colorbar(m, ax=ax, label="lab-frame u / √(g h∞)")
    axs[-1, 0].set_xlabel("ξ / h∞")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    # the head of the last snapshot, true aspect ratio (tip.png beside snapshots.png)
    t, u, ph = snaps[-1]
    wet = (ph > 0).any(axis=0)
    x_tip = xg[wet].max() if wet.any() else xg[-1]
    fig, ax = plt.subplots(figsize=(10, 3.2))
    win = (xg > x_tip - 5.0) & (xg < x_tip + 1.5)
    zw = zg < 0.6
    X, Zg = xg[win], zg[zw]
    m = ax.pcolormesh(X, Zg, u[np.ix_(zw, win)][..., 0] + c, cmap="RdBu_r", vmin=-2 * c, vmax=2 * c,
                      shading="auto")
    ax.contour(X, Zg, ph[np.ix_(zw, win)], [0.0], colors="k")
    ax.streamplot(X, Zg, u[np.ix_(zw, win)][..., 0], u[np.ix_(zw, win)][..., 1], density=1.2,
                  color="0.3", linewidth=0.5)
    ax.set_aspect(1.0)
    ax.set_xlabel("ξ / h∞")
    ax.set_ylabel("z / h∞")
    ax.set_title(f"head at t = {t:.1f}" + suffix + "; streamlines in the front's frame")
    plt.colorbar(m, ax=ax, label="lab-frame u / √(g h∞)")
    fig.tight_layout()
    fig.savefig(os.path.join(os.path.dirname(path), "tip.png"), dpi=100)


def cli(argv=None) -> int:
    """`main` with bad input reported in one line and exit code 2 (no traceback)."""
    from continuum.errors import ParameterError
    try:
        return main(argv)
    except ParameterError as e:
        print(f"front_twophase: error: {e}", file=sys.stderr)
        return 2
