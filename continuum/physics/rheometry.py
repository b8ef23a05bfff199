r"""Front-profile rheometry (seed, Discussion, Fig. rheology_front).

Inverting Eq. eq_gene_Fr at each point of a measured steady front h(ξ) gives one μ(I) point:

    μ = tan θ - [(α - 1) Fr² h∞/h + 1] dh/dξ,        Fr = u0 / sqrt(g h∞ cos θ)  (Eq. Froude)

with I the column's mean inertial number (Eq. defI) at ū = u0 (mass balance in the moving
frame): I = (5/2) u0 d / (h sqrt(φ g h cos θ)). α may be a number (1, 5/4) or an array of
local shape factors α(ξ) (from a depth-resolved simulation). dh/dξ is taken by second-order
finite differences on the samples (numpy.gradient, non-uniform spacing allowed).
"""
from __future__ import annotations

import math

import numpy as np

from continuum.errors import ParameterError, require_positive
from continuum.physics.bagnold import G, check_phi, mean_inertial_number


def front_rheometry(xi, h, *, theta: float, h_inf: float, u0: float, d: float,
                    phi: float = 0.6, alpha=1.25, g: float = G):
    """Return (I, μ) arrays from a sampled front profile (ξ, h) in metres; θ in radians."""
    xi = np.asarray(xi, dtype=float)
    h = np.asarray(h, dtype=float)
    if xi.ndim != 1 or xi.shape != h.shape or xi.size < 3:
        raise ParameterError("profile length", int(xi.size), "1-D xi and h of equal length >= 3")
    if not (np.all(np.diff(xi) > 0) or np.all(np.diff(xi) < 0)):
        raise ParameterError("xi", "not monotone", "strictly monotone samples")
    if np.any(~(h > 0)):
        raise ParameterError("h", float(h[np.argmax(~(h > 0))]), "(0, inf) m")
    if not (0.0 < theta < math.pi / 2):
        raise ParameterError("theta", math.degrees(theta), "(0°, 90°)")
    h_inf, u0, d = (require_positive(n, v) for n, v in (("h_inf", h_inf), ("u0", u0), ("d", d)))
    phi = check_phi(phi)
    alpha = np.asarray(alpha, dtype=float)
    if np.any(~(alpha >= 1.0)):
        raise ParameterError("alpha", float(alpha.flat[int(np.argmax(~(alpha >= 1.0)))]), "[1, inf)")
    fr2 = u0**2 / (g * h_inf * math.cos(theta))
    dh = np.gradient(h, xi, edge_order=2)
    mu = math.tan(theta) - ((alpha - 1.0) * fr2 * h_inf / h + 1.0) * dh
    I = mean_inertial_number(u0, h, theta, d, phi, g)
    return I, mu
