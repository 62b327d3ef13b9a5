"""The Akl–Toussaint throw-away (initial.h) never discards a point the hull needs.

From 1024 points on, points deeper than 4ε inside the hull of the extreme points along 13
directions skip the conflict lists; a ball inside those planes decides most of them with one
test. A discarded hull vertex would end outside the result, so each case is built with the
safety nets off (the final containment pass would re-insert it and hide the bug) and must still
have every input point within 2ε of the hull (``check_ok_hull``).
"""
import os
import sys
import zlib

import numpy as np
import pytest

from qhlab.hull_impl import quickhull

sys.path.insert(0, os.path.dirname(__file__))
from test_hull_impl_checks import check_ok_hull  # noqa: E402


def ball(rng, n):
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1)[:, None] * rng.random(n)[:, None] ** (1 / 3)


def cube_surface(rng, n):
    # points on the faces of the cube: on the filter polytope's own planes, kept by the margin
    p = rng.random((n, 3)) * 2 - 1
    axis = rng.integers(0, 3, n)
    p[np.arange(n), axis] = np.sign(p[np.arange(n), axis])
    return p


def octahedron_surface(rng, n):
    # |x| + |y| + |z| = 1: every point on a space-diagonal plane of the filter
    p = rng.normal(size=(n, 3))
    return p / np.abs(p).sum(axis=1)[:, None]


def shell(rng, n):
    # a thin spherical shell just outside the filter's ball: the ball must not eat it
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1)[:, None] * (0.9 + 0.1 * rng.random(n)[:, None])


FAMILIES = {
    "ball": ball,
    "cube": lambda rng, n: rng.random((n, 3)) * 2 - 1,
    "gaussian": lambda rng, n: rng.normal(size=(n, 3)),
    "cube_surface": cube_surface,
    "octahedron_surface": octahedron_surface,
    "shell": shell,
    "ball_off_origin": lambda rng, n: ball(rng, n) + 1e4,
    "slab": lambda rng, n: (rng.random((n, 3)) * [1, 1, 1e-4]),
}


# float32 slabs and far-off-origin balls bend merged faces past 2ε once the safety nets are off
# (status failed, with or without the filter): judged in float64 only
CASES = [(f, p) for f in sorted(FAMILIES) for p in ("float32", "float64")
         if not (p == "float32" and f in ("slab", "ball_off_origin"))]


@pytest.mark.parametrize("family,precision", CASES)
def test_throw_away_keeps_every_needed_point(family, precision):
    rng = np.random.default_rng(zlib.crc32(family.encode()))
    p = FAMILIES[family](rng, 6000)
    h = quickhull(p, precision=precision, safety_nets=False)
    check_ok_hull(p, h)


def test_throw_away_is_active_on_large_inputs_only():
    rng = np.random.default_rng(3)
    p = ball(rng, 20000)
    h = quickhull(p)
    assert h.status == "ok"
    # a uniform ball loses most of its points to the filter (≈ 3/4), none of them hull vertices
    assert h.stats["prefiltered"] > 10000
    small = quickhull(p[:1000])
    assert small.stats["prefiltered"] == 0
    assert quickhull(p, epsilon="exact").stats["prefiltered"] == 0


def test_throw_away_gives_the_same_hull_as_the_full_search():
    # the filter only skips points strictly inside: the hull of the kept points is the hull
    rng = np.random.default_rng(11)
    p = ball(rng, 5000)
    h = quickhull(p, precision="float64")
    # the same points with the hull vertices first and the rest after, below the 1024 threshold
    # for the rest: build on the vertices plus 300 interior points, compare vertex sets
    keep = np.concatenate([h.vertex_ids, np.setdiff1d(np.arange(len(p)), h.vertex_ids)[:300]])
    g = quickhull(p[keep], precision="float64")
    assert g.stats["prefiltered"] == 0
    assert sorted(keep[g.vertex_ids].tolist()) == h.vertex_ids.tolist()
