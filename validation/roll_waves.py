"""The roll-wave threshold with and without depth averaging (docs/theory.md §10, §11).

For each slope θ in the range of steady uniform flow of the seed's law (and of the slow-regime
law of Fig. Pouliquen_syst4), the depth-resolved long-wave threshold Fr_c(θ) of
continuum.physics.longwave, against the seed's Saint-Venant thresholds 2/sqrt(25 - 16α) for
α = 1 and 5/4 and against the depth-resolved threshold without its pressure term (0.8). Each
depth-resolved Fr_c is re-checked as the sign change of ν computed by quadrature.

Writes results/roll_waves/: roll_waves.png, roll_waves.csv (theta_deg, m, Fr_c for each law),
summary.json (Fr_c at 27°, the largest closed-form/quadrature threshold mismatch).

Run:  python validation/roll_waves.py [--out DIR]   (~5 s)
"""
import argparse
import json
import math
import os
import sys

import numpy as np

from continuum.physics import longwave as lw
from continuum.physics.rheology import make_rheology
from continuum.physics.stability import roll_wave_froude

LAWS = {"seed (0.41, 0.35, 0.38)": make_rheology("fractional", 0.41, 0.35, 0.38),
        "slow (0.35, 0.21, 0.38)": make_rheology("fractional", 0.35, 0.21, 0.38)}


def quadrature_threshold(rheo, theta, fc):
    """The sign change of ν by quadrature around the closed-form Fr_c (bisection)."""
    lo, hi = 0.9 * fc, 1.1 * fc
    nu = lambda fr: lw.mu_i_long_wave(rheo, theta, fr, n=2001).nu  # noqa: E731
    if not (nu(lo) > 0 > nu(hi)):
        return math.nan
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if nu(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/roll_waves")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows, mismatch = [], 0.0
    curves = {}
    for name, rheo in LAWS.items():
        lo, hi = rheo.theta_range_deg()
        th = np.linspace(lo + 0.05 * (hi - lo), hi - 0.02 * (hi - lo), 30)
        fc = []
        for deg in th:
            t = math.radians(deg)
            f = lw.roll_wave_froude_depth_resolved(rheo, t)
            fq = quadrature_threshold(rheo, t, f) if f > 0 else math.nan
            mismatch = max(mismatch, abs(fq / f - 1.0)) if f > 0 else mismatch
            fc.append(f)
            rows.append((name, deg, lw.friction_m(rheo, t), f, fq))
        curves[name] = (th, np.array(fc))
    seed = LAWS["seed (0.41, 0.35, 0.38)"]
    fc27 = lw.roll_wave_froude_depth_resolved(seed, math.radians(27.0))
    with open(os.path.join(a.out, "roll_waves.csv"), "w") as f:
        f.write("law,theta_deg,m,froude_c_depth_resolved,froude_c_quadrature\n")
        for r in rows:
            f.write(f'"{r[0]}",{r[1]:.6g},{r[2]:.8g},{r[3]:.8g},{r[4]:.8g}\n')
    summary = {"froude_c_depth_resolved_27deg": fc27,
               "froude_c_saint_venant_alpha_1": roll_wave_froude(1.0),
               "froude_c_saint_venant_alpha_5_4": roll_wave_froude(1.25),
               "froude_c_depth_resolved_without_pressure_term": 0.8,
               "alpha_equivalent_27deg": (25.0 - 4.0 / fc27**2) / 16.0,
               "max_rel_mismatch_closed_form_vs_quadrature": mismatch}
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for name, (th, fc) in curves.items():
        ax.plot(th, fc, lw=2, label=f"depth-resolved μ(I), {name}")
    ax.axhline(roll_wave_froude(1.0), color="k", ls="--", label="Saint-Venant, α = 1 (2/3)")
    ax.axhline(roll_wave_froude(1.25), color="k", ls=":", label="Saint-Venant, α = 5/4 (0.894)")
    ax.axhline(0.8, color="grey", ls="-.", label="depth-resolved without the pressure term")
    ax.plot([27.0], [fc27], "o", color="C0")
    ax.set_xlabel("θ (degrees)")
    ax.set_ylabel("roll-wave threshold Fr_c")
    ax.set_ylim(0.3, 1.0)
    ax.set_title("uniform flow unstable above the curves (seed's front: Fr ≈ 0.5–3)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "roll_waves.png"), dpi=120)
    print(f"Fr_c(27°) = {fc27:.4f} (Saint-Venant: {roll_wave_froude(1.0):.4f} at α = 1, "
          f"{roll_wave_froude(1.25):.4f} at α = 5/4); closed form vs quadrature: {mismatch:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
