r"""Travelling-front bookkeeping for the depth-resolved simulation (moving-layer issue).

Pure numpy/scipy: what the FEM front needs from the theory, and what its output is measured
with.

Front speed with a precursor film. Ahead of the front a film of depth h_f flows as a uniform
Bagnold layer (μ(I) has no h_stop: any layer on μ0 < tan θ < μ0 + Δμ flows), with mean speed
ū(h_f) = K h_f^{3/2}. In the frame moving at c the column flux q = h(ū - c) is uniform at the
steady state, so the upstream state (h∞, ū∞) and the film (h_f, ū_f) fix

    c = (h∞ ū∞ - h_f ū_f) / (h∞ - h_f) = K (h∞^{5/2} - h_f^{5/2}) / (h∞ - h_f)        (S)

(the shock condition); c → ū∞ = u0 as h_f → 0 (Eq. u_0, the seed's ū = u0), and
c/ū∞ = (1 - r^{5/2})/(1 - r) with r = h_f/h∞. Since ū∞ < c, in the front's frame the
upstream column moves backwards and the front swallows the film at the rate
h_f (c - ū_f) = h∞ (c - ū∞) per unit width.

Local depth-averaged quantities of a column of depth h with lab-frame velocity u(z):
q = ∫u dz, ū = q/h, α = h ∫u² dz / q² (Eq. alpha), Ī from Eq. defI, Fr = ū/sqrt(g h cos θ).

Comparison with the depth-averaged theory: align two profiles where H = 1/2 (or with the
seed's inflection tangent), then the RMS of H differences over 0.1 < H < 0.95 and the front
length ξ(H = 0.2) - ξ(H = 0.8), in units of h∞.

Variable shape factor. With α = α(H) the momentum flux derivative gains h dα/dξ, and Eq.
eq_gene_Fr becomes [Fr² (h∞/h) d(H(α - 1))/dH + 1] dh/dξ = tan θ - μ(Ī), i.e. (F) of
`continuum.physics.front` with a → Fr² d[H(α(H) - 1)]/dH.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate, optimize

from continuum.errors import ParameterError, require_positive
from continuum.physics import bagnold
from continuum.physics.front import FrontTheory


def front_speed_with_film(h_inf: float, h_film: float, theta: float, d: float, rheology,
                          phi: float = 0.6, g: float = bagnold.G) -> float:
    """Front speed c (m/s) from the flux balance (S) between the upstream flow and the film."""
    h_inf = require_positive("h_inf", h_inf)
    h_film = require_positive("h_film", h_film)
    if not h_film < h_inf:
        raise ParameterError("h_film", h_film, f"(0, h_inf = {h_inf:.6g} m)", "the film must be thinner than the flow")
    u_inf = bagnold.mean_velocity(h_inf, theta, d, rheology, phi, g)
    u_f = bagnold.mean_velocity(h_film, theta, d, rheology, phi, g)
    return (h_inf * u_inf - h_film * u_f) / (h_inf - h_film)


def relaxation_length(front: FrontTheory, tol: float = 1e-3) -> float:
    """Distance (in units of h∞) behind H = 1/2 over which 1 - H falls to tol (theory)."""
    if not 0.0 < tol < 0.5:
        raise ParameterError("tol", tol, "(0, 0.5)")
    return float(front.X(0.5) - front.X(1.0 - tol)) / front.slope_excess


def column_moments(z, u):
    """(q, ū, α) of one column: z from the bed (0) to the surface, u lab-frame velocity."""
    z = np.asarray(z, dtype=float)
    u = np.asarray(u, dtype=float)
    h = z[-1] - z[0]
    q = integrate.simpson(u, x=z)
    return float(q), float(q / h), float(h * integrate.simpson(u * u, x=z) / q**2)


def _crossing(x, H, level):
    """x where H crosses `level`, searching from the tip (largest x) upstream; linear interp."""
    order = np.argsort(x)[::-1]
    xs, Hs = np.asarray(x)[order], np.asarray(H)[order]
    above = np.nonzero(Hs >= level)[0]
    if above.size == 0 or above[0] == 0:
        raise ParameterError("profile", f"H never crosses {level} from below", "a front with H from < level to > level")
    i = above[0]
    t = (level - Hs[i - 1]) / (Hs[i] - Hs[i - 1])
    return float(xs[i - 1] + t * (xs[i] - xs[i - 1]))


def align_at_half(x, H):
    """x shifted so that H = 1/2 at x = 0 (the crossing nearest the tip)."""
    return np.asarray(x, dtype=float) - _crossing(x, H, 0.5)


def front_length(x, H, lo: float = 0.2, hi: float = 0.8) -> float:
    """x(H = lo) - x(H = hi) of a sampled front (same units as x)."""
    return _crossing(x, H, lo) - _crossing(x, H, hi)


def inflection_tangent_shift(x, H):
    """Shift making the tangent at the steepest point (inflection of H(x)) pass through (0, 0).

    For a sampled profile the inflection point is where |dH/dx| is largest (cubic-spline fit).
    """
    from scipy.interpolate import CubicSpline

    x = np.asarray(x, dtype=float)
    H = np.asarray(H, dtype=float)
    o = np.argsort(x)
    sp = CubicSpline(x[o], H[o])
    xf = np.linspace(x.min(), x.max(), 20001)
    s = sp(xf, 1)
    i = int(np.argmin(s))  # steepest descent towards the tip
    xi = optimize.minimize_scalar(lambda t: float(sp(t, 1)), bounds=(xf[max(i - 1, 0)], xf[min(i + 1, xf.size - 1)]),
                                  method="bounded", options={"xatol": 1e-12}).x
    slope, Hi = float(sp(xi, 1)), float(sp(xi))
    return -(xi - Hi / slope)  # the tangent meets H = 0 at xi - Hi/slope; move that to 0


def compare_with_theory(xi_over_h, H, theory: FrontTheory, h_lo: float = 0.1, h_hi: float = 0.95):
    """RMS of H_sim - H_theory over h_lo < H_sim < h_hi, both aligned at H = 1/2 (ξ/h∞ units).

    Returns dict with rms, front lengths (0.2-0.8) of both, in units of h∞.
    """
    x = align_at_half(xi_over_h, H)
    X_half = float(theory.X(0.5)) / theory.slope_excess
    sel = (np.asarray(H) > h_lo) & (np.asarray(H) < h_hi)
    Ht = theory.H_of_X((x[sel] + X_half) * theory.slope_excess)
    Xt, Htg = theory.profile(0.01 if theory.has_tail else 0.0, 0.99, 2000)
    return {"rms": float(np.sqrt(np.mean((np.asarray(H)[sel] - Ht) ** 2))),
            "front_length_sim": front_length(xi_over_h, H),
            "front_length_theory": front_length(Xt / theory.slope_excess, Htg)}


class VariableAlphaFront:
    """Depth-averaged front with a shape factor α(H) (e.g. measured in a simulation).

    dX/dH = (1 + Fr² [α(H) - 1 + H α'(H)] / H) (tan θ - μ0) / (tan θ - μ(I_θ H^{-3/2})),
    integrated by quadrature from H = 1/2; normalised at H = 1/2 (X(1/2) = 0), since the
    comparison with simulations aligns there.
    """

    def __init__(self, rheology, theta: float, froude: float, alpha, dalpha):
        self.base = FrontTheory(rheology, theta, 1.0, froude)
        self.alpha, self.dalpha = alpha, dalpha

    def dX_dH(self, H):
        H = np.asarray(H, dtype=float)
        fr2 = self.base.froude**2
        a_eff = fr2 * (self.alpha(H) - 1.0 + H * self.dalpha(H))
        g = self.base.dX_dH(H)  # α = 1 front: (tan θ - μ0)/(tan θ - μ)
        return (1.0 + a_eff / H) * g

    def X(self, H):
        H = np.atleast_1d(np.asarray(H, dtype=float))
        out = np.array([integrate.quad(lambda s: float(self.dX_dH(s)), 0.5, h, epsabs=1e-13, epsrel=1e-12,
                                       limit=400)[0] for h in H])
        return out

    def xi_over_h(self, H):
        return self.X(H) / self.base.slope_excess
