"""Clustered and nearly coincident points: clusters whose radius is below, at or above ε around
the vertices of a polytope, and point pairs a chosen multiple of ε apart. Quickhull must merge a
cluster into one vertex (or keep its extreme points) without building slivers between them.
"""
from __future__ import annotations

import numpy as np

from ..registry import Param, register
from ..units import talk_epsilon
from ._common import POLYTOPES, PRECISION_PARAM_DOC, in_ball, rng_for, unit_vectors

THEME = "clusters"
POLY_CHOICES = tuple(POLYTOPES)


def clustered_shape(n: int, seed: int, *, polytope: str, size: float, radius_eps: float,
                    distribution: str, include_centre: bool,
                    precision: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Returns (points, centres, owner, radius): ``max(1, n // V)`` points per vertex of the
    polytope (scaled by ``size``), each within ``radius = radius_eps · ε(vertices)`` of its
    centre ``centres[owner[i]]``; ``distribution`` ``sphere`` puts them exactly at that distance
    (up to rounding), ``ball`` uniformly inside. ``include_centre`` makes each cluster's first
    point the vertex itself."""
    rng = rng_for(seed)
    centres = POLYTOPES[polytope] * size
    radius = radius_eps * talk_epsilon(centres, precision)
    per = max(1, n // len(centres))
    owner = np.repeat(np.arange(len(centres)), per)
    if distribution == "sphere":
        off = unit_vectors(rng, len(owner)) * radius
    else:
        off = in_ball(rng, len(owner), radius)
    if include_centre:
        off[::per] = 0.0
    return centres[owner] + off, centres, owner, radius


@register("clustered", description="clusters of radius k·ε around the vertices of a polytope",
          degeneracy="near-coincident points: radius below/at/above ε must collapse or survive",
          params={
              "polytope": Param(None, None, "choice", "cube", "which polytope's vertices", POLY_CHOICES),
              "size": Param(1e-3, 1e4, "log", 1.0, "scale of the polytope"),
              "radius_eps": Param(1e-3, 1e3, "log", 1.0, "cluster radius in multiples of ε"),
              "distribution": Param(None, None, "choice", "ball", "inside the ball or on its sphere",
                                    ("ball", "sphere")),
              "include_centre": Param(None, None, "bool", False, "the vertex itself is in each cluster"),
              "precision": Param(None, None, "choice", "float32", PRECISION_PARAM_DOC,
                                 ("float32", "float64")),
          }, n_range=(4, 1000), theme=THEME)
def clustered(n: int, seed: int, **params) -> np.ndarray:
    return clustered_shape(n, seed, **params)[0]


def coincident_pairs_shape(n: int, seed: int, *, size: float, separation_eps: float,
                           base: str, precision: str) -> tuple[np.ndarray, float]:
    """Returns (points, separation): ``m = max(2, n // 2)`` base points (on a sphere or in a
    cube of ``size``), then their twins at exactly ``separation = separation_eps · ε(base)`` (up
    to rounding) in seeded directions; rows i and i + m are a pair."""
    rng = rng_for(seed)
    m = max(2, n // 2)
    if base == "sphere":
        pts = unit_vectors(rng, m) * size
    else:
        pts = rng.uniform(-size, size, (m, 3))
    sep = separation_eps * talk_epsilon(pts, precision)
    twins = pts + unit_vectors(rng, m) * sep
    return np.vstack([pts, twins]), sep


@register("coincident_pairs", description="point pairs exactly k·ε apart (rbox's nearly coincident points)",
          degeneracy="nearly coincident vertices: a pair's edge is shorter than the plane thickness",
          params={
              "size": Param(1e-3, 1e4, "log", 1.0, "radius of the base sphere / half cube edge"),
              "separation_eps": Param(1e-3, 1e3, "log", 1.0, "pair distance in multiples of ε"),
              "base": Param(None, None, "choice", "sphere", "where the base points lie",
                            ("sphere", "cube")),
              "precision": Param(None, None, "choice", "float32", PRECISION_PARAM_DOC,
                                 ("float32", "float64")),
          }, n_range=(4, 1000), theme=THEME)
def coincident_pairs(n: int, seed: int, **params) -> np.ndarray:
    return coincident_pairs_shape(n, seed, **params)[0]
