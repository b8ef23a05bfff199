"""Seed Fig. rheology_hstop: the three μ(I) laws of its caption, and their h_stop(θ).

Right: μ(I) for linear (μ0 = 0.42, I0 = 1.73), exponential (0.45, 0.24, 0.17) and fractional
(0.41, 0.35, 0.38). Left: the h_stop(θ)/d each law implies through the flow rule
Fr = β h/h_stop with β = 0.136 (Pouliquen 1999's glass-bead value; the seed does not give β,
so this panel is illustrative). As a check, each law's own h_stop curve (12 slopes) is fitted
back by `continuum.physics.calibration`; the summary records the recovered parameters.

Run:  python validation/rheology_hstop.py [--out results/rheology_hstop]
"""
import argparse
import os

import numpy as np

from continuum.io.figures import plot_calibration
from continuum.io.tables import write_columns, write_json
from continuum.physics.calibration import fit_hstop, h_stop
from continuum.physics.rheology import SEED_FITS

BETA = 0.136


def main(out):
    plot_calibration(os.path.join(out, "rheology_hstop.png"), None, None, SEED_FITS, beta=BETA)
    I = np.logspace(-3, 0.5, 200)
    write_columns(os.path.join(out, "rheology_hstop.csv"),
                  {"I": I, **{f"mu_{k}": r.mu(I) for k, r in SEED_FITS.items()}})
    summary = {"beta": BETA, "laws": {}}
    for law, r in SEED_FITS.items():
        lo, hi = r.theta_range_deg()
        th = np.radians(np.linspace(lo + 0.5, min(hi, 32.0) - 0.5, 12))
        fit = fit_hstop(th, h_stop(th, r, beta=BETA, d=1.0), law, beta=BETA, d=1.0)
        true = {"mu0": r.mu0, "I0": r.I0} | ({} if law == "linear" else {"delta_mu": r.delta_mu})
        got = fit.as_dict()["params"]
        summary["laws"][law] = {"true": true, "fitted": got,
                                "max_relative_error": max(abs(got[k] / v - 1) for k, v in true.items())}
    write_json(os.path.join(out, "summary.json"), summary)
    return summary


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/rheology_hstop")
    for law, v in main(ap.parse_args().out)["laws"].items():
        print(f"{law}: round-trip max relative error {v['max_relative_error']:.1e}")
