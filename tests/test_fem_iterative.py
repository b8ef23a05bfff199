"""The iterative linear solver (FGMRES + Schur field split) against MUMPS, serial and 2 ranks.

`SolverOptions(linear="iterative")`: BoomerAMG on the velocity block of the Newton Jacobian,
the PCD Schur approximation S⁻¹ ≈ -(M_{1/η}⁻¹ + M⁻¹ N L⁻¹) (`solver.SchurApproximation`),
ksp_rtol 1e-4 per Newton step (inexact Newton). Numbers asserted:

* the Newton iteration count and the residual at each Newton step are those of MUMPS (the
  steps differ by at most the linear tolerance, so each residual within 1e-4 relative of ||F||
  of the previous step, plus the final one below the same atol 1e-11);
* the profile equals the MUMPS one to 1e-8 of max|u| (both states satisfy ||F|| < 1e-11;
  the difference is that of two inexact-Newton end points, measured 1e-11 .. 1e-10 of max|u|);
  hence the exact-Bagnold error (a relative L2 norm, 3.9e-5 at nz = 16) is unchanged to 1e-8
  by the triangle inequality (measured 9e-12);
* the FGMRES iteration counts per Newton step are bounded, ≤ 150 at 64x16 (measured at most
  84 serial, 104 on 2 ranks; the broken set-up this replaces took > 500 or diverged), and on
  2 ranks the result equals the serial MUMPS one.
"""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("dolfinx")
from continuum.cases import BagnoldCase  # noqa: E402
from continuum.fem.layer import BagnoldLayer  # noqa: E402
from continuum.fem.solver import SolverOptions  # noqa: E402
from continuum.io.results import read_profile  # noqa: E402

pytestmark = pytest.mark.fem

MPIRUN = shutil.which("mpirun") or shutil.which("mpiexec")
ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
       "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1"}
Z = np.linspace(0.0, 1.0, 65)


def _solve(nz, **opts):
    lay = BagnoldLayer(BagnoldCase(nz=nz), options=SolverOptions(**opts))
    rep = lay.solve_steady()
    u, w, p = lay.profile(Z)
    return lay, rep, u


@pytest.fixture(scope="module")
def pair16():
    return _solve(16, linear="mumps"), _solve(16, linear="iterative")


def test_iterative_equals_mumps_serial(pair16):
    (lm, rm, um), (li, ri, ui) = pair16
    assert rm["converged"] and ri["converged"]
    assert ri["iterations"] == rm["iterations"] == 4
    # residual history: equal up to the linear tolerance (1e-4 of the previous residual)
    for k in range(1, len(rm["residuals"])):
        assert abs(ri["residuals"][k] - rm["residuals"][k]) <= \
            1e-4 * rm["residuals"][k - 1] + 1e-12, k
    assert ri["residuals"][-1] < 1e-11
    assert np.max(np.abs(ui - um)) <= 1e-8 * np.max(np.abs(um))
    em, ei = lm.errors(), li.errors()
    assert abs(ei["profile_rel_L2"] - em["profile_rel_L2"]) <= 1e-8
    assert 3e-5 < ei["profile_rel_L2"] < 5e-5          # 3.88e-5, docs/numerics.md
    for key in ("pressure_rel_L2", "w_rel_L2", "dudx_rel_L2"):   # x-invariance kept
        assert ei[key] < 1e-9, key


def test_krylov_iterations_bounded(pair16):
    _, (_, ri, _) = pair16
    its = ri["linear_iterations"][1:]
    assert len(its) == 4 and max(its) <= 150, its     # measured 35, 67, 78, 84 at 64x16


def test_mass_schur_and_exact_velocity_block():
    # exact velocity block (MUMPS) + PCD: the Newton right-hand sides are x-invariant, so one
    # FGMRES iteration solves each step (the Schur part is then not exercised: r_p = 0)
    _, r, _ = _solve(8, linear="iterative", velocity_pc="lu")
    assert r["iterations"] == 4 and r["linear_iterations"][1:] == [1, 1, 1, 1]
    # the mass-matrix-only Schur approximation converges too, with more iterations
    _, r2, u2 = _solve(8, linear="iterative", schur="mass")
    _, r3, u3 = _solve(8, linear="mumps")
    assert r2["iterations"] == r3["iterations"] == 4
    assert np.max(np.abs(u2 - u3)) <= 1e-8 * np.max(np.abs(u3))


def test_schur_operator_ordering():
    # Ŝ⁻¹ with exact inner solves ("mass" kind): M_{1/η} (-Ŝ⁻¹ x) = x in the Vp ordering,
    # checks the permutation between the split's vector and the pressure space
    from petsc4py import PETSc
    lay = BagnoldLayer(BagnoldCase(nz=4), options=SolverOptions(
        linear="iterative", schur="mass",
        extra={"schur_mass_pc_type": "lu", "schur_mass_pc_factor_mat_solver_type": "mumps"}))
    lay.initial_guess("poiseuille")
    sol = lay.solver
    sol._J(None, sol.x, sol.A, sol.P)
    S = sol.schur
    x, y = S.S.createVecs()
    rng = np.random.default_rng(1)
    x.setArray(rng.standard_normal(x.getLocalSize()))
    S.S.mult(x, y)
    yv, r = S.mats["mass_eta"].createVecs()
    yv.setArray(-y.getArray()[S.pos])
    S.mats["mass_eta"].mult(yv, r)
    assert np.allclose(r.getArray(), x.getArray()[S.pos], rtol=0, atol=1e-10)
    assert isinstance(S.S, PETSc.Mat)


@pytest.mark.mpi
@pytest.mark.skipif(MPIRUN is None, reason="no mpirun")
def test_iterative_two_ranks_equals_serial_mumps(tmp_path):
    args = ["-m", "continuum", "bagnold", "--nz", "16", "--theta", "27"]
    runs = {"serial": ([], "mumps"), "mpi": ([MPIRUN, "-n", "2"], "iterative")}
    for name, (prefix, linear) in runs.items():
        p = subprocess.run(prefix + [sys.executable] + args +
                           ["--linear", linear, "--out", str(tmp_path / name)],
                           env=ENV, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr[-2000:]
    a, b = read_profile(tmp_path / "serial/profile.csv"), read_profile(tmp_path / "mpi/profile.csv")
    assert np.max(np.abs(a["u"] - b["u"])) <= 1e-8 * np.max(np.abs(a["u"]))
    sa = json.loads((tmp_path / "serial/summary.json").read_text())
    sb = json.loads((tmp_path / "mpi/summary.json").read_text())
    assert sb["mesh"]["ranks"] == 2 and sb["converged"] and sb["solver"]["linear"] == "iterative"
    assert sb["newton"]["iterations"] == sa["newton"]["iterations"] == 4
    assert abs(sb["errors"]["profile_rel_L2"] - sa["errors"]["profile_rel_L2"]) <= 1e-8
    assert max(sb["newton"]["linear_iterations"][1:]) <= 150   # measured 36, 87, 76, 104
