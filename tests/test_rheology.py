"""μ(I) laws: inverse, derivative, limits and validation, against exact values."""
import math

import numpy as np
import pytest

from continuum.errors import ParameterError
from continuum.physics.rheology import LAWS, SEED_FITS, make_rheology

I = np.logspace(-2, 1, 50)  # exp(-I0/I) underflows the exponential law's inverse below


@pytest.mark.parametrize("law", LAWS)
def test_inverse_is_exact(law):
    r = SEED_FITS[law]
    mu = r.mu(I)
    assert np.allclose(r.inverse(mu[mu < r.mu_max]), I[mu < r.mu_max], rtol=1e-8, atol=0)


@pytest.mark.parametrize("law", LAWS)
def test_derivative_matches_central_difference(law):
    r = SEED_FITS[law]
    eps = 1e-4 * I
    fd = (r.mu(I + eps) - r.mu(I - eps)) / (2 * eps)
    assert np.allclose(r.dmu_dI(I), fd, rtol=1e-6, atol=0)


def test_exact_values():
    f = make_rheology("fractional", 0.41, 0.35, 0.38)
    assert f.mu(0.38) == pytest.approx(0.41 + 0.35 / 2, abs=1e-15)
    assert f.mu(0.0) == 0.41
    e = make_rheology("exponential", 0.45, 0.24, 0.17)
    assert e.mu(0.17) == pytest.approx(0.45 + 0.24 / math.e, abs=1e-15)
    assert e.mu(0.0) == 0.45
    lin = make_rheology("linear", 0.42, 0.0, 1.73)
    assert lin.mu(1.73) == pytest.approx(1.42, abs=1e-15)
    assert lin.mu_max == math.inf
    assert f.theta_range_deg() == pytest.approx((math.degrees(math.atan(0.41)), math.degrees(math.atan(0.76))))


def test_ufl_expression():
    ufl = pytest.importorskip("ufl")
    x = ufl.as_ufl(0.2)
    for law in LAWS:
        r = SEED_FITS[law]
        assert float(r.mu(x)) == pytest.approx(float(r.mu(0.2)), rel=1e-14)


@pytest.mark.parametrize("kw,name", [(dict(I0=-1.0), "I0"), (dict(delta_mu=0.0), "delta_mu"),
                                     (dict(mu0=-0.1), "mu0"), (dict(law="cubic"), "rheology")])
def test_bad_parameters(kw, name):
    args = dict(law="fractional", mu0=0.41, delta_mu=0.35, I0=0.38) | kw
    with pytest.raises(ParameterError) as e:
        make_rheology(**args)
    assert e.value.name == name and "valid range" in str(e.value)


def test_theta_without_steady_flow_names_degrees():
    r = SEED_FITS["fractional"]
    with pytest.raises(ParameterError, match=r"theta = 20: valid range is \(22.29°, 37.23°\)"):
        r.check_theta(math.radians(20))
    with pytest.raises(ParameterError):
        r.inverse(0.80)
