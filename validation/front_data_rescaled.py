"""Case 1 over a dry bed at several Fr: the seed's Fig. data_rescaled with two-phase simulations
in place of experiments, and α(ξ) for each Fr.

Reads finished runs of validation/front_twophase.py (one directory per Fr) and, for each, the
mean of its snapshot profiles at t >= T_MIN, each aligned at H = 1/2 first
(`physics.twophase.time_average(align=True)`; the drift of that point is reported): above the
roll-wave threshold Fr_c = 0.64 there is no steady front, docs/theory.md §11, so a time mean is
what can be compared). Writes results/front_data_rescaled/:
- fronts.png: H = h/h∞ against ξ/h∞ aligned at H = 1/2 for each run (the band is ± the
  standard deviation over the snapshots), with the depth-averaged fronts at the run's Fr, α = 5/4
  in the run's colour, and α = 1 in black (one curve: with α = 1 the front does not depend on
  Fr, checked to 1e-6 at Fr 0.5-3), as in the seed's figure;
- alpha.png: the mean α(ξ) of each run;
- fronts.csv (fr, xi, h_mean, h_std, alpha_mean), summary.json (`one_model`: whether every run
  has the same contact model and interface, `MODEL_KEYS`; for each run: Fr, the averaging
  window, its `contact_model`, `steady` and `mass_error` of the run (a warning above 0.1%),
  RMS against α = 1, 5/4 and the measured-α(H) front at H = 1/2 and
  in the inflection-tangent convention, the 0.2-0.8 lengths, the drift of the H = 1/2 point and
  the contact point's motion over the window, `twophase_run.window_contact_motion`: a run whose
  toe still moves is a transient window, not a statistically steady front).

Run:  python validation/front_data_rescaled.py RUN_DIR:T_MIN [RUN_DIR:T_MIN ...] [--out DIR]
      (the runs and their commands: docs/front.md, "The fronts by Froude number" and
      "Fig. data_rescaled with Q2–P1disc at every Fr")
      python validation/front_data_rescaled.py --from-checkpoints [--out DIR]
      (the runs stored in validation/checkpoints, `STORED_RUNS`: each copied to DIR/runs/NAME and
      resumed at its own t, which writes its outputs, ~40 s each serial; then the figure. The runs
      themselves took hours from their case files: their READMEs)
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))


HERE = os.path.dirname(os.path.abspath(__file__))
#: the stored runs of Fig. data_rescaled with one model (validation/checkpoints/NAME: each the
#: state of its case file's run, continued with the mist and droplets returned, which the case
#: files have since the twenty-fourth session) and the start of each one's averaging window:
#: after the switch's transient, the body settled (docs/front.md, "The figure without the
#: loss"). The runs before the return (fr05, fr1, fr2, fr3 from t = 100, 152, 100, 120) drew the
#: figure of the twenty-first session.
STORED_RUNS = (("fr05_reach", 201.0), ("fr1_reach", 201.0), ("fr2_reach", 175.0), ("fr3_reach", 195.0))


def stored_runs(out: str, names=STORED_RUNS) -> list:
    """RUN_DIR:T_MIN of each stored run, its outputs written under out/runs/NAME by a resume at
    the checkpoint's own t (a copy: a resume writes into its directory). A copy whose summary
    is already at that t is reused."""
    import shutil
    import subprocess
    args = []
    for name, t_min in names:
        src = os.path.join(HERE, "checkpoints", name)
        if not os.path.isfile(os.path.join(src, "checkpoint.json")):
            raise SystemExit(f"front_data_rescaled: error: stored run = {name}: valid range is a "
                             f"directory of validation/checkpoints with checkpoint.json")
        t_end = float(json.load(open(os.path.join(src, "checkpoint.json")))["front"]["t"])
        dst = os.path.join(out, "runs", name)
        done = os.path.join(dst, "summary.json")
        if not (os.path.isfile(done) and abs(json.load(open(done))["t"] - t_end) < 1e-9):
            shutil.rmtree(dst, ignore_errors=True)
            shutil.copytree(src, dst)
            print(f"{name}: resuming at its t = {t_end:g} -> {dst}", flush=True)
            r = subprocess.run([sys.executable, os.path.join(HERE, "front_twophase.py"), "--resume", dst,
                                "--t-end", f"{t_end:.12g}", "--no-pictures"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                raise SystemExit(f"front_data_rescaled: error: stored run = {name}: its resume "
                                 f"failed ({(r.stderr.strip().splitlines() or [''])[-1]})")
        args.append(f"{dst}:{t_min:g}")
    return args


def load_run(arg: str) -> dict:
    """RUN_DIR:T_MIN → the run's summary and its time-mean profile (units of h∞)."""
    from continuum.physics.twophase import time_average
    d, sep, t_min = arg.rpartition(":")
    if not sep:
        raise SystemExit(f"front_data_rescaled: error: run = {arg}: valid form is RUN_DIR:T_MIN")
    try:
        t_min = float(t_min)
    except ValueError:
        raise SystemExit(f"front_data_rescaled: error: T_MIN = {t_min!r} in {arg}: valid range "
                         f"is a number (the start of the averaging window)") from None
    for f in ("summary.json", "transient_profiles.csv"):
        if not os.path.isfile(os.path.join(d, f)):
            raise SystemExit(f"front_data_rescaled: error: run = {d}: valid range is a finished "
                             f"run of validation/front_twophase.py ({f} missing)")
    summ = json.load(open(os.path.join(d, "summary.json")))
    p = np.genfromtxt(os.path.join(d, "transient_profiles.csv"), delimiter=",", names=True)
    t_last = float(p["t"].max())
    if t_min > t_last:
        raise SystemExit(f"front_data_rescaled: error: T_MIN = {t_min:g} for {d}: valid range is "
                         f"<= {t_last:g} (its last snapshot)")
    r = time_average(p["t"], p["xi"], p["h"], p["alpha"], t_min, align=True)
    from continuum.fem.twophase_run import body_grid_mode, window_contact_motion
    grid = body_grid_mode(p, r["times"], r["xi_half"])
    return {"dir": d, "summary": summ, "t_min": t_min, "grid_mode_max": max(grid.values()),
            "contact_motion": window_contact_motion(d, r), **r}


# the settings that make a run's contact model and interface (the rest, the domain, the refined
# window, the light fluid's viscosity, are chosen per Fr; validation/cases/front_fr*_coulomb.toml)
MODEL_KEYS = ("interface", "cls_eps", "slip_zone", "slip_friction", "air_escape", "pressure", "rho_ratio",
              "mist_return", "mist_droplets", "mist_reach")


def contact_model(summary: dict) -> dict | None:
    """A run's contact model and interface from its summary.json's settings (None: a summary
    without settings). A key missing from an older summary takes the value the runs had before
    it existed (the checkpoints' `OLD_DEFAULTS`)."""
    from continuum.fem.twophase_run import OLD_DEFAULTS
    st = summary.get("settings")
    return None if st is None else {k: st.get(k, OLD_DEFAULTS.get(k)) for k in MODEL_KEYS}


def model_label(m: dict | None) -> str:
    if m is None:
        return "model unknown"
    bed = f"Coulomb zone μ_b = {m['slip_friction']:g}" if m["slip_friction"] else "free-slip zone"
    if m["interface"] != "conservative":
        return f"{bed}, level set"
    mist = "" if not m.get("mist_return") else (
        ", mist" + (" and droplets" if m.get("mist_droplets") else "") + " returned"
        + (f" within {m['mist_reach']:g} h∞" if m.get("mist_reach") is not None else ""))
    return f"{bed}, ε = {m['cls_eps']:g} cell{mist}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", metavar="RUN_DIR:T_MIN")
    ap.add_argument("--from-checkpoints", action="store_true",
                    help="the runs stored in validation/checkpoints (" +
                         ", ".join(f"{n} from t = {t:g}" for n, t in STORED_RUNS) + ")")
    ap.add_argument("--out", default="results/front_data_rescaled")
    a = ap.parse_args(argv)
    if bool(a.runs) == a.from_checkpoints:
        ap.error("give RUN_DIR:T_MIN arguments or --from-checkpoints (one of the two)")
    if a.from_checkpoints:
        a.runs = stored_runs(a.out)
    runs = sorted((load_run(r) for r in a.runs), key=lambda r: r["summary"]["froude"])
    os.makedirs(a.out, exist_ok=True)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from continuum.physics.travelling import align_at_half
    from continuum.fem.twophase_run import case_from_summary, seed_comparisons

    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(runs)))
    f1, ax = plt.subplots(figsize=(9, 5))
    f2, bx = plt.subplots(figsize=(9, 3.5))
    models = [contact_model(r["summary"]) for r in runs]
    one_model = all(m is not None and m == models[0] for m in models)
    summary, rows = {"runs": [], "one_model": one_model}, []
    for r, col, m in zip(runs, colours, models):
        fr = r["summary"]["froude"]
        case = case_from_summary(r["summary"])
        x, H, sd, al = r["xi"], r["h_mean"], r["h_std"], r["alpha_mean"]
        xa = align_at_half(x, H)
        n = len(r["times"])
        ax.fill_between(xa, H - sd, H + sd, color=col, alpha=0.25, lw=0)
        ax.plot(xa, H, "-", color=col, lw=2.5,
                label=f"two-phase μ(I), Fr = {fr:.2f} (mean of {n} aligned, t = {r['times'][0]:g}-{r['times'][-1]:g})"
                + ("" if one_model else f"; {model_label(m)}"))
        # α = 1 removes Fr from the front (the inertial terms go as (α - 1) Fr²): one black
        # curve for all runs, as in the seed's figure
        for alpha in ((1.25, 1.0) if r is runs[0] else (1.25,)):
            th = case.theory(alpha)
            X, Ht = th.profile(0.01 if th.has_tail else 0.0, 0.99, 800)
            lab = f"depth-averaged, α = 5/4, Fr = {fr:.2f}" if alpha > 1 else \
                "depth-averaged, α = 1 (any Fr)"
            ax.plot(X / th.slope_excess - float(th.X(0.5)) / th.slope_excess, Ht,
                    ":" if alpha > 1 else "-", color=col if alpha > 1 else "k", lw=1.2, label=lab)
        ok = H > 0.05
        bx.plot(xa[ok], al[ok], "-", color=col, lw=2, label=f"Fr = {fr:.2f}")
        comp = seed_comparisons(x, H, al, case)
        summary["runs"].append({
            "dir": r["dir"], "froude": fr, "t_window": [float(r["times"][0]), float(r["times"][-1])],
            "contact_model": m,
            "snapshots": n, "run_steady": r["summary"].get("steady"), "drift": r["drift"],
            # the grain volume's change over the run (None: a summary from before it was kept)
            "mass_error": r["summary"].get("mass_error"),
            "contact_motion": r["contact_motion"],
            "grid_mode_max": r["grid_mode_max"],
            "max_std_H": float(sd[H > 0.1].max()),
            "alpha_mean_at": {f"{hq:g}": float(al[np.argmin(np.abs(H - hq))])
                              for hq in (0.9, 0.6, 0.4, 0.3, 0.2)},
            "comparison": comp})
        rows += [(fr, xi, h, s, q) for xi, h, s, q in zip(x, H, sd, al)]
    ax.set_xlim(-40, 25)
    ax.set_ylim(-0.02, 1.1)
    ax.set_xlabel("ξ / h∞ (H = 1/2 at 0)")
    ax.set_ylabel("H = h / h∞")
    thetas = sorted({f"{case_from_summary(r['summary']).theta_deg:g}°" for r in runs})
    ax.set_title(f"Fronts over a dry bed, θ = {', '.join(thetas)}: time means (not steady fronts)\n"
                 + (f"one contact model: {model_label(models[0])}" if one_model else
                    "contact models differ between the runs (legend)"), fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    f1.tight_layout()
    f1.savefig(os.path.join(a.out, "fronts.png"), dpi=110)
    bx.axhline(1.25, color="r", ls=":", label="Bagnold 5/4")
    bx.set_xlim(-40, 25)
    bx.set_xlabel("ξ / h∞ (H = 1/2 at 0)")
    bx.set_ylabel("α = h∫u²/(∫u)²")
    bx.legend(fontsize=8)
    f2.tight_layout()
    f2.savefig(os.path.join(a.out, "alpha.png"), dpi=110)
    with open(os.path.join(a.out, "fronts.csv"), "w") as f:
        f.write("fr,xi,h_mean,h_std,alpha_mean\n")       # units of h_inf
        for row in rows:
            f.write(",".join(f"{v:.8g}" for v in row) + "\n")
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1, default=float)
    print("one contact model: " + model_label(models[0]) if one_model else
          "contact models differ: " + "; ".join(f"Fr {r['summary']['froude']:.2f} {model_label(m)}"
                                                for r, m in zip(runs, models)))
    for s in summary["runs"]:
        t = s["comparison"]
        print(f"Fr {s['froude']:.2f}, t {s['t_window'][0]:g}-{s['t_window'][1]:g}: RMS at H = 1/2 "
              f"vs alpha = 1 {t['alpha_1']['rms']:.3f}, 5/4 {t['alpha_1.25']['rms']:.3f}, measured "
              f"{t['alpha_measured']['rms']:.3f}; inflection tangent {t['alpha_1']['rms_inflection_tangent']:.3f}"
              f" / {t['alpha_1.25']['rms_inflection_tangent']:.3f} / "
              f"{t['alpha_measured']['rms_inflection_tangent']:.3f}; H = 1/2 drifts at "
              f"{s['drift']:+.2g}" + ("" if s["contact_motion"] is None else
                                      f", the contact point at {s['contact_motion']['rate']:+.2g}")
              + " h_inf per unit time")
        me = s["mass_error"]
        if me is not None and abs(me) > MASS_TOL:
            print(f"warning: Fr {s['froude']:.2f}: the run's grain volume changed by {me:.2g} (> {MASS_TOL:g}): "
                  f"its H = 1/2 point drifts back by that loss (docs/front.md, \"Where the Fr 2 and Fr 3 "
                  f"fronts' grains go\")", file=sys.stderr)
    return 0


#: the issue's "mass conserved to 0.1% over the run"
MASS_TOL = 1e-3


if __name__ == "__main__":
    sys.exit(main())
