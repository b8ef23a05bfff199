"""The conservative interface alone under a frozen exact flow (`continuum.fem.frozen_flow`): the
exact interface, a capsule's boundary, is a steady streamline, so the scheme's stationary contour
and what crosses it are the scheme's own (docs/front.md, "The contour's crossing on an exact
streamline"). The resolution study is `validation/interface_frozen_flow.py`."""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("dolfinx")
from continuum.errors import ParameterError  # noqa: E402
from continuum.fem.frozen_flow import FrozenCapsule, FrozenPacket, FrozenWedge, run, run_packet, run_wedge  # noqa: E402
from continuum.physics.twophase import windowed_normal_flux  # noqa: E402

pytestmark = pytest.mark.fem
MPIRUN = shutil.which("mpirun") or shutil.which("mpiexec")
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# a short domain: the same stationary contour as the validation's (0.2205 c pointwise, 3.68e-3
# c binned at nz 10, measured on both), in 26 time units (the upstream-to-outflow transit ~20)
SHORT = dict(nz=10, t_end=26.0, length_up=3.0, length_down=3.0, x2=1.0)


@pytest.fixture(scope="module")
def serial():
    return run(FrozenCapsule(**SHORT))


def test_the_contour_settles_on_the_frozen_flow_and_keeps_the_grains(serial):
    r = serial
    assert r["contour_speed"] < 1e-4                      # stationary (7e-6 c measured)
    assert abs(r["volume_defect"]) < 1e-12                # the boundary fluxes' bookkeeping, exact
    assert r["offset_max"] < 0.05                         # on a streamline near the exact one


def test_the_stationary_contour_is_crossed_at_the_capsules_end_only(serial):
    # the exact flow crosses no contour parallel to it: on the flat top, 2 h∞ (5 R) from the
    # end and away from the inflow, the bins are < 1e-4 c (1.5e-5 measured; 1e-4 at 1.5 h∞). At the end (radius R = 4 rows) the flow enters the
    # grains as the turn begins and leaves them round it, ~3.7e-3 c over a 1 h∞ bin, with the
    # contour at rest: held by the compression. The 1e-3 is under that floor at nz 10.
    r, p = serial, FrozenCapsule(**SHORT)
    P = r["profile"]
    flat = (P[:, 1] > p.zc) & (P[:, 0] > -p.length_up + p.inflow_skip) & (P[:, 0] < p.x2 - 2.0)
    assert flat.sum() > 5
    b = windowed_normal_flux(P[flat, 0], P[flat, 2], P[flat, 3], 1.0)
    assert b["max"] < 1e-4
    assert abs(r["binned_xi"] - (p.x2 + 0.5)) <= 0.75 and 3e-3 < r["binned_max"] < 4.5e-3
    assert abs(r["un_xi"] - p.x2) <= p.R + 0.01 and 0.15 < r["un_max"] < 0.3
    assert r["binned_max"] <= r["un_max"]


SCRIPT = """
import json
from mpi4py import MPI
from continuum.fem.frozen_flow import FrozenCapsule, run
r = run(FrozenCapsule(**json.loads('{args}')))
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({{k: r[k] for k in ("un_max", "binned_max", "offset_mean", "volume_defect",
                                        "contour_speed")}}))
"""


@pytest.mark.skipif(MPIRUN is None, reason="needs mpirun")
def test_two_ranks_give_the_serial_contour(serial):
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1",
           "PYTHONPATH": os.pathsep.join([REPO, os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run([MPIRUN, "-n", "2", sys.executable, "-c", SCRIPT.format(args=json.dumps(SHORT))],
                         env=env, capture_output=True, text=True, timeout=600, check=True)
    # (PETSc on Debian 13 prints its unused-options warning at exit, after the result)
    r2 = json.loads([ln for ln in out.stdout.splitlines() if ln.startswith("{")][-1])
    for k in ("un_max", "binned_max", "offset_mean"):
        assert r2[k] == pytest.approx(serial[k], rel=1e-8)
    assert abs(r2["volume_defect"]) < 1e-12


@pytest.mark.parametrize("kw, name", [({"nz": 3}, "nz"), ({"zc": 0.5}, "zc"), ({"x2": 3.5}, "x2"),
                                      ({"dt": 50.0}, "dt"), ({"R": -0.1}, "R")])
def test_bad_parameters_are_refused_by_name(kw, name):
    with pytest.raises(ParameterError) as e:
        FrozenCapsule(**{**SHORT, **kw})
    assert name in str(e.value)


def test_the_diffuse_contact_point_creeps_ahead_of_the_flows_stagnation_point_at_first_order():
    # the exact contact point stands still (a stagnation point of the frozen flow); the scheme's
    # moves ahead by itself: 0.14 c at nz 10, 0.07 c at nz 20 (measured; docs/front.md). On a
    # front the flow must cross the contour there to hold it, as the contact zone's 0.1 c does
    v = [run_wedge(FrozenWedge(nz=nz, t_end=8.0)) for nz in (10, 20)]
    assert 0.1 < v[0]["contact_speed"] < 0.2 and 0.04 < v[1]["contact_speed"] < 0.1
    # first order in the cell: halving it halves the creep (measured 0.1357 / 0.0693 = 1.959)
    assert v[0]["contact_speed"] / v[1]["contact_speed"] == pytest.approx(2.0, rel=0.05)
    assert all(abs(r["volume_defect"]) < 1e-12 for r in v)
    # the speed is set by ε in h∞, not by the cells: nz 10 with ε a quarter cell (the ε of nz 20's
    # half cell) creeps as nz 20 does (0.072 against 0.073 c, sixteenth session)
    half = run_wedge(FrozenWedge(nz=10, t_end=8.0, cls_eps=0.25))
    assert half["contact_speed"] == pytest.approx(v[1]["contact_speed"], rel=0.15)
    with pytest.raises(ParameterError, match="cls_eps_abs"):
        FrozenWedge(cls_eps_abs=0.0)


def test_interface_step_is_the_conservative_interfaces_only():
    from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
    from continuum.front_case import FrontCase
    tp = TwoPhaseFront(FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3),
                       TwoPhaseSettings(length_down=1.0, dx_front=0.5, nz=4, bed_refine=1), layer=True)
    with pytest.raises(ParameterError, match="interface"):
        tp.interface_step(0.05)


def test_the_flat_surfaces_contour_moves_1_23_times_as_far_as_its_grain_volume():
    """The travelling packet (`FrozenPacket`, the forced-wave check's Fr 1 body, ω = 1.2, cells
    0.5 × 0.1, a = 0.002): the ψ = 1/2 contour of ψ's Q1 interpolant, which the flow's H(φ)
    follows, moves 1.232 times as far as ψ's column volume (the same 1.232-1.235 at dx 0.5,
    0.25, 0.125 and k 1.15-2.69, measured), because the surface lies on a row of nodes, where
    linear interpolation across a profile half a row wide overshoots (1.31 for a sampled
    logistic, `physics.twophase.contour_gain`). The logit contour undershoots (0.918); their
    blend with β = 0.68 (`TwoPhaseSettings.contour = "blend"`) moves as the grains do. The
    transport itself keeps the packet: ψ's column volume is the exact surface's to 6% here (over
    t = 0-10 it oscillates within 4% in amplitude and 0.06 rad in phase, with no trend;
    docs/layer_stability.md §12)."""
    lin = run_packet(FrozenPacket(t_end=1.0), every=0.25)
    logit = run_packet(FrozenPacket(t_end=1.0, contour="logit"), every=0.25)
    blend = run_packet(FrozenPacket(t_end=1.0, contour="blend"), every=0.25)
    assert 1.22 < lin["gain"] < 1.25
    assert 0.9 < logit["gain"] < 0.94
    # the blend 0.32 × 4(ψ - 1/2) + 0.68 ln(ψ/(1 - ψ)), from the two gains (1/G linear in β):
    # 1.0005 measured
    assert abs(blend["gain"] - 1.0) < 5e-3
    # mid-row (the layer 1.05 deep) the linear contour undershoots (0.888) and the blend holds
    # (0.9976): measured at offsets 0, 1/4, 1/2, 3/4 of a row, 1.0005 / 1.0013 / 0.9976 / 1.0013
    mid_lin = run_packet(FrozenPacket(t_end=1.0, depth=1.05), every=0.25)
    mid_blend = run_packet(FrozenPacket(t_end=1.0, depth=1.05, contour="blend"), every=0.25)
    assert 0.87 < mid_lin["gain"] < 0.9 and abs(mid_blend["gain"] - 1.0) < 5e-3
    for r in (lin, logit, blend):
        assert 0.94 < abs(r["R_psi_end"]) < 1.0 and abs(np.angle(r["R_psi_end"])) < 0.03
        assert abs(r["volume_defect"]) < 1e-12
    # the flow sees the contour: H(φ)'s column depth and the contour's points agree
    assert abs(lin["R_flow_end"] - lin["R_end"]) < 2e-3
    with pytest.raises(ParameterError, match="contour"):
        run_packet(FrozenPacket(t_end=0.1, contour="cubic"))
    with pytest.raises(ParameterError, match="contour_blend"):
        run_packet(FrozenPacket(t_end=0.1, contour="blend", contour_blend=2.0))
    with pytest.raises(ParameterError, match="x0"):
        FrozenPacket(x0=0.0)
    with pytest.raises(ParameterError, match="amplitude"):
        FrozenPacket(amplitude=0.3)
    with pytest.raises(ParameterError, match="depth"):
        FrozenPacket(depth=1.2)


def test_interface_packet_script_writes_the_gain_and_the_theory_with_it(tmp_path):
    """validation/interface_packet.py on one short case: its files, the gain, and the theory's k
    with that gain against the FEM's forced k; bad input: one line, exit 2."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("interface_packet", os.path.join(REPO, "validation", "interface_packet.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "ip"
    assert mod.main(["--cases", "0.5:1.2", "--t-end", "0.5", "--out", str(out)]) == 0
    for f in ("packet.csv", "history.csv", "interface_packet.png", "summary.json"):
        assert (out / f).exists()
    s = json.load(open(out / "summary.json"))
    assert 1.22 < s["gain_median"] < 1.25 and s["rows"][0]["contour"] == "linear"
    t = s["theory"]["2"]
    assert t["fem_vs_theory"][0] < -0.07 and abs(t["fem_vs_theory_gain"][0]) < 0.02
    assert abs(t["fem_vs_theory_gain"][1]) < 0.06 < abs(t["fem_vs_theory"][1])
    for bad, name in ((["--cases", "0.5"], "cases"), (["--contour", "cubic"], "contour"),
                      (["--cases", "0.5:-1"], "omega")):
        r = subprocess.run([sys.executable, os.path.join(REPO, "validation", "interface_packet.py"), *bad,
                            "--out", str(tmp_path / "bad")], capture_output=True, text=True)
        assert r.returncode == 2 and name in r.stderr and "Traceback" not in r.stderr
