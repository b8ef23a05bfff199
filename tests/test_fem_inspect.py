"""Results folder and headless inspection: files, SI values against the exact flow, PNGs."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("dolfinx")
pv = pytest.importorskip("pyvista")
from continuum.cases import BagnoldCase  # noqa: E402
from continuum.cli import main  # noqa: E402
from continuum.io.inspect import field_ranges, load_fields  # noqa: E402
from continuum.io.results import read_profile  # noqa: E402

pytestmark = pytest.mark.fem


@pytest.fixture(scope="module")
def result_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("bagnold")
    assert main(["bagnold", "--nz", "8", "--out", str(out)]) == 0
    return out


def test_results_folder_contents(result_dir):
    for f in ("fields.xdmf", "fields.h5", "fields.pvd", "profile.csv", "summary.json"):
        assert (result_dir / f).is_file(), f
    s = json.loads((result_dir / "summary.json").read_text())
    assert s["converged"] is True and s["newton"]["iterations"] >= 1
    assert s["mesh"]["dofs"] == 2 * (65 * 17) + 33 * 9   # Q2 vector + Q1 on 32 x 8 cells
    assert s["errors"]["profile_rel_L2"] < 1e-3 and "solve" in s["wall_times"]
    prof = read_profile(result_dir / "profile.csv")
    c = BagnoldCase()
    assert prof["z"][0] == 0.0 and prof["z"][-1] == pytest.approx(c.h, rel=1e-14)
    np.testing.assert_allclose(prof["u_exact"], c.exact_velocity(prof["z"]), rtol=1e-12)
    assert np.max(np.abs(prof["u"] - prof["u_exact"])) < 2e-3 * prof["u_exact"].max()


def test_fields_in_SI_against_exact(result_dir):
    c = BagnoldCase()
    grid = load_fields(result_dir)
    rng = field_ranges(grid)
    assert set(rng) >= {"velocity", "pressure", "I", "eta", "gamma_dot"}
    assert grid.bounds[1] == pytest.approx(4 * c.h) and grid.bounds[3] == pytest.approx(c.h)
    assert rng["velocity"][2] == pytest.approx(float(c.exact_velocity(c.h)), rel=2e-3)
    p_bed = c.rho_b * c.g * math.cos(c.theta) * c.h
    assert rng["pressure"][2] == pytest.approx(p_bed, rel=1e-10)
    # I = I_theta in the interior (nodes below the surface)
    z = grid.points[:, 1]
    I = np.asarray(grid.point_data["I"])[(z > 0.05 * c.h) & (z < 0.7 * c.h)]
    np.testing.assert_allclose(I, c.I_theta, rtol=2e-2)


def test_inspect_command_headless(result_dir, tmp_path):
    p = subprocess.run([sys.executable, "-m", "continuum", "inspect", str(result_dir),
                        "--png-dir", str(tmp_path)], capture_output=True, text=True, timeout=120,
                       env={k: v for k, v in os.environ.items() if k != "DISPLAY"})
    assert p.returncode == 0, p.stderr
    for name in ("velocity", "pressure", "I", "eta", "gamma_dot"):
        assert any(line.split()[0] == name for line in p.stdout.splitlines()[1:] if line.strip())
    import matplotlib.image as mpimg
    for f in ("velocity.png", "pressure.png", "I.png"):
        img = mpimg.imread(tmp_path / f)
        assert img.shape[0] > 200 and img.shape[1] > 500
        assert np.std(img[..., :3]) > 0.05            # a picture, not a blank frame


def test_inspect_bad_folder(tmp_path):
    p = subprocess.run([sys.executable, "-m", "continuum", "inspect", str(tmp_path)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
