"""Seed Fig. sensibility: the front at θ = 29° for μ0 = 0.41 ± 0.1 and Δμ = 0.35 ± 0.1.

Left: H against ξ/h∞ (α = 1, which makes the shape independent of Fr, Eq. sol_anal_simpl) for the
reference law and the four variations. Right: the (μ0, Δμ) plane at θ = 29°, shading where no
steady uniform flow exists (tan θ ≤ μ0 or tan θ ≥ μ0 + Δμ), with the five choices marked; a
choice in the shaded region is reported in the summary and not drawn on the left.

Run:  python validation/front_sensibility.py [--out results/front_sensibility]
"""
import argparse
import math
import os

import numpy as np

from continuum.errors import ParameterError
from continuum.io.plots import new_figure, save
from continuum.io.tables import write_columns, write_json
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import make_rheology

THETA_DEG = 29.0
CHOICES = [(0.41, 0.35), (0.31, 0.35), (0.51, 0.35), (0.41, 0.25), (0.41, 0.45)]


def main(out):
    th = math.radians(THETA_DEG)
    fig, ax = new_figure(2, (11, 4))
    rows = {k: [] for k in ("mu0", "delta_mu", "X", "xi_over_h_inf", "H")}
    summary = {"theta_deg": THETA_DEG, "alpha": 1.0, "choices": []}
    for mu0, dmu in CHOICES:
        entry = {"mu0": mu0, "delta_mu": dmu}
        try:
            f = FrontTheory(make_rheology("fractional", mu0, dmu, 0.38), th, 1.0, 0.0)
        except ParameterError as e:
            entry.update(steady_flow=False, reason=str(e))
            ax[0, 1].plot(mu0, dmu, "rx", ms=9)
        else:
            X, H = f.profile(0.0, 0.99, 300)
            # in xi/h_inf, not X: X's scale tan(theta) - mu0 changes with mu0
            ax[0, 0].plot(X / f.slope_excess, H, label=f"mu0 = {mu0:g}, dmu = {dmu:g} (delta = {f.delta:.3f})")
            ax[0, 1].plot(mu0, dmu, "ko")
            for k, v in (("mu0", mu0), ("delta_mu", dmu)):
                rows[k].append(np.full(X.size, v))
            rows["X"].append(X)
            rows["xi_over_h_inf"].append(X / f.slope_excess)
            rows["H"].append(H)
            entry.update(steady_flow=True, delta=f.delta, front_length_0_2_0_8=f.front_length(),
                         contact_angle_deg=math.degrees(f.contact_angle()))
        summary["choices"].append(entry)
    t = math.tan(th)
    m0, dm = np.meshgrid(np.linspace(0.2, 0.65, 300), np.linspace(0.1, 0.6, 300))
    ax[0, 1].contourf(m0, dm, ((t <= m0) | (t >= m0 + dm)).astype(float), levels=[0.5, 1.5],
                      colors=["0.8"])
    ax[0, 1].set(xlabel="mu0", ylabel="delta_mu", title=f"grey: no steady flow at {THETA_DEG:g} deg")
    ax[0, 0].set(xlabel="xi / h_inf", ylabel="H = h/h_inf", ylim=(0, 1.05), xlim=(-40, 2), title=f"theta = {THETA_DEG:g} deg, alpha = 1")
    ax[0, 0].legend(fontsize=7)
    for a in ax[0]:
        a.grid(alpha=0.3)
    save(fig, os.path.join(out, "sensibility.png"))
    write_columns(os.path.join(out, "sensibility.csv"), {k: np.concatenate(v) for k, v in rows.items()})
    write_json(os.path.join(out, "summary.json"), summary)
    return summary


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/front_sensibility")
    for c in main(ap.parse_args().out)["choices"]:
        print(c)
