"""bench/bench_ranks.py reads PETSc's -log_view: the parser on an excerpt of a real 2-rank log."""
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("bench_ranks", ROOT / "bench" / "bench_ranks.py")
bench_ranks = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench_ranks)

# from a 40-step resume of the main job's Fr 2 run on 2 ranks (twenty-seventh session)
LOG = """\
------------------------------------------------------------------ PETSc Performance Summary: ------------------------------------------------------------------
                         Max       Max/Min     Avg       Total
Time (sec):           4.424e+01     1.000   4.424e+01
Event                Count      Time (sec)     Flop                              --- Global ---  --- Stage ----  Total
--- Event Stage 0: Main Stage
MatSolve            1551 1.0 1.5198e+01 1.0 4.89e+11 1.4 7.5e+03 6.2e+04 1.7e+03 34 99 53 96 27  34 99 53 96 28 55596
MatLUFactorNum       337 1.0 8.7202e+00 1.0 2.71e+08 1.9 0.0e+00 0.0e+00 0.0e+00 20  0  0  0  0  20  0  0  0  0    49
SNESSolve             40 1.0 3.0693e+01 1.0 4.89e+11 1.4 8.0e+03 5.7e+04 4.1e+03 69 100 57 96 67  69 100 57 96 67 27634
--- Event Stage 1: Unknown
SNESSolve              0 1.0 0.0000e+00 0.0 0.00e+00 0.0 0.0e+00 0.0e+00 0.0e+00  0  0  0  0  0   0  0  0  0  0     0
"""


def test_parse_log_view_takes_counts_and_max_times_of_the_main_stage():
    ev = bench_ranks.parse_log_view(LOG)
    assert ev["total"] == (1, 44.24)
    assert ev["MatSolve"] == (1551, 15.198)
    assert ev["MatLUFactorNum"] == (337, 8.7202)
    # the first stage's row, not the empty one of the stage that follows
    assert ev["SNESSolve"] == (40, 30.693)
    assert "KSPSolve" not in ev


def test_bench_ranks_refuses_a_directory_without_a_checkpoint(tmp_path):
    with pytest.raises(SystemExit, match="no checkpoint.json"):
        bench_ranks.main([str(tmp_path)])
    (tmp_path / "checkpoint.json").write_text("{}")
    with pytest.raises(SystemExit, match=r"--units = 0.0: valid range is > 0"):
        bench_ranks.main([str(tmp_path), "--units", "0"])
    with pytest.raises(SystemExit, match=r"--ranks = 1,x: valid values"):
        bench_ranks.main([str(tmp_path), "--ranks", "1,x"])
    with pytest.raises(SystemExit, match=r"--repeat = 0: valid range"):
        bench_ranks.main([str(tmp_path), "--repeat", "0"])
