"""What two processes can gain on this machine: memory bandwidth and arithmetic, 1 vs 2 at once.

The 2-rank target of issue 3 (1.5× at 200k DOFs) is a statement about the hardware as much as
about the code: sparse factorisations, AMG V-cycles and matrix assembly stream their data
through memory, and two ranks on one socket share one memory bus. This script measures, with
no DOLFINx involved, how much aggregate throughput a second process adds:

- ``triad``: a[:] = b + s*c on arrays of ``--mb`` MB each (far beyond the 8 MB L3 cache), the
  STREAM triad kernel; bandwidth counts 3 arrays × 8 bytes per element (no write-allocate).
- ``flops``: repeated 64×64 matrix products (in L1/L2, single-threaded OpenBLAS): arithmetic,
  no memory traffic.

Each kernel runs ``--repeat`` times in 1 process, then in 2 processes started together (a
barrier aligns their starts); the figures are medians. The speed-up is the 2-process aggregate
throughput over the 1-process one; a perfectly scaling kernel gives 2.0.

    python bench/bench_machine.py [--mb 400] [--repeat 5]
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import statistics
import time

import numpy as np

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def triad(n_elem: int, sweeps: int) -> float:
    """Median bandwidth (GB/s) of ``sweeps`` triad sweeps over arrays of ``n_elem`` doubles."""
    b = np.random.default_rng(0).random(n_elem)
    c = np.random.default_rng(1).random(n_elem)
    a = np.empty_like(b)
    rates = []
    for _ in range(sweeps):
        t0 = time.perf_counter()
        np.multiply(c, 3.0, out=a)
        np.add(a, b, out=a)
        dt = time.perf_counter() - t0
        # multiply: read c, write a; add: read a, b, write a -> 5 array passes
        rates.append(5 * 8 * n_elem / dt / 1e9)
    return statistics.median(rates)


def flops(n_mult: int) -> float:
    """GFLOP/s of ``n_mult`` 64×64 matrix products (cache-resident)."""
    rng = np.random.default_rng(2)
    x, y = rng.random((64, 64)), rng.random((64, 64))
    z = np.empty_like(x)
    t0 = time.perf_counter()
    for _ in range(n_mult):
        np.matmul(x, y, out=z)
    dt = time.perf_counter() - t0
    return 2 * 64**3 * n_mult / dt / 1e9


def _worker(kernel, args, barrier, queue):
    barrier.wait()
    queue.put(kernel(*args))


def run(kernel, args, nproc: int) -> float:
    """Aggregate throughput of ``nproc`` concurrent copies of ``kernel(*args)``."""
    ctx = mp.get_context("fork")
    barrier, queue = ctx.Barrier(nproc), ctx.Queue()
    procs = [ctx.Process(target=_worker, args=(kernel, args, barrier, queue))
             for _ in range(nproc)]
    for p in procs:
        p.start()
    out = [queue.get() for _ in procs]
    for p in procs:
        p.join()
    return sum(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mb", type=float, default=400.0, help="size of each triad array (MB)")
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    if a.mb <= 0 or a.repeat < 1:
        raise SystemExit(f"error: --mb must be > 0 (got {a.mb}) and --repeat >= 1 "
                         f"(got {a.repeat})")
    n_elem = int(a.mb * 1e6 / 8)
    rows = []
    for name, kernel, args, unit in (("triad", triad, (n_elem, 5), "GB/s"),
                                     ("flops", flops, (40000,), "GFLOP/s")):
        one = statistics.median(run(kernel, args, 1) for _ in range(a.repeat))
        two = statistics.median(run(kernel, args, 2) for _ in range(a.repeat))
        rows.append((name, unit, one, two))
    print(f"aggregate throughput, 1 vs 2 concurrent processes, median of {a.repeat} "
          f"(load average before: {os.getloadavg()[0]:.2f})")
    print(f"{'kernel':>7s} {'unit':>8s} {'1 proc':>8s} {'2 procs':>8s} {'speed-up':>9s}")
    for name, unit, one, two in rows:
        print(f"{name:>7s} {unit:>8s} {one:8.2f} {two:8.2f} {two / one:8.2f}x")


if __name__ == "__main__":
    main()
