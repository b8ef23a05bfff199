"""The depth-resolved linear stability (continuum.physics.layer_stability) against independent
results: the Newtonian film (Benney's long-wave ν, c_k = 3ū, Re_c = (5/6) cot θ), the μ(I)
long-wave expansion of continuum.physics.longwave (ν(c_k) in closed form, c_k = 5 Fr/2, the
threshold Fr_c), spectral convergence, Gaster's relation against the complex-k solution, and the
short-wave spectrum against the well-posedness of I_θ (Barker et al. 2015)."""
import math

import numpy as np
import pytest
from scipy.integrate import trapezoid
from scipy.optimize import brentq

from continuum.errors import ParameterError
from continuum.physics import layer_stability as ls
from continuum.physics import longwave as lw
from continuum.physics.rheology import SEED_FITS, ill_posed, well_posed_range

R = SEED_FITS["fractional"]
TH = math.radians(27.0)


def benney_nu(nu_v, t):
    return 1 / (3 * nu_v) - 2 / 15 * t**2 / nu_v**3


# ---------------------------------------------------------------- base flows

def test_mu_i_base_is_the_projects_bagnold_law():
    """The coefficients equal those of longwave.bagnold_law (u_z = F, η_t = 1/F_T,
    b = -F_p/F_T, η_0 = T0/F) at interior nodes, and the mean velocity is Fr."""
    for fr in (0.5, 1.0, 3.0):
        b = ls.mu_i_base(R, TH, fr)
        law, t = lw.bagnold_law(R, TH, fr)
        s = np.linspace(0.05, 1.0, 20)
        p = s**2
        T = t * p
        F = law.F(T, p)
        assert np.allclose(b.gamma0(s), F, rtol=1e-12)
        assert np.allclose(b.eta_t(s), 1 / law.F_T(T, p), rtol=1e-12)
        assert np.allclose(b.b(s), -law.F_p(T, p) / law.F_T(T, p), rtol=1e-12)
        assert np.allclose(b.eta0(s), T / F, rtol=1e-12)
        assert np.allclose(b.alpha(s), b.eta_t(s) / (2 * s), rtol=1e-12)
        assert b.mean_velocity == pytest.approx(fr, rel=1e-14)
        assert b.c_k == pytest.approx(2.5 * fr, rel=1e-14)
        # u0 = ∫ u0' dz with z = 1 - s²
        z = 1 - s**2
        assert b.u0(s) == pytest.approx(np.array([
            trapezoid(b.gamma0(np.sqrt(1 - np.linspace(0, zz, 4001))), np.linspace(0, zz, 4001))
            for zz in z]), rel=1e-6, abs=1e-9)


def test_chebyshev_differentiates_polynomials_exactly():
    x, D = ls.chebyshev(12)
    assert x[0] == 1.0 and x[-1] == pytest.approx(0.0, abs=1e-15)
    assert np.allclose(D @ x**7, 7 * x**6, atol=1e-10)


# ---------------------------------------------------------------- 1. Newtonian film

@pytest.mark.parametrize("nu_v,t", [(1.0, 0.3), (0.2, 0.3), (0.5, 1.0)])
def test_newtonian_long_wave_limit_is_benney(nu_v, t):
    """σ = -i k 3ū - ν_Benney k² + O(k³): exactly (perturbation series) and from the
    eigenvalues at small k (Richardson in k)."""
    b = ls.newtonian_base(nu_v, t)
    c, nu = ls.long_wave_series(b, 20)
    assert c == pytest.approx(3 * b.mean_velocity, rel=1e-10)
    assert nu == pytest.approx(benney_nu(nu_v, t), rel=1e-9)
    k = 1e-3 * min(1.0, c / abs(nu))
    c_e, nu_e = ls.long_wave_coefficients(b, 20, k=k)
    assert c_e == pytest.approx(3 * b.mean_velocity, rel=1e-7)
    assert nu_e == pytest.approx(benney_nu(nu_v, t), rel=1e-5)
    assert ls.surface_mode(b, k, 20).real / k**2 == pytest.approx(-benney_nu(nu_v, t), rel=1e-4)


@pytest.mark.parametrize("theta_deg", [5.0, 20.0, 45.0])
def test_newtonian_threshold_is_five_sixths_cot_theta(theta_deg):
    """ν = 0 at Re = ū h/ν_v = (5/6) cot θ (Benjamin 1957, Yih 1963), and the full
    eigenvalue's Re σ at small k changes sign there (10 % below: decays, above: grows)."""
    t = math.tan(math.radians(theta_deg))
    nu_c = brentq(lambda v: ls.long_wave_series(ls.newtonian_base(v, t), 16)[1], 1e-3, 1e3,
                  xtol=1e-14)
    re_c = ls.newtonian_base(nu_c, t).mean_velocity / nu_c
    assert re_c == pytest.approx(5 / 6 / t, rel=1e-9)
    for f, sign in ((0.9, -1), (1.1, 1)):
        b = ls.newtonian_base(nu_c / math.sqrt(f), t)          # Re ∝ 1/ν_v²
        assert b.mean_velocity / b.eta0(0.0)[()] == pytest.approx(f * re_c, rel=1e-12)
        for k in np.array([0.01, 0.03, 0.1]) * min(1.0, 1.0 / t):
            assert sign * ls.surface_mode(b, k, 24).real > 0


def orr_sommerfeld(nu, t, k, n=30):
    """Independent reference for the Newtonian film at finite k: the Orr-Sommerfeld equation
    in the stream function (u = ψ_z, w = -ikψ), Chebyshev in z (node 0 the surface z = 1),
    with the two bed and two surface conditions replacing the equation at the end nodes:
    (σ + iku0)(D² - k²)ψ - ik u0''ψ = ν(D² - k²)²ψ; ψ = ψ' = 0 at z = 0;
    ν(ψ'' + k²ψ) = t η_s, p + 2ikνψ' = η_s (p from x momentum), σ η_s = -ik u0 η_s - ikψ at 1."""
    from scipy import linalg
    z, D = ls.chebyshev(n)
    D2, I = D @ D, np.eye(n + 1)
    D3 = D2 @ D
    u0, du0 = (t / nu) * (z - z * z / 2), (t / nu) * (1 - z)
    L = D2 - k * k * I
    A = np.zeros((n + 2, n + 2), complex)
    B = np.zeros_like(A)
    A[:n + 1, :n + 1] = -1j * k * np.diag(u0) @ L - 1j * k * (t / nu) * I + nu * L @ L
    B[:n + 1, :n + 1] = L
    for r in (0, 1, n - 1, n):
        A[r], B[r] = 0, 0
    A[n, n] = 1.0
    A[n - 1, :n + 1] = D[n]
    A[0, :n + 1] = nu * (D2[0] + k * k * I[0])
    A[0, n + 1] = -t
    A[1, :n + 1] = (nu * (D3[0] - k * k * D[0]) - 1j * k * u0[0] * D[0] + 1j * k * du0[0] * I[0]
                    - 2 * k * k * nu * D[0])
    A[1, n + 1] = -1j * k
    B[1, :n + 1] = D[0]
    A[n + 1, n + 1] = -1j * k * u0[0]
    A[n + 1, :n + 1] = -1j * k * I[0]
    B[n + 1, n + 1] = 1.0
    ev = linalg.eigvals(A, B)
    ev = ev[np.isfinite(ev) & (np.abs(ev) < 1e6)]
    return ev[np.argsort(-ev.real)]


@pytest.mark.parametrize("nu_v,t", [(0.5, 0.5), (0.2, 0.3), (1.0, 1.0)])
def test_newtonian_finite_k_matches_orr_sommerfeld(nu_v, t):
    """The primitive-variable solver against the stream-function Orr-Sommerfeld problem at
    k = 0.3, 1, 3: the two least stable eigenvalues agree (this checks the finite-k terms,
    -2k²η_0 u and -k²η_t w, which the long-wave limit does not reach)."""
    b = ls.newtonian_base(nu_v, t)
    for k in (0.3, 1.0, 3.0):
        e1 = ls.eigenvalues(b, k, 30)[:2]
        e2 = orr_sommerfeld(nu_v, t, k, 30)[:2]
        assert np.all(np.abs(e1 - e2) < 2e-6 * np.maximum(1.0, np.abs(e2)))


# ---------------------------------------------------------------- 2. μ(I) long waves

@pytest.mark.parametrize("fr", [0.4, 1.0, 2.0, 3.0])
def test_mu_i_long_wave_limit_is_the_depth_resolved_expansion(fr):
    """c → 5 Fr/2 and Re σ/k² → -ν(c_k) of longwave.mu_i_nu_closed_form (and of its
    quadrature): the series to round-off, the eigenvalues at small k (|ν| k/c_k = 3e-3)
    to 2e-5 after Richardson extrapolation in k, to 2e-3 at that single k."""
    b = ls.mu_i_base(R, TH, fr)
    nu_cf = lw.mu_i_nu_closed_form(R, TH, fr)
    c, nu = ls.long_wave_series(b, 30)
    assert c == pytest.approx(2.5 * fr, rel=1e-10)
    assert nu == pytest.approx(nu_cf, rel=1e-9)
    assert nu == pytest.approx(lw.mu_i_long_wave(R, TH, fr).nu, rel=1e-5)   # quadrature O(n⁻²)
    k = 3e-3 * min(1.0, c / abs(nu))
    c_e, nu_e = ls.long_wave_coefficients(b, 30, k=k)
    assert c_e == pytest.approx(2.5 * fr, rel=1e-6)
    assert nu_e == pytest.approx(nu_cf, rel=2e-5)
    s = ls.surface_mode(b, k, 30)
    assert -s.imag / k == pytest.approx(2.5 * fr, rel=1e-4)
    assert s.real / k**2 == pytest.approx(-nu_cf, rel=2e-3)


def test_mu_i_marginal_froude_is_the_long_wave_threshold():
    """ν(Fr) = 0 of the eigenproblem's series at Fr_c = roll_wave_froude_depth_resolved
    (0.639 at 27°), and the small-k eigenvalue decays below it and grows above it."""
    fr_c = lw.roll_wave_froude_depth_resolved(R, TH)
    assert fr_c == pytest.approx(0.639, abs=5e-4)
    root = brentq(lambda f: ls.long_wave_series(ls.mu_i_base(R, TH, f), 30)[1], 0.3, 1.0,
                  xtol=1e-13)
    assert root == pytest.approx(fr_c, abs=1e-8)
    for f, sign in ((0.97, -1), (1.03, 1)):
        b = ls.mu_i_base(R, TH, f * fr_c)
        for k in (0.005, 0.02, 0.05):
            assert sign * ls.surface_mode(b, k, 30).real > 0


# ---------------------------------------------------------------- 3. spectral convergence

@pytest.mark.parametrize("fr,k", [(1.0, 0.2), (1.0, 1.0), (1.0, 5.0), (3.0, 0.5), (3.0, 10.0)])
def test_spectral_convergence_mu_i(fr, k):
    b = ls.mu_i_base(R, TH, fr)
    s40 = ls.eigenvalues(b, k, 40)[0]
    s50 = ls.eigenvalues(b, k, 50)[0]
    assert abs(s50 - s40) < 1e-8 * max(1.0, abs(s50))


@pytest.mark.parametrize("k", [0.1, 1.0, 5.0])
def test_spectral_convergence_newtonian(k):
    b = ls.newtonian_base(0.5, 0.5)
    s30 = ls.eigenvalues(b, k, 30)[0]
    s40 = ls.eigenvalues(b, k, 40)[0]
    assert abs(s40 - s30) < 1e-8 * max(1.0, abs(s40))


def test_leading_eigenvalue_is_the_surface_mode_at_small_k():
    """At small k the least stable eigenvalue is the kinematic-wave mode σ ≈ -i k c_k."""
    b = ls.mu_i_base(R, TH, 1.0)
    k = 0.01
    assert ls.eigenvalues(b, k, 30)[0] == pytest.approx(ls.surface_mode(b, k, 30), abs=1e-14)
    assert ls.surface_mode(b, k, 30) == pytest.approx(-1j * k * 2.5, rel=0.05)


# ---------------------------------------------------------------- 4. spatial vs temporal

@pytest.mark.parametrize("fr", [0.7, 1.0])
def test_spatial_newton_agrees_with_gaster_where_growth_is_weak(fr):
    """Frame V = Fr: the complex k solving σ(k) + i k V = -i ω' at Gaster's ω' has
    Re k ≈ k_r and -Im k ≈ Re σ(k_r)/(c_g - V); the two agree to O(Im k²)."""
    b = ls.mu_i_base(R, TH, fr)
    V = fr
    for kr in (0.05, 0.1, 0.2):
        om, rate_g, cg = ls.gaster(b, kr, V, 30)
        assert cg > V
        k, s = ls.spatial_k(b, om, V, 30)
        # the solution satisfies the dispersion relation with a real frame frequency
        assert abs(s + 1j * k * V + 1j * om) < 1e-10
        assert abs(ls.leading_eigenvalue(b, k, 30, guess=s) - s) < 1e-12
        assert -k.imag > 0 and rate_g > 0
        assert abs(k.real - kr) < 0.2 * (-k.imag)
        rel = 2e-3 if fr < 0.8 else 2e-2
        assert -k.imag == pytest.approx(rate_g, rel=rel)


def test_spatial_rate_is_frame_dependent_as_gaster_says():
    """Re σ(k_r) is frame independent, so -Im k scales as 1/(c_g - V): lab frame vs V = Fr."""
    b = ls.mu_i_base(R, TH, 0.7)
    kr = 0.1
    om0, g0, cg = ls.gaster(b, kr, 0.0, 30)
    om1, g1, _ = ls.gaster(b, kr, 0.7, 30)
    assert g1 / g0 == pytest.approx(cg / (cg - 0.7), rel=1e-10)
    assert om1 == pytest.approx(om0 - 0.7 * kr, rel=1e-12)
    k0, _ = ls.spatial_k(b, om0, 0.0, 30)
    k1, _ = ls.spatial_k(b, om1, 0.7, 30)
    assert -k1.imag / -k0.imag == pytest.approx(cg / (cg - 0.7), rel=1e-2)


def test_max_spatial_growth_fr1_brackets_and_matches_temporal():
    """The maximum over ω' is interior, the Newton solutions at the scan points are converged
    in N, and the maximum -Im k is bounded by max Re σ/(c_g - V) estimates (weak growth)."""
    b = ls.mu_i_base(R, TH, 1.0)
    om = np.linspace(0.05, 1.0, 12)
    res = ls.max_spatial_growth(b, 1.0, 30, omegas=om)
    assert om[0] < res["omega"] < om[-1]
    assert res["rate"] > np.max(res["scan_rate"]) - 1e-12
    k40, _ = ls.spatial_k(b, res["omega"], 1.0, 40, k_guess=res["k"], sigma_guess=res["sigma"])
    assert abs(k40 - res["k"]) < 1e-8
    tm = ls.temporal_maximum(b, 30, k_hi=1.5, nk=30)
    _, g, _ = ls.gaster(b, tm["k"], 1.0, 30, guess=tm["sigma"])
    assert res["rate"] == pytest.approx(g, rel=2e-2)
    assert res["efold_length"] == pytest.approx(1 / res["rate"])


def test_a_decaying_source_adds_its_decay_rate_over_the_group_velocity():
    """A source decaying as e^{-γt} (ω' = ω_r - iγ): -Im k grows by γ/(c_g - V) (Gaster, the
    group velocity from the temporal branch, an independent route), to O(γ Im k). At the Fr 1
    domain check's measured decay (γ = 0.055, the std halving every 12.6 units at the inflow) the
    e-fold length is 16-18 h∞ at ω' = 0.1-0.5, against 87 h∞ or more for a steady source (docs/
    layer_stability.md §9)."""
    b = ls.mu_i_base(R, TH, 1.0)
    V = 1.0
    k0, s0 = ls.spatial_k(b, 0.3, V, 30)
    _, _, cg = ls.gaster(b, k0.real, V, 30)
    kg = k0
    for gam in (0.005, 0.01):
        k, s = ls.spatial_k(b, 0.3 - 1j * gam, V, 30, k_guess=kg)
        kg = k
        assert abs(s + 1j * k * V + 1j * (0.3 - 1j * gam)) < 1e-10
        assert (k0.imag - k.imag) / gam == pytest.approx(1 / (cg - V), rel=3e-2)
    for om in (0.1, 0.3, 0.5):
        kg = None
        for gam in np.linspace(0.0, 0.055, 6):   # continued in γ along the steady branch
            k, _ = ls.spatial_k(b, om - 1j * gam, V, 30, k_guess=kg)
            kg = k
        assert 16.0 < 1 / -k.imag < 18.0
        assert abs(k.real - ls.spatial_k(b, om, V, 30)[0].real) < 0.01


# ---------------------------------------------------------------- short waves, posedness

def test_short_waves_stable_and_converged_where_well_posed():
    """27°: I_θ is inside the well-posed window; every eigenvalue decays at large k (the
    least stable travels at about the surface velocity), converged in N."""
    lo, hi = well_posed_range(R)
    I = R.inverse(math.tan(TH))
    assert lo < I < hi and not ill_posed(R, I)
    for fr in (1.0, 3.0):
        b = ls.mu_i_base(R, TH, fr)
        for k in (5.0, 20.0, 40.0):
            s50 = ls.eigenvalues(b, k, 50)[0]
            s60 = ls.eigenvalues(b, k, 60)[0]
            assert s60.real < 0
            assert abs(s60 - s50) < 1e-5 * abs(s60)


@pytest.mark.parametrize("theta_deg", [23.0, 34.0])
def test_short_waves_grow_without_convergence_where_ill_posed(theta_deg):
    """At an ill-posed I_θ (below / above the window) short waves grow, faster at larger k,
    and the growth rate is not converged in N: the Barker et al. ill-posedness."""
    th = math.radians(theta_deg)
    assert ill_posed(R, R.inverse(math.tan(th)))
    b = ls.mu_i_base(R, th, 1.0)
    g5 = ls.eigenvalues(b, 5.0, 40)[0].real
    g20 = [ls.eigenvalues(b, 20.0, n)[0].real for n in (40, 60)]
    assert g5 > 1.0
    assert g20[1] > 3 * g5
    assert g20[1] > 1.5 * g20[0]


# ---------------------------------------------------------------- errors

def test_a_viscous_surface_band_barely_moves_k():
    """The two-phase FEM's diffuse surface blends the light fluid's viscosity into the grains'
    over the ψ profile. As an added viscosity ν in a band of 0.05 h∞ (collocation in z, q = 1,
    N = 100): k at Fr 1, ω = 1 and 2 (the forced-wave check, FEM units) moves by < 0.2% in Re k
    and < 4% in -Im k up to ν = 0.01 (the case files' η_air), and tends to `mu_i_base`'s as ν
    → 0 (an independent collocation of the same problem: measured 5e-5 / 8e-4 at ν = 0.002)."""
    sc = math.sqrt(math.cos(TH))
    exact = ls.mu_i_base(R, TH, 1.0)
    for w in (1.0, 2.0):
        k0, _ = ls.spatial_k(exact, w / sc, 1.0)
        prev = None
        for nu in (0.002, 0.01):
            k, _ = ls.spatial_k(ls.surface_viscosity_base(R, TH, 1.0, nu, 0.05), w / sc, 1.0, n=100,
                                k_guess=k0)
            assert abs(k.real / k0.real - 1) < 2e-3
            assert abs(k.imag / k0.imag - 1) < 4e-2
            if prev is None:
                assert abs(k.real - k0.real) < 1e-3 and abs(k.imag - k0.imag) < 2e-3
            else:
                assert abs(k - k0) > abs(prev - k0)          # more band, farther
            prev = k


@pytest.mark.parametrize("k", [0.1, 1.0])
def test_rows_converge_to_the_collocation_at_fourth_order_on_the_newtonian_film(k):
    """`Rows` (the FEM's P2-P1disc rows in z, an independent discretisation): on the Newtonian
    film, whose fields are polynomials, the eigenvalue error goes like h⁴ (2p for P2;
    measured rates 3.99-4.08 at nz 5-20)."""
    b = ls.newtonian_base(0.5, 0.5)
    s0 = ls.eigenvalues(b, k, 40)[0]
    err = [abs(ls.leading_eigenvalue(b, k, ls.Rows(nz), guess=s0) - s0) for nz in (5, 10, 20)]
    for e0, e1 in zip(err, err[1:]):
        assert 3.7 < math.log2(e0 / e1) < 4.3
    assert err[-1] < 1e-9


@pytest.mark.parametrize("k", [0.2, 1.0, 2.0])
def test_rows_converge_at_three_halves_on_bagnold(k):
    """On the Bagnold layer the fields go like sqrt(1 - z) at the surface (u_z ~ (1 - z)^-1/2),
    which P2 rows in z resolve at O(h^3/2) (measured rates 1.42-1.62 at nz 10-40); at the FEM's
    nz = 10 the surface mode's σ is within 4e-4 of the collocation's."""
    b = ls.mu_i_base(R, TH, 1.0)
    s0 = ls.eigenvalues(b, k, 50)[0]
    err = [abs(ls.leading_eigenvalue(b, k, ls.Rows(nz), guess=s0) - s0) for nz in (10, 20, 40)]
    for e0, e1 in zip(err, err[1:]):
        assert 1.4 < math.log2(e0 / e1) < 1.7
    assert err[0] < 4e-4


def test_the_fems_rows_alone_do_not_explain_its_faster_less_damped_waves():
    """The forced-wave check (docs/layer_stability.md §10-11): the FEM's k at Fr 1 is 5-8% low
    in Re k and 13-18% low in Im k (1.0637 + 0.0651i, 1.8058 + 0.2135i at ω = 1.2, 2 on nz 10).
    Its vertical discretisation alone, a sharp surface on 10 P2 rows, moves k by < 0.3%: the
    gap is not the vertical resolution."""
    sc = math.sqrt(math.cos(TH))
    b = ls.mu_i_base(R, TH, 1.0)
    fem = {1.2: 1.0637 + 0.0651j, 2.0: 1.8058 + 0.2135j}
    for w in (1.2, 2.0, 2.7):
        k0, s0 = ls.spatial_k(b, w / sc, 1.0)
        k10, _ = ls.spatial_k(b, w / sc, 1.0, n=ls.Rows(10), k_guess=k0, sigma_guess=s0)
        assert abs(k10.real / k0.real - 1) < 3e-3
        assert abs(k10.imag / k0.imag - 1) < 3e-3
        if w in fem:
            assert k0.real - fem[w].real > 20 * abs(k10.real - k0.real)
            assert k0.imag - fem[w].imag > 5 * abs(k10.imag - k0.imag)


def test_the_contours_gain_accounts_for_most_of_the_fems_wave_gap():
    """The FEM's surface, the contour the flow sees, moves G = 1.233 times as far as its grain
    volume on a flat layer at a row of nodes (`tests/test_fem_frozen_flow.py`, measured). The
    linear problem with that gain (`with_surface_gain`) moves k by -6.3% in Re and -13 to -16%
    in Im, and comes within 1.7% in Re k and 6.2% in Im k of the FEM's (§10: 1.0637 + 0.0651i,
    1.8058 + 0.2135i on dx 0.5, 2.5502 + 0.4191i on dx 0.25), against 5-8% and 13-18% without.
    G = 1 is the exact problem."""
    sc = math.sqrt(math.cos(TH))
    b = ls.mu_i_base(R, TH, 1.0)
    assert ls.with_surface_gain(b, 1.0) == b
    fem = {1.2: 1.0637 + 0.0651j, 2.0: 1.8058 + 0.2135j, 2.7: 2.5502 + 0.4191j}
    for w, kf in fem.items():
        k0, s0 = ls.spatial_k(b, w / sc, 1.0)
        kg, _ = ls.spatial_k(ls.with_surface_gain(b, 1.233), w / sc, 1.0, k_guess=k0, sigma_guess=s0)
        assert abs(kf.real / kg.real - 1) < 0.018 and abs(kf.imag / kg.imag - 1) < 0.065
        assert abs(kf.real / k0.real - 1) > 0.05 and abs(kf.imag / k0.imag - 1) > 0.12
        assert -0.065 < kg.real / k0.real - 1 < -0.06 and -0.17 < kg.imag / k0.imag - 1 < -0.12
        kr, _ = ls.spatial_k(ls.with_surface_gain(b, 1.233), w / sc, 1.0, n=ls.Rows(10), k_guess=kg)
        assert abs(kr - kg) < 1e-3 * abs(kg)              # the rows model agrees
    with pytest.raises(ParameterError, match="gain"):
        ls.with_surface_gain(b, 0.0)


def test_the_contours_gain_lowers_the_roll_wave_threshold():
    """With G = 1.233 the long-wave threshold falls from Fr_c = 0.639 to 0.599 (ν(Fr) = 0)."""
    def nu(fr, g):
        return ls.long_wave_coefficients(ls.with_surface_gain(ls.mu_i_base(R, TH, fr), g), 30)[1]
    f1 = brentq(lambda fr: nu(fr, 1.0), 0.3, 1.5, xtol=1e-7)
    fg = brentq(lambda fr: nu(fr, 1.233), 0.3, 1.5, xtol=1e-7)
    assert f1 == pytest.approx(lw.roll_wave_froude_depth_resolved(R, TH), abs=1e-4)
    assert fg == pytest.approx(0.5989, abs=5e-4)


def test_bad_inputs_raise_parameter_error():
    with pytest.raises(ParameterError, match="froude"):
        ls.mu_i_base(R, TH, -1.0)
    with pytest.raises(ParameterError, match="theta"):
        ls.mu_i_base(R, math.radians(10.0), 1.0)
    with pytest.raises(ParameterError, match="nu_v"):
        ls.newtonian_base(0.0, 0.3)
    with pytest.raises(ParameterError, match="n = 2"):
        ls.chebyshev(2)
    with pytest.raises(ParameterError, match="nz = 0"):
        ls.Rows(0)
    with pytest.raises(ParameterError, match="quad = 2"):
        ls.Rows(10, quad=2)
    with pytest.raises(ParameterError, match="k"):
        ls.operators(ls.newtonian_base(1.0, 0.3), complex(np.nan, 0.0))
    with pytest.raises(ParameterError, match="V = 3"):
        ls.max_spatial_growth(ls.mu_i_base(R, TH, 1.0), 3.0, 20)


def test_validation_script_writes_its_numbers(tmp_path):
    """validation/layer_stability.py at a coarse N: its summary holds the checked numbers (the
    long-wave ν equal to the closed form, the Fr 1 decaying source within the measured e-fold)."""
    import json
    import runpy
    import sys
    from pathlib import Path
    script = Path(__file__).resolve().parents[1] / "validation" / "layer_stability.py"
    argv = sys.argv
    sys.argv = [str(script), "--n", "24", "--out", str(tmp_path)]
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        sys.argv = argv
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["froude_c_long_wave"] == pytest.approx(0.638896, abs=1e-6)
    for fr, d in s["froudes"].items():
        assert d["nu_rel_error"] < 1e-8, fr
        assert d["spatial_max_rate_front_frame"] == pytest.approx(d["gaster_rate_at_temporal_max"], rel=2e-2)
        assert d["re_sigma_at_k2"] < 0, fr
    assert s["froudes"]["1"]["spatial_efold_front_frame"] == pytest.approx(87.2, rel=1e-2)
    assert s["fr1_decaying_source"]["within_measured"]
    assert (tmp_path / "stability.png").stat().st_size > 0
