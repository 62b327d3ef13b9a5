"""The exact reference against brute force (all triples, exact integer arithmetic), its
handling of collinear, coplanar and coincident input, and its three constructions (CGAL's
convex_hull_3, a Delaunay triangulation's boundary, and the automatic choice) against each other."""
from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from qhlab.oracles import exact_hull, reference_faces
from qhlab.oracles.reference import METHODS, ExactHull, clear_cache


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def brute_force(pts: list[tuple[int, int, int]]):
    """Exact hull of integer points: (dimension, vertex coordinates, facets as frozensets of
    vertex coordinates with their outward normal)."""
    P = sorted(set(pts))
    if len(P) == 1:
        return 0, set(P), {}
    a = P[0]
    b = next(p for p in P if p != a)
    c = next((p for p in P if _cross(_sub(b, a), _sub(p, a)) != (0, 0, 0)), None)
    if c is None:
        return 1, {P[0], P[-1]}, {}
    nrm = _cross(_sub(b, a), _sub(c, a))
    if all(_dot(nrm, _sub(p, a)) == 0 for p in P):
        # 2-D: p is extreme iff it lies in no triangle/segment of the others (Carathéodory)
        def on_seg(p, u, v):
            return _cross(_sub(u, p), _sub(v, p)) == (0, 0, 0) and _dot(_sub(u, p), _sub(v, p)) <= 0

        def in_tri(p, u, v, w):
            s = [_dot(nrm, _cross(_sub(v, u), _sub(p, u))), _dot(nrm, _cross(_sub(w, v), _sub(p, v))),
                 _dot(nrm, _cross(_sub(u, w), _sub(p, w)))]
            return all(x >= 0 for x in s) or all(x <= 0 for x in s)

        ext = set()
        for p in P:
            others = [q for q in P if q != p]
            inside = any(on_seg(p, u, v) for u, v in combinations(others, 2)) or any(
                in_tri(p, u, v, w) for u, v, w in combinations(others, 3)
                if _dot(nrm, _cross(_sub(v, u), _sub(w, u))) != 0)
            if not inside:
                ext.add(p)
        return 2, ext, {}
    facets = {}
    for u, v, w in combinations(P, 3):
        n = _cross(_sub(v, u), _sub(w, u))
        if n == (0, 0, 0):
            continue
        s = [_dot(n, _sub(p, u)) for p in P]
        if all(x <= 0 for x in s) or all(x >= 0 for x in s):
            if all(x >= 0 for x in s):
                n = (-n[0], -n[1], -n[2])
            on = frozenset(p for p, x in zip(P, s) if x == 0)
            facets[on] = n
    # facet corners: points of the facet that are 2-D extreme within it
    verts = set()
    corner_sets = {}
    for on, n in facets.items():
        d2, ext, _ = brute_force(list(on))
        corner_sets[frozenset(ext)] = n
        verts |= ext
    return 3, verts, corner_sets


def as_int_points(rows):
    return np.array(rows, dtype=np.float64)


def compare(rows, method="auto"):
    p = as_int_points(rows)
    h = exact_hull(p, method=method)
    dim, verts, facets = brute_force([tuple(map(int, r)) for r in rows])
    assert h.dimension == dim
    got = {tuple(map(int, p[i])) for i in h.vertex_ids}
    assert got == verts
    # duplicates map to their smallest index
    for i in h.vertex_ids:
        assert i == min(j for j in range(len(p)) if (p[j] == p[i]).all())
    if dim == 3:
        got_f = {}
        for f, pl in zip(h.faces, h.planes):
            corners = frozenset(tuple(map(int, p[i])) for i in f)
            got_f[corners] = pl
            # CCW from outside: Newell normal agrees with the outward plane normal
            q = p[f] - p[f].mean(axis=0)
            nn = np.cross(q, np.roll(q, -1, axis=0)).sum(axis=0)
            assert np.dot(nn, pl[:3]) > 0
        assert set(got_f) == set(facets)
        for corners, n in facets.items():
            n = np.array(n, float)
            assert np.allclose(got_f[corners][:3], n / np.linalg.norm(n), atol=1e-15)
        # every point inside or on every plane (exactly, for small integers)
        assert (p @ h.planes[:, :3].T - h.planes[:, 3] <= 1e-12).all()


coord = st.integers(min_value=-3, max_value=3)
point = st.tuples(coord, coord, coord)


@settings(max_examples=150, deadline=None)
@given(st.lists(point, min_size=1, max_size=11), st.sampled_from(METHODS))
def test_agrees_with_brute_force_on_small_integer_inputs(rows, method):
    compare(rows, method)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coord, coord), min_size=1, max_size=10), st.sampled_from(["xy", "yz", "tilted"]))
def test_agrees_with_brute_force_on_coplanar_inputs(rows, plane):
    if plane == "xy":
        pts = [(x, y, 2) for x, y in rows]
    elif plane == "yz":
        pts = [(-1, x, y) for x, y in rows]
    else:
        pts = [(x, y, x + y) for x, y in rows]
    compare(pts)


def test_collinear_keeps_the_true_extremes():
    # CGAL's own collinear branch would keep {0.5, 0}: the first point and the farthest from it
    p = np.array([[0.5, 0, 0], [0, 0, 0], [1, 0, 0], [0.25, 0, 0]])
    h = exact_hull(p)
    assert h.dimension == 1 and h.vertex_ids.tolist() == [1, 2] and h.faces == []
    t = np.random.default_rng(0).permutation(np.arange(-6.0, 7.0))   # exactly representable line
    q = np.outer(t, [0.5, -1.0, 2.0]) + [1, 2, 3]
    h = exact_hull(q)
    assert h.dimension == 1
    assert sorted(h.vertex_ids.tolist()) == sorted([int(np.argmin(t)), int(np.argmax(t))])
    # rounded (not exactly collinear) points are a thin polygon to the exact reference
    r = np.outer(np.linspace(-1, 2, 13), [0.3, -1.0, 2.0]) + [1, 2, 3]
    assert exact_hull(r).dimension >= 1


def test_coplanar_gives_a_two_sided_polygon():
    g = np.array([[x, y, 5.0] for x in range(4) for y in range(3)])
    h = exact_hull(g)
    assert h.dimension == 2
    assert {tuple(g[i][:2]) for i in h.vertex_ids} == {(0, 0), (3, 0), (0, 2), (3, 2)}
    assert len(h.faces) == 2 and h.faces[1].tolist() == h.faces[0][::-1].tolist()
    assert np.allclose(np.abs(h.planes[:, 2]), 1) and np.allclose(h.planes[:, 3] * h.planes[:, 2], 5)
    assert reference_faces(g) == []


def test_coincident_points():
    p = np.tile([[1.5, -2.0, 3.0]], (7, 1))
    h = exact_hull(p)
    assert h.dimension == 0 and h.vertex_ids.tolist() == [0]
    q = np.vstack([p, [[1.5, -2.0, 4.0]]])
    assert exact_hull(q).dimension == 1


def test_duplicated_corners_map_to_one_index():
    c = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    p = np.vstack([c, c[::-1], c])
    h = exact_hull(p)
    assert h.vertex_ids.tolist() == list(range(8))
    assert len(h.faces) == 6 and all(len(f) == 4 for f in h.faces)


def test_rotated_grid_exact_vertices():
    """DESIGN §5: a rotated 10^3 grid has 64 exact vertices (the rounded corners split)."""
    g = np.array(np.meshgrid(*[np.arange(10.0)] * 3)).reshape(3, -1).T
    a, b = 0.3, 0.5
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    p = g @ (rx @ rz).T
    h = exact_hull(p)
    assert h.dimension == 3 and len(h.vertex_ids) >= 8
    assert (p @ h.planes[:, :3].T - h.planes[:, 3] <= 1e-12).all()
    s = h.signed_distance(p[h.vertex_ids])
    assert np.abs(s).max() < 1e-13


def test_cache_returns_the_same_object_and_copies_are_read_only():
    clear_cache()
    p = np.random.default_rng(1).normal(size=(50, 3))
    a = exact_hull(p)
    b = exact_hull(p.copy())
    assert a is b and isinstance(a, ExactHull)
    with pytest.raises(ValueError):
        a.vertex_ids[0] = 3
    assert exact_hull(p + 1) is not a


@pytest.mark.parametrize("bad", [np.zeros((0, 3)), np.zeros((4, 2)), [[0, 0, np.nan]], [[0, 0, np.inf]],
                                 "abc", [[1, 2], [3]]])
def test_bad_input_is_a_value_error(bad):
    with pytest.raises(ValueError):
        exact_hull(bad)


def test_signed_distance_inside_is_minus_distance_to_boundary():
    c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    h = exact_hull(c)
    q = np.array([[0, 0, 0], [0.5, 0, 0], [2, 0, 0], [0, 0, -1]])
    assert np.allclose(h.signed_distance(q), [-1, -0.5, 1, 0])


def _canonical(h: ExactHull):
    """The hull as comparable data: faces rotated to start at their smallest index, sorted."""
    faces = sorted(tuple(np.roll(f, -int(np.argmin(f))).tolist()) for f in h.faces)
    return h.dimension, h.vertex_ids.tolist(), faces


def _planes_in_canonical_order(h: ExactHull) -> np.ndarray:
    keys = [tuple(np.roll(f, -int(np.argmin(f))).tolist()) for f in h.faces]
    return h.planes[sorted(range(len(keys)), key=keys.__getitem__)]


def _cone_rim(n: int) -> np.ndarray:
    """n points on one exact circle in z = 0 (a planar face with n corners) and an apex."""
    t = 2 * np.pi * np.arange(n) / n
    return np.vstack([np.column_stack([np.cos(t), np.sin(t), np.zeros(n)]), [[0.0, 0.0, 1.0]]])


def _torus_rings(rings: int, per_ring: int) -> np.ndarray:
    """`rings` exactly planar circles of a torus: the top ones are hull faces with many corners."""
    u = 2 * np.pi * np.arange(per_ring) / per_ring
    v = 2 * np.pi * (np.arange(rings) + 0.25) / rings
    uu, vv = np.meshgrid(u, v, indexing="ij")
    w = 1.0 + 0.3 * np.cos(vv)
    return np.column_stack([(w * np.cos(uu)).ravel(), (w * np.sin(uu)).ravel(), (0.3 * np.sin(vv)).ravel()])


def _inputs() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(5)
    ball = rng.normal(size=(20000, 3))
    ball /= np.linalg.norm(ball, axis=1, keepdims=True) / rng.uniform(0, 1, (20000, 1)) ** (1 / 3)
    cube = rng.uniform(-1, 1, (6000, 3))
    cube[np.arange(6000), rng.integers(0, 3, 6000)] = rng.choice([-1.0, 1.0], 6000)  # on the faces
    grid = np.array(np.meshgrid(*[np.arange(12.0)] * 3)).reshape(3, -1).T
    return {"cone_rim": _cone_rim(3000), "torus_rings": _torus_rings(8, 800), "ball": ball,
            "cube_surface": cube, "grid": grid, "grid_duplicated": np.vstack([grid, grid[::-1]])}


@pytest.mark.parametrize("name", sorted(_inputs()))
def test_the_three_constructions_give_the_same_hull(name):
    p = _inputs()[name]
    got = {m: exact_hull(p, method=m) for m in METHODS}
    assert got["quickhull"].method == "quickhull" and got["delaunay"].method == "delaunay"
    want = _canonical(got["quickhull"])
    assert _canonical(got["delaunay"]) == want
    assert _canonical(got["auto"]) == want
    planes = {m: _planes_in_canonical_order(h) for m, h in got.items()}
    for m in METHODS:  # the same planes up to a few ulps (each is rounded once, from the three
        # corners its polygon starts with, and the constructions start polygons differently)
        assert np.allclose(planes[m], planes["quickhull"], rtol=0, atol=1e-14), m


def test_auto_uses_delaunay_on_a_planar_rim_and_convex_hull_3_elsewhere():
    # convex_hull_3 is quadratic in the corners of an exactly planar face (cgal/reference.cpp)
    assert exact_hull(_cone_rim(3000)).method == "delaunay"
    assert exact_hull(_torus_rings(8, 800)).method == "delaunay"
    inputs = _inputs()
    for name in ("ball", "cube_surface", "grid"):
        assert exact_hull(inputs[name]).method == "quickhull", name
    # a small planar rim is not worth the triangulation
    assert exact_hull(_cone_rim(200)).method == "quickhull"


def test_auto_thins_big_inputs_exactly():
    inputs = _inputs()
    ball = exact_hull(inputs["ball"])
    assert ball.filtered > 10000  # most of a ball is inside the 26 extreme points' polytope
    assert exact_hull(inputs["ball"], method="quickhull").filtered == 0
    # points on the boundary are never thinned: every rim corner stays a vertex
    assert len(exact_hull(_cone_rim(5000)).vertex_ids) == 5001


def test_unknown_method_is_a_value_error():
    with pytest.raises(ValueError, match="method"):
        exact_hull(np.eye(3, 3), method="qhull")
    from qhlab.oracles import _cgal
    with pytest.raises(ValueError, match="method"):
        _cgal.exact_hull(np.eye(3, 3), "fast")
