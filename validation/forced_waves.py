"""The FEM's finite-wavelength dynamics against the depth-resolved linear theory: the body of a
simulated front forced at its inflow at a few frequencies, the spatial response's complex
wavenumber k(ω) measured along ξ and compared with `continuum.physics.layer_stability.spatial_k`
(docs/layer_stability.md; docs/front.md, "The FEM's waves against the linear theory").

A stored front (default `validation/checkpoints/fr1_reach`, Fig. data_rescaled's Fr 1 run) is
continued with its case file's flags and `--inflow-wave A:OMEGA,...`: the inflow's lab-frame
velocity times 1 + Σ A sin(ω t), its depth kept (`TwoPhaseSettings.inflow_wave`). In the front's
frame (speed c = ū) a steady forcing at ω is a spatial mode h' = Re(Z e^{i k ξ - i ω t}) of the
uniform layer, growing (-Im k > 0) or decaying along ξ; the body is uniform where the front's
tail has relaxed, so the theory of the uniform Bagnold layer applies there.

Analysis: at every column, a least-squares fit over the time window of

    h(ξ, t) = b0 + b1 t + Σ_j (A_j cos ω_j t + B_j sin ω_j t),      Z_j(ξ) = A_j + i B_j,

with the quadratic interactions' frequencies |ω_i ± ω_j| fitted too and dropped (`combinations`),
then, over the ξ range where |Z_j| stands above `--snr` times the fit's residual, ln|Z_j| = -Im k ξ + const and
arg Z_j = Re k ξ + const by least squares. The theory's units are g cos θ = 1 (`longwave`):
ω' = ω/sqrt(cos θ), V = c/sqrt(cos θ) = Fr; lengths are h∞ in both.

    python validation/forced_waves.py [--from validation/checkpoints/fr1_reach]
        [--case validation/cases/front_fr1_twophase.toml] [--waves 0.003:1.2,0.003:2,0.003:2.7]
        [--duration 55] [--every 0.5] [--driver-args "--remap --dx-max 0.25 ..."]
        [--out results/forced_waves]
    python validation/forced_waves.py --analyse DIR [--t-fit T0] [--xi-min XI] [--snr 30]

writes under --out (or DIR): the run (`continuum.fem.twophase_run`'s files), forced_waves.png
(|Z_j| and arg Z_j along ξ with the theory's slopes), forced_waves.csv and forced_waves.json
(each frequency's fitted and theoretical k, their differences, the fit's ranges and halves).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from continuum.errors import ParameterError  # noqa: E402

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
#: columns of the fit start this far downstream of the inflow (h∞): the inflow's adjustment (the
#: forcing's non-modal part) decays over ~1 h∞
INFLOW_SKIP = 3.0
#: and end before the front's tail (h∞ behind the H = 1/2 point) or where |Z| falls below this
#: many times the fit's residual
TAIL_MARGIN = 12.0
SIGNAL_OVER_NOISE = 30.0


def parse_waves(text: str) -> list:
    """The forcing's (A, ω) pairs, checked as the solver will (`TwoPhaseSettings`)."""
    from continuum.fem.twophase import TwoPhaseSettings
    from continuum.fem.twophase_run import parse_inflow_wave
    waves = parse_inflow_wave(text)
    if not waves:
        raise ParameterError("waves", text, "one or more A:OMEGA pairs")
    TwoPhaseSettings(inflow_wave=waves)
    return [tuple(p) for p in waves]


def run_argv(a) -> list:
    """The driver's command line: the case file's flags, the forcing, snapshots every `every`."""
    from argparse import Namespace

    from continuum.commands.simulate import twophase_argv
    from continuum.front_case import PHYSICS_FLAGS, read_case_file
    t0 = json.load(open(os.path.join(a.from_dir, "checkpoint.json")))["front"]["t"]
    argv = twophase_argv(Namespace(**{f: None for f in PHYSICS_FLAGS}, resume=None, out=a.out),
                         read_case_file(a.case))
    # the case's own run length and snapshots give way to this run's
    for flag in ("--t-end", "--snap"):
        i = argv.index(flag)
        del argv[i:i + 2]
    t_end = t0 + a.duration
    n = int(math.floor(a.duration / a.every + 1e-9))
    snaps = ",".join(f"{t0 + a.every * (i + 1):.6g}" for i in range(n))
    return argv + ["--start-from", a.from_dir, "--inflow-wave", a.waves, "--t-end", f"{t_end:.6g}",
                   "--snap", snaps, "--no-pictures", *shlex.split(a.driver_args)]


def theory(froude: float, theta: float, rheology, c: float, omegas, n: int = 40) -> list:
    """k(ω) of the uniform Bagnold layer in the front's frame and its temporal σ (lab frame, the
    FEM's units sqrt(g h∞)/h∞)."""
    from continuum.physics import layer_stability as L
    sc = math.sqrt(math.cos(theta))
    base = L.mu_i_base(rheology, theta, froude)
    out = []
    for w in omegas:
        k, sigma = L.spatial_k(base, w / sc, c / sc, n=n)
        out.append({"omega": w, "k": [k.real, k.imag], "sigma_lab": [sigma.real * sc, sigma.imag * sc]})
    return out


def combinations(omegas, span: float) -> tuple[list, list]:
    """The quadratic interactions' frequencies |ω_i ± ω_j| that a window of length ``span`` tells
    from the forcing's (2π/span apart from each of them, from 0 and from each other), and those
    it cannot (confounded with a forcing frequency: that wave's fit then holds both)."""
    res = 2.0 * math.pi / span
    combos = sorted({abs(a + b) for a in omegas for b in omegas} | {abs(a - b) for a in omegas for b in omegas})
    keep, confounded = [], []
    for w in combos:
        if w < res:
            continue
        if min(abs(w - f) for f in omegas) < res:      # e.g. 2 ω_1 = ω_3, or ω_3 - ω_1 = ω_1
            confounded.append(w)
        elif not keep or w - keep[-1] >= res:
            keep.append(w)
    return keep, confounded


def demodulate(t, h, omegas, nuisance=()):
    """Least-squares fit of each column's h(t) (rows: times) to a line plus the forcing's
    harmonics and the ``nuisance`` frequencies (the quadratic interactions, fitted and dropped):
    (Z (columns × forcing frequencies), residual rms per column)."""
    cols = [np.ones_like(t), t - t.mean()]
    for w in list(omegas) + list(nuisance):
        cols += [np.cos(w * t), np.sin(w * t)]
    M = np.array(cols).T
    coef, *_ = np.linalg.lstsq(M, h, rcond=None)
    res = h - M @ coef
    Z = np.array([coef[2 + 2 * j] + 1j * coef[3 + 2 * j] for j in range(len(omegas))]).T
    return Z, np.sqrt(np.mean(res ** 2, axis=0))


def fit_k(xi, Z, noise, xi_min, xi_max, snr: float = SIGNAL_OVER_NOISE):
    """k = d arg Z/dξ - i d ln|Z|/dξ by least squares over [xi_min, ξ_end), ξ_end the first
    column past xi_min where |Z| < snr × noise, or xi_max."""
    sel = xi >= xi_min
    idx = np.nonzero(sel)[0]
    end = xi_max
    for i in idx:
        if xi[i] > xi_max or abs(Z[i]) < snr * noise[i]:
            end = min(xi_max, xi[i])
            break
    m = (xi >= xi_min) & (xi < end)
    if m.sum() < 8:
        raise ParameterError("xi range", f"{xi_min:g}..{end:g}", "at least 8 columns with the signal "
                             f"above {snr:g} times the noise")
    x = xi[m]
    ph = np.unwrap(np.angle(Z[m]))
    la = np.log(np.abs(Z[m]))
    pr, pi = np.polyfit(x, ph, 1), np.polyfit(x, la, 1)
    return {"k": [float(pr[0]), float(-pi[0])], "xi_range": [float(x[0]), float(x[-1])],
            "columns": int(m.sum()), "amplitude_at_start": float(np.abs(Z[m][0])),
            "rms_phase_residual": float(np.std(ph - np.polyval(pr, x))),
            "rms_logamp_residual": float(np.std(la - np.polyval(pi, x)))}


def analyse(out: str, t_fit: float | None = None, xi_min: float | None = None,
            snr: float = SIGNAL_OVER_NOISE) -> dict:
    """The fit of a forced run in ``out``, from its checkpoint (the snapshots' h(ξ) so far: a
    run may be analysed while it goes on)."""
    from continuum.fem.twophase_run import args_of_checkpoint, make_case, parse_inflow_wave
    from continuum.physics import bagnold
    ck = json.load(open(os.path.join(out, "checkpoint.json")))
    waves = list(parse_inflow_wave(ck["settings"].get("inflow_wave", "")))
    if not waves:
        raise ParameterError("run", out, "a run with --inflow-wave", "its settings have no forcing")
    omegas = [float(w) for _, w in waves]
    case = make_case(args_of_checkpoint(out))
    c = bagnold.mean_velocity(1.0, case.theta, case.d / case.h, case.rheo, case.phi, g=1.0)
    th = theory(case.froude_number, case.theta, case.rheo, c, omegas)
    d = np.array(ck["loop"]["profiles"], dtype=float)        # rows t, ξ, h, α
    times = np.unique(d[:, 0])
    xi_all = np.unique(d[:, 1])
    xi_in = float(xi_all.min())
    lo = xi_in + INFLOW_SKIP if xi_min is None else xi_min
    hi = -TAIL_MARGIN
    if t_fit is None:       # the run's second half (the response must have crossed the range)
        t_fit = 0.5 * float(times[0] + times[-1])
    tt = times[times >= t_fit - 1e-9]
    if len(tt) < 4 * len(omegas) + 4:
        raise ParameterError("t_fit", t_fit, f"times leaving >= {4 * len(omegas) + 4} snapshots "
                             f"(the run's last is {times[-1]:g})")
    H = np.array([d[np.isclose(d[:, 0], t), 2] for t in tt])      # times × columns
    nuis, confounded = combinations(omegas, float(tt[-1] - tt[0]))
    Z, noise = demodulate(tt, H, omegas, nuis)
    res = {"run": out, "froude": case.froude_number, "c": c, "t_fit": [float(tt[0]), float(tt[-1])], "snr": snr,
           "snapshots": int(len(tt)), "xi_inflow": xi_in, "nuisance_frequencies": nuis,
           "confounded_frequencies": confounded, "waves": []}
    for j, (a, w) in enumerate(waves):
        kt = th[j]["k"]
        try:
            f = fit_k(xi_all, Z[:, j], noise, lo, hi, snr)
        except ParameterError as e:     # this wave not (yet) above the noise: said, not fitted
            res["waves"].append({"amplitude": a, "omega": w, "theory": th[j], "error": str(e)})
            continue
        f.update({"amplitude": a, "omega": w, "theory": th[j],
                  "dk_real_rel": (f["k"][0] - kt[0]) / kt[0],
                  "dk_imag_abs": f["k"][1] - kt[1]})
        res["waves"].append(f)
    # the same fit on the window's halves: is the response periodic (arrived, steady)?
    half = len(tt) // 2
    for part, sl in (("first_half", slice(0, half)), ("second_half", slice(half, None))):
        Zh, nh = demodulate(tt[sl], H[sl], omegas, combinations(omegas, float(tt[sl][-1] - tt[sl][0]))[0])
        for j in range(len(waves)):
            if "error" in res["waves"][j]:
                continue
            try:
                res["waves"][j][part] = fit_k(xi_all, Zh[:, j], nh, lo, hi, snr)["k"]
            except ParameterError as e:
                res["waves"][j][part] = str(e)
    res["profile"] = {"xi": xi_all.tolist(), "Z_abs": np.abs(Z).T.tolist(),
                      "Z_arg": np.unwrap(np.angle(Z), axis=0).T.tolist(), "noise": noise.tolist()}
    return res


def write(out: str, res: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    p = res.pop("profile")
    xi = np.array(p["xi"])
    with open(os.path.join(out, "forced_waves.csv"), "w") as f:
        names = [f"omega_{w['omega']:g}" for w in res["waves"]]
        f.write("xi,noise," + ",".join(f"abs_{n},arg_{n}" for n in names) + "\n")
        for i in range(len(xi)):
            vals = [xi[i], p["noise"][i]]
            for j in range(len(names)):
                vals += [p["Z_abs"][j][i], p["Z_arg"][j][i]]
            f.write(",".join(f"{v:.8g}" for v in vals) + "\n")
    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for j, w in enumerate(res["waves"]):
        if "error" in w:
            continue
        za, zg = np.array(p["Z_abs"][j]), np.array(p["Z_arg"][j])
        ln, = ax[0].semilogy(xi, za, label=f"ω = {w['omega']:g}: k = {w['k'][0]:.3f} {w['k'][1]:+.3f}i "
                                            f"(theory {w['theory']['k'][0]:.3f} {w['theory']['k'][1]:+.3f}i)")
        x0, x1 = w["xi_range"]
        i0 = int(np.argmin(np.abs(xi - x0)))
        xs = np.linspace(x0, x1, 50)
        kt = w["theory"]["k"]
        ax[0].semilogy(xs, za[i0] * np.exp(-kt[1] * (xs - x0)), "--", color=ln.get_color())
        ax[1].plot(xi, zg - zg[i0], color=ln.get_color())
        ax[1].plot(xs, kt[0] * (xs - x0), "--", color=ln.get_color())
    ax[0].semilogy(xi, p["noise"], ":", color="grey", label="fit residual (rms)")
    ax[0].set_ylabel("|Z| (h∞)")
    ax[0].legend(fontsize=7)
    ax[1].set_ylabel("arg Z (rad, from the fit's start)")
    ax[1].set_xlabel("ξ (h∞)")
    ax[0].set_title(f"Fr {res['froude']:g}: forced inflow, FEM (solid) against linear theory (dashed)",
                    fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "forced_waves.png"), dpi=120)
    with open(os.path.join(out, "forced_waves.json"), "w") as f:
        json.dump(res, f, indent=1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--from", dest="from_dir", default=os.path.join(REPO, "validation", "checkpoints", "fr1_reach"))
    ap.add_argument("--case", default=os.path.join(REPO, "validation", "cases", "front_fr1_twophase.toml"))
    ap.add_argument("--waves", default="0.003:1.2,0.003:2,0.003:2.7")
    ap.add_argument("--duration", type=float, default=55.0)
    ap.add_argument("--every", type=float, default=0.5)
    ap.add_argument("--out", default="results/forced_waves")
    ap.add_argument("--driver-args", default="",
                    help="more flags of the driver, e.g. \"--remap --length-up 50 --dx-max 0.25\" (a finer mesh)")
    ap.add_argument("--analyse", metavar="DIR")
    ap.add_argument("--t-fit", type=float, default=None)
    ap.add_argument("--xi-min", type=float, default=None)
    ap.add_argument("--snr", type=float, default=SIGNAL_OVER_NOISE,
                    help="a column is fitted while |Z| exceeds this many times the fit's residual")
    a = ap.parse_args(argv)
    try:
        if not a.analyse:
            parse_waves(a.waves)
            if not a.duration > 0:
                raise ParameterError("duration", a.duration, "(0, inf) h_inf/sqrt(g h_inf)")
            if not 0 < a.every <= a.duration:
                raise ParameterError("every", a.every, f"(0, duration = {a.duration:g}]")
            from continuum.fem.twophase_run import cli
            rc = cli(run_argv(a))
            if rc != 0:
                return rc
            out = a.out
        else:
            out = a.analyse
        from mpi4py import MPI
        if MPI.COMM_WORLD.rank == 0:
            res = analyse(out, a.t_fit, a.xi_min, a.snr)
            write(out, res)
            for w in res["waves"]:
                if "error" in w:
                    print(f"omega {w['omega']:g}: not fitted ({w['error']})")
                    continue
                print(f"omega {w['omega']:g}: k = {w['k'][0]:.4f} {w['k'][1]:+.4f}i over xi "
                      f"{w['xi_range'][0]:.1f}..{w['xi_range'][1]:.1f}; theory {w['theory']['k'][0]:.4f} "
                      f"{w['theory']['k'][1]:+.4f}i; halves {w['first_half']} / {w['second_half']}")
    except ParameterError as e:
        print(f"forced_waves: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
