"""The front case: derived numbers and the checks made before any compilation."""
import math

import pytest

from continuum.errors import ParameterError
from continuum.front_case import FrontCase, load_case
from continuum.physics import bagnold as b
from continuum.physics import travelling as t


def test_derived_numbers():
    c = FrontCase(froude=2.0)
    assert c.froude_number == pytest.approx(2.0, rel=1e-13)
    assert c.h / c.d == pytest.approx(42.7504, rel=1e-5)
    r = c.h_film / c.h
    assert c.c / c.u_mean == pytest.approx((1 - r**2.5) / (1 - r), rel=1e-12)
    # the upstream domain holds the depth-averaged relaxation to 1% (α = 5/4), with 20% margin
    assert c.length_up >= t.relaxation_length(c.theory(1.25), 1e-2)
    assert c.scales["velocity"] == pytest.approx(math.sqrt(b.G * c.h))


@pytest.mark.parametrize("kw,name", [
    (dict(theta_deg=20.0), "theta"),
    (dict(h_film_over_d=30.0), "h_film_over_d"),          # film thicker than half the flow
    (dict(length_up=10.0), "length_up"),                   # shorter than the relaxation length
    (dict(dx_front=20.0, dx_max=20.0), "dx_front"),        # front not resolved
    # the film's toe (1.91 h_inf from 10% to 1% above a 2 d film at Fr 0.3) on fewer than 2 cells
    (dict(froude=0.3, dx_front=1.0, dx_max=4.0), "dx_front"),
    (dict(froude=-1.0), "froude"),
    (dict(d=0.0), "d"),
    (dict(nz=1), "nz"),
    (dict(initial_alpha=0.5), "initial_alpha"),
])
def test_bad_cases_rejected_before_compilation(kw, name):
    with pytest.raises(ParameterError) as e:
        FrontCase(**kw)
    assert e.value.name == name and "valid range" in str(e.value)


def test_the_films_toe_is_resolved_by_two_cells_or_more():
    # Fr 0.3 over a 2 d film: the toe spans 1.91 h_inf, so dx 0.95 is valid and 1.0 is not
    c = FrontCase(froude=0.3, dx_front=0.95, dx_max=4.0)
    assert c.film_theory() is not None
    with pytest.raises(ParameterError, match=r"dx_front = 1.*\(0, 0.95[0-9]*\] h_inf.*film's toe"):
        FrontCase(froude=0.3, dx_front=1.0, dx_max=4.0)
    # over a supercritical film (Fr 2) there is no film wave and no toe to resolve
    assert FrontCase(froude=2.0, dx_front=1.0, dx_max=4.0).film_theory() is None


def test_case_file_unknown_key(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[front]\nfroude = 1.0\nnot_a_key = 3\n")
    with pytest.raises(ParameterError, match="not_a_key"):
        load_case(str(p))
    p.write_text("[front]\nfroude = 1.0\n")
    assert load_case(str(p), theta_deg=28.0).theta_deg == 28.0
