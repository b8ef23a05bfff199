"""bench/bench_main_job.py: a run's figures read from its directory, and their medians."""
import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("bench_main_job", ROOT / "bench" / "bench_main_job.py")
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


def fake_run(d: Path, wall: float, newton: list, rms: tuple) -> Path:
    d.mkdir()
    (d / "summary.json").write_text(json.dumps({"wall_time_s": wall, "steps": 10 * len(newton), "dofs": 64370,
                                                "mass_error": -8.3e-6, "steady": False, "failure": None}))
    (d / "average.json").write_text(json.dumps({"alpha_1": {"rms": rms[0]}, "alpha_1.25": {"rms": rms[1]}}))
    (d / "history.csv").write_text("t,step,newton\n" + "".join(f"{k},{10 * k},{n}\n" for k, n in
                                                              enumerate(newton, 1)))
    return d


def test_run_numbers_and_medians(tmp_path):
    a = bench.run_numbers(fake_run(tmp_path / "a", 500.0, [10, 6, 8], (0.2, 0.016)), 520.0, 10.0)
    assert a["total_s"] == 530.0 and a["marching_s"] == 500.0 and a["steps"] == 30
    assert a["newton_per_step"] == pytest.approx(8.0) and a["rms_alpha_5/4"] == 0.016
    b = bench.run_numbers(fake_run(tmp_path / "b", 600.0, [5, 5], (0.19, 0.015)), 640.0, 12.0)
    c = bench.run_numbers(fake_run(tmp_path / "c", 550.0, [7], (0.21, 0.017)), 580.0, 11.0)
    m = bench.medians([a, b, c])
    assert m["total_s"] == 591.0 and m["marching_s"] == 550.0 and m["newton_per_step"] == 7.0
    assert m["rms_alpha_1"] == 0.2 and set(m) == set(bench.FIELDS)


def test_bad_arguments_are_one_line(capsys):
    with pytest.raises(SystemExit) as e:
        bench.main(["--repeat", "0"])
    assert e.value.code == 2 and "error: repeat = 0: valid range is [1, inf)" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        bench.main(["--case", "/nonexistent.toml"])
    assert e.value.code == 2 and "case = /nonexistent.toml" in capsys.readouterr().err
