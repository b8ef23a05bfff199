"""The command line: help everywhere, the CSV/JSON contracts, and one-line errors with exit 2."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from continuum.cli import COMMANDS
from continuum.io.tables import read_columns, write_columns
from continuum.physics import bagnold as b
from continuum.physics.calibration import h_stop
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import SEED_FITS


def cli(*args):
    return subprocess.run([sys.executable, "-m", "continuum", *args], capture_output=True, text=True)


def test_help_for_every_subcommand():
    r = cli("--help")
    assert r.returncode == 0
    for name in COMMANDS:
        assert name in r.stdout
        h = cli(name, "--help")
        assert h.returncode == 0 and "usage: continuum " + name in h.stdout


def test_front_csv_contract(tmp_path):
    out = tmp_path / "f.csv"
    r = cli("front", "--theta", "27", "--mu0", "0.41", "--dmu", "0.35", "--alpha", "1.25", "--froude", "2",
            "--csv", str(out), "--plot", str(tmp_path / "f.png"))
    assert r.returncode == 0, r.stderr
    data = read_columns(str(out), ["X", "H"])
    assert data["H"].min() == pytest.approx(0.01) and data["H"].max() == pytest.approx(0.99)
    f = FrontTheory(SEED_FITS["fractional"], math.radians(27), 1.25, 2.0)
    assert np.allclose(data["X"], f.X(data["H"]), atol=1e-13)
    assert (tmp_path / "f.png").stat().st_size > 10_000
    info = json.loads(r.stdout)
    assert info["normalisation"].startswith("inflection") and info["froude"] == 2.0


def test_front_from_depth_gives_froude_and_dimensional_columns(tmp_path):
    out = tmp_path / "f.csv"
    r = cli("front", "--theta", "27", "--alpha", "1", "--h-inf", "8e-3", "--d", "2e-4", "--I0", "0.38",
            "--csv", str(out))
    assert r.returncode == 0, r.stderr
    fr = b.froude(8e-3, math.radians(27), 2e-4, SEED_FITS["fractional"], 0.6)
    assert json.loads(r.stdout)["froude"] == pytest.approx(fr, rel=1e-14)
    data = read_columns(str(out), ["X", "H", "xi", "h"])
    assert data["H"][0] == 0.0 and data["X"][0] == 0.0  # α = 1: from the tip
    assert np.allclose(data["h"], 8e-3 * data["H"], rtol=1e-15)


def test_rheometry_roundtrip(tmp_path):
    r0 = SEED_FITS["fractional"]
    th = math.radians(27)
    h_inf = b.h_inf_for_froude(2.0, th, 2e-4, r0, 0.6)
    u0 = b.mean_velocity(h_inf, th, 2e-4, r0, 0.6)
    xi, h = FrontTheory(r0, th, 1.25, 2.0).dimensional(h_inf, 0.02, 0.98, 3000)
    write_columns(str(tmp_path / "p.csv"), {"xi": xi, "h": h})
    r = cli("rheometry", str(tmp_path / "p.csv"), "--theta", "27", "--h-inf", repr(h_inf), "--u0", repr(u0),
            "--d", "2e-4", "--alpha", "1.25", "--out", str(tmp_path / "mu.csv"))
    assert r.returncode == 0, r.stderr
    d = read_columns(str(tmp_path / "mu.csv"), ["I", "mu"])
    assert np.max(np.abs(d["mu"] - r0.mu(d["I"]))) < 1e-6


def test_calibrate_roundtrip(tmp_path):
    r0 = SEED_FITS["fractional"]
    th = np.linspace(23.0, 31.0, 10)
    write_columns(str(tmp_path / "hs.csv"), {"theta": th, "h_stop": h_stop(np.radians(th), r0, beta=0.136, d=2e-4)})
    r = cli("calibrate", str(tmp_path / "hs.csv"), "--beta", "0.136", "--d", "2e-4", "--law", "fractional",
            "--json", str(tmp_path / "c.json"), "--plot", str(tmp_path / "c.png"))
    assert r.returncode == 0, r.stderr
    p = json.loads((tmp_path / "c.json").read_text())["fits"]["fractional"]["params"]
    assert p["mu0"] == pytest.approx(0.41, rel=1e-7) and p["I0"] == pytest.approx(0.38, rel=1e-7)
    assert p["delta_mu"] == pytest.approx(0.35, rel=1e-7)


@pytest.mark.parametrize("args,needle", [
    (["front", "--theta", "20", "--froude", "1"], "theta = 20: valid range is (22.29°, 37.23°)"),
    (["front", "--theta", "38", "--froude", "1"], "theta = 38"),
    (["front", "--theta", "27", "--froude", "-1"], "froude = -1"),
    (["front", "--theta", "27", "--froude", "1", "--alpha", "0.9"], "alpha = 0.9: valid range is [1, inf)"),
    (["front", "--theta", "27", "--froude", "1", "--I0", "-2"], "I0 = -2"),
    (["front", "--theta", "27", "--h-inf=-1e-3", "--d", "2e-4", "--I0", "0.38"], "h_inf = -0.001"),
    (["front", "--theta", "27", "--h-inf", "1e-2", "--d", "0", "--I0", "0.38"], "d = 0"),
    (["front", "--theta", "27", "--froude", "1", "--rheology", "exponential"], "I0 = missing"),
    (["front", "--theta", "27"], "--froude = missing"),
    (["front", "--theta", "abc", "--froude", "1"], "invalid float value"),
    (["calibrate", "nonexistent.csv", "--beta", "0.1"], "no such file"),
])
def test_bad_input_one_line_exit_2(args, needle):
    r = cli(*args)
    assert r.returncode == 2
    assert needle in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) <= 3  # argparse adds usage


def test_malformed_csv(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("theta,h_stop\n25,abc\n")
    r = cli("calibrate", str(bad), "--beta", "0.1", "--d", "2e-4")
    assert r.returncode == 2 and "not numeric" in r.stderr and "Traceback" not in r.stderr
    bad.write_text("xi,hh\n0,1\n")
    r = cli("rheometry", str(bad), "--theta", "27", "--h-inf", "1e-2", "--u0", "0.1", "--d", "2e-4")
    assert r.returncode == 2 and "missing column(s) h" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("extra,needle", [
    (["--theta", "20"], "theta = 20: valid range is (22.29°, 37.23°)"),
    (["--h-inf=-0.01"], "h_inf = -0.01"),
    (["--d", "0.0"], "d = 0"),
    (["--resume", "/nonexistent/run"], "resume = /nonexistent/run: valid range is a directory with checkpoint.json"),
])
def test_simulate_bad_input_before_any_compilation(tmp_path, extra, needle):
    case = tmp_path / "c.toml"
    case.write_text("[front]\nfroude = 2.0\n")
    r = cli("simulate", str(case), "--out", str(tmp_path / "o"), *extra)
    assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "o").exists()  # nothing ran


@pytest.mark.parametrize("table", ["[front]\nfroude = 2.0\n",
                                   "[front]\nfroude = 2.0\n[twophase]\nt_end = 0.1\n"],
                         ids=["moving_layer", "twophase"])
@pytest.mark.parametrize("extra,needle", [
    (["--mu0=-0.1"], "mu0 = -0.1: valid range is [0, inf)"),
    (["--dmu=-0.2"], "delta_mu = -0.2: valid range is (0, inf)"),
    (["--I0", "0"], "I0 = 0: valid range is (0, inf)"),
    (["--phi", "1.5"], "phi = 1.5: valid range is (0, 1)"),
    # a valid μ0 that leaves the case's θ = 27° without a steady flow: the flag reached the law
    (["--mu0", "0.6"], "theta = 27: valid range is (30.96°, 43.53°)"),
])
def test_simulate_physics_flags_reach_both_drivers_before_any_compilation(tmp_path, table, extra, needle):
    case = tmp_path / "c.toml"
    case.write_text(table)
    r = cli("simulate", str(case), "--out", str(tmp_path / "o"), *extra)
    lines = [ln for ln in r.stderr.strip().splitlines() if "error" in ln]
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert not (tmp_path / "o").exists()


def test_simulate_physics_flags_set_the_twophase_runs_physics():
    # the two-phase driver's physics from a case table and every physics flag: the FrontCase
    # built directly from the same values (h_inf from Fr at that law and θ)
    import argparse
    from continuum.commands.simulate import twophase_argv
    from continuum.fem.twophase_run import build_parser, make_case
    from continuum.front_case import FrontCase
    flags = {"theta": 28.0, "mu0": 0.40, "dmu": 0.36, "I0": 0.37, "phi": 0.59, "d": 3e-4, "h_inf": None}
    args = argparse.Namespace(resume=None, out="o", **flags)
    a = build_parser().parse_args(twophase_argv(args, {"front": {"froude": 1.5}, "twophase": {"t_end": 1.0}}))
    got = make_case(a)
    ref = FrontCase(theta_deg=28.0, mu0=0.40, delta_mu=0.36, I0=0.37, phi=0.59, d=3e-4, froude=1.5)
    for k in ("theta_deg", "mu0", "delta_mu", "I0", "phi", "d"):
        assert getattr(got, k) == getattr(ref, k), k
    assert got.h == pytest.approx(ref.h, rel=1e-12) and got.froude_number == pytest.approx(1.5, rel=1e-9)
    # --h-inf instead of Fr: the depth is the flag's, Fr follows from it
    args.h_inf = 2.0 * ref.h
    got = make_case(build_parser().parse_args(twophase_argv(args, {"front": {"froude": 1.5}, "twophase": {}})))
    assert got.h == pytest.approx(2.0 * ref.h, rel=1e-12)
    assert got.froude_number == pytest.approx(3.0, rel=1e-9)      # Bagnold: ū ∝ h^(3/2), Fr ∝ h


@pytest.mark.parametrize("line,needle", [
    ("dt_max = 0.0", "dt_max = 0: valid range is (0, inf)"),
    ("t_end = -1.0", "t_end = -1: valid range is (0, inf)"),
    ("max_speed = 0.0", "max_speed = 0: valid range is (0, inf)"),
    ('snap = "1,x"', "snap = x: valid range is comma-separated times >= 0"),
    ("checkpoint_every = -2", "checkpoint_every = -2: valid range is [0, inf) steps"),
    ("lag = 0", "lag = 0: valid range is [1, inf) Newton iterations"),
    ("newton_rtol = 2.0", "newton_rtol = 2: valid range is (0, 1)"),
])
def test_simulate_twophase_march_arguments_checked_before_any_compilation(tmp_path, line, needle):
    # the march's own arguments: a zero step would never end, a non-positive burst guard would
    # stop at the first step; each is refused in one line before the output folder is made
    case = tmp_path / "c.toml"
    case.write_text(f"[front]\nfroude = 2.0\n[twophase]\n{line}\n")
    r = cli("simulate", str(case), "--out", str(tmp_path / "o"))
    lines = [ln for ln in r.stderr.strip().splitlines() if "error" in ln]
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert not (tmp_path / "o").exists()


def test_simulate_case_file_errors(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text("[front]\nfroude = 2.0\nh_film_over_d = 40.0\n")
    r = cli("simulate", str(case), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "h_film_over_d = 40" in r.stderr
    case.write_text("[front]\nfroud = 2.0\n")
    r = cli("simulate", str(case), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "froud" in r.stderr
    case.write_text("[front\n")
    r = cli("simulate", str(case), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "not valid TOML" in r.stderr


def test_every_twophase_case_file_is_a_valid_run():
    # each case file with a [twophase] table becomes the driver's command line, which parses
    # and gives valid settings and physics (no compilation): a case file that names an option
    # the driver no longer has, or a bad value, fails here and not after a long set-up
    import argparse
    import glob
    import os
    from continuum.commands.simulate import twophase_argv
    from continuum.fem.twophase_run import (INFLOW_H_MIN, build_parser, make_case, settings_from_args,
                                            theory_H_at_inflow)
    from continuum.front_case import PHYSICS_FLAGS, read_case_file
    args = argparse.Namespace(resume=None, out="o", **{f: None for f in PHYSICS_FLAGS})
    seen = {}
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for path in sorted(glob.glob(os.path.join(repo, "validation", "cases", "*.toml"))):
        table = read_case_file(path)
        if "twophase" not in table:
            continue
        a = build_parser().parse_args(twophase_argv(args, table))
        settings_from_args(a)
        # each domain holds the seed's α = 5/4 front's tail to H = 0.99 (0.9937 at Fr 0.5, 0.9964
        # at Fr 2, 0.9965 at Fr 3): none of the runs starts with the short-domain warning
        assert theory_H_at_inflow(make_case(a), a.length_up) >= INFLOW_H_MIN, path
        seen[os.path.basename(path)] = a
    assert "front_fr05_refined.toml" in seen and "front_fr05_stationary.toml" in seen
    st, ref = seen["front_fr05_stationary.toml"], seen["front_fr05_refined.toml"]
    # the stationary front is the refined one with the interface's width at 0.4 cell and, as
    # Fig. data_rescaled's model since the twenty-fourth session, the mist and droplets returned
    # on the nose (at Fr 0.5 a change of round-off: docs/front.md)
    mist = {"mist_return": True, "mist_droplets": True, "mist_reach": 1.0}
    diff = {k for k in vars(st) if getattr(st, k) != getattr(ref, k)}
    assert diff == {"cls_eps", *mist} and st.cls_eps == 0.4 and ref.cls_eps == 0.5
    # Fig. data_rescaled's runs: one contact model and one interface at every Fr (the steady
    # Fr 0.5 front's), the rest (the domain, the refined window where the contact point is,
    # the light fluid's viscosity, the shear-rate regularisation) chosen per Fr
    model = ("interface", "cls_eps", "slip_friction", "slip_zone", "air_escape", "pressure", "rho_air",
             "inflow_psi", "nz", "dx", "dx_window", "bed_growth", "bed_refine", "dt_max", "contact_slip",
             *mist)
    runs = ("front_fr05_stationary.toml", "front_fr1_twophase.toml", "front_fr2_coulomb.toml",
            "front_fr3_coulomb.toml")
    assert [seen[r].froude for r in runs] == [0.5, 1.0, 2.0, 3.0]
    assert {k: getattr(st, k) for k in mist} == mist
    for r in runs[1:]:
        assert {k: getattr(seen[r], k) for k in model} == {k: getattr(st, k) for k in model}, r
    # the main job's case is Fig. data_rescaled's Fr 2 run on a mesh with fewer columns (upstream
    # cells of 1.5 h∞, the contact point's window over ξ = 8-14 only) with a longer step, from the
    # cut α = 5/4 front, to t = 30: nothing else differs
    main, fr2 = seen["front_fr2_main.toml"], seen["front_fr2_coulomb.toml"]
    diff = {k for k in vars(main) if getattr(main, k) != getattr(fr2, k)}
    assert diff == {"dx_max", "refine_window", "dt_max", "t_end", "snap", "initial_alpha", "initial_cut"}
    assert (main.dx_max, tuple(main.refine_window), main.dt_max, main.t_end) == (1.5, (8.0, 14.0), 0.1, 25.0)
    assert main.dx_window == fr2.dx_window == 0.0625
    assert (main.initial_alpha, main.initial_cut) == (1.25, 0.15) and fr2.initial_alpha == 1.0


def test_a_case_file_cannot_name_another_mode_of_the_driver():
    from continuum.commands.simulate import twophase_argv
    from continuum.errors import ParameterError
    import argparse
    args = argparse.Namespace(resume=None, out="o")
    for k in ("settling", "crossing", "average"):
        with pytest.raises(ParameterError, match=rf"\[twophase\] {k}"):
            twophase_argv(args, {"twophase": {k: "x"}})
