"""The depth-resolved linear stability of the uniform μ(I) layer at finite k (docs/layer_stability.md,
docs/theory.md §12): the seed's law on θ = 27° at Fr = 1, 2, 3.

Writes under --out (default results/layer_stability/):
- stability.png: (a) the temporal growth rate Re σ(k) of the surface branch; (b) the spatial
  growth rate -Im k against the frame frequency ω' in the front's frame (V = Fr), for a steady
  source and, at Fr 1, for a source decaying as e^{-γt} with the Fr 1 domain check's γ = 0.055;
- stability.csv: those curves;
- summary.json: per Fr the long-wave coefficients (against the closed form of
  `longwave.mu_i_nu_closed_form`), the temporal maximum and the unstable band, the maximum
  spatial growth and its e-fold length (direct and Gaster), and the Fr 1 decaying source's
  e-fold lengths against the measured 16-20 h∞.

Run:  python validation/layer_stability.py [--n 30] [--out results/layer_stability]   (~1-2 min)
"""
import argparse
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from continuum.physics import layer_stability as ls  # noqa: E402
from continuum.physics import longwave as lw  # noqa: E402
from continuum.physics.rheology import make_rheology  # noqa: E402

THETA_DEG = 27.0
FROUDES = (1.0, 2.0, 3.0)
GAMMA_FR1 = 0.055      # the Fr 1 domain check's source decay (docs/front.md, docs/layer_stability.md §9)
MEASURED_EFOLD_FR1 = (16.0, 20.0)


def decaying_source_curve(base, V, omegas, gamma, n):
    """-Im k(ω_r - iγ), each continued in γ from the steady branch (the low-ω end jumps
    branches: docs/layer_stability.md §9)."""
    out = []
    for om in omegas:
        kg = None
        for g in np.linspace(0.0, gamma, 6):
            k, _ = ls.spatial_k(base, om - 1j * g, V, n, k_guess=kg)
            kg = k
        out.append(-k.imag)
    return np.array(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=30, help="Chebyshev degree (30: converged to 1e-10 for k ≤ 2)")
    ap.add_argument("--out", default="results/layer_stability")
    a = ap.parse_args(argv)
    if not 10 <= a.n <= 80:
        raise SystemExit(f"error: --n = {a.n}: valid range is [10, 80]")
    os.makedirs(a.out, exist_ok=True)
    R = make_rheology("fractional", 0.41, 0.35, 0.38)
    th = math.radians(THETA_DEG)
    ks = np.linspace(0.02, 3.0, 75)
    rows, summ = [], {"theta_deg": THETA_DEG, "law": "fractional (0.41, 0.35, 0.38)", "n": a.n,
                      "froude_c_long_wave": lw.roll_wave_froude_depth_resolved(R, th), "froudes": {}}
    curves = {}
    for fr in FROUDES:
        b = ls.mu_i_base(R, th, fr)
        c, nu = ls.long_wave_series(b, a.n)
        nu_closed = lw.mu_i_nu_closed_form(R, th, fr)
        sig = ls.temporal_curve(b, ks, a.n)
        tm = ls.temporal_maximum(b, a.n, k_hi=3.0, nk=60)
        _, rate_g, cg = ls.gaster(b, tm["k"], fr, a.n, guess=tm["sigma"])
        om = np.linspace(0.05, 3.0, 40) * (b.c_k - fr)
        sp = ls.max_spatial_growth(b, fr, a.n, omegas=om)
        curves[fr] = (sig, sp["scan_omega"], sp["scan_rate"])
        summ["froudes"][f"{fr:g}"] = {
            "c_k": c, "nu": nu, "nu_closed_form": nu_closed, "nu_rel_error": abs(nu / nu_closed - 1),
            "temporal_max_re_sigma": tm["sigma"].real, "temporal_max_k": tm["k"],
            "unstable_band_k_below": tm["k_band"],
            "re_sigma_at_k2": ls.surface_mode(b, 2.0, a.n).real,
            "spatial_max_rate_front_frame": sp["rate"], "spatial_efold_front_frame": sp["efold_length"],
            "spatial_max_omega": sp["omega"], "gaster_rate_at_temporal_max": rate_g, "c_g": cg}
        for kk, s in zip(ks, sig):
            rows.append({"froude": fr, "curve": "temporal", "x": kk, "value": s.real})
        for o, r in zip(sp["scan_omega"], sp["scan_rate"]):
            rows.append({"froude": fr, "curve": "spatial_steady", "x": o, "value": r})
    b1 = ls.mu_i_base(R, th, 1.0)
    om1 = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    dec = decaying_source_curve(b1, 1.0, om1, GAMMA_FR1, a.n)
    for o, r in zip(om1, dec):
        rows.append({"froude": 1.0, "curve": f"spatial_gamma_{GAMMA_FR1:g}", "x": o, "value": r})
    efold = 1.0 / dec
    summ["fr1_decaying_source"] = {
        "gamma": GAMMA_FR1, "omega": om1.tolist(), "efold_length": efold.tolist(),
        "measured_efold": list(MEASURED_EFOLD_FR1),
        "within_measured": bool(np.all((efold > MEASURED_EFOLD_FR1[0] - 0.5) & (efold < MEASURED_EFOLD_FR1[1])))}
    with open(os.path.join(a.out, "stability.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["froude", "curve", "x", "value"])
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summ, f, indent=2)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for fr, (sig, oms, rates) in curves.items():
        ax1.plot(ks, sig.real, label=f"Fr = {fr:g}")
        ax2.plot(oms, rates, label=f"Fr = {fr:g}, steady source")
    ax2.plot(om1, dec, "ko-", label=f"Fr = 1, source decaying at γ = {GAMMA_FR1:g}")
    ax2.axhspan(1 / MEASURED_EFOLD_FR1[1], 1 / MEASURED_EFOLD_FR1[0], color="0.85",
                label="Fr 1 simulation: e-fold 16–20 h∞")
    ax1.axhline(0.0, color="k", lw=0.5)
    ax1.set_xlabel("k h∞")
    ax1.set_ylabel("Re σ  (units sqrt(g cos θ / h∞))")
    ax1.set_title(f"(a) temporal, θ = {THETA_DEG:g}°, seed's law")
    ax1.set_ylim(-0.3, 0.05)
    ax1.legend()
    ax2.set_xlabel("ω' (front frame, V = Fr)")
    ax2.set_ylabel("−Im k h∞ (growth per h∞ downstream)")
    ax2.set_title("(b) spatial, in the front's frame")
    ax2.set_ylim(0, 0.08)
    ax2.set_xlim(0, 4.5)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "stability.png"), dpi=120)
    for fr, d in summ["froudes"].items():
        print(f"Fr {fr}: nu {d['nu']:.6f} (closed form {d['nu_closed_form']:.6f}), max Re σ "
              f"{d['temporal_max_re_sigma']:.5f} at k {d['temporal_max_k']:.3f}, unstable below k "
              f"{d['unstable_band_k_below']:.2f}; front frame: max -Im k {d['spatial_max_rate_front_frame']:.5f}"
              f" (e-fold {d['spatial_efold_front_frame']:.1f} h∞)")
    print(f"Fr 1, source decaying at γ = {GAMMA_FR1}: e-fold " + ", ".join(f"{e:.1f}" for e in efold)
          + f" h∞ at ω' = {', '.join(f'{o:g}' for o in om1)} (measured 16–20)")
    print(f"{a.out}/stability.png, stability.csv, summary.json")


if __name__ == "__main__":
    main()
