"""Steady Bagnold flow with the FEM solver against the exact profile (serial; MPI in test_fem_mpi).

Reference: the exact Bagnold profile u(z) = (2/3) I_θ sqrt(φ g cos θ)(h^{3/2} - (h-z)^{3/2})/d
(continuum.physics.bagnold) and the lithostatic pressure. Numbers asserted: the issue's
bounds (profile error < 1e-3 at 16 cells, rate ≥ 1.8 over three meshes, α within 1e-3 of 5/4,
pressure to 1e-3, w and ∂u/∂x at round-off on quadrilaterals).
"""
import dataclasses
import math
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("dolfinx")
from continuum.cases import BagnoldCase  # noqa: E402
from continuum.errors import ParameterError, SolveError  # noqa: E402
from continuum.fem.layer import BagnoldLayer  # noqa: E402
from continuum.fem.solver import SolverOptions  # noqa: E402
from continuum.physics.rheology import SEED_FITS  # noqa: E402

pytestmark = pytest.mark.fem


@pytest.fixture(scope="module")
def layer16():
    lay = BagnoldLayer(BagnoldCase(nz=16))
    lay.solve_steady()
    return lay


def test_case1_profile_pressure_alpha_invariance(layer16):
    rep = layer16.reports[-1]
    assert rep["converged"] and rep["residuals"][-1] < 1e-11
    e = layer16.errors()
    assert e["profile_rel_L2"] < 1e-3
    assert e["profile_rel_L2"] > 1e-6            # a real discretisation error, not a copy
    assert abs(e["alpha"] - 1.25) < 1e-3
    assert e["pressure_rel_L2"] < 1e-3
    # exact x-invariance of the discrete solution on quadrilaterals (docs/numerics.md)
    for key in ("pressure_rel_L2", "w_rel_L2", "w_max_abs_over_surface_u", "dudx_rel_L2"):
        assert e[key] < 1e-11, key


def test_convergence_rate_three_meshes(layer16):
    errs, hs = [], []
    for nz in (4, 8):
        lay = BagnoldLayer(BagnoldCase(nz=nz))
        lay.solve_steady()
        errs.append(lay.errors()["profile_rel_L2"])
        hs.append(1.0 / nz)
    errs.append(layer16.errors()["profile_rel_L2"])
    hs.append(1.0 / 16)
    rate = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert rate >= 1.8
    assert rate < 2.3                            # P2 on a (1-z)^{3/2} profile: order 2


def test_regularisation_error_goes_to_discretisation_error(layer16):
    """Large ε = δ spoils the profile; as they go to 0 the error tends to the mesh's."""
    base = layer16.errors()["profile_rel_L2"]
    c = layer16.case
    errs = {}
    try:
        for eps in (1e-2, 1e-3, 1e-8):
            layer16.set_case(dataclasses.replace(c, eps_gamma=eps, delta_p=eps))
            layer16.solve_steady()
            errs[eps] = layer16.errors()["profile_rel_L2"]
    finally:
        layer16.set_case(c)
        layer16.solve_steady()
    assert errs[1e-2] > 10 * base
    assert errs[1e-2] > errs[1e-3] > errs[1e-8]
    assert errs[1e-8] == pytest.approx(base, rel=1e-6)


@pytest.mark.parametrize("law", ["fractional", "exponential", "linear"])
def test_theta_sweep_each_law(law):
    """Three slopes across the admissible range of each law (the seed's fits), nz = 8."""
    r = SEED_FITS[law]
    lo, hi = r.theta_range_deg()
    hi = min(hi, 60.0)
    lay = None
    for f in (0.15, 0.5, 0.85):
        case = BagnoldCase(theta_deg=lo + f * (hi - lo), rheology=law, mu0=r.mu0,
                           delta_mu=r.delta_mu if law != "linear" else 0.35, I0=r.I0, nz=8)
        if lay is None:
            lay = BagnoldLayer(case)
        else:
            lay.set_case(case)                   # constants only: no recompilation
        lay.solve_steady()
        e = lay.errors()
        assert e["profile_rel_L2"] < 1e-3, (law, case.theta_deg)
        assert abs(e["alpha"] - 1.25) < 1e-3
        assert e["w_rel_L2"] < 1e-11 and e["pressure_rel_L2"] < 1e-11


def test_triangles_converge():
    """P2–P1 on triangles: error < 1e-3 at nz = 16 (x-invariance only to discretisation)."""
    lay = BagnoldLayer(BagnoldCase(nz=16, cell="triangle"))
    lay.solve_steady()
    e = lay.errors()
    assert e["profile_rel_L2"] < 1e-3 and abs(e["alpha"] - 1.25) < 1e-3
    assert e["pressure_rel_L2"] < 1e-3 and 1e-12 < e["w_rel_L2"] < 1e-4


def test_non_convergence_reports_iterations_and_residuals(layer16):
    lay = BagnoldLayer(BagnoldCase(nz=4), options=SolverOptions(max_it=1))
    with pytest.raises(SolveError) as ei:
        lay.solve_steady()
    rep = ei.value.report
    assert rep["converged"] is False and rep["iterations"] == 1
    assert len(rep["residuals"]) == 2 and rep["residuals"][1] < rep["residuals"][0]
    assert "DIVERGED_MAX_IT" in str(ei.value) and "residuals" in str(ei.value)


@pytest.mark.parametrize("args, word", [
    (["--theta", "40"], "theta"), (["--nz", "0"], "nz"), (["--h", "-1"], "h"),
    (["--rheology", "plastic"], "rheology"), (["--phi", "1.5"], "phi"),
    (["--theta", "20", "--rheology", "linear"], "theta"), (["--bogus", "1"], "bogus")])
def test_bad_input_one_line_exit_2_before_compilation(args, word):
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "continuum", "bagnold", *args, "--out", "/nonexistent"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0]
    assert time.perf_counter() - t0 < 10        # nothing compiled


def test_case_rejects_unknown_parameter():
    with pytest.raises(ParameterError, match="unknown"):
        BagnoldCase.from_mapping({"theta_deg": 27.0, "viscosity": 1.0})
    with pytest.raises(ParameterError, match="delta_p"):
        BagnoldCase(delta_p=-1.0)
    assert math.isclose(BagnoldCase().I_theta, 0.38 * (math.tan(math.radians(27)) - 0.41)
                        / (0.35 - (math.tan(math.radians(27)) - 0.41)), rel_tol=1e-12)
