"""Figures of the depth-averaged theory (seed Figs. sol_analytique, sensibility, rheology_hstop)."""
from __future__ import annotations

import math

import numpy as np

from continuum.io.plots import new_figure, save


def plot_calibration(path, theta, hstop_over_d, rheologies: dict, *, beta, phi=0.6):
    """Left: h_stop/d against θ with each law's fit; right: the fitted μ(I)."""
    from continuum.physics.calibration import h_stop

    fig, ax = new_figure(2, (11, 4))
    if theta is not None:
        ax[0, 0].plot(np.degrees(theta), hstop_over_d, "ko", label="data")
    for law, r in rheologies.items():
        lo, hi = r.theta_range_deg()
        th = np.radians(np.linspace(lo + 0.05, min(hi, 40.0) - 0.05, 300))
        ax[0, 0].plot(np.degrees(th), h_stop(th, r, beta=beta, d=1.0, phi=phi), label=law)
        I = np.logspace(-3, 0.5, 300)
        ax[0, 1].plot(I, r.mu(I), label=_label(r))
    ax[0, 0].set(xlabel="theta (deg)", ylabel="h_stop / d", yscale="log",
                 title=f"flow rule Fr = beta h/h_stop, beta = {beta:g}")
    ax[0, 1].set(xlabel="I", ylabel="mu(I)", xscale="log")
    for a in ax[0]:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return save(fig, path)


def _label(r):
    if r.law == "linear":
        return f"linear mu0={r.mu0:g}, I0={r.I0:g}"
    return f"{r.law} mu0={r.mu0:g}, dmu={r.delta_mu:g}, I0={r.I0:g}"
