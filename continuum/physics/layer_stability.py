r"""Linear stability of the steady uniform flow down an incline WITHOUT depth averaging: the
full 2-D linearised incompressible equations for a normal mode on a layer with a deformable
free surface, by Chebyshev collocation (a generalised eigenproblem A q = σ B q).

Units (those of `continuum.physics.longwave`): h∞, g cos θ = 1, velocities in sqrt(g h∞ cos θ)
(the μ(I) uniform flow's mean velocity is its Froude number Fr), stresses in ρ g cos θ h∞,
density 1, gravity (tan θ, -1) in (x along the slope, z normal to the bed, bed z = 0).

Equations: u_t + (u·∇)u = -∇p + ∇·τ + (tan θ, -1), ∇·u = 0, τ = 2 η D, with a local law
|γ̇| = F(T, p) for the shear stress T = τ_xz (μ(I): η = μ(I) p/|γ̇|, |γ̇| = sqrt(2 D:D),
I = κ |γ̇|/sqrt(p), F = sqrt(p) I(T/p)/κ, κ = 2 I_θ/(5 Fr) as in `longwave.bagnold_law`;
Newtonian: η = ν_v, F = T/ν_v).

Base state: T0 = tan θ (1 - z), p0 = 1 - z, u0' = F(T0, p0) (Bagnold: u0' = a sqrt(1 - z),
a = I_θ/κ = 5 Fr/2 = c_k; Newtonian: the half-Poiseuille u0' = tan θ (1 - z)/ν_v), w0 = 0.

Perturbation (u, w, p, η_s) e^{ikx + σt}. Since D_xx = 0 in the base state, |γ̇| =
u0' + (u_z + ikw) to first order, so

    δτ_xz = δT = η_t (u_z + i k w) + b δp,      δτ_xx = -δτ_zz = 2 η_0 i k u,

with the tangent viscosity η_t = 1/F_T, b = -F_p/F_T and the secant viscosity η_0 = T0/u0'.
μ(I) on Bagnold (m = I μ'(I) at I_θ, t = tan θ): η_t = (m/a) sqrt(1 - z), b = t - m/2,
η_0 = (t/a) sqrt(1 - z) -- both viscosities vanish at the surface. Newtonian: η_t = η_0 = ν_v,
b = 0. The linear equations are

    (σ + i k u0) u + u0' w = -i k δp - 2 k² η_0 u + ∂_z δT,
    (σ + i k u0) w       = -∂_z δp + i k δT + ∂_z(-2 i k η_0 u),          i k u + ∂_z w = 0,

bed z = 0: u = w = 0; free surface z = 1 + η_s, linearised about z = 1 (the base stresses all
vanish at z = 1, so only the base stress gradients times η_s survive):

    δT(1) = tan θ η_s  (τ_xz0' = -tan θ),    δp(1) + 2 i k η_0(1) u(1) = η_s  (p0' = -1),
    σ η_s + i k u0(1) η_s = w(1)  (kinematic).

Coordinate: ζ with z = 1 - ζ^q (ζ = 0 the surface, ζ = 1 the bed); q = 2 for μ(I), where
the perturbation fields behave like sqrt(1 - z) = ζ at the surface (u_z ~ 1/sqrt(1 - z),
the linearisation of I = κ|γ̇|/sqrt(p) about p0 → 0): in ζ they are polynomials and the
problem is a regular ODE system (η_t ∂_z = -(m/(2a)) ∂_ζ is finite); q = 1 for the Newtonian
film. With ∂_z = -J ∂_ζ, J = 1/(q ζ^{q-1}), M = 1/J, the momentum equations are multiplied by
M, which makes every coefficient regular at ζ = 0:

    σ M u = -ik M u0 u - M u0' w - ik M p - 2k² M η_0 u - ∂_ζ(-α u_ζ + ik η_t w + b p),
    σ M w = -ik M u0 w + p_ζ + ik M(-α u_ζ + ik η_t w + b p) + 2ik ∂_ζ(η_0 u),
    0 = ik M u - w_ζ,          α = η_t J.

Collocation on N + 1 Chebyshev-Gauss-Lobatto nodes in ζ: x momentum at the interior nodes
with u(bed) = 0 and the tangential condition at the surface; continuity at all nodes but the
bed, plus w(bed) = 0; z momentum at all nodes but the surface, plus the normal condition;
and the kinematic condition: 3N + 4 unknowns (u, w, p, η_s). `scipy.linalg.eig` gives σ;
the infinite eigenvalues (algebraic rows) are discarded.

Temporal problem: real k, σ(k). Spatial problem in a frame moving at V (x = x' + V t): the
mode is e^{ikx' + (σ + ikV) t}; for a real frame frequency ω' solve σ(k) + i k V = -i ω' for
complex k (the equations are analytic in k, so the eigenproblem is continued to complex k);
-Im k > 0 is growth per unit length towards +x'. Gaster's estimate for weak growth:
-Im k ≈ Re σ(k_r)/(c_g - V), c_g = d(-Im σ)/dk at real k_r, ω' = -Im σ(k_r) - k_r V.
Long-wave checks: σ = -i k c_k - ν(c_k) k² + O(k³) (`continuum.physics.longwave`).
Derivation and numbers: docs/layer_stability.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import linalg

from continuum.errors import ParameterError, require_positive
from continuum.physics.longwave import friction_m
from continuum.physics.rheology import Rheology


@dataclass(frozen=True)
class BaseFlow:
    """Coefficients of the linear problem as functions of ζ (z = 1 - ζ^q), units above."""

    name: str
    tan_theta: float
    q: int
    u0: Callable          # base velocity
    gamma0: Callable      # u0'(z)
    eta_t: Callable       # tangent viscosity 1/F_T
    alpha: Callable       # η_t J (regular at ζ = 0)
    b: Callable           # ∂δT/∂δp = -F_p/F_T
    eta0: Callable        # secant viscosity T0/u0'
    mean_velocity: float
    c_k: float            # kinematic-wave speed d q0/dh
    surface_gain: float = 1.0   # G: the stress conditions see the surface at G η_s while the
                                # kinematic condition moves η_s (1: the exact problem; the
                                # diffuse-interface FEM's contour moves ~1.23 times as far as its
                                # grain volume, docs/layer_stability.md §12). Set it with
                                # `with_surface_gain`


def with_surface_gain(base: BaseFlow, gain: float) -> BaseFlow:
    """`base` whose surface conditions (tangential δT = tan θ G η_s, normal δp + 2ik η_0 u = G η_s)
    see G times the kinematic displacement η_s: a model of a discretisation whose interface, as
    the flow sees it, moves G times as far as the volume it encloses."""
    import dataclasses
    return dataclasses.replace(base, surface_gain=require_positive("gain", gain))


def newtonian_base(nu_v: float, tan_theta: float) -> BaseFlow:
    """The Newtonian film (half-Poiseuille): u0 = (t/ν_v)(z - z²/2), ū = t/(3ν_v), c_k = 3ū."""
    nu = require_positive("nu_v", nu_v)
    t = require_positive("tan_theta", tan_theta)
    one = lambda x: np.ones_like(np.asarray(x, dtype=float))  # noqa: E731

    def u0(x):
        z = 1.0 - np.asarray(x, dtype=float)
        return (t / nu) * (z - 0.5 * z * z)

    return BaseFlow("newtonian", t, 1, u0, lambda x: (t / nu) * np.asarray(x, dtype=float),
                    lambda x: nu * one(x), lambda x: nu * one(x), lambda x: 0.0 * one(x),
                    lambda x: nu * one(x), t / (3.0 * nu), t / nu)


def mu_i_base(rheology: Rheology, theta: float, froude: float) -> BaseFlow:
    """The Bagnold flow of Froude number `froude` on θ (radians) with κ = 2 I_θ/(5 Fr), i.e.
    `longwave.bagnold_law`; with s = ζ = sqrt(1 - z), a = 5 Fr/2, m = I μ'(I) at I_θ:
    u0 = (2/3) a (1 - s³), u0' = a s, η_t = (m/a) s, α = m/(2a), b = tan θ - m/2,
    η_0 = (tan θ/a) s."""
    fr = require_positive("froude", froude)
    t = math.tan(theta)
    m = friction_m(rheology, theta)        # checks θ
    a = 2.5 * fr
    arr = lambda x: np.asarray(x, dtype=float)  # noqa: E731
    return BaseFlow("mu_i", t, 2,
                    lambda s: (2.0 / 3.0) * a * (1.0 - arr(s) ** 3),
                    lambda s: a * arr(s),
                    lambda s: (m / a) * arr(s),
                    lambda s: np.full_like(arr(s), m / (2.0 * a)),
                    lambda s: np.full_like(arr(s), t - 0.5 * m),
                    lambda s: (t / a) * arr(s),
                    0.4 * a, a)


def surface_viscosity_base(rheology: Rheology, theta: float, froude: float, nu: float,
                           width: float) -> BaseFlow:
    """`mu_i_base` with an added Newtonian viscosity ν (1 - tanh((1 - z)/width))/2 in both
    perturbation viscosities (η_t and η_0), the base flow kept: how much a viscous band at the
    surface moves k, as the two-phase FEM's diffuse interface has (its light fluid's viscosity
    blended over the ψ profile). The fields are no longer polynomial in sqrt(1 - z), so the
    collocation is in z (q = 1) and needs ~100 nodes; ν → 0 tends to `mu_i_base`'s result
    (tested), which it cannot reach at ν = 0 (the sqrt(1 - z) surface layer is unresolved in z)."""
    require_positive("nu", nu)
    require_positive("width", width)
    fr = require_positive("froude", froude)
    t = math.tan(theta)
    m = friction_m(rheology, theta)
    a = 2.5 * fr
    arr = lambda x: np.asarray(x, dtype=float)  # noqa: E731
    band = lambda x: nu * 0.5 * (1.0 - np.tanh(arr(x) / width))  # noqa: E731   (x = 1 - z)
    eta_t = lambda x: (m / a) * np.sqrt(arr(x)) + band(x)  # noqa: E731
    return BaseFlow("mu_i_band", t, 1,
                    lambda x: (2.0 / 3.0) * a * (1.0 - arr(x) ** 1.5),
                    lambda x: a * np.sqrt(arr(x)),
                    eta_t, eta_t,                       # α = η_t J, J = 1 for q = 1
                    lambda x: np.full_like(arr(x), t - 0.5 * m),
                    lambda x: (t / a) * np.sqrt(arr(x)) + band(x),
                    0.4 * a, a)


def chebyshev(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Lobatto nodes ζ_j = (1 + cos(π j/n))/2 on [0, 1] (ζ_0 = 1 the bed, ζ_n = 0 the
    surface) and the differentiation matrix d/dζ (Trefethen, Spectral Methods in MATLAB)."""
    if not (isinstance(n, (int, np.integer)) and 4 <= n <= 200):
        raise ParameterError("n", n, "integers in [4, 200]")
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    X = np.tile(x, (n + 1, 1)).T
    dX = X - X.T
    D = np.outer(c, 1.0 / c) / (dX + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    return 0.5 * (1.0 + x), 2.0 * D


@dataclass(frozen=True)
class Rows:
    """The two-phase FEM's vertical discretisation, for `operators` in place of the Chebyshev
    N: a Galerkin method in z on `nz` uniform rows of 1/nz h∞ with a sharp surface at z = 1,
    velocity P2 and pressure P1 discontinuous in each row (the x direction is exact, e^{ikx}).
    It is Q2–P1disc (`continuum.fem.twophase`) restricted to one Fourier mode, without the
    diffuse interface and the regularisations: what the rows alone do to k (docs/layer_stability.md
    §11). Weak form (test functions v, r for u, w; the bed terms vanish, the surface terms are
    the linearised tangential and normal conditions of the module docstring):

        σ∫uv = ∫(-ik u0 u - u0' w - ik p - 2k²η_0 u)v - ∫δT v_z + tan θ η_s v(1),
        σ∫wr = ∫(-ik u0 w + ik δT)r + ∫(p + 2ik η_0 u) r_z - η_s r(1),
        0 = ∫(ik u + w_z) q,        σ η_s = w(1) - ik u0(1) η_s,

    δT = η_t(u_z + ik w) + b p, integrated by `quad` Gauss points per row (the coefficients go
    like sqrt(1 - z) in the top row)."""

    nz: int
    quad: int = 8

    def __post_init__(self):
        if not (isinstance(self.nz, (int, np.integer)) and 1 <= self.nz <= 2000):
            raise ParameterError("nz", self.nz, "integers in [1, 2000]")
        if not (isinstance(self.quad, (int, np.integer)) and 3 <= self.quad <= 40):
            raise ParameterError("quad", self.quad, "integers in [3, 40]")


def _rows_operators(base: BaseFlow, k: complex, rows: Rows) -> tuple[np.ndarray, np.ndarray]:
    """`Rows`'s A, B: unknowns u, w at the 2 nz + 1 P2 nodes (node 0 the bed), p's two
    coefficients (1, z - z_cell) per row, η_s."""
    nz, ik = rows.nz, 1j * k
    nn = 2 * nz + 1
    U, W, P, H = 0, nn, 2 * nn, 2 * nn + 2 * nz
    m = H + 1
    A = np.zeros((m, m), dtype=complex)
    B = np.zeros_like(A)
    xg, wg = np.polynomial.legendre.leggauss(rows.quad)
    r = 0.5 * (xg + 1.0)                                 # reference points on [0, 1]
    # P2 shape functions on [0, 1] (nodes 0, 1/2, 1) and their r-derivatives
    N = np.array([2 * (r - 0.5) * (r - 1.0), -4 * r * (r - 1.0), 2 * r * (r - 0.5)])
    dN = np.array([4 * r - 3.0, -8 * r + 4.0, 4 * r - 1.0])
    h = 1.0 / nz
    for e in range(nz):
        z = (e + r) * h
        zeta = (1.0 - z) ** (1.0 / base.q)
        u0, g0 = base.u0(zeta), base.gamma0(zeta)
        et, b, e0 = base.eta_t(zeta), base.b(zeta), base.eta0(zeta)
        w = 0.5 * wg * h
        dz = dN / h
        Q = np.array([np.ones_like(r), (r - 0.5) * h])   # P1disc basis
        idx = 2 * e + np.arange(3)
        pi = P + 2 * e + np.arange(2)
        ev = lambda f: (N * f * w) @ N.T                 # noqa: E731  ∫ f N_i N_j
        # x momentum, rows U + idx (test v = N_i)
        A[np.ix_(U + idx, U + idx)] += ev(-ik * u0 - 2 * k * k * e0) - (dz * et * w) @ dz.T
        A[np.ix_(U + idx, W + idx)] += ev(-g0) - (dz * et * ik * w) @ N.T
        A[np.ix_(U + idx, pi)] += (N * (-ik) * w) @ Q.T - (dz * b * w) @ Q.T
        B[np.ix_(U + idx, U + idx)] += ev(1.0)
        # z momentum, rows W + idx (test r = N_i)
        A[np.ix_(W + idx, U + idx)] += (N * ik * et * w) @ dz.T + (dz * 2 * ik * e0 * w) @ N.T
        A[np.ix_(W + idx, W + idx)] += ev(-ik * u0 - k * k * et)
        A[np.ix_(W + idx, pi)] += (N * ik * b * w) @ Q.T + (dz * w) @ Q.T
        B[np.ix_(W + idx, W + idx)] += ev(1.0)
        # continuity, rows pi (test q = Q_j)
        A[np.ix_(pi, U + idx)] += (Q * ik * w) @ N.T
        A[np.ix_(pi, W + idx)] += (Q * w) @ dz.T
    top = nn - 1
    A[U + top, H] += base.tan_theta * base.surface_gain
    A[W + top, H] += -base.surface_gain
    for r0 in (U, W):                                   # u = w = 0 at the bed
        A[r0, :] = 0.0
        B[r0, :] = 0.0
        A[r0, r0] = 1.0
    zeta1 = np.zeros(1)
    A[H, H] = -ik * float(base.u0(zeta1)[0])
    A[H, W + top] = 1.0
    B[H, H] = 1.0
    return A, B


def operators(base: BaseFlow, k: complex, n: int | Rows = 40) -> tuple[np.ndarray, np.ndarray]:
    """A, B (complex, size 3(n + 1) + 1) with A q = σ B q, q = (u, w, p, η_s) (module docstring);
    `n` a `Rows` gives the FEM's vertical discretisation instead of Chebyshev collocation."""
    k = complex(k)
    if not (np.isfinite(k.real) and np.isfinite(k.imag)):
        raise ParameterError("k", str(k), "finite complex numbers")
    if isinstance(n, Rows):
        return _rows_operators(base, k, n)
    zeta, D = chebyshev(n)
    N1 = n + 1
    Qm = base.q * zeta ** (base.q - 1)                 # M = 1/J
    u0, g0 = base.u0(zeta), base.gamma0(zeta)
    et, al, b, e0 = base.eta_t(zeta), base.alpha(zeta), base.b(zeta), base.eta0(zeta)
    dg = np.diag
    ik = 1j * k
    I = np.eye(N1)
    A = np.zeros((3 * N1 + 1, 3 * N1 + 1), dtype=complex)
    B = np.zeros_like(A)
    U, W, P, H = slice(0, N1), slice(N1, 2 * N1), slice(2 * N1, 3 * N1), 3 * N1
    # x momentum (multiplied by M)
    A[U, U] = -ik * dg(Qm * u0) - 2 * k * k * dg(Qm * e0) + D @ dg(al) @ D
    A[U, W] = -dg(Qm * g0) - ik * D @ dg(et)
    A[U, P] = -ik * dg(Qm) - D @ dg(b)
    B[U, U] = dg(Qm)
    # z momentum (multiplied by M)
    A[W, U] = -ik * dg(Qm * al) @ D + 2 * ik * D @ dg(e0)
    A[W, W] = -ik * dg(Qm * u0) - k * k * dg(Qm * et)
    A[W, P] = D + ik * dg(Qm * b)
    B[W, W] = dg(Qm)
    # continuity, in the p block of rows
    A[P, U] = ik * dg(Qm)
    A[P, W] = -D
    # boundary rows: bed is node 0, surface node n
    ib, is_ = 0, n
    t = base.tan_theta

    def clear(r):
        A[r, :] = 0.0
        B[r, :] = 0.0

    r = ib                                              # u(bed) = 0
    clear(r)
    A[r, ib] = 1.0
    r = is_                                             # δT(1) = t η_s
    clear(r)
    A[r, U] = -al[is_] * D[is_]
    A[r, N1 + is_] = ik * et[is_]
    A[r, 2 * N1 + is_] = b[is_]
    A[r, H] = -t * base.surface_gain
    r = N1 + is_                                        # normal stress: δp + 2ik η0 u = η_s
    clear(r)
    A[r, 2 * N1 + is_] = 1.0
    A[r, is_] = 2 * ik * e0[is_]
    A[r, H] = -base.surface_gain
    r = 2 * N1 + ib                                     # w(bed) = 0 (replaces continuity)
    clear(r)
    A[r, N1 + ib] = 1.0
    # kinematic
    A[H, H] = -ik * u0[is_]
    A[H, N1 + is_] = 1.0
    B[H, H] = 1.0
    return A, B


def eigenvalues(base: BaseFlow, k: complex, n: int = 40, sigma_max: float = 1e6) -> np.ndarray:
    """Finite eigenvalues σ (|σ| < sigma_max), sorted by decreasing real part."""
    A, B = operators(base, k, n)
    ev = linalg.eigvals(A, B)
    ev = ev[np.isfinite(ev) & (np.abs(ev) < sigma_max)]
    return ev[np.argsort(-ev.real)]


def leading_eigenvalue(base: BaseFlow, k: complex, n: int = 40, guess: complex | None = None):
    """The surface mode: the eigenvalue of largest Re σ, or the one nearest `guess`."""
    ev = eigenvalues(base, k, n)
    if ev.size == 0:
        raise ParameterError("n", n, "larger values (no finite eigenvalue found)")
    if guess is None:
        return complex(ev[0])
    return complex(ev[np.argmin(np.abs(ev - guess))])


def surface_mode(base: BaseFlow, k: complex, n: int = 40) -> complex:
    """The surface (kinematic-wave) branch, followed from σ ≈ -i k c_k: the eigenvalue nearest
    the long-wave prediction for |k| ≤ 0.5, else the one of largest Re σ."""
    if abs(k) <= 0.5:
        return leading_eigenvalue(base, k, n, guess=-1j * k * base.c_k)
    return leading_eigenvalue(base, k, n)


def long_wave_coefficients(base: BaseFlow, n: int = 40, k: float = 0.01) -> tuple[float, float]:
    """(c, ν) of σ = -i k c - ν k² + O(k³) from σ at k and 2k (Richardson: error O(k⁴))."""
    s1 = surface_mode(base, k, n)
    s2 = surface_mode(base, 2 * k, n)
    nu = -(4 * s1.real / k**2 - s2.real / (4 * k * k)) / 3.0
    c = (4 * (-s1.imag / k) - (-s2.imag / (2 * k))) / 3.0
    return c, nu


def temporal_curve(base: BaseFlow, ks, n: int = 40) -> np.ndarray:
    """σ of the surface branch at increasing real wavenumbers ks, followed by continuation
    from the smallest k (which should be ≤ 0.5) with a linear predictor."""
    ks = np.asarray(ks, dtype=float)
    out = np.empty(ks.size, dtype=complex)
    for i, kk in enumerate(ks):
        if i == 0:
            sig = surface_mode(base, kk, n)
        else:
            # predictor: linear extrapolation in k (first step: the slope -i c_k)
            slope = -1j * base.c_k if i == 1 else (out[i - 1] - out[i - 2]) / (ks[i - 1] - ks[i - 2])
            sig = leading_eigenvalue(base, kk, n, guess=out[i - 1] + slope * (kk - ks[i - 1]))
        out[i] = sig
    return out


def _sigma_and_slope(base, k, n, guess, dk=1e-6):
    s0 = leading_eigenvalue(base, k, n, guess=guess)
    sp = leading_eigenvalue(base, k + dk, n, guess=s0)
    sm = leading_eigenvalue(base, k - dk, n, guess=s0)
    return s0, (sp - sm) / (2 * dk)


def gaster(base: BaseFlow, k_r: float, V: float, n: int = 40, guess: complex | None = None):
    """Gaster's estimate at real k_r in the frame moving at V: returns (ω', -Im k, c_g)."""
    if guess is None:
        guess = surface_mode(base, k_r, n)
    s0, ds = _sigma_and_slope(base, k_r, n, guess)
    cg = -ds.imag
    omega = -s0.imag - k_r * V
    return omega, s0.real / (cg - V), cg


def spatial_k(base: BaseFlow, omega: complex, V: float, n: int = 40, k_guess: complex = None,
              sigma_guess: complex | None = None, tol: float = 1e-12, maxit: int = 30):
    """Complex k with σ(k) + i k V = -i ω', by Newton's method on the surface branch
    continued to complex k (dσ/dk by central differences, analytic in k). Returns (k, σ).

    ω' real is a steady forcing; ω' = ω_r - i γ is a source whose amplitude decays in time as
    e^{-γ t} (the frame's time dependence e^{-i ω' t}): downstream, a signal emitted earlier,
    when it was larger, arrives later, so -Im k grows by about γ/(c_g - V) (Gaster)."""
    if k_guess is None:
        k_guess = omega / (base.c_k - V)
    k = complex(k_guess)
    guess = sigma_guess if sigma_guess is not None else -1j * k * base.c_k
    for _ in range(maxit):
        s0, ds = _sigma_and_slope(base, k, n, guess)
        f = s0 + 1j * k * V + 1j * omega
        dk = -f / (ds + 1j * V)
        k += dk
        guess = s0 + ds * dk
        if abs(dk) < tol * max(1.0, abs(k)):
            s0 = leading_eigenvalue(base, k, n, guess=guess)
            return k, s0
    raise ParameterError("omega", complex(omega), "values where the spatial Newton iteration "
                         "converges", f"|dk| = {abs(dk):.2e} after {maxit} iterations")


def max_spatial_growth(base: BaseFlow, V: float, n: int = 40, omegas=None) -> dict:
    """max over real ω' of -Im k (frame V): a scan in ω' continued from ω' → 0 along the
    surface branch, refined by a golden-section search. Returns the rate, e-fold length 1/rate,
    ω', the complex k and σ there."""
    if omegas is None:
        if not base.c_k > V:
            raise ParameterError("V", float(V), f"(-inf, c_k = {base.c_k:.6g}) for the default "
                                 "ω' scan (the k+ branch starts at ω' = (c_k - V) k)")
        omegas = np.linspace(0.02, 3.0, 60) * (base.c_k - V)
    omegas = np.asarray(omegas, dtype=float)
    ks, sig = [], []
    kg, sg = None, None
    for om in omegas:
        kk, ss = spatial_k(base, om, V, n, k_guess=kg, sigma_guess=sg)
        ks.append(kk)
        sig.append(ss)
        kg, sg = kk, ss
    rates = np.array([-kk.imag for kk in ks])
    i = int(np.argmax(rates))
    if i == 0 or i == omegas.size - 1:
        raise ParameterError("omegas", f"[{omegas[0]:.3g}, {omegas[-1]:.3g}]",
                             "a range whose interior contains the maximum of -Im k")
    lo, hi = omegas[i - 1], omegas[i + 1]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    cache = {}

    def f(om):
        kk, ss = spatial_k(base, om, V, n, k_guess=ks[i], sigma_guess=sig[i])
        cache[om] = (kk, ss)
        return -kk.imag

    a, bb = lo, hi
    c, d = bb - g * (bb - a), a + g * (bb - a)
    fc, fd = f(c), f(d)
    while bb - a > 1e-7 * max(1.0, abs(omegas[i])):
        if fc > fd:
            bb, d, fd = d, c, fc
            c = bb - g * (bb - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (bb - a)
            fd = f(d)
    om = c if fc > fd else d
    kk, ss = cache[om]
    rate = -kk.imag
    return {"rate": rate, "efold_length": 1.0 / rate if rate > 0 else math.inf, "omega": om,
            "k": kk, "sigma": ss, "scan_omega": omegas, "scan_rate": rates}


def long_wave_series(base: BaseFlow, n: int = 40) -> tuple[float, float]:
    """(c, ν) of σ = -i k c - ν k² + O(k³) exactly (to round-off) by perturbation theory of
    the eigenproblem about k = 0: A(k) = A0 + k A1 + k² A2 (the operators are quadratic in k),
    σ = 0 at k = 0 with the depth-shift mode q0 (A0 q0 = 0) and left null vector y0;
    σ1 = y0ᴴA1q0 / y0ᴴBq0, (A0 - ...) q1 = (σ1 B - A1) q0 (bordered, η_s-component 0),
    σ2 = y0ᴴ(A1 q1 + A2 q0 - σ1 B q1) / y0ᴴBq0;  c = i σ1, ν = -σ2."""
    A0, B = operators(base, 0.0, n)
    Ap, _ = operators(base, 1.0, n)
    Am, _ = operators(base, -1.0, n)
    A1 = 0.5 * (Ap - Am)
    A2 = 0.5 * (Ap + Am) - A0
    # null vectors of A0 (the smallest singular value)
    Uu, sv, Vh = linalg.svd(A0)
    if sv[-1] > 1e-8 * sv[0] or sv[-2] < 1e-10 * sv[0]:
        raise ParameterError("n", n, "values where A(k = 0) has a simple null space",
                             f"singular values {sv[-2]:.2e}, {sv[-1]:.2e}")
    q0 = Vh[-1].conj()
    y0 = Uu[:, -1]
    q0 = q0 / q0[-1]                                      # η_s = 1
    yB = y0.conj() @ B @ q0
    s1 = (y0.conj() @ A1 @ q0) / yB
    rhs = (s1 * B - A1) @ q0
    m = A0.shape[0]
    K = np.zeros((m + 1, m + 1), dtype=complex)
    K[:m, :m] = A0
    K[:m, m] = y0                                         # a multiplier keeps K regular
    K[m, m - 1] = 1.0                                     # η_s component of q1 = 0
    sol = linalg.solve(K, np.concatenate([rhs, [0.0]]))
    q1 = sol[:m]
    s2 = (y0.conj() @ (A1 @ q1 + A2 @ q0 - s1 * B @ q1)) / yB
    return float((1j * s1).real), float((-s2).real)


def temporal_maximum(base: BaseFlow, n: int = 40, k_hi: float = 3.0, nk: int = 150) -> dict:
    """max over real k of Re σ on the surface branch: a scan of (0, k_hi] refined by Brent's
    method. Returns k, σ there and the first scanned k with Re σ < 0 (upper end of the
    unstable band, to the scan's resolution; inf if none)."""
    from scipy.optimize import minimize_scalar

    ks = np.linspace(k_hi / nk, k_hi, nk)
    sig = temporal_curve(base, ks, n)
    i = int(np.argmax(sig.real))
    if i == 0 or i == ks.size - 1:
        raise ParameterError("k_hi", k_hi, "a range whose interior contains the maximum of Re σ")
    r = minimize_scalar(lambda k: -leading_eigenvalue(base, k, n, guess=sig[i]).real,
                        bracket=(ks[i - 1], ks[i], ks[i + 1]), tol=1e-10)
    s = leading_eigenvalue(base, r.x, n, guess=sig[i])
    neg = np.nonzero(sig.real < 0)[0]
    return {"k": float(r.x), "sigma": s, "k_band": float(ks[neg[0]]) if neg.size else math.inf,
            "scan_k": ks, "scan_sigma": sig}


def summary(theta_deg: float = 27.0, froudes=(1.0, 2.0, 3.0), n: int = 40,
            rheology: Rheology | None = None) -> list[dict]:
    """Print and return the numbers of docs/layer_stability.md: per Fr the long-wave
    coefficients, the temporal maximum, the short-wave spectrum, and the maximum spatial growth
    in the frame V = Fr (and in the lab frame), by Newton (direct) and Gaster at the maximum."""
    from continuum.physics import longwave as lw
    from continuum.physics.rheology import make_rheology, well_posed_range

    R = rheology if rheology is not None else make_rheology("fractional", 0.41, 0.35, 0.38)
    th = math.radians(theta_deg)
    I = float(R.inverse(math.tan(th)))
    print(f"theta {theta_deg} deg, I_theta {I:.6f}, m {lw.friction_m(R, th):.6f}, well-posed "
          f"window {well_posed_range(R)}, Fr_c (long-wave) "
          f"{lw.roll_wave_froude_depth_resolved(R, th):.6f}, N = {n}")
    out = []
    for fr in froudes:
        b = mu_i_base(R, th, fr)
        c, nu = long_wave_series(b, n)
        tm = temporal_maximum(b, n)
        short = {kk: complex(eigenvalues(b, kk, n)[0]) for kk in (5.0, 10.0, 20.0, 40.0)}
        om_g, rate_g, cg = gaster(b, tm["k"], fr, n, guess=tm["sigma"])
        sp = max_spatial_growth(b, fr, n)
        lab = max_spatial_growth(b, 0.0, n)
        row = {"froude": fr, "c_k": c, "nu": nu, "k_tmax": tm["k"], "sigma_tmax": tm["sigma"],
               "k_band": tm["k_band"], "short": short, "gaster": (om_g, rate_g, cg),
               "spatial": sp, "spatial_lab": lab}
        out.append(row)
        s = tm["sigma"]
        print(f"Fr {fr}: c_k {c:.8f} nu {nu:.6f}; temporal max Re σ {s.real:.6f} at k "
              f"{tm['k']:.5f} (c = {-s.imag / tm['k']:.5f}), Re σ < 0 from k ≈ {tm['k_band']:.2f}")
        print("   short waves, max Re σ over the spectrum: " + ", ".join(
            f"k {kk:g}: {v.real:.4f} (c {-v.imag / kk:.4f})" for kk, v in short.items())
            + f"; u0(1) = {5 * fr / 3:.4f}")
        print(f"   Gaster at the temporal max (frame V = Fr): ω' {om_g:.6f}, -Im k {rate_g:.6f}, "
              f"c_g {cg:.6f}")
        print(f"   spatial, frame V = Fr: max -Im k {sp['rate']:.6f}, e-fold {sp['efold_length']:.2f} "
              f"h∞, at ω' {sp['omega']:.6f}, k {sp['k']:.6f}")
        print(f"   spatial, lab frame V = 0: max -Im k {lab['rate']:.6f}, e-fold "
              f"{lab['efold_length']:.2f} h∞, at ω {lab['omega']:.6f}, k {lab['k']:.6f}")
    return out
