"""ULP grids after Kettner, Mehlhorn, Pion, Schirra, Yap, "Classroom examples of robustness
problems in geometric computations" (CGTA 40(1), 2008): a g×g grid of points p + (i·u, j·u)
around a point p that is (nearly) collinear or coplanar with others, u = ulp(p). Each grid point
is the float nearest its intended position, so the orientation predicate evaluated in floats
flips in a fractal pattern over the grid — exactly what fat planes are supposed to absorb.
"""
from __future__ import annotations

import numpy as np

from ..registry import Param, register
from ._common import rng_for

THEME = "ulp_grids"

# Kettner et al., section 4: p near the line through q and r (first and second example).
KETTNER_BASES = {
    "kettner1": ((0.5, 0.5), (12.0, 12.0), (24.0, 24.0)),
    "kettner2": ((0.50000000000002531, 0.5000000000000171), (17.300000000000001, 17.300000000000001),
                 (24.00000000000005, 24.0000000000000053)),
}


def grid_size(n: int, extra: int) -> int:
    return max(2, int(np.floor(np.sqrt(max(n - extra, 4)))))


def ulp_step(x: float, precision: str) -> float:
    """u = ulp(x) at the requested precision (the grid is built in float64 either way; a float32
    step is a multiple of the float64 ulp, so the grid stays exact)."""
    dt = np.float32 if precision == "float32" else np.float64
    return float(np.spacing(dt(abs(x))))


def collinear_grid(n: int, base: str, precision: str) -> tuple[np.ndarray, float, int]:
    """Returns (points, u, g): rows 0..g²-1 are p + (i·u, j·u, 0) (row i·g + j), then q, r, and
    two apexes (18, 6, ±1) on one side of the line qr, so the line through p, q, r carries a hull
    edge of the 3-D input."""
    p, q, r = (np.array(v, dtype=np.float64) for v in KETTNER_BASES[base])
    g = grid_size(n, 4)
    u = ulp_step(p[0], precision)
    i, j = np.meshgrid(np.arange(g), np.arange(g), indexing="ij")
    grid = np.column_stack([p[0] + i.ravel() * u, p[1] + j.ravel() * u, np.zeros(g * g)])
    extra = np.array([[q[0], q[1], 0.0], [r[0], r[1], 0.0], [18.0, 6.0, 1.0], [18.0, 6.0, -1.0]])
    return np.vstack([grid, extra]), u, g


@register("ulp_near_collinear", description="Kettner's ulp grid around p near the line qr, in a 3-D hull",
          degeneracy="float orientation tests flip over the grid: near-collinear points on a hull edge",
          params={
              "base": Param(None, None, "choice", "kettner1", "Kettner et al.'s p, q, r",
                            tuple(KETTNER_BASES)),
              "precision": Param(None, None, "choice", "float64", "ulp of which precision",
                                 ("float64", "float32")),
          }, n_range=(8, 1000), theme=THEME, random=False)
def ulp_near_collinear(n: int, seed: int, *, base: str, precision: str) -> np.ndarray:
    """N = g² + 4 with g = max(2, ⌊√(n-4)⌋); deterministic (the seed is unused)."""
    return collinear_grid(n, base, precision)[0]


def coplanar_grid(n: int, seed: int, precision: str) -> tuple[np.ndarray, np.ndarray, float, int]:
    """Returns (points, abc, u, g). A seeded plane through integer points a, b, c (coordinates in
    [-20, 20], not axis-aligned); p0 = a float near the centroid of abc; grid points
    (p0x + i·u, p0y + j·u, z_ij) with z_ij the plane's height at (x, y) rounded to float64 — as
    close to the plane as a float can be. Rows 0..g²-1 are the grid, then a, b, c and an apex d
    on the plane's far side, so the grid lies in the tetrahedron's face abc."""
    rng = rng_for(seed)
    while True:
        abc = rng.integers(-20, 21, (3, 3)).astype(np.float64)
        nrm = np.cross(abc[1] - abc[0], abc[2] - abc[0])
        if abs(nrm[2]) > 0.2 * np.linalg.norm(nrm) and np.all(nrm != 0):
            break
    cen = abc.mean(axis=0)
    g = grid_size(n, 4)
    u = ulp_step(max(abs(cen[0]), abs(cen[1]), 0.5), precision)
    i, j = np.meshgrid(np.arange(g), np.arange(g), indexing="ij")
    x = cen[0] + i.ravel() * u
    y = cen[1] + j.ravel() * u
    # plane: nrm · (p - a) = 0  →  z = a_z - (nx (x - a_x) + ny (y - a_y)) / nz
    z = abc[0, 2] - (nrm[0] * (x - abc[0, 0]) + nrm[1] * (y - abc[0, 1])) / nrm[2]
    apex = cen - 10.0 * nrm / np.linalg.norm(nrm)
    pts = np.vstack([np.column_stack([x, y, z]), abc, apex])
    return pts, abc, u, g


@register("ulp_near_coplanar", description="ulp grid in the plane of a seeded integer triangle, inside a tetrahedron",
          degeneracy="points within rounding of a face plane: orient3d's sign is noise over the grid",
          params={"precision": Param(None, None, "choice", "float64", "ulp of which precision",
                                     ("float64", "float32"))},
          n_range=(8, 1000), theme=THEME)
def ulp_near_coplanar(n: int, seed: int, *, precision: str) -> np.ndarray:
    """N = g² + 4 with g = max(2, ⌊√(n-4)⌋)."""
    return coplanar_grid(n, seed, precision)[0]
