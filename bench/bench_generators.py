"""Case-drawing throughput of the whole drawer (every family, with transforms) as a ratio to its
cheapest peer in the same process: the same drawer restricted to the `uniform_cube` control
without transforms. Prints cases/s and the ratio; exits 1 if the mix costs more than 20x the
control per case (some family or transform got slow)."""
from __future__ import annotations

import sys
import time

import numpy as np

from qhlab.generators.cases import draw_case


def _rate(count: int, **kw) -> tuple[float, float]:
    draw_case(0, 0, **kw)  # warm-up: imports, caches
    t0 = time.perf_counter()
    sizes = [len(draw_case(1, i, **kw).points) for i in range(count)]
    return count / (time.perf_counter() - t0), float(np.mean(sizes))


def main(count: int = 1000) -> int:
    mix, n_mix = _rate(count)
    ctl, n_ctl = _rate(count, families=["uniform_cube"], transforms=False)
    ratio = ctl / mix
    print(f"draw_case, all families + transforms: {mix:.0f} cases/s (mean N {n_mix:.0f}); "
          f"uniform_cube control: {ctl:.0f} cases/s (mean N {n_ctl:.0f}); ratio {ratio:.1f}x")
    return 0 if ratio < 20 else 1


if __name__ == "__main__":
    sys.exit(main())
