"""Speed of the oracles: all of check() plus the exact reference, on 1k, 10k and 100k points.

Reported per input: the exact reference (cold cache) and check() (warm reference) in ms, and their
sum as a ratio to scipy/Qhull building the same hull in the same process (the peer). Target: about
5 ms per 1k-point case, so campaigns judge hundreds of cases per second.

    .venv/bin/python bench/oracle_speed.py [--sizes 1000,10000,100000] [--repeat 3]
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.spatial import ConvexHull

from qhlab.oracles import check
from qhlab.oracles.reference import clear_cache, exact_hull


def shapes(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    v = rng.normal(size=(n, 3))
    sphere = v / np.linalg.norm(v, axis=1)[:, None]
    return {"cube": rng.uniform(-1, 1, (n, 3)), "ball": sphere * rng.uniform(0, 1, (n, 1)) ** (1 / 3),
            "sphere": sphere}


def best(fn, repeat: int) -> float:
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return min(t)


def triangles(points: np.ndarray) -> list[np.ndarray]:
    h = ConvexHull(points)
    s = h.simplices.copy()
    a, b, c = points[s[:, 0]], points[s[:, 1]], points[s[:, 2]]
    flip = np.einsum("ij,ij->i", np.cross(b - a, c - a), h.equations[:, :3]) < 0
    s[flip] = s[flip][:, ::-1]
    return list(s)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,10000,100000")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'input':>8} {'n':>7} {'faces':>7} {'ref ms':>8} {'check ms':>9} {'total ms':>9} "
          f"{'qhull ms':>9} {'ratio':>6}  findings")
    for n in (int(s) for s in args.sizes.split(",")):
        rep = args.repeat if n <= 10_000 else 1
        for name, p in shapes(n, rng).items():
            tris = triangles(p)
            faces = [np.asarray(f) for f in exact_hull(p).faces]   # polygons: strict convexity

            def ref():
                clear_cache()
                exact_hull(p)

            t_ref = best(ref, rep)
            exact_hull(p)
            t_chk = best(lambda: check(p, faces, epsilon=None), rep)
            t_peer = best(lambda: ConvexHull(p), rep)
            found = check(p, faces, epsilon=None) + check(p, tris, epsilon=None, convexity="weak")
            total = t_ref + t_chk
            print(f"{name:>8} {n:>7} {len(faces):>7} {1e3 * t_ref:>8.2f} {1e3 * t_chk:>9.2f} "
                  f"{1e3 * total:>9.2f} {1e3 * t_peer:>9.2f} {total / t_peer:>6.2f}  "
                  f"{sorted({f.oracle for f in found}) or '-'}")


if __name__ == "__main__":
    main()
