"""Plane fitting and the distance kernels (dense, nearest-vertex candidates, numpy fallback)."""
from __future__ import annotations

import numpy as np

from qhlab.oracles import check, exact_hull, geometry
from qhlab.oracles.inputs import from_lists


def sphere(n, seed=0):
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


def test_newell_plane_of_a_tilted_square():
    p = np.array([[0, 0, 0], [1, 0, 1], [1, 1, 1], [0, 1, 0]], float)
    fp = geometry.face_planes(p, from_lists([[0, 1, 2, 3]]))
    assert np.allclose(fp.normal[0], [-1 / np.sqrt(2), 0, 1 / np.sqrt(2)])
    assert np.isclose(fp.area[0], np.sqrt(2)) and np.isclose(fp.d[0], 0)


def test_candidate_distances_match_dense_near_the_surface():
    p = sphere(2000)
    h = exact_hull(p)
    polys = from_lists(h.faces)
    rng = np.random.default_rng(1)
    q = sphere(500, seed=2) * rng.uniform(0.95, 1.05, (500, 1))
    dense = geometry.max_plane_distance(q, h.planes)
    old = geometry.DENSE_LIMIT
    try:
        geometry.DENSE_LIMIT = 0
        near = geometry.max_plane_distance(q, h.planes, points=p, polys=polys)
    finally:
        geometry.DENSE_LIMIT = old
    assert (near <= dense + 1e-15).all()           # a subset of planes never overestimates
    assert np.allclose(near, dense, atol=1e-12)     # and near the surface finds the true maximum


def test_big_hull_uses_candidates_and_still_finds_a_lost_vertex():
    p = sphere(3000, seed=4)
    h = exact_hull(p)
    assert len(h.vertex_ids) * len(h.faces) > geometry.DENSE_LIMIT
    faces = [np.asarray(f) for f in h.faces]
    assert check(p, faces, epsilon=None) == []
    # drop vertex 0: re-hull the rest
    rest = np.arange(1, len(p))
    sub = exact_hull(p[rest])
    broken = [rest[f] for f in sub.faces]
    found = {f.oracle: f for f in check(p, broken, epsilon=None)}
    assert found["lost_vertex"].elements == [0] and 0 in found["containment"].elements


def test_numpy_fallback_matches_the_kernel():
    p = sphere(300)
    h = exact_hull(p)
    q = np.random.default_rng(3).normal(size=(50, 3))
    fast = geometry.max_plane_distance(q, h.planes)
    old = geometry._kernel
    try:
        geometry._kernel = None
        slow = geometry.max_plane_distance(q, h.planes)
    finally:
        geometry._kernel = old
    assert np.allclose(fast, slow, rtol=0, atol=1e-15)
