"""Controls: random clouds Quickhull should never get wrong. A finding here is a plain bug."""
from __future__ import annotations

import numpy as np

from ..registry import Param, register
from ._common import in_ball, rng_for, unit_vectors

THEME = "controls"


@register("uniform_cube", description="uniform random points in the cube [-s, s]^3",
          degeneracy="none (control); hull ≈ 1.5·(ln n)² vertices",
          params={"size": Param(1e-3, 1e3, "log", 1.0, "half the cube's edge length")},
          n_range=(4, 2000), theme=THEME)
def uniform_cube(n: int, seed: int, *, size: float) -> np.ndarray:
    return rng_for(seed).uniform(-size, size, (n, 3))


@register("uniform_ball", description="uniform random points in a ball of radius r",
          degeneracy="none (control); hull ≈ 4.48·√n vertices",
          params={"radius": Param(1e-3, 1e3, "log", 1.0, "ball radius")},
          n_range=(4, 2000), theme=THEME)
def uniform_ball(n: int, seed: int, *, radius: float) -> np.ndarray:
    return in_ball(rng_for(seed), n, radius)


@register("gaussian", description="isotropic Gaussian cloud with standard deviation sigma",
          degeneracy="none (control); a few far outliers dominate the hull",
          params={"sigma": Param(1e-3, 1e3, "log", 1.0, "standard deviation per axis")},
          n_range=(4, 2000), theme=THEME)
def gaussian(n: int, seed: int, *, sigma: float) -> np.ndarray:
    return rng_for(seed).normal(0.0, sigma, (n, 3))


@register("sphere", description="random points on a sphere of radius r (|p| = r up to rounding)",
          degeneracy="every point is a hull vertex; neighbours nearly coplanar at large n",
          params={"radius": Param(1e-3, 1e3, "log", 1.0, "sphere radius")},
          n_range=(4, 2000), theme=THEME)
def sphere(n: int, seed: int, *, radius: float) -> np.ndarray:
    return unit_vectors(rng_for(seed), n) * radius
