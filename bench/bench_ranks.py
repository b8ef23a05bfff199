"""Where a two-phase front's step goes on 1 and on 2 ranks (PETSc's own event log).

Resumes a copy of a run's checkpoint (RUN_DIR, e.g. `results/front_twophase_fr2` after
`bash scripts/main`) for `--units` time units, `--repeat` times on each rank count, with
`-log_view`, and prints the medians of PETSc's events: the whole process, the Newton solves
(SNESSolve) and inside them the Jacobian and residual assembly, the LU factorisations
(MatLUFactorNum) and the triangular solves (MatSolve; both counts include the interface's
small transport and compression LUs), and the ratio 1 rank / 2 ranks of each. The checkpoint's
settings are kept (`--resume`), so the stretch is the run's own march from its last state.

Run:  python bench/bench_ranks.py RUN_DIR [--units 2] [--ranks 1,2] [--repeat 3]
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

EVENTS = ("SNESSolve", "SNESJacobianEval", "SNESFunctionEval", "MatLUFactorNum", "MatSolve",
          "KSPSolve", "MatMult")
ROOT = Path(__file__).resolve().parents[1]


def parse_log_view(text: str) -> dict:
    """Event name → (count, max time over ranks in s), and "total" → the process's time."""
    out = {}
    m = re.search(r"^Time \(sec\):\s+(\S+)", text, re.M)
    if m:
        out["total"] = (1, float(m.group(1)))
    for line in text.splitlines():
        f = line.split()
        if len(f) > 4 and f[0] in EVENTS and f[0] not in out:
            out[f[0]] = (int(f[1]), float(f[3]))
    return out


def one(run_dir: Path, ranks: int, units: float) -> dict:
    import json
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / "run"
        work.mkdir()
        for p in run_dir.glob("checkpoint.*"):
            shutil.copy(p, work)
        t0 = json.loads((work / "checkpoint.json").read_text())["front"]["t"]
        log = Path(tmp) / "log_view.txt"
        env = dict(os.environ, OMP_NUM_THREADS="1", PETSC_OPTIONS=f"-log_view :{log}")
        cmd = [sys.executable, str(ROOT / "validation" / "front_twophase.py"), "--resume", str(work),
               "--t-end", f"{t0 + units:.6f}"]
        if ranks > 1:
            cmd = ["mpirun", "-n", str(ranks)] + cmd
        r = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(f"error: the resume on {ranks} rank(s) failed: {r.stderr.strip()[-400:]}")
        return parse_log_view(log.read_text())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--units", type=float, default=2.0)
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    if not (a.run_dir / "checkpoint.json").exists():
        raise SystemExit(f"error: run_dir: no checkpoint.json in {a.run_dir}")
    if a.units <= 0:
        raise SystemExit(f"error: --units = {a.units}: valid range is > 0")
    try:
        ranks = [int(r) for r in a.ranks.split(",")]
    except ValueError:
        ranks = []
    if not ranks or min(ranks) < 1:
        raise SystemExit(f"error: --ranks = {a.ranks}: valid values are comma-separated integers >= 1")
    if a.repeat < 1:
        raise SystemExit(f"error: --repeat = {a.repeat}: valid range is >= 1")
    res = {n: [] for n in ranks}
    for _ in range(a.repeat):          # interleaved, so that a change of load hits both
        for n in ranks:
            res[n].append(one(a.run_dir, n, a.units))
    med = {n: {k: statistics.median(r[k][1] for r in res[n]) for k in ("total",) + EVENTS
               if all(k in r for r in res[n])} for n in ranks}
    counts = {k: res[ranks[0]][0][k][0] for k in EVENTS if k in res[ranks[0]][0]}
    print(f"{a.units} time units from {a.run_dir}, medians of {a.repeat} (max over ranks, s)")
    print(f"{'event':18s} {'calls':>6s} " + " ".join(f"{str(n) + ' rank(s)':>11s}" for n in ranks)
          + (f" {'ratio':>7s}" if len(ranks) > 1 else ""))
    for k in ("total",) + EVENTS:
        if k not in med[ranks[0]]:
            continue
        row = f"{k:18s} {counts.get(k, 1):6d} " + " ".join(f"{med[n].get(k, float('nan')):11.2f}"
                                                          for n in ranks)
        if len(ranks) > 1 and med[ranks[-1]].get(k):
            row += f" {med[ranks[0]][k] / med[ranks[-1]][k]:7.2f}"
        print(row)


if __name__ == "__main__":
    main()
