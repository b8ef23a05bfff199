"""Travelling-front bookkeeping: film flux balance, relaxation length, column moments,
comparison metrics and the variable-α front, against exact relations."""
import math

import numpy as np
import pytest

from continuum.errors import ParameterError
from continuum.physics import bagnold as b
from continuum.physics import travelling as t
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import SEED_FITS

R = SEED_FITS["fractional"]
TH, D = math.radians(27.0), 2e-4
H_INF = b.h_inf_for_froude(2.0, TH, D, R, 0.6)


def test_film_speed_is_the_flux_balance():
    for r in (0.01, 0.05, 0.2):
        hf = r * H_INF
        c = t.front_speed_with_film(H_INF, hf, TH, D, R)
        u_inf, u_f = b.mean_velocity(H_INF, TH, D, R), b.mean_velocity(hf, TH, D, R)
        assert H_INF * (u_inf - c) == pytest.approx(hf * (u_f - c), rel=1e-12)
        assert c / u_inf == pytest.approx((1 - r**2.5) / (1 - r), rel=1e-13)
    c = t.front_speed_with_film(H_INF, 1e-6 * H_INF, TH, D, R)
    assert c / b.mean_velocity(H_INF, TH, D, R) == pytest.approx(1.0, abs=2e-6)
    with pytest.raises(ParameterError, match="h_film"):
        t.front_speed_with_film(H_INF, H_INF, TH, D, R)


def test_relaxation_length_matches_inversion():
    f = FrontTheory(R, TH, 1.25, 2.0)
    L = t.relaxation_length(f, 1e-3)
    X_half = float(f.X(0.5))
    assert f.H_of_X(X_half - L * f.slope_excess) == pytest.approx(1 - 1e-3, abs=1e-10)
    assert t.relaxation_length(f, 1e-2) < L


def test_column_moments_of_bagnold_column():
    z = np.linspace(0, H_INF, 801)
    u = b.velocity_profile(z, H_INF, TH, D, R)
    q, ubar, alpha = t.column_moments(z, u)
    assert ubar == pytest.approx(b.mean_velocity(H_INF, TH, D, R), rel=1e-7)
    assert alpha == pytest.approx(1.25, abs=1e-7)


def test_alignment_length_and_self_comparison():
    f = FrontTheory(R, TH, 1.25, 2.0)
    X, H = f.profile(0.01, 0.99, 3000)
    x = X / f.slope_excess
    assert t.front_length(x, H) == pytest.approx(f.front_length() / f.slope_excess, rel=1e-5)
    assert abs(np.interp(0.0, t.align_at_half(x, H)[::-1], H[::-1]) - 0.5) < 1e-6
    cmp = t.compare_with_theory(x, H, f)
    assert cmp["rms"] < 1e-5
    # the seed's convention: the tangent at the inflection already passes through 0
    assert abs(t.inflection_tangent_shift(X, H)) < 1e-6
    # a plug-flow theory is a different front: the metric sees it
    assert t.compare_with_theory(x, H, FrontTheory(R, TH, 1.0, 2.0))["rms"] > 0.05


def test_variable_alpha_front():
    Hs = np.array([0.05, 0.2, 0.5, 0.8, 0.97])
    const = t.VariableAlphaFront(R, TH, 2.0, lambda H: 1.25 + 0 * H, lambda H: 0 * H)
    f = FrontTheory(R, TH, 1.25, 2.0)
    assert np.allclose(const.X(Hs), f.X(Hs) - f.X(0.5), atol=1e-10)
    # α(H) = 1 + 0.3 H: check the momentum balance d(α h u0²)/dξ - u0² dh/dξ = g h cosθ (tanθ - μ - dh/dξ)
    fr = 2.0
    v = t.VariableAlphaFront(R, TH, fr, lambda H: 1 + 0.3 * H, lambda H: 0.3 + 0 * H)
    eps = 1e-5
    for H in (0.2, 0.5, 0.8):
        X = lambda h: float(v.X(h)[0])
        dXdH = (X(H + eps) - X(H - eps)) / (2 * eps)
        dHdX = 1 / dXdH
        # in units h∞ = 1, g cosθ = 1, u0 = Fr; ξ = X/(tanθ - μ0)
        dHdxi = dHdX * f.slope_excess
        lhs = fr**2 * ((1 + 0.3 * H) * dHdxi + H * 0.3 * dHdxi) - fr**2 * dHdxi
        mu = R.mu(f.I_theta * H**-1.5)
        assert lhs == pytest.approx(H * (math.tan(TH) - mu - dHdxi), rel=1e-6)
    # the vectorised grid integration against the adaptive quadrature, near both singular ends
    Hg = np.concatenate([np.linspace(0.01, 0.99, 300), Hs])
    grid = v.xi_over_h_grid(Hg)
    assert np.allclose(grid[-5:], v.xi_over_h(Hs), rtol=1e-9, atol=1e-9)
    assert np.allclose(grid[[0, 150, 299]], v.xi_over_h(Hg[[0, 150, 299]]), rtol=1e-9, atol=1e-9)
    with pytest.raises(ParameterError, match="^H = 1"):
        v.xi_over_h_grid([0.5, 1.0])


# ---------------------------------------------------------------- film, critical depth, jump
def test_comoving_film_speed_is_the_flux_balance():
    for r in (0.01, 0.05, 0.2):
        hf = r * H_INF
        c = t.front_speed_comoving_film(H_INF, hf, TH, D, R)
        # the fluxes by quadrature of the Bagnold profiles (independent of mean_velocity):
        # front frame, upstream ∫(u - c) dz over h∞; the film on a bed moving with the front
        # flows at its own profile relative to it, + ∫u dz over h_f; they must be equal
        from scipy.integrate import quad
        q_up = quad(lambda z: float(b.velocity_profile(z, H_INF, TH, D, R)), 0.0, H_INF,
                    epsabs=0.0, epsrel=1e-13)[0] - c * H_INF
        q_film = quad(lambda z: float(b.velocity_profile(z, hf, TH, D, R)), 0.0, hf, epsabs=0.0, epsrel=1e-13)[0]
        assert q_up == pytest.approx(q_film, rel=1e-9)


def test_critical_depth_is_the_root_of_the_bracket():
    for q, c, a in ((-0.0917, 1.98, 1.25), (-0.67, 2.56, 1.0), (0.3, 1.0, 1.5)):
        hc = t.critical_depth(q, c, a, TH)
        assert abs(t.travelling_wave_bracket(hc, q, c, a, TH)) < 1e-12
        assert t.travelling_wave_bracket(0.9 * hc, q, c, a, TH) < 0 < t.travelling_wave_bracket(1.1 * hc, q, c, a, TH)
    assert t.critical_depth(0.0, 2.0, 1.25, TH) == 0.0


def test_bracket_is_the_derivative_of_the_jump_invariant():
    q, c, a = -0.0917, 1.98, 1.25
    for h in (0.05, 0.2, 0.7):
        e = 1e-6 * h
        dM = (t.jump_invariant(h + e, q, c, a, TH) - t.jump_invariant(h - e, q, c, a, TH)) / (2 * e)
        assert dM == pytest.approx(t.travelling_wave_bracket(h, q, c, a, TH), rel=1e-7, abs=1e-9)


def test_conjugate_depth_is_belanger_for_alpha_one_on_the_flat():
    # α = 1, cos θ = 1 (θ = 0): M = q²/h + h²/2, the classical jump h2/h1 = (sqrt(1 + 8F1²) - 1)/2
    for h1, q in ((0.1, 0.2), (0.3, 0.5), (0.05, 0.02)):
        F1 = abs(q) / h1**1.5
        h2 = t.conjugate_depth(h1, q, 1.7, 1.0, 0.0)
        assert h2 / h1 == pytest.approx(0.5 * (math.sqrt(1 + 8 * F1 * F1) - 1), rel=1e-10)
    with pytest.raises(ParameterError, match="h1"):
        t.conjugate_depth(0.5, 0.02, 1.0, 1.0, 0.0)   # subcritical inflow: no jump


def test_a_film_on_the_lab_bed_enters_the_front_supercritically():
    Hf = 2 * D / H_INF
    lab = t.film_toe(Hf, TH, R, 2.0, 1.25, "lab", D / H_INF)
    assert lab["supercritical"] and lab["film_froude"] > 9
    assert Hf < lab["h_c"] < lab["h_jump"] < 1.0
    # no smooth wave through h_c: the column there is far from its frictional balance
    assert lab["friction_at_h_c"] < -0.1
    front = t.film_toe(Hf, TH, R, 2.0, 1.25, "front", D / H_INF)
    assert not front["supercritical"] and front["h_c"] < Hf
    # the comoving film's Froude number relative to the front is Fr h_f/h∞
    assert front["film_froude"] == pytest.approx(2.0 * Hf, rel=1e-12)
    with pytest.raises(ParameterError, match="film_bed"):
        t.film_toe(Hf, TH, R, 2.0, 1.25, "moving")


def _film_front(fr=0.3, hf_over_d=2.0, alpha=1.25):
    h = b.h_inf_for_froude(fr, TH, D, R, 0.6)
    return t.FilmFront(R, TH, fr, hf_over_d * D / h, D / h, alpha)


def test_film_front_obeys_the_saint_venant_momentum_balance():
    # -c (h ū)' + (α h ū²)' + cos θ h h' = h (sin θ - μ(Ī) cos θ), ū = c + q/h, lab frame
    F = _film_front()
    X, Hh = F.profile(1200)
    o = np.argsort(X)
    x = np.linspace(-30.0, 4.0, 20001)
    from scipy.interpolate import CubicSpline
    sp = CubicSpline(X[o], Hh[o])
    h, dh = sp(x), sp(x, 1)
    U = F.mean_velocity(h)
    dU = -F.q / h**2 * dh
    lhs = -F.c * (dh * U + h * dU) + F.alpha * (dh * U * U + 2 * h * U * dU) + math.cos(TH) * h * dh
    rhs = h * (math.sin(TH) - R.mu(F.inertial_number(h)) * math.cos(TH))
    assert np.max(np.abs(lhs - rhs)) < 1e-6 * np.max(np.abs(rhs))
    # and it joins the two uniform flows: depth 1 upstream, the film downstream
    assert Hh[-1] == pytest.approx(F.h_f, rel=1e-5) and Hh[0] == pytest.approx(1.0, abs=1e-5)


def test_film_front_without_film_flux_is_the_seed_front():
    F = _film_front(alpha=1.25)
    seed = FrontTheory(R, TH, 1.25, 0.3)
    F.q, F.c = 0.0, 0.3 * math.sqrt(math.cos(TH))     # no film flux: ū = c = u0 everywhere
    H = np.linspace(0.05, 0.95, 19)
    assert np.allclose(F.dxi_dh(H), seed.dX_dH(H) / seed.slope_excess, rtol=1e-12)


def test_supercritical_film_has_no_smooth_wave():
    with pytest.raises(ParameterError, match="h_film.*jump at the toe"):
        _film_front(fr=2.0)


def test_front_rheometry_recovers_the_law_of_a_film_front():
    F = _film_front()
    X, Hh = F.profile(1500)
    sel = (Hh > F.h_f + 0.02) & (Hh < 0.98)
    I, mu = t.front_rheometry(X[sel], Hh[sel], F.alpha, F.q, F.c, TH, F.d_over_h)
    assert np.max(np.abs(mu - R.mu(I))) < 2e-4       # second-order differences on a fine table
    # reading it with the wrong α misreads μ (slightly: at Fr = 0.3 inertia is small)
    _, mu1 = t.front_rheometry(X[sel], Hh[sel], 1.0, F.q, F.c, TH, F.d_over_h)
    assert np.max(np.abs(mu1 - R.mu(I))) > 5 * np.max(np.abs(mu - R.mu(I)))


def test_variable_alpha_film_front_reduces_to_constant_alpha():
    h = b.h_inf_for_froude(0.3, TH, D, R, 0.6)
    const = t.FilmFront(R, TH, 0.3, 2 * D / h, D / h, 1.25)
    var = t.FilmFront(R, TH, 0.3, 2 * D / h, D / h, 1.25, alpha_of_h=lambda x: 1.25 + 0 * x,
                      dalpha_of_h=lambda x: 0 * x)
    H = np.linspace(0.35, 0.95, 13)
    assert np.allclose(var.dxi_dh(H), const.dxi_dh(H), rtol=1e-14)
    # with α(h) = 1.1 + 0.15 h the profile obeys the lab-frame momentum balance with α(h(ξ))
    lin = t.FilmFront(R, TH, 0.3, 2 * D / h, D / h, 1.25, alpha_of_h=lambda x: 1.1 + 0.15 * x,
                      dalpha_of_h=lambda x: 0.15 + 0 * x)
    X, Hh = lin.profile(1200)
    o = np.argsort(X)
    from scipy.interpolate import CubicSpline
    sp = CubicSpline(X[o], Hh[o])
    x = np.linspace(-30.0, 4.0, 20001)
    hh, dh = sp(x), sp(x, 1)
    U = lin.mean_velocity(hh)
    M = (1.1 + 0.15 * hh) * hh * U * U
    dM = np.gradient(M, x)
    lhs = -lin.c * lin.c * dh + dM + math.cos(TH) * hh * dh      # (h ū)' = c h' (uniform q)
    rhs = hh * (math.sin(TH) - R.mu(lin.inertial_number(hh)) * math.cos(TH))
    assert np.max(np.abs(lhs - rhs)[5:-5]) < 1e-5 * np.max(np.abs(rhs))


def test_compare_with_profile_is_zero_for_the_theory_itself_under_both_alignments():
    F = _film_front()
    X, Hh = F.profile(800)
    shifted = X + 3.7                                  # any frame: both conventions realign
    lev = (F.h_f + 0.2 * (1 - F.h_f), F.h_f + 0.8 * (1 - F.h_f))
    m = t.compare_with_profile(shifted, Hh, X, Hh, h_lo=F.h_f + 0.05, levels=lev)
    assert m["rms"] < 1e-10 and m["rms_inflection_tangent"] < 1e-6
    assert m["front_length_sim"] == pytest.approx(m["front_length_theory"], rel=1e-12)
    # and a steeper profile is measured as such
    m2 = t.compare_with_profile(0.7 * X, Hh, X, Hh, h_lo=F.h_f + 0.05, levels=lev)
    assert m2["front_length_sim"] == pytest.approx(0.7 * m2["front_length_theory"], rel=1e-10)
    assert m2["rms"] > 0.01 and m2["rms_inflection_tangent"] > 0.01


def test_front_length_ignores_a_raised_toe_at_the_contact_point():
    # the mean Fr 2 front: H falls to 0.08 and rises again to 0.22 in the last 0.2 h∞ before the
    # contact point. The H = 0.2 point is where H falls through 0.2 from the body, not the
    # bump's crossing nearest the tip (that made two runs' lengths differ by 1.2 h∞ for a bump
    # 0.017 apart, measured); a monotone front has the same point either way
    from continuum.physics.travelling import BODY_LEVEL, _crossing, front_length
    x = np.linspace(-20.0, 12.0, 3201)
    H = 0.5 * (1.0 - np.tanh(x / 4.0))
    L0 = front_length(x, H)
    assert L0 == pytest.approx(4.0 * (np.arctanh(0.6) - np.arctanh(-0.6)), rel=1e-4)
    bump = H + 0.21 * np.exp(-((x - 10.0) / 0.08) ** 2)
    assert bump[np.argmin(np.abs(x - 10.0))] > 0.2 and BODY_LEVEL > 0.8
    assert front_length(x, bump) == pytest.approx(L0, rel=1e-4)
    assert _crossing(x, bump, 0.5) == pytest.approx(0.0, abs=1e-6)
    # a profile that never reaches BODY_LEVEL: the crossing nearest the tip, as before
    low = 0.8 * H
    assert _crossing(x, low, 0.2) == pytest.approx(4.0 * np.arctanh(1.0 - 2 * 0.25), abs=1e-3)
