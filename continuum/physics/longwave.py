r"""Long-wave (Benney) expansion of the depth-resolved flow down an incline: the roll-wave
threshold and the upstream relaxation rate of a front, without depth averaging.

Scales: h∞ (the local depth, h = 1 about the uniform flow), g cos θ = 1, so velocities are in
units of sqrt(g h∞ cos θ) (the uniform flow's mean velocity is then its Froude number) and
stresses in units of ρ g cos θ h∞ (ρ = φ ρ_s the bulk density). Along the slope gravity is tan θ.

A local constitutive law gives the shear rate from the shear stress T and the pressure p,
u_z = F(T, p) (μ(I): F = sqrt(p) I(T/p)/κ, κ = d/(h∞ sqrt(φ)); Newtonian: F = T/ν_v), and
the deviatoric stress is τ = 2 (T/F) D. For a layer whose depth h(x, t) varies slowly
(∂_x = O(ε)), to first order in ε:

* leading order: the local uniform flow, T0 = tan θ (h - z), p0 = h - z, u0(z; h) with
  u0_z = F(T0, p0); flux q0(h) = ∫ (h - z) u0_z dz, kinematic-wave speed c_k = dq0/dh = h u0_z(0);
  ∂_h u0 = u0_z(0) - u0_z(z) (F depends on h - z only); w0 = -h_x U1, U1 = ∫_0^z ∂_h u0.
* first order, with h_t = -c_w h_x (c_w = c_k for the linear stability of the uniform flow,
  c_w = c for a front travelling at c):
  - x momentum (τ_xz(h) = O(ε²)):  T = T0 + T1,  T1 = -h_x [(h - z) + ∫_z^h A],
    A = (u0 - c_w) ∂_h u0 - U1 u0_z  (the inertia Du0/Dt = h_x A);
  - z momentum (σ_nn(h) = O(ε²)):  p = p0 + p1,  p1 = τ_zz - ∫_z^h ∂_x τ_xz
    = -h_x [2 (T0/u0_z) ∂_h u0 + tan θ (h - z)]   (τ_zz = -2 η ∂_x u0);
  - u_z = F + F_T T1 + F_p p1, so q = q0(h) - ν(c_w) h_x,
    ν = -∫_0^h (h - z)(F_T T1 + F_p p1) dz / h_x.                                      (B)

Linear stability of the uniform flow (h = 1 + ĥ e^{ikx+σt}): σ = -i k c_k - ν(c_k) k² + O(k³),
unstable to long waves when ν(c_k) < 0. Newtonian check (tests/test_longwave.py): in these
units ν = 1/(3ν_v) - (2/15) tan²θ/ν_v³ (Benney 1966), zero at Re = ū h/ν_v = (5/6) cot θ
(Benjamin 1957, Yih 1963). For μ(I) on the Bagnold profile (s = sqrt(1 - z), a = c_k = 5 Fr/2,
t = tan θ, m = I μ'(I) at I_θ) the integrals are polynomials in s and

    ν = (a/m) [2/5 + (7/90) a² - (8/45) a c_w + (3/10) t m - (3/5) t²],                 (Bν)

so that the depth-resolved roll-wave threshold (ν(c_k) = 0) is

    Fr_c² = (16/25) (1 + (3/4) t m - (3/2) t²),                                         (Bc)

0.639 for the seed's law on 27°, below the depth-averaged 2/3 (α = 1) and 0.894 (α = 5/4),
and, unlike them, dependent on θ and m: the -(3/5) t² term is the pressure perturbation p1
(the extension -2η ∂_x u and the downstream growth of the shear stress unload the grains)
acting on μ(I) = |τ|/p, which depth averaging with a hydrostatic pressure leaves out.

Upstream of a front travelling at c the depth relaxes as 1 - H ∝ exp(λ ξ) with
λ = (c_k - c)/ν(c) (the travelling-wave flux balance -c h + q = const, linearised). On a dry
bed (c = ū = Fr) this is λ = (3/2) m / (1 + (5/48) Fr² + (3/4) t m - (3/2) t²); the seed's
Saint-Venant front (continuum.physics.front) gives λ_SV = (3/2) m / (1 + (α - 1) Fr²), and over
a film λ_SV = m (5/2 - c/ū) / (1 - c² + α ū (2c - ū)) (`tail_rate_saint_venant`, checked
against the seed's and the film front's ODEs). Derivation and comparison with the simulations:
docs/theory.md §11.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from continuum.errors import ParameterError, require_positive
from continuum.physics.rheology import Rheology


@dataclass(frozen=True)
class LocalLaw:
    """u_z = F(T, p) and its partial derivatives, on numpy arrays (units above)."""

    F: Callable
    F_T: Callable
    F_p: Callable


def newtonian_law(nu_v: float) -> LocalLaw:
    """A Newtonian fluid of kinematic viscosity nu_v (units h∞ sqrt(g h∞ cos θ))."""
    require_positive("nu_v", nu_v)
    return LocalLaw(F=lambda T, p: T / nu_v,
                    F_T=lambda T, p: np.full_like(T, 1.0 / nu_v),
                    F_p=lambda T, p: np.zeros_like(T))


def mu_i_law(rheology: Rheology, kappa: float) -> LocalLaw:
    """μ(I): u_z = sqrt(p) I(T/p)/κ, κ = d/(h∞ sqrt(φ)); the surface (p → 0) is singular
    like 1/sqrt(p) in F_T, F_p, which the s = sqrt(1 - z) grid absorbs."""
    require_positive("kappa", kappa)

    def I_of(T, p):
        return rheology.inverse(T / p)

    def F(T, p):
        return np.sqrt(p) * I_of(T, p) / kappa

    def F_T(T, p):
        I = I_of(T, p)
        return 1.0 / (kappa * np.sqrt(p) * rheology.dmu_dI(I))

    def F_p(T, p):
        I = I_of(T, p)
        mu = T / p
        return (0.5 * I - mu / rheology.dmu_dI(I)) / (kappa * np.sqrt(p))

    return LocalLaw(F, F_T, F_p)


def _cumulative(y, z):
    """∫_{z_0}^{z} y dz' by the trapezoid rule (z increasing)."""
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(z))
    return out


def _integral(y, z):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(z)))


@dataclass(frozen=True)
class LongWave:
    """The first two orders of (B) about h = 1: flux q0 (= Fr for μ(I)), c_k, ν(c_w)."""

    q0: float
    c_k: float
    nu: float
    c_wave: float
    nu_pressure: float      # the part of ν from p1 (zero for a pressure-independent law)
    nu_inertia: float       # the part of ν from the inertia A


def long_wave(law: LocalLaw, tan_theta: float, c_wave: float | None = None,
              n: int = 4001) -> LongWave:
    """Evaluate (B) on n nodes of s = sqrt(1 - z) (z = 1 - s²), the trapezoid rule in z.

    The grid is uniform in s so that the sqrt(1 - z) behaviour of the μ(I) fields at the
    surface is polynomial in s; the error then falls as n^-2 (tests)."""
    require_positive("tan_theta", tan_theta)
    if n < 11:
        raise ParameterError("n", n, "[11, inf)")
    s = np.linspace(1.0, 0.0, n)                      # bed (s = 1) to surface (s = 0)
    z = 1.0 - s**2
    depth = s**2                                       # h - z
    # the surface node has p = 0, where F_T, F_p ~ 1/sqrt(p): evaluate them just below it
    # (finite); they enter only as (h - z) F_T, (h - z) F_p, whose limit 0 is set below
    p_floor = 1e-300
    T0 = tan_theta * np.maximum(depth, p_floor)
    p0 = np.maximum(depth, p_floor)
    uz = law.F(T0, p0)
    u0 = _cumulative(uz, z)
    dhu = uz[0] - uz
    U1 = _cumulative(dhu, z)
    q0 = _integral(depth * uz, z)
    c_k = float(uz[0])                                  # h u0_z(0) with h = 1
    cw = c_k if c_wave is None else float(c_wave)
    A = (u0 - cw) * dhu - U1 * uz
    intA_to_top = _integral(A, z) - _cumulative(A, z)   # ∫_z^1 A
    T1_grav = -depth
    T1_inert = -intA_to_top
    eta = np.where(uz > 0, T0 / np.where(uz > 0, uz, 1.0), 0.0)
    p1 = -(2.0 * eta * dhu + tan_theta * depth)
    FT = law.F_T(T0, p0)
    Fp = law.F_p(T0, p0)
    # (h - z) F_T and (h - z) F_p are finite at the surface; set the surface node by continuity
    wT = depth * FT
    wp = depth * Fp
    wT[-1] = 0.0
    wp[-1] = 0.0
    nu_g = -_integral(wT * T1_grav, z)
    nu_i = -_integral(wT * T1_inert, z)
    nu_p = -_integral(wp * p1, z)
    return LongWave(q0=q0, c_k=c_k, nu=nu_g + nu_i + nu_p, c_wave=cw,
                    nu_pressure=nu_p, nu_inertia=nu_i)


def bagnold_law(rheology: Rheology, theta: float, froude: float) -> tuple[LocalLaw, float]:
    """The μ(I) law whose uniform flow on θ has Froude number `froude`: κ = 2 I_θ/(5 Fr)
    (Fr = (2/5) sqrt(φ) I_θ h∞/d, continuum.physics.bagnold); returns (law, tan θ)."""
    rheology.check_theta(theta)
    require_positive("froude", froude)
    I_theta = rheology.inverse(math.tan(theta))
    return mu_i_law(rheology, 2.0 * I_theta / (5.0 * froude)), math.tan(theta)


def friction_m(rheology: Rheology, theta: float) -> float:
    """m = I μ'(I) at I_θ."""
    rheology.check_theta(theta)
    I_theta = rheology.inverse(math.tan(theta))
    return float(I_theta * rheology.dmu_dI(I_theta))


def mu_i_nu_closed_form(rheology: Rheology, theta: float, froude: float,
                        c_wave: float | None = None) -> float:
    """(B) for the Bagnold profile in closed form (a = 5 Fr/2 = c_k, t = tan θ):

        ν = (a/m) [2/5 + (7/90) a² - (8/45) a c_w + (3/10) t m - (3/5) t²],

    the terms: hydrostatic pressure gradient, inertia, the pressure p1 (τ_zz and ∂_x τ_xz)
    entering μ(I) = |τ|/p; c_w = c_k gives 2/5 - a²/10 + ... (derivation: docs/theory.md §11)."""
    m = friction_m(rheology, theta)
    t = math.tan(theta)
    a = 2.5 * froude
    cw = a if c_wave is None else c_wave
    return (a / m) * (0.4 + 7.0 / 90.0 * a * a - 8.0 / 45.0 * a * cw + 0.3 * t * m - 0.6 * t * t)


def mu_i_long_wave(rheology: Rheology, theta: float, froude: float,
                   c_wave: float | None = None, n: int = 4001) -> LongWave:
    """(B) by quadrature for the μ(I) uniform flow of Froude number `froude` on θ."""
    law, t = bagnold_law(rheology, theta, froude)
    return long_wave(law, t, c_wave=c_wave, n=n)


def roll_wave_froude_depth_resolved(rheology: Rheology, theta: float) -> float:
    """Fr_c where ν(c_k) = 0: Fr_c² = (16/25)(1 + (3/4) t m - (3/2) t²); inf if never unstable
    (the inertia term -a²/10 makes ν negative at large Fr whenever the bracket is positive;
    a non-positive bracket means the flow is unstable at every Fr: returns 0)."""
    m = friction_m(rheology, theta)
    t = math.tan(theta)
    b = 0.64 * (1.0 + 0.75 * t * m - 1.5 * t * t)
    return math.sqrt(b) if b > 0 else 0.0


def tail_rate(rheology: Rheology, theta: float, froude: float, c: float) -> float:
    """λ = (c_k - c)/ν(c): 1 - H ∝ exp(λ ξ) upstream of a front travelling at c (units
    sqrt(g h∞ cos θ); a dry bed has c = ū = Fr)."""
    a = 2.5 * froude
    return (a - c) / mu_i_nu_closed_form(rheology, theta, froude, c_wave=c)


def tail_rate_saint_venant(rheology: Rheology, theta: float, froude: float, c: float,
                           alpha: float) -> float:
    """The same rate in the seed's model (SV of continuum.physics.stability), linearised
    about h = 1 in the travelling frame: λ = m (5/2 - c/ū) / (1 - c² + α ū (2c - ū))."""
    m = friction_m(rheology, theta)
    u = froude
    return m * (2.5 - c / u) / (1.0 - c * c + alpha * u * (2.0 * c - u))


def fit_tail_rate(xi, H, lo: float = 0.005, hi: float = 0.1) -> dict:
    """λ of a simulated tail: the least-squares slope of ln(1 - H) against ξ (units h∞) over
    the upstream points with lo ≤ 1 - H ≤ hi, ξ below the front's H = 1 - hi point (so the
    body, not the nose, is fitted). Returns rate, n (points), residual (RMS of ln(1 - H) about
    the line) and the ξ range."""
    xi = np.asarray(xi, dtype=float)
    H = np.asarray(H, dtype=float)
    if xi.shape != H.shape or xi.ndim != 1:
        raise ParameterError("H", f"shape {H.shape}", f"the shape of xi, {xi.shape}, 1-D")
    if not (0.0 < lo < hi < 1.0):
        raise ParameterError("lo", lo, f"(0, hi = {hi:.3g})")
    order = np.argsort(xi)
    xi, H = xi[order], H[order]
    # the body: upstream of the first point where the profile drops below 1 - hi
    below = np.nonzero(1.0 - H > hi)[0]
    end = below[0] if below.size else xi.size
    g = 1.0 - H[:end]
    sel = (g >= lo) & (g <= hi)
    if sel.sum() < 3:
        raise ParameterError("tail", int(sel.sum()), "at least 3 points with lo <= 1 - H <= hi",
                             "the tail is too short or too flat to fit")
    x, y = xi[:end][sel], np.log(g[sel])
    A = np.vstack([x, np.ones_like(x)]).T
    (rate, icpt), *_ = np.linalg.lstsq(A, y, rcond=None)
    res = float(np.sqrt(np.mean((y - (rate * x + icpt)) ** 2)))
    return {"rate": float(rate), "n": int(sel.sum()), "residual": res,
            "xi_min": float(x.min()), "xi_max": float(x.max())}
