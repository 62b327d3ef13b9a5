"""Harness overhead as ratios in the same process: the same seed-addressed cases judged
(a) in-process by ``worker.run_task``, (b) through ``WorkerPool(1)`` (pickling, pipes,
supervision), (c) through ``WorkerPool(2)``, and (d) a crash respawn vs a plain task.

Ratios, not absolute times, are the result (the machine is shared). Hull: scipy's Qhull through
the ``qhull`` adapter; cases from ``qhlab.generators.cases.draw_case``; checker ``qhlab.oracles``.
Usage: python bench/bench_harness.py [CASES]
"""
from __future__ import annotations

import sys
import time

import numpy as np

from qhlab.generators.cases import draw_case
from qhlab.harness.cells import Cell
from qhlab.harness.pool import WorkerPool
from qhlab.harness.worker import run_task


def through_pool(pool: WorkerPool, payloads: list[dict]) -> float:
    t = time.perf_counter()
    done, i = 0, 0
    while done < len(payloads):
        while pool.idle and i < len(payloads):
            pool.submit(i, payloads[i])
            i += 1
        done += len(pool.poll(0.05))
    return time.perf_counter() - t


def main(n_cases: int = 60) -> None:
    cell = Cell("qhull").to_dict()
    payloads = [{"points": draw_case(1, i).points, "cell": cell} for i in range(n_cases)]
    for p in payloads[:3]:
        run_task(p)  # warm caches and imports
    t = time.perf_counter()
    for p in payloads:
        run_task(p)
    inproc = time.perf_counter() - t
    with WorkerPool(1, timeout=60) as pool:
        through_pool(pool, payloads[:3])
        one = through_pool(pool, payloads)
    with WorkerPool(2, timeout=60) as pool:
        through_pool(pool, payloads[:3])
        two = through_pool(pool, payloads)
    crash = {"points": np.zeros((5, 3)), "cell": Cell("user:tests.fixtures.bad_hulls:crash_on_far_point").to_dict()}
    crash["points"][0, 0] = 1.0
    plain = {"points": np.random.default_rng(0).random((8, 3)), "cell": Cell("user:tests.fixtures.bad_hulls:good").to_dict()}
    with WorkerPool(1, timeout=60) as pool:
        through_pool(pool, [plain])
        t_plain = through_pool(pool, [plain] * 20) / 20
        t_crash = through_pool(pool, [crash] * 20) / 20
    print(f"cases={n_cases}  in-process {inproc / n_cases * 1e3:.2f} ms/case")
    print(f"WorkerPool(1) / in-process = {one / inproc:.2f}")
    print(f"WorkerPool(2) / in-process = {two / inproc:.2f}")
    print(f"crash+respawn / plain task = {t_crash / t_plain:.1f}  ({t_crash * 1e3:.1f} ms per crash)")


if __name__ == "__main__":
    sys.path.insert(0, ".")
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 60)
