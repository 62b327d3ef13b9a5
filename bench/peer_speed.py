"""Peer hull speed as ratios to Qhull (scipy) in the same process: cube and ball clouds.

Prints one line per (cloud, n, impl): median seconds of the library's build (what the harness
times; peers' output conversion is deferred, see adapters.DeferredHullResult), its ratio to qhull,
and the same with the lab's conversion (faces, judging ε) included. Ratios, not absolute times,
are the result (the machine is shared). Usage: python bench/peer_speed.py [N...]
"""
from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from qhlab.harness.adapters import get_adapter


def clouds(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    ball = rng.normal(size=(n, 3))
    ball *= (rng.uniform(size=(n, 1)) ** (1 / 3)) / np.linalg.norm(ball, axis=1, keepdims=True)
    return {"cube": rng.uniform(-1, 1, size=(n, 3)), "ball": ball}


def median_seconds(build, p: np.ndarray, repeats: int) -> float:
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        build(p)
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def _uncached(build):
    """The exact reference caches hulls per input; time a fresh build every repeat."""
    from qhlab.oracles import reference

    def run(p):
        reference.clear_cache()
        return build(p)

    return run


def main(sizes: list[int]) -> None:
    rng = np.random.default_rng(0)
    impls = ["qhull", "qhull:QJ", "manifold3d", "cgal", "qhlab"]
    adapters = {}
    for name in impls:
        try:
            a = get_adapter(name, precision="float64") if name == "qhlab" else get_adapter(name)
            a.build(rng.uniform(size=(10, 3)))
            adapters[name] = a
        except Exception as e:  # an impl not built in this tree is skipped, and said so
            print(f"# {name}: skipped ({type(e).__name__}: {e})")
    print(f"{'cloud':6} {'n':>8} {'impl':12} {'median s':>10} {'vs qhull':>9} {'+convert s':>11}"
          f" {'vs qhull':>9}")
    for n in sizes:
        for cname, p in clouds(n, rng).items():
            repeats = max(3, int(2e5 / n))
            base = median_seconds(adapters["qhull"].build, p, repeats)
            full_base = median_seconds(lambda q: (adapters["qhull"].build(q)).epsilon, p, repeats)
            for name, a in adapters.items():
                build = a.build
                if name == "cgal":
                    build = _uncached(a.build)
                s = base if name == "qhull" else median_seconds(build, p, repeats)
                full = full_base if name == "qhull" else \
                    median_seconds(lambda q, b=build: b(q).epsilon, p, repeats)
                print(f"{cname:6} {n:8d} {name:12} {s:10.5f} {s / base:9.2f} {full:11.5f}"
                      f" {full / full_base:9.2f}")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [1_000, 20_000])
