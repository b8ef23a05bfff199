"""Seed Fig. sol_analytique: the depth-averaged front H(X) for θ = 27°, μ0 = 0.41, Δμ = 0.35.

(a) α = 5/4 and Fr from 0 to 3.2; (b) Fr = 2 and α from 1 (plug) to 4/3 (linear profile).
Each curve uses the corrected closed form (docs/theory.md) and is checked against the
quadrature of the front ODE; the summary records that difference and the front length
X(0.2) - X(0.8), which must grow with Fr and with α (the flattening the seed describes).

Run:  python validation/front_sol_analytique.py [--out results/front_sol_analytique]
Time: about 2 s.
"""
import argparse
import math
import os

import numpy as np

from continuum.io.plots import new_figure, save
from continuum.io.tables import write_columns, write_json
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import make_rheology

THETA_DEG, MU0, DMU = 27.0, 0.41, 0.35
FROUDES = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.2)
ALPHAS = (1.0, 6 / 5, 5 / 4, 4 / 3)


def curves():
    rheo = make_rheology("fractional", MU0, DMU, 0.38)
    th = math.radians(THETA_DEG)
    a = [("a", 1.25, fr, FrontTheory(rheo, th, 1.25, fr)) for fr in FROUDES]
    b = [("b", al, 2.0, FrontTheory(rheo, th, al, 2.0)) for al in ALPHAS]
    return a + b


def main(out):
    rows = {k: [] for k in ("panel", "alpha", "froude", "X", "H")}
    summary = {"theta_deg": THETA_DEG, "mu0": MU0, "delta_mu": DMU, "curves": []}
    fig, ax = new_figure(2, (11, 4))
    H_check = np.linspace(0.01, 0.99, 99)
    for panel, al, fr, f in curves():
        X, H = f.profile(0.01 if f.has_tail else 0.0, 0.99, 300)
        for k, v in (("panel", 0 if panel == "a" else 1), ("alpha", al), ("froude", fr)):
            rows[k].append(np.full(X.size, v))
        rows["X"].append(X)
        rows["H"].append(H)
        diff = float(np.max(np.abs(f.X(H_check) - f.X_quadrature(H_check))))
        summary["curves"].append({"panel": panel, "alpha": al, "froude": fr, "a": f.a,
                                  "front_length_0.2_0.8": f.front_length(),
                                  "max_closed_form_minus_quadrature": diff})
        lab = f"Fr = {fr:g}" if panel == "a" else f"alpha = {al:.4g}"
        ax[0, 0 if panel == "a" else 1].plot(X, H, label=lab)
    for j, t in enumerate(("(a) alpha = 5/4", "(b) Fr = 2")):
        ax[0, j].set(xlabel="X = xi (tan theta - mu0)/h_inf", ylabel="H = h/h_inf", xlim=(-12, 4),
                     ylim=(0, 1.05), title=f"{t}, theta = {THETA_DEG:g} deg")
        ax[0, j].grid(alpha=0.3)
        ax[0, j].legend(fontsize=8)
    save(fig, os.path.join(out, "sol_analytique.png"))
    write_columns(os.path.join(out, "sol_analytique.csv"), {k: np.concatenate(v) for k, v in rows.items()})
    la = [c["front_length_0.2_0.8"] for c in summary["curves"] if c["panel"] == "a"]
    lb = [c["front_length_0.2_0.8"] for c in summary["curves"] if c["panel"] == "b"]
    summary["flattening_with_froude"] = bool(np.all(np.diff(la) > 0))
    summary["flattening_with_alpha"] = bool(np.all(np.diff(lb) > 0))
    summary["max_closed_form_minus_quadrature"] = max(c["max_closed_form_minus_quadrature"]
                                                      for c in summary["curves"])
    write_json(os.path.join(out, "summary.json"), summary)
    return summary


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/front_sol_analytique")
    s = main(ap.parse_args().out)
    print(f"front lengths (a): {[round(c['front_length_0.2_0.8'], 3) for c in s['curves'] if c['panel'] == 'a']}")
    print(f"closed form vs quadrature: max |dX| = {s['max_closed_form_minus_quadrature']:.2e}")
