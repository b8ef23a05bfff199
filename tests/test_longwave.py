"""The depth-resolved long-wave expansion (continuum.physics.longwave) against exact results:
the Newtonian Benney equation and its Re_c = (5/6) cot θ, the closed form for μ(I), the
quadrature's rate, and the Saint-Venant tail rate against the seed's front profiles."""
import math

import numpy as np
import pytest

from continuum.errors import ParameterError
from continuum.physics import longwave as lw
from continuum.physics import travelling as t
from continuum.physics import bagnold as b
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import SEED_FITS, make_rheology

R = SEED_FITS["fractional"]
TH = math.radians(27.0)


@pytest.mark.parametrize("tan_theta", [0.05, 0.3, 1.0])
@pytest.mark.parametrize("nu_v", [0.2, 1.0])
def test_newtonian_is_benney(tan_theta, nu_v):
    """Benney (1966): q = t h³/(3ν) - [h³/(3ν) - (2/15) t² h⁶/ν³] h_x (units g cos θ = 1)."""
    L = lw.long_wave(lw.newtonian_law(nu_v), tan_theta, n=4001)
    assert L.q0 == pytest.approx(tan_theta / (3 * nu_v), rel=1e-6)
    assert L.c_k == pytest.approx(3 * L.q0, rel=1e-6)          # q ∝ h³
    exact = 1 / (3 * nu_v) - 2 / 15 * tan_theta**2 / nu_v**3
    assert L.nu == pytest.approx(exact, rel=1e-6, abs=1e-9)
    assert L.nu_pressure == 0.0


@pytest.mark.parametrize("theta_deg", [5.0, 20.0, 45.0])
def test_newtonian_threshold_is_five_sixths_cot_theta(theta_deg):
    """ν(c_k) = 0 at Re = ū h/ν_v = (5/6) cot θ (Benjamin 1957, Yih 1963)."""
    from scipy.optimize import brentq
    t_ = math.tan(math.radians(theta_deg))
    nu_c = brentq(lambda v: lw.long_wave(lw.newtonian_law(v), t_, n=2001).nu, 1e-3, 1e3, xtol=1e-14)
    re_c = (t_ / (3 * nu_c)) / nu_c
    assert re_c == pytest.approx(5 / 6 / t_, rel=1e-5)


@pytest.mark.parametrize("froude", [0.1, 0.3, 1.0, 2.0, 3.0])
@pytest.mark.parametrize("c_ratio", [None, 0.4, 1.0])
def test_mu_i_quadrature_matches_closed_form(froude, c_ratio):
    cw = None if c_ratio is None else c_ratio * froude
    L = lw.mu_i_long_wave(R, TH, froude, c_wave=cw, n=6401)
    assert L.q0 == pytest.approx(froude, rel=1e-7)              # ū = Fr in these units
    assert L.c_k == pytest.approx(2.5 * froude, rel=1e-12)     # q ∝ h^{5/2} at I = I_θ
    closed = lw.mu_i_nu_closed_form(R, TH, froude, cw)
    assert L.nu == pytest.approx(closed, rel=3e-7)
    # the trapezoid error is C/n² (next test): Richardson's extrapolation removes it
    fine = lw.mu_i_long_wave(R, TH, froude, c_wave=cw, n=12801).nu
    assert (4 * fine - L.nu) / 3 == pytest.approx(closed, rel=1e-10)


def test_quadrature_converges_at_second_order():
    closed = lw.mu_i_nu_closed_form(R, TH, 1.0)
    errs = [abs(lw.mu_i_long_wave(R, TH, 1.0, n=n).nu - closed) for n in (201, 401, 801)]
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert min(rates) > 1.9 and max(rates) < 2.1


@pytest.mark.parametrize("law,mu0,dmu,I0,theta_deg", [
    ("fractional", 0.41, 0.35, 0.38, 27.0), ("fractional", 0.41, 0.35, 0.38, 29.0),
    ("fractional", 0.35, 0.21, 0.38, 25.0), ("exponential", 0.41, 0.35, 0.2, 27.0)])
def test_threshold_is_where_nu_changes_sign(law, mu0, dmu, I0, theta_deg):
    r, th = make_rheology(law, mu0, dmu, I0), math.radians(theta_deg)
    fc = lw.roll_wave_froude_depth_resolved(r, th)
    assert 0.3 < fc < 0.8
    assert lw.mu_i_long_wave(r, th, 0.99 * fc, n=3001).nu > 0 > lw.mu_i_long_wave(r, th, 1.01 * fc, n=3001).nu


def test_seed_threshold_lies_below_both_depth_averaged_ones():
    from continuum.physics.stability import roll_wave_froude
    fc = lw.roll_wave_froude_depth_resolved(R, TH)
    assert fc == pytest.approx(0.6389, abs=1e-4)
    assert fc < roll_wave_froude(1.0) < roll_wave_froude(1.25)


def _lam_numeric(dxi_dh, H=1.0 - 1e-7):
    """λ = d ln(1 - H)/dξ near H = 1 of a tabulated front ODE."""
    return 1.0 / ((H - 1.0) * dxi_dh(H))


@pytest.mark.parametrize("froude,alpha", [(0.3, 1.25), (1.0, 1.0), (2.0, 1.25), (3.0, 1.25)])
def test_saint_venant_tail_rate_is_the_seed_front(froude, alpha):
    f = FrontTheory(R, TH, alpha, froude)
    lam = _lam_numeric(lambda H: float(f.dX_dH(H)) / f.slope_excess)
    assert lw.tail_rate_saint_venant(R, TH, froude, froude, alpha) == pytest.approx(lam, rel=1e-5)


def test_saint_venant_tail_rate_over_a_film():
    d = 2e-4
    h = b.h_inf_for_froude(0.3, TH, d, R, 0.6)
    f = t.FilmFront(R, TH, 0.3, 2 * d / h, d / h, 1.25)
    c = f.c / math.sqrt(math.cos(TH))        # FilmFront's units are sqrt(g h∞)
    lam = _lam_numeric(lambda H: float(f.dxi_dh(H)))
    assert lw.tail_rate_saint_venant(R, TH, 0.3, c, 1.25) == pytest.approx(lam, rel=1e-5)


def test_bad_input_names_the_parameter():
    with pytest.raises(ParameterError, match="froude"):
        lw.mu_i_long_wave(R, TH, 0.0)
    with pytest.raises(ParameterError, match="theta"):
        lw.mu_i_long_wave(R, math.radians(10.0), 1.0)
    with pytest.raises(ParameterError, match="nu_v"):
        lw.newtonian_law(-1.0)
    with pytest.raises(ParameterError, match="^n = 5"):
        lw.long_wave(lw.newtonian_law(1.0), 0.1, n=5)


def test_fit_tail_rate_recovers_an_exponential_tail():
    xi = np.linspace(-60.0, 5.0, 400)
    H = np.where(xi < 0, 1.0 - 0.3 * np.exp(0.101 * xi), 0.5 * np.exp(-xi))   # body, then a nose
    fit = lw.fit_tail_rate(xi[::-1], H[::-1], 0.005, 0.1)      # order does not matter
    assert fit["rate"] == pytest.approx(0.101, rel=1e-12)
    assert fit["residual"] < 1e-12 and fit["xi_max"] < math.log(0.1 / 0.3) / 0.101 + 1e-9
    with pytest.raises(ParameterError, match="tail"):
        lw.fit_tail_rate(xi, np.ones_like(xi))
