"""h_stop(θ) calibration: known parameters come back, exactly without noise and within their
stated uncertainties with noise (the stated errors match the scatter of repeated fits)."""
import math

import numpy as np
import pytest

from continuum.errors import ParameterError
from continuum.physics.calibration import fit_hstop, h_stop
from continuum.physics.rheology import SEED_FITS

BETA, D = 0.136, 2e-4


def slopes(r, n=12):
    lo, hi = r.theta_range_deg()
    return np.radians(np.linspace(lo + 0.5, min(hi, 32.0) - 0.5, n))


def test_fractional_hstop_is_pouliquens_form():
    r = SEED_FITS["fractional"]
    th = slopes(r)
    t = np.tan(th)
    L = 5 * BETA * D / (2 * math.sqrt(0.6) * r.I0)
    assert np.allclose(h_stop(th, r, beta=BETA, d=D), L * (r.mu0 + r.delta_mu - t) / (t - r.mu0), rtol=1e-14)


@pytest.mark.parametrize("law", ["fractional", "exponential", "linear"])
def test_noiseless_fit_is_exact(law):
    r = SEED_FITS[law]
    th = slopes(r)
    p = fit_hstop(th, h_stop(th, r, beta=BETA, d=D), law, beta=BETA, d=D).as_dict()["params"]
    assert p["mu0"] == pytest.approx(r.mu0, rel=1e-8)
    assert p["I0"] == pytest.approx(r.I0, rel=1e-8)
    if law != "linear":
        assert p["delta_mu"] == pytest.approx(r.delta_mu, rel=1e-8)


@pytest.mark.parametrize("law", ["fractional", "exponential"])
def test_noisy_fits_unbiased_with_honest_errors(law):
    r = SEED_FITS[law]
    th = slopes(r, 15)
    exact = h_stop(th, r, beta=BETA, d=D)
    rng = np.random.default_rng(12345)
    est, err = [], []
    for _ in range(60):
        noisy = exact * np.exp(0.03 * rng.standard_normal(th.size))
        f = fit_hstop(th, noisy, law, beta=BETA, d=D)
        est.append([f.rheology.mu0, f.rheology.delta_mu, f.rheology.I0])
        err.append([f.stderr["mu0"], f.stderr["delta_mu"], f.stderr["I0"]])
    est, err = np.array(est), np.array(err)
    true = np.array([r.mu0, r.delta_mu, r.I0])
    scatter = est.std(axis=0, ddof=1)
    # unbiased to within 4 standard errors of the mean, and stated errors within 35% of the scatter
    assert np.all(np.abs(est.mean(axis=0) - true) < 4 * scatter / math.sqrt(len(est)))
    assert np.all(np.abs(np.median(err, axis=0) / scatter - 1) < 0.35)


def test_sigma_weighting_and_bad_input():
    r = SEED_FITS["fractional"]
    th = slopes(r)
    hs = h_stop(th, r, beta=BETA, d=D)
    f = fit_hstop(th, hs, "fractional", beta=BETA, d=D, sigma=0.05 * hs)
    assert f.rheology.mu0 == pytest.approx(r.mu0, rel=1e-8)
    with pytest.raises(ParameterError, match="sigma"):
        fit_hstop(th, hs, "fractional", beta=BETA, d=D, sigma=0 * hs)
    with pytest.raises(ParameterError, match="number of data points"):
        fit_hstop(th[:3], hs[:3], "fractional", beta=BETA, d=D)
    with pytest.raises(ParameterError, match="h_stop"):
        fit_hstop(th, -hs, "fractional", beta=BETA, d=D)
    with pytest.raises(ParameterError, match="beta"):
        fit_hstop(th, hs, "fractional", beta=0.0, d=D)
