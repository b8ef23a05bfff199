"""Matplotlib (Agg) figures of the FEM validation: profiles, convergence, transient approach."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def profile_figure(path, z, u, z_ex, u_ex, title: str) -> Path:
    """Computed u(z) (points) against the exact Bagnold profile (line), SI units."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(9, 4))
    ax[0].plot(u_ex, z_ex * 1e3, "k-", label="exact Bagnold")
    ax[0].plot(u, z * 1e3, "o", ms=3, label="FEM (mid-length)")
    ax[0].set_xlabel("u (m/s)")
    ax[0].set_ylabel("z (mm)")
    ax[0].legend()
    ue = np.interp(z, z_ex, u_ex)
    ax[1].plot((u - ue) / np.max(u_ex), z * 1e3, "-")
    ax[1].set_xlabel("(u - u_exact) / u_surface")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def convergence_figure(path, series: dict, xlabel: str, ylabel: str, title: str,
                       ref_slope: float | None = 2.0) -> Path:
    """log-log of name → (x, y) series, with a reference slope."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for name, (x, y) in series.items():
        ax.loglog(x, y, "o-", label=name)
    if ref_slope is not None and series:
        x, y = next(iter(series.values()))
        x = np.asarray(x, float)
        ax.loglog(x, y[0] * (x / x[0]) ** ref_slope, "k--", label=f"slope {ref_slope:g}")
    return _finish(plt, fig, ax, path, xlabel, ylabel, title)


def semilogx_figure(path, series: dict, xlabel: str, ylabel: str, title: str,
                    hline: float | None = None, logy: bool = True) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for name, (x, y) in series.items():
        (ax.loglog if logy else ax.semilogx)(x, y, "o-", label=name)
    if hline is not None:
        ax.axhline(hline, color="k", ls="--", label="discretisation error")
    return _finish(plt, fig, ax, path, xlabel, ylabel, title)


def transient_figure(path, t, surface_ratio, distance, profiles, title: str) -> Path:
    """Approach to the steady state: u_s(t)/u_s,exact, distance to the steady solve, profiles."""
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    ax[0].plot(t, surface_ratio)
    ax[0].set_xlabel("t sqrt(g/h)")
    ax[0].set_ylabel("u(h, t) / u_s exact")
    ax[0].axhline(1.0, color="k", ls=":")
    ax[1].semilogy(t, distance)
    ax[1].set_xlabel("t sqrt(g/h)")
    ax[1].set_ylabel("||U(t) - U_steady|| / ||U_steady||")
    for tk, (z, u) in profiles.items():
        ax[2].plot(u, z, label=f"t = {tk:.3g}")
    ax[2].set_xlabel("u / sqrt(g h)")
    ax[2].set_ylabel("z / h")
    ax[2].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def _finish(plt, fig, ax, path, xlabel, ylabel, title) -> Path:
    """Labels, grid and legend of a log-axes figure, then save and close it."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
