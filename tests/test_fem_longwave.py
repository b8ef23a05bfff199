"""The FEM flux over a frozen gentle bump against the depth-resolved long-wave expansion
(continuum.physics.longwave): the pressure term that depth averaging drops is there, to 0.5%.
(validation/longwave_flux.py runs the finer, longer version and Fr = 1, 2.)"""
import math
import sys
from pathlib import Path

import pytest
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
import longwave_flux as lf  # noqa: E402


@pytest.fixture(scope="module")
def rows():
    return lf.run([0.3], (False, True), 0.04, 48.0, 1.0, 6, MPI.COMM_WORLD, log=lambda s: None)[0]


def test_stokes_flux_is_the_expansion_with_its_pressure_term(rows):
    stokes = rows[0]
    assert not stokes["inertia"]
    assert stokes["nu_fem"] == pytest.approx(stokes["nu_theory"], rel=5e-3)
    # the hydrostatic (depth-averaged) reading is a third off
    assert stokes["rel_diff_without_pressure_term"] < -0.3
    # the O(A) part removed by the extrapolation is real: the two amplitudes differ
    assert stokes["nu_fem_amplitude"] / stokes["nu_fem_half_amplitude"] - 1 > 0.005


def test_inertial_flux_at_fr_03(rows):
    inert = rows[1]
    assert inert["inertia"] and inert["nu_fem"] == pytest.approx(inert["nu_theory"], rel=5e-3)
    # inertia (c_w = 0) raises ν by (a/m)(7/90)a²: 17% at Fr = 0.3
    assert inert["nu_fem"] / rows[0]["nu_fem"] - 1 == pytest.approx(
        inert["nu_theory"] / rows[0]["nu_theory"] - 1, rel=0.03)
    assert all(max(r["newton_iterations"]) < 20 for r in rows)


def test_two_ranks_give_the_serial_flux(rows, tmp_path):
    import json
    import os
    import shutil
    import subprocess
    mpirun = shutil.which("mpirun") or shutil.which("mpiexec")
    assert mpirun is not None, "mpirun is missing: scripts/setup installs openmpi-bin"
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1"}
    script = str(Path(__file__).resolve().parents[1] / "validation" / "longwave_flux.py")
    p = subprocess.run([mpirun, "-n", "2", sys.executable, script, "--nz", "6", "--dx", "1",
                        "--width", "48", "--froude", "0.3", "--out", str(tmp_path)],
                       env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stdout.count("Fr 0.3 Stokes") == 1                 # rank 0 prints, once
    mpi = json.loads((tmp_path / "summary.json").read_text())["cases"]
    for a, b in zip(rows, mpi):
        assert b["nu_fem"] == pytest.approx(a["nu_fem"], rel=1e-9)
