"""Oracle ``convexity``, polygon part (strict mode): a merged face with a reflex corner is found,
in the face's own plane, with its depth in units of ε; correct hulls (Qhull facets, the exact CGAL
hull, our hull on regular shapes) stay quiet, and so do corners within ε of straight."""
from __future__ import annotations

import numpy as np
import pytest

from qhlab.oracles import check
from qhlab.oracles.convexity import check_reflex_corners, corner_reflex_depth
from qhlab.oracles.geometry import face_planes
from qhlab.oracles.inputs import as_epsilon, as_polygons

try:
    from .test_oracles_cases import SHAPES, SOURCES, ball, cube, ours_polygons, prism
except ImportError:
    from test_oracles_cases import SHAPES, SOURCES, ball, cube, ours_polygons, prism


def reflex(findings, severity=None):
    return [f for f in findings if f.oracle == "convexity" and "reflex polygon corner" in f.message
            and (severity is None or f.severity == severity)]


# --- a box whose top face is notched ------------------------------------------------------------

BOX = np.array([[x, y, z] for z in (-1.0, 1.0) for y in (-1.0, 1.0) for x in (-1.0, 1.0)])
# 0..3 bottom (-1,-1) (1,-1) (-1,1) (1,1); 4..7 top in the same order


def notched_box(depth: float):
    """The box [-1, 1]^3 plus a point N = (0, 1 − depth, 1) on its top plane: the top face is the
    pentagon 4 5 7 N 6 (reflex at N by exactly ``depth`` when depth > 0) and the notch is filled
    by the coplanar triangle 7 6 N. Closed, consistently oriented, every face flat; only the top
    pentagon's corner N is wrong (and, in strict mode, the unmerged coplanar edge 7–6; N has
    only two faces, which ``vertex_degree`` reports)."""
    p = np.vstack([BOX, [[0.0, 1.0 - depth, 1.0]]])
    faces = [[0, 2, 3, 1],          # bottom z = -1
             [4, 5, 7, 8, 6],       # top z = +1 with the notch corner 8
             [7, 6, 8],             # the notch, coplanar with the top
             [0, 1, 5, 4],          # y = -1
             [2, 6, 7, 3],          # y = +1
             [0, 4, 6, 2],          # x = -1
             [1, 3, 7, 5]]          # x = +1
    return p, faces


def eps_of(p):
    return as_epsilon(None, p)[1]


def test_notched_box_is_a_closed_flat_surface_apart_from_the_notch():
    p, faces = notched_box(0.1)
    got = check(p, faces, epsilon=None)
    assert {f.oracle for f in got} == {"convexity", "vertex_degree"}
    (f,) = reflex(got)
    assert f.severity == "error" and "reflex polygon corner" in f.message
    assert f.elements == [1]
    assert f.measure == pytest.approx(0.1 / eps_of(p), rel=1e-9)


def test_strict_mode_only():
    # weak mode accepts pieces of faces (module docstring): the notch is a coplanar piece
    p, faces = notched_box(1e-3)
    assert [f.elements for f in reflex(check(p, faces, epsilon=None), "error")] == [[1]]
    assert reflex(check(p, faces, epsilon=None, convexity="weak")) == []


@pytest.mark.parametrize("units, severity", [(0.5, None), (0.99, None), (1.5, "warning"),
                                              (1.99, "warning"), (2.5, "error"), (50.0, "error")])
def test_thresholds_in_units_of_epsilon(units, severity):
    eps = 1e-6  # a fat-plane thickness, well above the coordinates' resolution
    p, faces = notched_box(units * eps)
    got = reflex(check(p, faces, epsilon=eps))
    if severity is None:
        assert got == []
    else:
        assert [f.severity for f in got] == [severity]
        assert got[0].measure == pytest.approx(units, rel=1e-6)


def test_default_epsilon_is_the_unit():
    p0, _ = notched_box(0.0)
    p, faces = notched_box(8.0 * eps_of(p0))
    (f,) = reflex(check(p, faces, epsilon=None))
    assert f.severity == "error" and f.measure == pytest.approx(8.0, rel=0.05)


def test_k_moves_the_error_threshold():
    p0, _ = notched_box(0.0)
    p, faces = notched_box(3.0 * eps_of(p0))
    assert [f.severity for f in reflex(check(p, faces, epsilon=None, k=2.0))] == ["error"]
    assert [f.severity for f in reflex(check(p, faces, epsilon=None, k=4.0))] == ["warning"]


def test_epsilon_given_is_the_unit():
    p, faces = notched_box(1e-3)
    assert reflex(check(p, faces, epsilon=1e-2)) == []
    (f,) = reflex(check(p, faces, epsilon=4e-4))
    assert f.severity == "error" and f.measure == pytest.approx(2.5, rel=1e-9)


def test_convex_and_straight_corners_are_quiet():
    # depth < 0: N bulges outward past the y = 1 edge, a convex corner (other oracles object: N is
    # outside the side face, but the polygon itself is convex); depth = 0: a straight corner.
    for depth in (-0.1, 0.0):
        p, faces = notched_box(depth)
        assert reflex(check(p, faces, epsilon=None)) == []


def test_corner_depth_is_measured_in_the_face_plane():
    # tilt the whole notched box: the depth is a distance within the plane, not along an axis
    p, faces = notched_box(0.05)
    a, b = 0.3, 1.1
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    rz = np.array([[np.cos(b), -np.sin(b), 0], [np.sin(b), np.cos(b), 0], [0, 0, 1]])
    q = p @ (rz @ rx).T * 7.0 + np.array([3.0, -2.0, 5.0])
    polys = as_polygons(faces)
    depth = corner_reflex_depth(q, polys, face_planes(q, polys))
    top = slice(polys.offsets[1], polys.offsets[2])
    assert depth[top].max() == pytest.approx(0.35, rel=1e-9)  # 0.05 scaled by 7, at corner N
    assert np.argmax(depth[top]) == 3
    # every other corner is convex (negative) or on a straight run
    assert (np.delete(depth, np.arange(top.start, top.stop)[3]) <= 1e-12).all()


def test_spike_corner_is_not_overstated():
    # a polygon a, b, a' with a ≈ a': the corner at the spike tip b is on the polygon's convex hull;
    # its depth is bounded by |a − a'|, not the (ill-defined) distance from the line a a'.
    p = np.array([[0, 0, 0], [4, 0, 0], [4, 1, 0], [2, 1, 0], [2, 5, 0], [2 - 1e-9, 1, 0],
                  [0, 1, 0]], float)
    polys = as_polygons([[0, 1, 2, 3, 4, 5, 6]])
    fp = face_planes(p, polys)
    fp.normal[:] = [0.0, 0.0, 1.0]
    depth = corner_reflex_depth(p, polys, fp)
    assert depth[4] <= 1e-9 + 1e-15
    # the spike's base corners are reflex (the spike leaves the rectangle): found (depth 8/√20 ≈ 1.79)
    assert depth[3] == pytest.approx(8 / np.sqrt(20)) and depth[5] == pytest.approx(8 / np.sqrt(20))


def test_triangles_and_empty_input_are_never_reflex():
    p = cube(0)
    tris = [[0, 1, 2]]
    polys = as_polygons(tris)
    assert check_reflex_corners(p, polys, face_planes(p, polys), 1e-9) == []
    polys = as_polygons([])
    assert corner_reflex_depth(p, polys, face_planes(p, polys)).shape == (0,)


# --- quiet on correct hulls -------------------------------------------------------------------
# Peers are judged in weak mode, where this check does not run; their polygons are judged here
# directly, to show the measure itself is quiet on convex facets.

def reflex_direct(points, faces, eps):
    polys = as_polygons(faces)
    return check_reflex_corners(points, polys, face_planes(points, polys), eps)


@pytest.mark.parametrize("source", sorted(SOURCES))
@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_quiet_on_qhull_and_cgal_polygons(shape, source):
    p = SHAPES[shape]()
    faces = SOURCES[source](p)
    assert max(len(f) for f in faces) >= 3
    assert reflex_direct(p, faces, eps_of(p)) == []


@pytest.mark.parametrize("name", ["qhull", "cgal", "manifold3d"])
def test_quiet_on_peer_adapters_over_campaign_cases(name):
    from qhlab.generators.cases import draw_cases
    from qhlab.harness.adapters import get_adapter
    from qhlab.oracles.inputs import talk_epsilon

    ad = get_adapter(name)
    for case in draw_cases(7, 0, 25):
        try:
            r = ad.build(case.points)
        except (ImportError, ModuleNotFoundError):
            pytest.skip(f"{name} is not installed")
        except Exception:  # the peer's own failure is not this oracle's business
            continue
        if r.status != "ok":
            continue
        eps = talk_epsilon(case.points)
        if np.isfinite(r.epsilon):
            eps = max(eps, float(r.epsilon))
        got = reflex_direct(case.points, r.faces, eps)
        assert got == [], (name, case.generator, [f.message for f in got])


@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("shape", [cube, prism, ball], ids=["cube", "prism", "ball"])
def test_quiet_on_our_hull_of_regular_shapes(shape, precision):
    p = shape()
    h = ours_polygons(p, precision)
    assert reflex(check(p, hull=h, epsilon=h.epsilon)) == []


def test_quiet_on_box_face_with_corners_within_eps_of_straight():
    # the top/back edge of the box carries 30 corners jittered by up to ε/2 across it (so each is
    # within ε of the line through its neighbours), shared by
    # the top face and the y = +1 face: a fat hull's straight run, not a reflex corner
    eps = 1e-6
    rng = np.random.default_rng(5)
    x = np.sort(rng.uniform(-0.9, 0.9, 30))[::-1]
    run = np.column_stack([x, 1.0 + rng.uniform(-0.45, 0.45, 30) * eps, np.ones(30)])
    p = np.vstack([BOX, run])
    ids = list(range(8, 38))
    faces = [[0, 2, 3, 1], [4, 5, 7, *ids, 6], [0, 1, 5, 4], [2, 6, *ids[::-1], 7, 3],
             [0, 4, 6, 2], [1, 3, 7, 5]]
    got = check(p, faces, epsilon=eps, oracles=["convexity", "planarity", "integrity"])
    assert [f for f in got if f.severity == "error"] == [] and reflex(got) == []
    polys = as_polygons(faces)
    depth = corner_reflex_depth(p, polys, face_planes(p, polys))
    assert 0.2 * eps < depth.max() <= 0.9 * eps  # some corners are reflex, all within ε


def test_qt_fold_is_a_notched_facet_that_weak_mode_accepts():
    # Qhull keeps a vertex lying inside a facet (tests/test_harness_adapters.py QT_FOLD); the facet
    # rebuilt from its Qt triangles is an arrowhead whose notch is a coplanar facet: a correct
    # surface in weak mode, a reflex corner as a polygon
    try:
        from .test_harness_adapters import QT_FOLD
    except ImportError:
        from test_harness_adapters import QT_FOLD
    from qhlab.harness.adapters import get_adapter

    ad = get_adapter("qhull")
    r = ad.build(QT_FOLD)
    (f,) = reflex_direct(QT_FOLD, r.faces, r.epsilon)
    assert f.severity == "error" and len(r.faces[f.elements[0]]) == 4
    assert reflex(check(QT_FOLD, r.faces, epsilon=r.epsilon, convexity=ad.convexity)) == []


# Our float64 hull of 6 points (draw_case(7, 271) lattice, shrunk): a slab about ε thick whose face
# 3 0 1 5 is notched at 5 by 0.2 units, every vertex within 1.01ε of every face plane, so no edge
# or containment test sees it. Faces as the hull returned them (kept here so the oracle's verdict
# does not depend on hull_impl).
SLAB = np.array([[2.333333333333346, -6.333333333333341, 5.333333333333301],
                 [4.999999999999975, -5.0000000000000115, 7.999999999999975],
                 [1.6666666666666734, -8.666666666666629, 2.6666666666666714],
                 [5.666666666666648, -6.6666666666666305, 6.6666666666666305],
                 [4.999999999999972, -7.999999999999991, 5.000000000000031],
                 [7.0000000000000115, -7.000000000000015, 6.999999999999971]])
SLAB_FACES = [[1, 0, 2, 4], [5, 1, 4], [3, 0, 1, 5], [2, 3, 5, 4], [3, 2, 0]]
SLAB_EPS = 1.5765166949677188e-14


def test_fires_on_a_notched_merged_face_of_a_thin_slab():
    got = check(SLAB, SLAB_FACES, epsilon=SLAB_EPS)
    assert [f for f in got if f.severity == "error" and not reflex([f])] == []
    (f,) = reflex(got)
    assert f.severity == "error" and f.elements == [2] and f.measure > 1e12
    assert reflex(check(SLAB, SLAB_FACES, epsilon=SLAB_EPS, convexity="weak")) == []
