"""Depth-averaged front: the corrected closed form against the quadrature of eq_gene_Fr, the
seed's normalisations, and the physics (upstream limit, precursor tail, flattening)."""
import math

import numpy as np
import pytest

from continuum.errors import ParameterError
from continuum.physics import bagnold as b
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import SEED_FITS, make_rheology

R = SEED_FITS["fractional"]
H = np.linspace(0.01, 0.99, 197)
CASES = [(27.0, 1.0, 0.0), (27.0, 1.25, 0.0), (27.0, 1.25, 0.5), (27.0, 1.25, 2.0), (27.0, 4 / 3, 3.2),
         (24.0, 1.2, 1.0), (29.0, 1.25, 3.0), (35.0, 1.1, 0.7)]


def front(theta_deg=27.0, alpha=1.25, fr=2.0, r=R):
    return FrontTheory(r, math.radians(theta_deg), alpha, fr)


@pytest.mark.parametrize("theta,alpha,fr", CASES)
def test_closed_form_equals_quadrature(theta, alpha, fr):
    f = front(theta, alpha, fr)
    assert np.max(np.abs(f.X(H) - f.X_quadrature(H))) < 1e-10


@pytest.mark.parametrize("theta,alpha,fr", CASES)
def test_slope_obeys_dimensional_eq_gene_Fr(theta, alpha, fr):
    """Independent route: differentiate h(ξ) and compare with eq_gene_Fr written in SI,
    with Ī from the Bagnold relation u0 = (2Ī/5) sqrt(φ g h cos θ) h/d (Eq. u_0)."""
    th, d, phi = math.radians(theta), 2e-4, 0.6
    f = front(theta, alpha, fr)
    h_inf = b.h_inf_for_froude(fr, th, d, R, phi) if fr > 0 else 5e-3
    u0 = b.mean_velocity(h_inf, th, d, R, phi)
    Hs = np.linspace(0.05, 0.95, 19)
    dH = 1e-6
    dXdH = (f.X(Hs + dH) - f.X(Hs - dH)) / (2 * dH)
    dh_dxi = (f.slope_excess) / dXdH  # dh/dξ = (tanθ - μ0) dH/dX
    h = Hs * h_inf
    Ibar = b.mean_inertial_number(u0, h, th, d, phi)
    frr = u0 / math.sqrt(b.G * h_inf * math.cos(th)) if fr > 0 else 0.0  # Fr -> 0: a slow flow
    lhs = ((alpha - 1) * frr**2 * h_inf / h + 1) * dh_dxi
    assert np.max(np.abs(lhs - (math.tan(th) - R.mu(Ibar)))) < 1e-8


def test_printed_ode_and_closed_form_are_not_eq_gene_Fr():
    """The seed's printed dX/dH and Eq. sol_anal_impl disagree with eq_gene_Fr (docs/theory.md)."""
    f = front(27.0, 1.25, 2.0)
    dl, a = f.delta, f.a
    D = dl + H**1.5 * (1 - dl)
    printed_ode = D / ((D - 1) * (1 + (1 - 1.25) * 4.0 / H))
    assert np.max(np.abs(printed_ode / f.dX_dH(H) - 1)) > 0.3
    ours = D * (1 + a / H) / (D - 1)
    assert np.allclose(ours, f.dX_dH(H), rtol=1e-13)
    s = np.sqrt(H)
    printed = -1 / (3 * (dl - 1)) * (3 * H * (dl - 1) - 2 * math.sqrt(3) * np.arctan((1 + 2 * s) / math.sqrt(3))
                                     - 2 * np.log(1 - s) + 3 * dl * (-a) * np.log(H) + np.log(1 + s + H)
                                     - 2 * (-a) * np.log(1 - H**1.5))
    # a constant X0 cannot reconcile them: the difference is not constant
    diff = printed - f.X(H)
    assert np.ptp(diff) > 1.0
    # the correction: prefactor +1/(3(δ-1)) and (α-1) in place of (1-α)
    fixed = 1 / (3 * (dl - 1)) * (3 * H * (dl - 1) - 2 * math.sqrt(3) * np.arctan((1 + 2 * s) / math.sqrt(3))
                                  - 2 * np.log(1 - s) + 3 * dl * a * np.log(H) + np.log(1 + s + H)
                                  - 2 * a * np.log(1 - H**1.5))
    assert np.ptp(fixed - f.X(H)) < 1e-12


def test_alpha_one_tip_at_origin_and_sol_anal_simpl():
    f = front(27.0, 1.0, 2.0)  # α = 1: Fr drops out
    assert f.a == 0 and not f.has_tail
    assert abs(float(f.X(1e-14))) < 1e-6
    assert f.H_of_X(0.0) == 0.0 and f.H_of_X(0.3) == 0.0
    dl = f.delta
    s = np.sqrt(H)
    simpl = ((dl - 1) * H - 2 / 3 * np.log(1 - s) + np.log(H + s + 1) / 3
             - 2 * np.arctan((2 * s + 1) / math.sqrt(3)) / math.sqrt(3)) / (dl - 1)
    # Eq. sol_anal_simpl as printed puts the tip at X = π/(3√3(1-δ)), not 0
    assert np.allclose(simpl - f.X(H), math.pi / (3 * math.sqrt(3) * (1 - dl)), atol=1e-13, rtol=0)
    assert front(27.0, 1.0, 0.0).X(0.5) == f.X(0.5) == front(27.0, 1.3, 0.0).X(0.5)


def test_contact_angle():
    f = front(27.0, 1.0, 0.0)
    h_inf = 5e-3
    dH = 1e-7
    # dimensional slope at the tip: dh/dξ = (tanθ - μ0) dH/dX → tan θ - (μ0 + Δμ)
    slope = f.slope_excess * dH / (float(f.X(dH)) - 0.0)
    assert math.atan(-slope) == pytest.approx(f.contact_angle(), abs=1e-5)
    assert math.degrees(f.contact_angle()) == pytest.approx(math.degrees(math.atan(0.76 - math.tan(math.radians(27)))), abs=1e-12)
    with pytest.raises(ParameterError):
        front(27.0, 1.25, 2.0).contact_angle()
    xi, h = f.dimensional(h_inf, 0.0, 0.99, 50)
    assert np.allclose(xi, f.profile(0.0, 0.99, 50)[0] * h_inf / f.slope_excess)


@pytest.mark.parametrize("alpha,fr", [(1.25, 0.5), (1.25, 2.0), (4 / 3, 3.2), (1.2, 1.0)])
def test_inflection_tangent_through_origin(alpha, fr):
    f = front(27.0, alpha, fr)
    Hi, _ = f.inflection
    Xi = float(f.X(Hi))
    slope = 1 / float(f.dX_dH(Hi))  # dH/dX at the inflection point
    assert abs(Hi + slope * (0.0 - Xi)) < 1e-12  # the tangent line at X = 0 gives H = 0
    # it is an inflection of H(X): the curvature of H(X) changes sign there
    for eps, sign in ((-1e-3, 1), (1e-3, -1)):
        h0 = Hi + eps
        curv = -float(f.d2X_dH2(h0)) / float(f.dX_dH(h0)) ** 3
        assert np.sign(curv) == sign * np.sign(-float(f.d2X_dH2(Hi - 1e-3)) / float(f.dX_dH(Hi - 1e-3)) ** 3)
    assert abs(float(f.d2X_dH2(Hi))) < 1e-8


def test_upstream_limit_and_precursor_tail():
    f = front(27.0, 1.25, 2.0)
    assert f.H_of_X(-60.0) > 1 - 1e-6
    # H ~ exp(-(1-δ) X / (a δ)) as H → 0
    dl, a = f.delta, f.a
    Hs = np.array([1e-7, 1e-6])
    rate = np.diff(np.log(Hs)) / np.diff(f.X(Hs))
    assert float(rate[0]) == pytest.approx(-(1 - dl) / (a * dl), rel=1e-4)
    X = np.linspace(-8, 10, 37)
    assert np.all(f.H_of_X(X) > 0)
    assert np.allclose(f.X(f.H_of_X(X)), X, atol=1e-9)


def test_flattening_with_froude_and_alpha():
    lengths = [front(27.0, 1.25, fr).front_length() for fr in (0, 0.5, 1, 2, 3.2)]
    assert np.all(np.diff(lengths) > 0)
    lengths = [front(27.0, al, 2.0).front_length() for al in (1.0, 1.2, 1.25, 4 / 3)]
    assert np.all(np.diff(lengths) > 0)


@pytest.mark.parametrize("law", ["exponential", "linear"])
def test_other_laws_by_quadrature(law):
    r = SEED_FITS[law]
    f = front(30.0, 1.25, 1.5, r)
    Hs = np.linspace(0.05, 0.95, 10)
    dH = 1e-6
    dXdH = (f.X(Hs + dH) - f.X(Hs - dH)) / (2 * dH)
    Ibar = f.I_theta * Hs**-1.5
    lhs = (f.a / Hs + 1) * f.slope_excess / dXdH
    assert np.max(np.abs(lhs - (math.tan(math.radians(30)) - r.mu(Ibar)))) < 1e-7
    if law == "linear":  # unbounded μ: a finite tip even with inertia
        assert not f.has_tail and abs(float(f.X(1e-12))) < 1e-5


def test_fractional_profile_independent_of_I0():
    a = front(27.0, 1.25, 2.0, make_rheology("fractional", 0.41, 0.35, 0.38))
    c = front(27.0, 1.25, 2.0, make_rheology("fractional", 0.41, 0.35, 1.7))
    assert np.allclose(a.X(H), c.X(H), atol=1e-13)


def test_bad_input():
    with pytest.raises(ParameterError, match="alpha"):
        front(27.0, 0.9, 1.0)
    with pytest.raises(ParameterError, match="froude"):
        front(27.0, 1.25, -1.0)
    with pytest.raises(ParameterError, match="theta"):
        front(40.0, 1.25, 1.0)
    with pytest.raises(ParameterError, match=r"H = 1\.2"):
        front().X(np.array([0.5, 1.2]))
    with pytest.raises(ParameterError, match="H = 0"):
        front().X(0.0)
