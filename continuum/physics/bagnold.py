r"""Steady uniform flow down a rough incline: the Bagnold profile (seed, Sec. II).

Convention for the whole project: I = γ̇ d / sqrt(P/ρ_s), ρ_s the grain density, P the
granular pressure. In a steady uniform layer of depth h on a slope θ, with z normal to the bed,

    P(z) = φ ρ_s g cos θ (h - z),     τ(z) = φ ρ_s g sin θ (h - z),

so τ/P = tan θ = μ(I) everywhere: I = I_θ is uniform (Eq. tan_theta). Then
γ̇ = du/dz = (I_θ/d) sqrt(φ g cos θ (h - z)) and, with u(0) = 0 (no slip),

    u(z) = (2/3) I_θ sqrt(φ g cos θ) [h^{3/2} - (h - z)^{3/2}] / d,            (1)

    ū = (3/5) u(h) = (2/5) I_θ sqrt(φ g cos θ) h^{3/2} / d                      (Eqs. defI, u_0)

The seed's Eq. champ_vitesse prints (1) without the factor sqrt(φ); Eqs. defI and u_0 carry it,
and they are what (1) gives with this convention, so (1) is the consistent form (docs/theory.md).
The Froude number (Eq. Froude) of the uniform flow is then

    Fr = ū / sqrt(g h cos θ) = (2/5) sqrt(φ) I_θ h / d,                          (2)

independent of g and cos θ; its inverse gives the depth h∞ of a target Fr.
The shape factor (Eq. alpha) α = <u²>/<u>² is 5/4 for (1).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate

from continuum.errors import ParameterError, require_in, require_positive
from continuum.physics.rheology import Rheology

G = 9.81  # m/s², the project's gravity


def check_phi(phi: float) -> float:
    """Solid fraction, in (0, 1)."""
    return require_in("phi", phi, 0.0, 1.0)


def inertial_number_theta(rheology: Rheology, theta: float) -> float:
    """I_θ solving tan θ = μ(I_θ) (Eq. tan_theta); θ in radians."""
    rheology.check_theta(theta)
    return float(rheology.inverse(math.tan(theta)))


def velocity_profile(z, h: float, theta: float, d: float, rheology: Rheology,
                     phi: float = 0.6, g: float = G):
    """Bagnold velocity u(z) (m/s), Eq. (1) above, for 0 ≤ z ≤ h."""
    h, d = require_positive("h", h), require_positive("d", d)
    phi = check_phi(phi)
    I = inertial_number_theta(rheology, theta)
    z = np.asarray(z, dtype=float)
    tol = 1e-12 * h
    if z.size and (z.min() < -tol or z.max() > h + tol):
        bad = float(z.min() if z.min() < -tol else z.max())
        raise ParameterError("z", bad, f"[0, h = {h:.6g} m]")
    zeta = np.clip(h - z, 0.0, None)
    return (2.0 / 3.0) * I * math.sqrt(phi * g * math.cos(theta)) * (h**1.5 - zeta**1.5) / d


def mean_velocity(h: float, theta: float, d: float, rheology: Rheology, phi: float = 0.6,
                  g: float = G) -> float:
    """Depth-averaged velocity ū of the Bagnold profile (Eq. u_0)."""
    I = inertial_number_theta(rheology, theta)
    h, d = require_positive("h", h), require_positive("d", d)
    return 0.4 * I * math.sqrt(check_phi(phi) * g * math.cos(theta)) * h**1.5 / d


def surface_velocity(h: float, theta: float, d: float, rheology: Rheology, phi: float = 0.6,
                     g: float = G) -> float:
    """Free-surface velocity u(h) = (5/3) ū (Eq. defI)."""
    return mean_velocity(h, theta, d, rheology, phi, g) * 5.0 / 3.0


def froude(h_inf: float, theta: float, d: float, rheology: Rheology, phi: float = 0.6) -> float:
    """Froude number of the uniform flow, Eq. (2): Fr = (2/5) sqrt(φ) I_θ h∞/d."""
    I = inertial_number_theta(rheology, theta)
    return 0.4 * math.sqrt(check_phi(phi)) * I * require_positive("h_inf", h_inf) / \
        require_positive("d", d)


def h_inf_for_froude(froude_number: float, theta: float, d: float, rheology: Rheology,
                     phi: float = 0.6) -> float:
    """Depth h∞ (m) whose uniform flow has the Froude number given (inverse of Eq. 2)."""
    fr = require_positive("froude", froude_number)
    I = inertial_number_theta(rheology, theta)
    return fr * require_positive("d", d) / (0.4 * math.sqrt(check_phi(phi)) * I)


def mean_inertial_number(u_mean, h, theta: float, d: float, phi: float = 0.6, g: float = G):
    """Ī of a column of depth h moving at ū (Eq. defI): Ī = (5/2) ū d / (h sqrt(φ g h cos θ))."""
    h = np.asarray(h, dtype=float)
    return 2.5 * np.asarray(u_mean) * d / (h * np.sqrt(phi * g * h * math.cos(theta)))


def shape_factor(z, u) -> float:
    """α = h ∫u² dz / (∫u dz)² (Eq. alpha) of a sampled profile u(z), 0 = z[0] < ... < z[-1] = h.

    Uses composite Simpson's rule (trapezoid ends on odd intervals, as scipy does): fourth
    order for smooth profiles; the Bagnold profile's (h - z)^{3/2} limits it to order 2.5.
    """
    z = np.asarray(z, dtype=float)
    u = np.asarray(u, dtype=float)
    if z.ndim != 1 or z.shape != u.shape or z.size < 3:
        raise ParameterError("profile size", int(z.size), "1-D z and u of equal length >= 3")
    if np.any(np.diff(z) <= 0):
        raise ParameterError("z", "not increasing", "strictly increasing samples")
    depth = z[-1] - z[0]
    q = integrate.simpson(u, x=z)
    if q == 0.0:
        raise ParameterError("flux", 0.0, "non-zero ∫u dz")
    return float(depth * integrate.simpson(u * u, x=z) / q**2)


#: exact shape factors of classical profiles (z/h = s in [0, 1])
EXACT_ALPHA = {"plug": 1.0, "bagnold": 5.0 / 4.0, "poiseuille": 6.0 / 5.0, "linear": 4.0 / 3.0}


def classical_profile(name: str, s):
    """Dimensionless profiles u(s), s = z/h: plug, Bagnold, Poiseuille half-parabola, linear."""
    s = np.asarray(s, dtype=float)
    if name == "plug":
        return np.ones_like(s)
    if name == "bagnold":
        return 1.0 - (1.0 - s) ** 1.5
    if name == "poiseuille":
        return 2.0 * s - s * s
    if name == "linear":
        return s.copy()
    raise ParameterError("profile", name, "plug, bagnold, poiseuille, linear")


def regularised_mean_velocity_ratio(rheology: Rheology, theta: float, d_over_h: float,
                                    eps_gamma: float, phi: float = 0.6, n: int = 4000) -> float:
    """ū_ε/ū of the uniform layer when |γ̇| is regularised as |γ̇|_ε = sqrt(γ̇² + ε²).

    Nondimensional (length h, velocity sqrt(g h), ε in sqrt(g/h)), the regularisation of
    `continuum.fem.flow`: the shear stress is μ(I_ε) p γ̇/|γ̇|_ε with I_ε = (d/h)|γ̇|_ε/sqrt(φ p),
    and the uniform balance tan θ = μ(I_ε) γ̇/|γ̇|_ε is solved for γ̇ at each depth (Brent),
    then integrated twice (trapezoid, n intervals; the ratio cancels most of that error).
    """
    from scipy import optimize

    t = math.tan(theta)
    cos_t = math.cos(theta)

    def gamma(z, eps):
        p = cos_t * (1.0 - z)
        f = lambda g: rheology.mu(d_over_h * math.sqrt(g * g + eps * eps) / math.sqrt(phi * p)) \
            * g / math.sqrt(g * g + eps * eps) - t
        return optimize.brentq(f, 1e-150, 1e6, xtol=1e-300, rtol=4 * np.finfo(float).eps)

    z = np.linspace(0.0, 1.0, n + 1)
    means = []
    for eps in (eps_gamma, 0.0):
        g = np.array([gamma(zz, eps) for zz in z[:-1]] + [0.0])
        u = integrate.cumulative_trapezoid(g, z, initial=0.0)
        means.append(integrate.trapezoid(u, z))
    return float(means[0] / means[1])
