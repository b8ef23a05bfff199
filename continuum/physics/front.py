r"""Depth-averaged travelling front (seed, Sec. II, Eqs. eq_gene_Fr to sol_anal_simpl).

In the frame ξ = x - u0 t (ξ grows downslope, the tip is at the largest ξ, the body at X < 0)
the Saint-Venant equations with a shape factor α give (Eq. eq_gene_Fr, checked in
docs/theory.md)

    [(α - 1) Fr² h∞/h + 1] dh/dξ = tan θ - μ(Ī),       Ī = I_θ (h∞/h)^{3/2}   (Eq. I_h)

With X = ξ (tan θ - μ0)/h∞, H = h/h∞ (Eq. adim) and a = (α - 1) Fr², for any law

    dX/dH = (1 + a/H) (tan θ - μ0) / (tan θ - μ(I_θ H^{-3/2})).                 (F)

For the fractional law, with δ = (tan θ - μ0)/Δμ and D = δ + (1 - δ) H^{3/2},

    dX/dH = (1 + a/H) D / (D - 1)                                               (F')

(the seed prints the factor as 1/(1 + (1-α)Fr²/H), its first-order expansion only), and
(F') integrates in closed form (s = sqrt(H), k = 1 - δ):

    X(H) = X0 + H + a ln H
           + (1/k) [ (2/3) ln(1 - s) - (1/3) ln(1 + s + H) + (2/sqrt3) atan((2s + 1)/sqrt3) ]
           + (a/k) [ (2/3) ln(1 - H^{3/2}) - ln H ].                            (C)

For a = 0 this is Eq. sol_anal_simpl; Eq. sol_anal_impl as printed has the Fr terms with the
wrong sign relative to the others (docs/theory.md). Normalisation of X0 (the seed's): for
a = 0 the tip H = 0 is at X = 0; for a > 0 (a precursor tail H ~ exp(-(1-δ)X/(aδ)) for the
fractional law) the tangent at the inflection point passes through (0, 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import integrate, optimize

from continuum.errors import ParameterError, require_in, require_positive
from continuum.physics.rheology import Rheology

SQ3 = math.sqrt(3.0)
_H_REF = 0.5  # quadrature reference point: both ends of (0, 1) are singular


def check_H(H):
    """Raise unless every H is in the open interval (0, 1)."""
    Ha = np.asarray(H, dtype=float)
    bad = ~((Ha > 0.0) & (Ha < 1.0))
    if np.any(bad):
        raise ParameterError("H", float(Ha.flat[int(np.argmax(bad))]), "(0, 1)")
    return Ha


@dataclass(frozen=True)
class FrontTheory:
    """The depth-averaged front for one slope θ (radians), law, shape factor α and Fr."""

    rheology: Rheology
    theta: float
    alpha: float = 1.25
    froude: float = 0.0

    def __post_init__(self):
        self.rheology.check_theta(self.theta)
        if not (self.alpha >= 1.0 and math.isfinite(self.alpha)):
            raise ParameterError("alpha", self.alpha, "[1, inf)")
        if not (self.froude >= 0.0 and math.isfinite(self.froude)):
            raise ParameterError("froude", self.froude, "[0, inf)")

    # --- parameters -------------------------------------------------------------------
    @property
    def a(self) -> float:
        """Inertial coefficient (α - 1) Fr²."""
        return (self.alpha - 1.0) * self.froude**2

    @property
    def slope_excess(self) -> float:
        """tan θ - μ0, the X scale of Eq. adim."""
        return math.tan(self.theta) - self.rheology.mu0

    @property
    def delta(self) -> float:
        """δ = (tan θ - μ0)/Δμ (Eq. adim); in (0, 1) for a steady flow."""
        if self.rheology.law == "linear":
            raise ParameterError("rheology", "linear", "fractional or exponential (δ needs Δμ)")
        return self.slope_excess / self.rheology.delta_mu

    @cached_property
    def I_theta(self) -> float:
        """I_θ: tan θ = μ(I_θ)."""
        return float(self.rheology.inverse(math.tan(self.theta)))

    @property
    def has_tail(self) -> bool:
        """True if H → 0 only as X → +inf (precursor tail): a > 0 and a bounded μ(I).

        Near the tip (F) behaves as (a/H) (tan θ - μ0)/(tan θ - μ_max), whose integral
        diverges logarithmically; the linear law's unbounded μ keeps a finite tip.
        """
        return self.a > 0.0 and math.isfinite(self.rheology.mu_max)

    @property
    def has_closed_form(self) -> bool:
        return self.rheology.law == "fractional"

    # --- the ODE (F) and its derivative ----------------------------------------------
    def dX_dH(self, H):
        """Right-hand side of (F), any law; H in (0, 1)."""
        H = np.asarray(H, dtype=float)
        mu = self.rheology.mu(self.I_theta * H**-1.5)
        return (1.0 + self.a / H) * self.slope_excess / (math.tan(self.theta) - mu)

    def d2X_dH2(self, H):
        """d²X/dH² of (F): zero at the inflection point of H(X)."""
        H = np.asarray(H, dtype=float)
        I = self.I_theta * H**-1.5
        den = math.tan(self.theta) - self.rheology.mu(I)
        g = self.slope_excess / den
        dg = self.slope_excess * self.rheology.dmu_dI(I) * (-1.5 * I / H) / den**2
        return -self.a / H**2 * g + (1.0 + self.a / H) * dg

    # --- X(H) -----------------------------------------------------------------------
    def X_closed_form_raw(self, H):
        """Closed form (C) with X0 = 0 (fractional law only)."""
        if not self.has_closed_form:
            raise ParameterError("rheology", self.rheology.law, "fractional (closed form)")
        H = check_H(H)
        s = np.sqrt(H)
        k = 1.0 - self.delta
        a = self.a
        core = (2.0 / 3.0) * np.log1p(-s) - np.log1p(s + H) / 3.0 \
            + 2.0 / SQ3 * np.arctan((2.0 * s + 1.0) / SQ3)
        return H + a * np.log(H) + core / k + a / k * ((2.0 / 3.0) * np.log1p(-H**1.5) - np.log(H))

    def X_quadrature_raw(self, H):
        """X(H) - X(1/2) by adaptive quadrature of (F), any law."""
        H = check_H(H)
        f = lambda s: float(self.dX_dH(s))
        out = np.empty(H.shape)
        for i, h in np.ndenumerate(H):
            # the integrand has log-type ends at 0 and 1: integrate away from them with
            # breakpoints so quad's error estimate stays honest
            val, _ = integrate.quad(f, _H_REF, h, epsabs=1e-14, epsrel=1e-13, limit=400)
            out[i] = val
        return out if out.ndim else float(out)

    def _X_raw(self, H):
        return self.X_closed_form_raw(H) if self.has_closed_form else self.X_quadrature_raw(H)

    def _X_raw_tip(self) -> float:
        """Raw X at H = 0 (finite when a = 0)."""
        if self.has_closed_form:
            return 2.0 / SQ3 * math.atan(1.0 / SQ3) / (1.0 - self.delta)  # = π/(3√3 (1-δ))
        f = lambda s: float(self.dX_dH(s))
        val, _ = integrate.quad(f, _H_REF, 0.0, epsabs=1e-14, epsrel=1e-13, limit=400)
        return val

    @cached_property
    def inflection(self) -> tuple[float, float]:
        """(H_i, raw X_i) of the inflection point of H(X); only for a front with a tail."""
        if not self.has_tail:
            raise ParameterError("(alpha - 1) Fr^2", self.a, "(0, inf) with a bounded mu(I)",
                                 "no inflection point")
        Hs = np.logspace(-8, math.log10(1 - 1e-9), 4000)
        f = self.d2X_dH2(Hs)
        idx = np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]
        if idx.size == 0:
            raise RuntimeError("no inflection point found in (1e-8, 1)")
        i = idx[0]
        Hi = optimize.brentq(lambda s: float(self.d2X_dH2(s)), Hs[i], Hs[i + 1], xtol=1e-15,
                             rtol=1e-15)
        return Hi, float(self._X_raw(Hi))

    @cached_property
    def X0(self) -> float:
        """Shift applied to the raw X (the seed's normalisation, module docstring).

        Without a tail the tip H = 0 is put at X = 0; with one, the tangent at the inflection
        point goes through (0, 0) (for the fractional law with a > 0 there is exactly one
        inflection point; without a tail d²X/dH² < 0 and there is none).
        """
        if not self.has_tail:
            return -self._X_raw_tip()
        Hi, Xi = self.inflection
        return Hi * float(self.dX_dH(Hi)) - Xi  # tangent X = X_i + X'(H_i)(H - H_i) through 0

    def X(self, H):
        """Normalised X(H): closed form for the fractional law, quadrature otherwise."""
        return self._X_raw(H) + self.X0

    def X_quadrature(self, H):
        """Normalised X(H) by quadrature of (F) (an independent check of the closed form)."""
        return self.X_quadrature_raw(H) + (self.X0 + float(self._X_raw(_H_REF)))

    # --- profiles ------------------------------------------------------------------
    def H_of_X(self, X):
        """H(X) by inverting the monotone X(H) (brentq); H = 0 ahead of a finite tip."""
        X = np.asarray(X, dtype=float)
        out = np.empty(X.shape)
        lo, hi = 1e-300, 1.0 - 1e-15
        for i, x in np.ndenumerate(X):
            if not self.has_tail and x >= 0.0:
                out[i] = 0.0
                continue
            g = lambda s: float(self.X(s)) - x
            if g(hi) > 0.0:
                out[i] = 1.0
            elif g(lo) < 0.0:
                out[i] = 0.0
            else:
                # solve in log H: the tail is exponential in X
                out[i] = math.exp(optimize.brentq(lambda t: g(math.exp(t)), math.log(lo),
                                                  math.log(hi), xtol=1e-14))
        return out if out.ndim else float(out)

    def profile(self, H_min: float = 0.01, H_max: float = 0.99, n: int = 400):
        """(X, H) sampled in H (clustered at both ends); H_min = 0 gives the tip if there is one."""
        require_in("H_max", H_max, 0.0, 1.0)
        if H_min == 0.0 and not self.has_tail:
            t = 0.5 - 0.5 * np.cos(np.linspace(0.0, math.pi, n))
            H = H_max * t
            X = np.concatenate([[0.0], self.X(H[1:])])
            return X, H
        require_in("H_min", H_min, 0.0, H_max)
        t = 0.5 - 0.5 * np.cos(np.linspace(0.0, math.pi, n))
        H = np.exp(np.log(H_min) + (np.log(H_max) - np.log(H_min)) * t) if H_min < 0.05 \
            else H_min + (H_max - H_min) * t
        return self.X(H), H

    def dimensional(self, h_inf: float, H_min: float = 0.01, H_max: float = 0.99, n: int = 400):
        """(ξ, h) in metres for an upstream depth h∞ (inverse of Eq. adim)."""
        h_inf = require_positive("h_inf", h_inf)
        X, H = self.profile(H_min, H_max, n)
        return X * h_inf / self.slope_excess, H * h_inf

    def contact_angle(self) -> float:
        """θ_c (radians): angle of the dimensional h(ξ) with the bed at a finite tip.

        atan(μ0 + Δμ - tan θ) for a = 0 (the seed's formula; the slope of H(X) itself is
        (1 - δ)/δ); π/2 for the linear law, whose μ → inf at the tip.
        """
        if self.has_tail:
            raise ParameterError("(alpha - 1) Fr^2", self.a, "0 (bounded mu) for a finite tip",
                                 "a precursor tail has no contact angle")
        if not math.isfinite(self.rheology.mu_max):
            return math.pi / 2
        return math.atan(self.rheology.mu_max - math.tan(self.theta))

    def front_length(self, H_lo: float = 0.2, H_hi: float = 0.8) -> float:
        """X(H_lo) - X(H_hi) > 0: the length over which H falls from H_hi to H_lo."""
        return float(self.X(check_H(H_lo)) - self.X(check_H(H_hi)))
