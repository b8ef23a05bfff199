"""The main job's Fr 2 run, timed end to end: the issue's performance item at the default resolution.

Runs scripts/main's two commands for case 1 at Fr = 2, `--repeat` times one after the other, each
into a fresh directory:

    mpirun -n RANKS python -m continuum simulate CASE --out DIR
    python validation/front_twophase.py --average DIR T_MIN

and prints, for each run and as medians: the two commands' wall times and their sum, the
marching wall time (summary.json's ``wall_time_s``), the steps, the DOFs, Newton iterations per
step (the mean over history.csv's rows, which sample every 10th step), the mass error, and the
mean front's RMS against the seed's fronts α = 1 and 5/4 (average.json). The front is above the
roll-wave threshold, so there is no steady state to time: the time to a settled mean (t = T_MIN to
the case's t_end) is what is timed.

Run it on an otherwise idle machine (a second process on the cores doubles the times; pause
other runs by their Python pids, `pgrep -f`, not a wrapper's):

    python bench/bench_main_job.py [--repeat 3] [--ranks 2] [--case validation/cases/front_fr2_main.toml]
        [--t-min 15] [--keep DIR]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FIELDS = ("simulate_s", "average_s", "total_s", "marching_s", "steps", "dofs", "newton_per_step",
          "mass_error", "rms_alpha_1", "rms_alpha_5/4")


def run_numbers(out: Path, simulate_s: float, average_s: float) -> dict:
    """One run's figures from its directory (summary.json, history.csv, average.json)."""
    s = json.loads((out / "summary.json").read_text())
    a = json.loads((out / "average.json").read_text())
    hist = np.genfromtxt(out / "history.csv", delimiter=",", names=True, ndmin=1)
    return {"simulate_s": simulate_s, "average_s": average_s, "total_s": simulate_s + average_s,
            "marching_s": float(s["wall_time_s"]), "steps": int(s["steps"]), "dofs": int(s["dofs"]),
            "newton_per_step": float(np.mean(hist["newton"])), "mass_error": float(s["mass_error"]),
            "rms_alpha_1": float(a["alpha_1"]["rms"]), "rms_alpha_5/4": float(a["alpha_1.25"]["rms"]),
            "steady": bool(s["steady"]), "failure": s["failure"]}


def medians(rows: list) -> dict:
    """The median of each figure over the runs."""
    return {k: statistics.median(r[k] for r in rows) for k in FIELDS}


def one_run(a, out: Path) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg", PYVISTA_OFF_SCREEN="true",
               OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    sim = ["mpirun", "-n", str(a.ranks)] if a.ranks > 1 else []
    sim += [sys.executable, "-m", "continuum", "simulate", str(a.case), "--out", str(out)]
    t0 = time.perf_counter()
    p = subprocess.run(sim, env=env, capture_output=True, text=True, cwd=ROOT)
    t1 = time.perf_counter()
    if p.returncode != 0:                   # a failed run (summary.json's failure) times nothing
        raise SystemExit(f"error: the simulate command failed (exit {p.returncode}): "
                         f"{(p.stderr.strip().splitlines() or [''])[-1]}")
    q = subprocess.run([sys.executable, str(ROOT / "validation" / "front_twophase.py"), "--average",
                        str(out), str(a.t_min)], env=env, capture_output=True, text=True, cwd=ROOT)
    t2 = time.perf_counter()
    if q.returncode != 0:
        raise SystemExit(f"error: --average failed (exit {q.returncode}): "
                         f"{(q.stderr.strip().splitlines() or [''])[-1]}")
    return run_numbers(out, t1 - t0, t2 - t1)


def fmt(r: dict) -> str:
    return (f"total {r['total_s']:.0f} s (simulate {r['simulate_s']:.0f}, average {r['average_s']:.0f}; "
            f"marching {r['marching_s']:.0f}), {r['steps']:.0f} steps, {r['dofs']:.0f} DOFs, "
            f"{r['newton_per_step']:.2f} Newton/step, mass {r['mass_error']:.2e}, "
            f"RMS vs alpha = 1 / 5/4 {r['rms_alpha_1']:.3f} / {r['rms_alpha_5/4']:.3f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--case", type=Path, default=ROOT / "validation" / "cases" / "front_fr2_main.toml")
    ap.add_argument("--t-min", type=float, default=15.0, help="the mean's start (scripts/main's 15)")
    ap.add_argument("--keep", type=Path, help="keep the runs' directories under this one")
    a = ap.parse_args(argv)
    for name, v, ok, rng in (("repeat", a.repeat, a.repeat >= 1, "[1, inf)"),
                             ("ranks", a.ranks, a.ranks >= 1, "[1, inf)")):
        if not ok:
            ap.exit(2, f"error: {name} = {v}: valid range is {rng}\n")
    if not a.case.is_file():
        ap.exit(2, f"error: case = {a.case}: no such case file\n")
    base = a.keep or Path(tempfile.mkdtemp(prefix="bench_main_job_"))
    rows = []
    for k in range(a.repeat):
        out = base / f"run{k}"
        if out.exists():
            shutil.rmtree(out)
        rows.append(one_run(a, out))
        print(f"run {k + 1}/{a.repeat}: {fmt(rows[-1])}", flush=True)
    print(f"median of {a.repeat} ({a.case.name}, {a.ranks} ranks): {fmt(medians(rows))}")
    if a.keep is None:
        shutil.rmtree(base)
    return 0


if __name__ == "__main__":
    sys.exit(main())
