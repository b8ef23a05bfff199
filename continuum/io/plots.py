"""Matplotlib figures (Agg backend, files only)."""
from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _save(fig, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)


def plot_fronts(path, curves, title="", ax_labels=("X = xi (tan theta - mu0)/h_inf", "H = h/h_inf"),
                xlim=None):
    """curves: list of (x, y, label[, style dict])."""
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for c in curves:
        style = c[3] if len(c) > 3 else {}
        ax.plot(c[0], c[1], label=c[2], **style)
    ax.set_xlabel(ax_labels[0])
    ax.set_ylabel(ax_labels[1])
    if xlim:
        ax.set_xlim(*xlim)
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    _save(fig, path)
    return path


def new_figure(ncols=1, size=(6.4, 3.6)):
    return plt.subplots(1, ncols, figsize=size, squeeze=False)


def save(fig, path):
    _save(fig, path)
    return path


def finish_profiles(ax, path, ylabel="z / h", fontsize=7):
    """The depth profiles' figure (front_profiles.png): Bagnold's u/ū = (5/3)(1 − (1 − ζ)^{3/2})
    for reference, labels, legend, saved."""
    import numpy as np
    zz = np.linspace(0, 1, 50)
    ax.plot((5 / 3) * (1 - (1 - zz) ** 1.5), zz, "k--", lw=0.8, label="Bagnold")
    ax.set_xlabel("u / u_mean (lab frame)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=fontsize)
    return save(ax.figure, path)

