"""Newton's work per step of a two-phase front, from a run's checkpoint, under other settings.

At Fr = 3 the nose is a plug (α = 1), where the regularised μ(I) viscosity μ p/|γ̇|_ε is at its
most nonlinear: Newton converges linearly there (docs/front.md, "Newton at Fr = 3's nose"). This
loads the state of a run of validation/front_twophase.py (its checkpoint.json and .npz, written
by `--checkpoint-every` and at the end), takes `--steps` BDF2 steps at the checkpoint's dt with
each variant, and prints, for each: the Newton iterations of every step, their mean, and the wall
time per step (the median over `--repeat` runs). A variant is a comma-separated list of
`name=value` overrides of the run's arguments (the driver's names: eps, lag, newton_rtol,
cls_eps, ...); `base` is the run's own settings. The state is the checkpoint's for every variant,
so the variants see the same flow.

Run:  python bench/bench_newton_start.py RUN_DIR [--steps 4] [--repeat 1]
          [--variants "base;eps=1e-2;lag=5"]
"""
import argparse
import os
import statistics
import sys
import time

from mpi4py import MPI

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from continuum.fem.solver import SolverOptions  # noqa: E402
from continuum.fem.twophase import TwoPhaseFront  # noqa: E402
from continuum.fem.twophase_run import (args_of_checkpoint, build_parser, make_case,  # noqa: E402
                                        settings_from_args)


def parse_variant(text: str) -> dict:
    """'eps=1e-2,lag=1' → {"eps": 0.01, "lag": 1}, typed as the driver's parser types them."""
    if text.strip() in ("", "base"):
        return {}
    known = {act.dest: act for act in build_parser()._actions}
    out = {}
    for item in text.split(","):
        k, _, v = (x.strip() for x in item.partition("="))
        if k not in known:
            raise SystemExit(f"bench_newton_start: error: variant key = {k}: valid range is the "
                             f"driver's options ({', '.join(sorted(known))})")
        out[k] = (known[k].type or str)(v)
    return out


def one_run(run_dir, overrides, steps, comm):
    a = args_of_checkpoint(run_dir, overrides)
    tp = TwoPhaseFront(make_case(a), settings_from_args(a), comm=comm,
                       options=SolverOptions(max_it=40, rtol=a.newton_rtol, lag=a.lag))
    tp.initial_state()
    loop = tp.load_checkpoint(run_dir)["loop"]
    dt = dt_prev = loop["dt_prev"]
    its, t0 = [], time.perf_counter()
    for n in range(steps):
        rep = tp.step(dt, dt_prev, "bdf2")
        tp.accept(dt, loop["n"] + n + 1)
        its.append(rep["iterations"])
    return its, (time.perf_counter() - t0) / steps


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--variants", default="base;eps=1e-2")
    a = ap.parse_args(argv)
    comm = MPI.COMM_WORLD
    if not os.path.isfile(os.path.join(a.run_dir, "checkpoint.json")):
        if comm.rank == 0:
            print(f"bench_newton_start: error: run_dir = {a.run_dir}: valid range is a directory "
                  f"with checkpoint.json", file=sys.stderr)
        return 2
    rows = []
    for text in a.variants.split(";"):
        over = parse_variant(text)
        times, its = [], None
        for _ in range(a.repeat):
            its, per_step = one_run(a.run_dir, over, a.steps, comm)
            times.append(per_step)
        rows.append((text.strip() or "base", its, statistics.median(times)))
    if comm.rank == 0:
        print(f"{a.run_dir}: {a.steps} steps from its checkpoint, {comm.size} rank(s), "
              f"median of {a.repeat}")
        print(f"{'variant':<24} {'Newton iterations per step':<30} {'mean':>6} {'s/step':>8} {'ratio':>6}")
        t_ref = rows[0][2]
        for name, its, t in rows:
            print(f"{name:<24} {', '.join(map(str, its)):<30} {sum(its) / len(its):6.2f} {t:8.2f} "
                  f"{t / t_ref:6.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
