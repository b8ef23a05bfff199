"""Front rheometry: an analytical front gives back the law it was made with."""
import math

import numpy as np
import pytest

from continuum.errors import ParameterError
from continuum.physics import bagnold as b
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import SEED_FITS
from continuum.physics.rheometry import front_rheometry

TH, D, PHI = math.radians(27.0), 2e-4, 0.6


def synthetic(law="fractional", alpha=1.25, fr=2.0, theta=TH, n=3000):
    r = SEED_FITS[law]
    h_inf = b.h_inf_for_froude(fr, theta, D, r, PHI)
    u0 = b.mean_velocity(h_inf, theta, D, r, PHI)
    f = FrontTheory(r, theta, alpha, fr)
    xi, h = f.dimensional(h_inf, 0.02, 0.98, n)
    return r, xi, h, h_inf, u0


@pytest.mark.parametrize("law,alpha,fr,theta", [("fractional", 1.25, 2.0, TH), ("fractional", 1.0, 1.0, TH),
                                                ("fractional", 4 / 3, 3.0, TH),
                                                ("exponential", 1.25, 1.5, math.radians(30))])
def test_recovers_own_law(law, alpha, fr, theta):
    r, xi, h, h_inf, u0 = synthetic(law, alpha, fr, theta)
    I, mu = front_rheometry(xi, h, theta=theta, h_inf=h_inf, u0=u0, d=D, phi=PHI, alpha=alpha)
    assert np.max(np.abs(mu - r.mu(I))) < 1e-6
    # I spans the front: from I_θ upstream to larger values near the tip
    assert I.min() == pytest.approx(b.inertial_number_theta(r, theta) * 0.98**-1.5, rel=1e-10)


def test_wrong_alpha_is_visible_and_local_alpha_accepted():
    r, xi, h, h_inf, u0 = synthetic()
    I, mu1 = front_rheometry(xi, h, theta=TH, h_inf=h_inf, u0=u0, d=D, alpha=1.0)
    assert np.max(np.abs(mu1 - r.mu(I))) > 0.05   # assuming a plug profile misreads the law
    I, mul = front_rheometry(xi, h, theta=TH, h_inf=h_inf, u0=u0, d=D, alpha=np.full(xi.size, 1.25))
    assert np.max(np.abs(mul - r.mu(I))) < 1e-6


def test_bad_input():
    r, xi, h, h_inf, u0 = synthetic(n=50)
    with pytest.raises(ParameterError, match="alpha"):
        front_rheometry(xi, h, theta=TH, h_inf=h_inf, u0=u0, d=D, alpha=0.5)
    with pytest.raises(ParameterError, match="h = "):
        front_rheometry(xi, -h, theta=TH, h_inf=h_inf, u0=u0, d=D)
    with pytest.raises(ParameterError, match="u0"):
        front_rheometry(xi, h, theta=TH, h_inf=h_inf, u0=0.0, d=D)
    with pytest.raises(ParameterError, match="xi"):
        front_rheometry(np.r_[xi[:10], xi[:10]], np.r_[h[:10], h[:10]], theta=TH, h_inf=h_inf, u0=u0, d=D)
