"""Steady uniform flow: the Bagnold profile satisfies μ(I) = tan θ, and its moments are exact."""
import math

import numpy as np
import pytest
from scipy import integrate

from continuum.errors import ParameterError
from continuum.physics import bagnold as b
from continuum.physics.rheology import SEED_FITS

TH = math.radians(27.0)
D, PHI = 2e-4, 0.6
R = SEED_FITS["fractional"]


def test_I_theta_solves_tan_theta():
    for law, r in SEED_FITS.items():
        lo, hi = r.theta_range_deg()
        for deg in np.linspace(lo + 0.1, min(hi, 40) - 0.1, 7):
            assert r.mu(b.inertial_number_theta(r, math.radians(deg))) == pytest.approx(math.tan(math.radians(deg)), rel=1e-13)


def test_profile_is_the_uniform_mu_of_I_solution():
    """Independent route: the shear rate of u(z) and the lithostatic pressure give μ(I) = tan θ."""
    h = 25 * D
    z = np.linspace(0, 0.99 * h, 20001)  # away from the surface, where γ̇ ~ (h - z)^{1/2}
    u = b.velocity_profile(z, h, TH, D, R, PHI)
    gamma = np.gradient(u, z, edge_order=2)
    P_over_rho_s = PHI * b.G * math.cos(TH) * (h - z)  # P/ρ_s
    I = gamma * D / np.sqrt(P_over_rho_s)
    assert np.max(np.abs(R.mu(I) - math.tan(TH))) < 1e-6
    # no slip: h^{3/2} - (h - 0)^{3/2}, zero up to the rounding of the power (which differs
    # between numpy's scalar and SIMD paths on some CPUs: -6e-17 m/s measured)
    assert abs(u[0]) <= 1e-14 * abs(u[-1])


def test_mean_surface_froude_consistency():
    h = 25 * D
    ubar_quad = integrate.quad(lambda z: b.velocity_profile(z, h, TH, D, R, PHI), 0, h, epsabs=0, epsrel=1e-13)[0] / h
    ubar = b.mean_velocity(h, TH, D, R, PHI)
    assert ubar == pytest.approx(ubar_quad, rel=1e-12)
    assert b.surface_velocity(h, TH, D, R, PHI) == pytest.approx(ubar * 5 / 3, rel=1e-14)
    fr = b.froude(h, TH, D, R, PHI)
    assert fr == pytest.approx(ubar / math.sqrt(b.G * h * math.cos(TH)), rel=1e-13)
    assert b.h_inf_for_froude(fr, TH, D, R, PHI) == pytest.approx(h, rel=1e-13)
    # Eq. defI gives back I_θ from the mean velocity (this is where sqrt(φ) must be in u(z))
    assert b.mean_inertial_number(ubar, h, TH, D, PHI) == pytest.approx(b.inertial_number_theta(R, TH), rel=1e-13)


def test_printed_champ_vitesse_lacks_sqrt_phi():
    """Eq. champ_vitesse as printed (no sqrt φ) is inconsistent with Eq. defI by exactly sqrt φ."""
    h = 25 * D
    I = b.inertial_number_theta(R, TH)
    u_printed_surface = math.sqrt(b.G * D) * (2 / 3) * I * math.sqrt(math.cos(TH)) * h**1.5 / D**1.5
    ubar_printed = 0.6 * u_printed_surface
    assert b.mean_inertial_number(ubar_printed, h, TH, D, PHI) / I == pytest.approx(1 / math.sqrt(PHI), rel=1e-13)


@pytest.mark.parametrize("name", ["plug", "bagnold", "poiseuille", "linear"])
def test_shape_factor_exact_values(name):
    s = np.linspace(0, 1, 4001)
    alpha = b.shape_factor(s, b.classical_profile(name, s))
    tol = 1e-9 if name == "bagnold" else 1e-13
    assert abs(alpha - b.EXACT_ALPHA[name]) < tol


def test_shape_factor_of_the_dimensional_bagnold_profile_and_its_rate():
    h = 25 * D
    errs = []
    ns = [16, 32, 64, 128]
    for n in ns:
        z = np.linspace(0, h, n + 1)
        errs.append(abs(b.shape_factor(z, b.velocity_profile(z, h, TH, D, R, PHI)) - 1.25))
    rate = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert 2.3 < rate < 2.7  # (h - z)^{3/2} at the surface limits Simpson's rule to order 2.5
    assert errs[-1] < 1e-5


def test_bad_input():
    with pytest.raises(ParameterError, match="h_inf"):
        b.froude(-1.0, TH, D, R, PHI)
    with pytest.raises(ParameterError, match="phi"):
        b.froude(1e-2, TH, D, R, 1.5)
    with pytest.raises(ParameterError, match="d = 0"):
        b.mean_velocity(1e-2, TH, 0.0, R, PHI)
    with pytest.raises(ParameterError, match="z"):
        b.velocity_profile([0, 2e-2], 1e-2, TH, D, R, PHI)


def test_shear_rate_regularisation_barely_changes_the_uniform_flow():
    """|γ̇|_ε = sqrt(γ̇² + ε²) (the FEM's form) changes ū by O(ε²): < 1e-6 at ε = 1e-3 for the
    Fr = 2 layer of the front cases (h/d = 42.75), < 1e-3 even at ε = 0.03."""
    r = SEED_FITS["fractional"]
    small = b.regularised_mean_velocity_ratio(r, TH, 1 / 42.75, 1e-3, n=800) - 1
    mid = b.regularised_mean_velocity_ratio(r, TH, 1 / 42.75, 1e-2, n=800) - 1
    assert 0 < small < 1e-6
    assert mid / small == pytest.approx(100, rel=0.05)  # quadratic in ε
    assert b.regularised_mean_velocity_ratio(r, TH, 1 / 42.75, 3e-2, n=800) - 1 < 1e-3
