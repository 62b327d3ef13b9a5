"""Speed of our Quickhull (float32, talk) on the large-case source's degenerate inputs, against
Qhull (scipy) and manifold3d on the same points, in one process.

``hull_speed.py`` times clean clouds; this times what the nightly's large cases are: tori,
capsules, prisms, lenses, point pairs, coplanar clouds at 1e4-1e5 points, where merging,
repairs and the final containment check do most of the work. Ratios, median of repeats, per
case and as a geometric mean per family (> 1 means ours is faster); never a timed test.
Run: ``python bench/hull_large.py [--cases 40] [--max-n 50000] [--seed 20261215]`` (~3 minutes
with the defaults, most of it one Qhull build of case 17, a 42k-point polygon ring).
"""
from __future__ import annotations

import argparse
import math
from collections import defaultdict

from hull_speed import median_seconds

# a run over this many seconds is not repeated (Qhull takes ~3 minutes on one 42k-point
# polygon ring here)
ONCE_OVER = 2.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=20261215, help="campaign seed of draw_large_case")
    ap.add_argument("--cases", type=int, default=40, help="cases to time (the first that fit --max-n)")
    ap.add_argument("--max-n", type=int, default=50_000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    from scipy.spatial import ConvexHull
    import manifold3d

    from qhlab.generators.cases import draw_large_case
    from qhlab.hull_impl import quickhull

    print(f"{'case':>5} {'family':>18} {'n':>7} | {'ours s':>8} {'qhull s':>8} {'manif s':>8} | "
          f"{'vs qhull':>8} {'vs manif':>8} | status, containment walks")
    ratios: dict[str, list[tuple[float, float]]] = defaultdict(list)
    index = timed = 0
    while timed < args.cases:
        c = draw_large_case(args.seed, index)
        index += 1
        if c.n > args.max_n:  # before the points are made: the largest take seconds each
            continue
        p = c.points
        timed += 1
        h = quickhull(p)
        ours = median_seconds(lambda: quickhull(p), args.repeats, ONCE_OVER)
        try:
            qh = median_seconds(lambda: ConvexHull(p), args.repeats, ONCE_OVER)
        except Exception:  # Qhull refuses flat input; its ratio is left out
            qh = math.nan
        mf = median_seconds(lambda: manifold3d.Manifold.hull_points(p).to_mesh64(), args.repeats, ONCE_OVER)
        ratios[c.generator].append((qh / ours, mf / ours))
        print(f"{index - 1:>5} {c.generator:>18} {len(p):>7} | {ours:8.4f} {qh:8.4f} {mf:8.4f} | "
              f"{qh / ours:7.2f}x {mf / ours:7.2f}x | {h.status}, {h.stats['contain_walked']}")

    def gmean(xs: list[float]) -> float:
        xs = [x for x in xs if x == x and x > 0]
        return math.exp(sum(map(math.log, xs)) / len(xs)) if xs else math.nan

    print(f"\n{'family':>18} {'cases':>5} | {'vs qhull':>8} {'vs manif':>8}  (geometric means)")
    every = [r for rs in ratios.values() for r in rs]
    for fam, rs in sorted(ratios.items()) + [("all", every)]:
        print(f"{fam:>18} {len(rs):>5} | {gmean([r[0] for r in rs]):7.2f}x {gmean([r[1] for r in rs]):7.2f}x")


if __name__ == "__main__":
    main()
