"""Speed of our Quickhull (float32, talk) against Qhull (scipy) and manifold3d on the same points.

Ratios in one process, median of repeats; never a timed test. Run: ``python bench/hull_speed.py
[--quick]``. Prints one row per input: seconds and ns/point for each hull, and ours' speed-up
over each peer (> 1 means ours is faster).
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def ball(n: int, rng) -> np.ndarray:
    p = rng.normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    return p * rng.random(n)[:, None] ** (1 / 3)


def cube(n: int, rng) -> np.ndarray:
    return rng.random((n, 3)) * 2 - 1


def sphere(n: int, rng) -> np.ndarray:
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1)[:, None]


def median_seconds(fn, repeats: int, once_over: float = float("inf")) -> float:
    """Median of `repeats` runs, or the first run alone when it takes over `once_over` s."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        if times[0] > once_over:
            break
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="1e5 inputs only")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    from scipy.spatial import ConvexHull
    import manifold3d

    from qhlab.hull_impl import quickhull

    cases = [("ball", 100_000), ("cube", 100_000), ("sphere", 100_000)]
    if not args.quick:
        cases += [("ball", 1_000_000), ("cube", 1_000_000)]
    gens = {"ball": ball, "cube": cube, "sphere": sphere}
    print(f"{'input':>8} {'n':>8} | {'ours s':>8} {'ns/pt':>6} | {'qhull s':>8} {'ns/pt':>6} | "
          f"{'manif s':>8} {'ns/pt':>6} | {'vs qhull':>8} {'vs manif':>8} | ours V")
    for name, n in cases:
        p = gens[name](n, np.random.default_rng(12345))
        h = quickhull(p)
        if h.status != "ok":  # timed all the same: a verdict costs the same build
            print(f"{name:>8} {n:>8} | ours: {h.status}: {h.message}")
        ours = median_seconds(lambda: quickhull(p), args.repeats)
        qh = median_seconds(lambda: ConvexHull(p), args.repeats)
        mf = median_seconds(lambda: manifold3d.Manifold.hull_points(p).to_mesh64(), args.repeats)
        ns = lambda s: 1e9 * s / n  # noqa: E731
        print(f"{name:>8} {n:>8} | {ours:8.4f} {ns(ours):6.0f} | {qh:8.4f} {ns(qh):6.0f} | "
              f"{mf:8.4f} {ns(mf):6.0f} | {qh / ours:7.2f}x {mf / ours:7.2f}x | {len(h.vertex_ids) if h.status == 'ok' else h.status}")


if __name__ == "__main__":
    main()
