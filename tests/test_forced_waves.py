"""validation/forced_waves.py's analysis: the demodulation and the spatial fit recover a known
complex k from synthetic h(ξ, t); a synthetic run built from the theory's own k reads back as
the theory (units: the FEM's sqrt(g h∞) against the linear problem's g cos θ = 1); bad input is
one line."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "validation"))
import forced_waves as F  # noqa: E402


def _field(t, xi, waves):
    """h = 1 + drift + Σ a e^{-k_i (ξ - ξ0)} cos(k_r (ξ - ξ0) - ω t + φ_j)."""
    T, X = np.meshgrid(t, xi, indexing="ij")
    h = 1.0 + 1e-4 * (T - t[0]) / (t[-1] - t[0])
    for j, (a, w, k) in enumerate(waves):
        h = h + a * np.exp(-k.imag * (X - xi[0])) * np.cos(k.real * (X - xi[0]) - w * T + 0.3 * j)
    return h


def test_demodulation_and_fit_recover_a_known_k():
    t = np.arange(0.0, 40.0, 0.5)
    xi = np.arange(-90.0, -10.0, 0.5)
    waves = [(0.01, 1.0, 0.96 + 0.044j), (0.01, 2.0, 1.96 + 0.26j)]
    rng = np.random.default_rng(1)
    h = _field(t, xi, waves) + 1e-7 * rng.standard_normal((len(t), len(xi)))
    Z, noise = F.demodulate(t, h, [w for _, w, _ in waves])
    assert np.all(noise < 2e-7)          # the model holds: only the noise is left
    for j, (_, _, k) in enumerate(waves):
        f = F.fit_k(xi, Z[:, j], noise, -87.0, -12.0)
        assert f["k"][0] == pytest.approx(k.real, abs=1e-4)
        assert f["k"][1] == pytest.approx(k.imag, abs=1e-4)
    # the fast-decaying wave's range ends where it sinks into the noise (30 times it)
    f2 = F.fit_k(xi, Z[:, 1], noise, -87.0, -12.0)
    assert f2["xi_range"][1] < -40.0
    assert np.abs(Z[:, 1])[np.searchsorted(xi, f2["xi_range"][1])] > 30 * 1e-7


def test_analysis_of_a_synthetic_run_reads_back_the_theory(tmp_path):
    # a run's checkpoint.json whose snapshots hold the theory's spatial modes (Fig.
    # data_rescaled's Fr 1 settings, the forcing added): the fit gives the theory's k
    src = json.load(open(os.path.join(REPO, "validation", "checkpoints", "fr1_reach", "checkpoint.json")))
    settings = {**src["settings"], "inflow_wave": "0.01:1,0.01:2"}
    from continuum.fem.twophase_run import args_of_checkpoint, make_case
    from continuum.physics import bagnold
    (tmp_path / "checkpoint.json").write_text(json.dumps({"settings": settings, "loop": {"profiles": []}}))
    case = make_case(args_of_checkpoint(str(tmp_path)))
    c = bagnold.mean_velocity(1.0, case.theta, case.d / case.h, case.rheo, case.phi, g=1.0)
    assert c == pytest.approx(math.sqrt(math.cos(case.theta)), rel=1e-9)      # Fr = 1
    th = F.theory(case.froude_number, case.theta, case.rheo, c, [1.0, 2.0])
    # the theory's numbers at Fr 1 (docs/front.md): decay lengths 22.6 and 3.9 h∞
    assert 1 / th[0]["k"][1] == pytest.approx(22.6, abs=0.1)
    assert 1 / th[1]["k"][1] == pytest.approx(3.86, abs=0.02)
    t = np.arange(400.0, 460.0, 0.5)
    xi = np.arange(-90.0, 6.0, 0.5)
    h = _field(t, xi, [(0.01, 1.0, complex(*th[0]["k"])), (0.005, 2.0, complex(*th[1]["k"]))])
    rows = [[float(tt), float(x), float(v), 1.25] for i, tt in enumerate(t) for x, v in zip(xi, h[i])]
    (tmp_path / "checkpoint.json").write_text(json.dumps({"settings": settings, "loop": {"profiles": rows}}))
    res = F.analyse(str(tmp_path), t_fit=420.0)
    for w in res["waves"]:
        assert abs(w["dk_real_rel"]) < 1e-6 and abs(w["dk_imag_abs"]) < 1e-6
        assert w["xi_range"][0] == pytest.approx(-90.0 + F.INFLOW_SKIP)
        for half in ("first_half", "second_half"):
            assert w[half][1] == pytest.approx(w["k"][1], abs=1e-6)
    F.write(str(tmp_path), res)
    assert (tmp_path / "forced_waves.png").stat().st_size > 10_000
    head = (tmp_path / "forced_waves.csv").read_text().splitlines()[0]
    assert head == "xi,noise,abs_omega_1,arg_omega_1,abs_omega_2,arg_omega_2"


@pytest.mark.parametrize("args, name", [(["--waves", "0.5:1"], "inflow_wave"),
                                        (["--waves", "0.01:1", "--duration", "0"], "duration"),
                                        (["--waves", "0.01:1", "--every", "-1"], "every")])
def test_bad_input_is_one_line(args, name, tmp_path):
    p = subprocess.run([sys.executable, os.path.join(REPO, "validation", "forced_waves.py"), *args,
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=300,
                       env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.strip().splitlines() if "forced_waves" in ln]
    assert len(lines) == 1 and f"error: {name} = " in lines[0] and "valid range" in lines[0]
