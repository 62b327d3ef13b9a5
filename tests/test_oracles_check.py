"""Every oracle both ways: quiet on correct hulls from independent sources, firing on hulls broken
on purpose (each broken kind of issue 3)."""
from __future__ import annotations

import numpy as np
import pytest

from qhlab.oracles import ORACLES, Finding, check

try:
    from .test_oracles_cases import (SHAPES, SOURCES, FakeHull, concave_tent, cube, dropped_extreme,
                                     duplicated_face, flipped_face, merged_nonplanar, missing_face,
                                     ours_polygons, prism, pulled_vertex, qhull_polygons, qhull_triangles,
                                     vertex_on_edge)
except ImportError:
    from test_oracles_cases import (SHAPES, SOURCES, FakeHull, concave_tent, cube, dropped_extreme,
                                    duplicated_face, flipped_face, merged_nonplanar, missing_face,
                                    ours_polygons, prism, pulled_vertex, qhull_polygons, qhull_triangles,
                                    vertex_on_edge)


def fired(findings, severity="error"):
    return {f.oracle for f in findings if f.severity == severity}


# --- quiet on correct hulls -------------------------------------------------------------------

@pytest.mark.parametrize("source", sorted(SOURCES))
@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_quiet_on_correct_polygon_hulls(shape, source):
    p = SHAPES[shape]()
    faces = SOURCES[source](p)
    assert check(p, faces, epsilon=None) == []


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_quiet_on_correct_hull_with_half_edge_mesh(shape):
    p = SHAPES[shape]()
    h = FakeHull(qhull_polygons(p))
    assert check(p, epsilon=None, hull=h) == []


@pytest.mark.parametrize("shape", ["ball", "cube"])
def test_triangulated_hull_quiet_in_weak_mode_and_flagged_coplanar_in_strict(shape):
    p = SHAPES[shape]()
    tris = qhull_triangles(p)
    assert check(p, tris, epsilon=None, convexity="weak") == []
    strict = check(p, tris, epsilon=None, convexity="strict")
    if shape == "cube":   # the cube's square faces come as two coplanar triangles each
        assert fired(strict) == {"convexity"}
        (f,) = strict
        assert "coplanar" in f.message and len(f.elements) == 12
    else:                 # random ball points: no coplanar pairs
        assert strict == []


@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_quiet_on_our_quickhull(shape, precision):
    p = SHAPES[shape]()
    h = ours_polygons(p, precision)
    findings = check(p, h.faces, epsilon=h.epsilon, hull=h)
    assert [f for f in findings if f.severity == "error"] == []


def test_quiet_on_a_fat_hull_at_its_own_epsilon():
    """A hull built with a merge radius: corners jittered by less than ε stay one quad per face."""
    rng = np.random.default_rng(5)
    p = cube(30)
    eps = 1e-6
    p[:8] += rng.uniform(-0.2 * eps, 0.2 * eps, size=(8, 3))
    faces = qhull_polygons(cube(0))          # topology of the unjittered cube: 6 quads
    findings = check(p, faces, epsilon=eps)
    assert [f for f in findings if f.severity == "error"] == []


# --- fires on broken hulls --------------------------------------------------------------------

@pytest.fixture(params=["cube", "prism"])
def hull(request):
    p = SHAPES[request.param]()
    return p, qhull_polygons(p)


def test_flipped_face(hull):
    p, faces = hull
    got = fired(check(p, flipped_face(faces), epsilon=None))
    assert {"integrity", "orientation"} <= got


def test_missing_face(hull):
    p, faces = hull
    got = fired(check(p, missing_face(faces), epsilon=None))
    assert {"integrity", "euler"} <= got


def test_duplicated_face(hull):
    p, faces = hull
    got = fired(check(p, duplicated_face(faces), epsilon=None))
    assert {"integrity", "euler"} <= got


def test_dropped_extreme_point():
    p = cube(50)
    lost, faces = dropped_extreme(p)
    findings = check(p, faces, epsilon=None)
    got = {f.oracle: f for f in findings}
    assert {"lost_vertex", "containment"} <= set(got)
    assert got["lost_vertex"].elements == [lost]
    assert lost in got["containment"].elements
    assert got["lost_vertex"].measure > 2


def test_concave_tent_with_interior_apex():
    p = np.vstack([cube(0), [[0.0, 0.0, 0.2]]])   # index 8: well inside
    faces = qhull_polygons(p)
    findings = check(p, concave_tent(p, faces, 8), epsilon=None)
    got = fired(findings)
    assert {"convexity", "interior_vertex"} <= got
    iv = next(f for f in findings if f.oracle == "interior_vertex")
    assert iv.elements == [8] and iv.measure > 1e10


def test_vertex_pulled_inward_leaves_a_point_outside():
    p = np.vstack([cube(0), [[0.7, 0.7, 0.7]]])   # index 8 inside, near corner 7 = (1, 1, 1)
    tris = qhull_triangles(p)
    broken = pulled_vertex(tris, 7, 8)
    findings = check(p, broken, epsilon=None, convexity="weak")
    got = {f.oracle: f for f in findings}
    assert "containment" in got and 7 in got["containment"].elements
    assert "lost_vertex" in got


def test_vertex_left_on_an_edge():
    p = np.vstack([cube(0), [[1.0, 1.0, 0.0]]])   # midpoint of the edge (1,1,-1)-(1,1,1)
    faces = qhull_polygons(p)
    a = int(np.flatnonzero((p == [1, 1, -1]).all(1))[0])
    b = int(np.flatnonzero((p == [1, 1, 1]).all(1))[0])
    broken = vertex_on_edge(faces, a, b, 8)
    findings = check(p, broken, epsilon=None)
    vd = [f for f in findings if f.oracle == "vertex_degree"]
    assert len(vd) == 1 and vd[0].elements == [8]
    assert fired(findings) == {"vertex_degree"}


def test_nonplanar_merged_polygon(hull):
    p, faces = hull
    findings = check(p, merged_nonplanar(faces), epsilon=None)
    assert "planarity" in fired(findings)
    pl = next(f for f in findings if f.oracle == "planarity")
    assert pl.elements == [0] and pl.measure > 1e6


def test_slightly_bent_polygon_is_a_warning_not_an_error():
    p = cube(0)
    faces = qhull_polygons(p)
    eps = 1e-6
    top = next(f for f in faces if (p[f][:, 2] == 1).all())
    p = p.copy()
    p[top[0], 2] += 3 * eps      # opposite corners up: ±1.5ε around the Newell plane
    p[top[2], 2] += 3 * eps
    findings = check(p, faces, epsilon=eps, oracles=["planarity"])
    assert findings and all(f.severity == "warning" for f in findings)


def test_bad_polygons():
    p = cube(0)
    faces = qhull_polygons(p)
    findings = check(p, faces + [np.array([0, 1])], epsilon=None)
    assert "polygon" in fired(findings)
    findings = check(p, [np.array([0, 1, 99])] + faces[1:], epsilon=None)
    pf = [f for f in findings if f.oracle == "polygon"]
    assert pf and pf[0].elements == [0]
    findings = check(p, [np.array([0, 1, 1, 3])] + faces[1:], epsilon=None)
    assert "polygon" in fired(findings)
    assert fired(check(p, [], epsilon=None)) == {"polygon"}
    # a duplicate of corner 0 used next to corner 0: a zero-length edge
    q = np.vstack([p, p[:1]])
    i = next(i for i, f in enumerate(faces) if 0 in f)
    f0 = faces[i]
    bent = [np.insert(f0, int(np.flatnonzero(f0 == 0)[0]) + 1, 8) if j == i else f for j, f in enumerate(faces)]
    pf = [f for f in check(q, bent, epsilon=None) if f.oracle == "polygon"]
    assert pf and pf[0].elements == [i] and "same point" in pf[0].message


def test_half_edge_mesh_corruption_fires_integrity():
    p = cube(0)
    h = FakeHull(qhull_polygons(p))
    h.mesh["edge_twin"] = h.mesh["edge_twin"].copy()
    h.mesh["edge_twin"][[0, 1]] = h.mesh["edge_twin"][[1, 0]]
    got = [f for f in check(p, epsilon=None, hull=h) if f.oracle == "integrity"]
    assert got and all(f.message.startswith("mesh:") for f in got)
    h2 = FakeHull(qhull_polygons(p))
    h2.mesh["edge_next"] = h2.mesh["edge_next"].copy()
    h2.mesh["edge_next"][0] = h2.mesh["edge_next"][1]
    assert "integrity" in fired(check(p, epsilon=None, hull=h2))


def test_invalid_faces_and_a_broken_mesh_are_judged_without_crashing():
    # found by the nightly profile: a hull with faces naming vertex -1 and a mesh whose
    # edge_tail is out of range; check() mapped the mesh finding's edge ids back as if they
    # were face ids of the valid subset and raised IndexError
    p = cube(0)
    faces = qhull_polygons(p)
    h = FakeHull(faces)
    h.mesh["edge_tail"] = h.mesh["edge_tail"].copy()
    h.mesh["edge_tail"][len(h.mesh["edge_tail"]) - 1] = -1
    broken = [np.array(f) for f in faces]
    broken[3] = np.array([-1, *broken[3][1:]])
    h.faces = broken
    got = check(p, epsilon=None, hull=h)
    poly = [f for f in got if f.oracle == "polygon"]
    assert poly and poly[0].elements == [3]
    mesh = [f for f in got if f.oracle == "integrity" and "edge_tail out of range" in f.message]
    assert mesh and mesh[0].elements == [len(h.mesh["edge_tail"]) - 1]  # an edge id, as found
    # face findings judged on the valid subset name faces of the list given: face 3 is gone, so
    # its neighbours have lone edges, and every index named is a valid face other than 3
    soup = [f for f in got if f.oracle == "integrity" and "without an opposite" in f.message]
    assert soup and set(soup[0].elements) <= set(range(len(faces))) - {3}
    assert len(soup[0].elements) == len(faces[3])


def test_degenerate_status_both_ways():
    cubep = cube(10)
    flat = np.column_stack([np.random.default_rng(3).uniform(-1, 1, (40, 2)), np.zeros(40)])
    # a degenerate claim on a solid cube fires; on truly flat input it is quiet
    f = check(cubep, [], epsilon=None, status="degenerate", dimension=2)
    assert fired(f) == {"degenerate_status"} and f[0].measure > 1e10
    assert check(flat, [], epsilon=None, status="degenerate", dimension=2) == []
    # an ok 3-D hull of flat input fires
    tent = [np.array([0, 1, 2]), np.array([0, 2, 1])]
    assert "degenerate_status" in fired(check(flat, tent, epsilon=None))
    # within tolerance: a slab thinner than ε is fine to call flat, a thicker one is not
    thin = flat.copy()
    thin[:, 2] = np.random.default_rng(4).uniform(-1e-7, 1e-7, 40)
    assert check(thin, [], epsilon=1e-6, status="degenerate", dimension=2) == []
    assert fired(check(thin, [], epsilon=1e-9, status="degenerate", dimension=2)) == {"degenerate_status"}
    # collinear claim on coplanar input; point claim on collinear input
    assert fired(check(flat, [], epsilon=None, status="degenerate", dimension=1)) == {"degenerate_status"}
    line = np.outer(np.linspace(0, 1, 9), [1.0, 2.0, 3.0])
    assert check(line, [], epsilon=None, status="degenerate", dimension=1) == []
    assert fired(check(line, [], epsilon=None, status="degenerate", dimension=0)) == {"degenerate_status"}
    assert check(np.ones((5, 3)), [], epsilon=None, status="degenerate", dimension=0) == []
    assert check(cubep, [], epsilon=None, status="failed") == []


def test_every_oracle_is_exercised_by_some_broken_kind():
    """The broken kinds above together fire every oracle name."""
    p = np.vstack([cube(0), [[0.0, 0.0, 0.2]], [[1.0, 1.0, 0.0]]])
    faces = qhull_polygons(p[:8])
    seen = set()
    seen |= fired(check(p, flipped_face(faces), epsilon=None))
    seen |= fired(check(p, missing_face(faces), epsilon=None))
    seen |= fired(check(p, concave_tent(p, faces, 8), epsilon=None))
    seen |= fired(check(p, merged_nonplanar(faces), epsilon=None))
    seen |= fired(check(p, faces + [np.array([0, 1])], epsilon=None))
    a = int(np.flatnonzero((p == [1, 1, -1]).all(1))[0])
    b = int(np.flatnonzero((p == [1, 1, 1]).all(1))[0])
    seen |= fired(check(p, vertex_on_edge(faces, a, b, 9), epsilon=None))
    seen |= fired(check(p, pulled_vertex(qhull_triangles(p[:9]), 7, 8), epsilon=None))
    seen |= fired(check(p, [], epsilon=None, status="degenerate", dimension=2))
    from types import SimpleNamespace

    claims_wrong_eps = SimpleNamespace(status="ok", strategy="talk", precision="float32", mesh=None)
    seen |= fired(check(p, faces, epsilon=1.0, hull=claims_wrong_eps))
    assert seen == set(ORACLES)


def test_findings_are_dataclasses_with_measures():
    p = cube(0)
    f = check(p, flipped_face(qhull_polygons(p)), epsilon=None)
    assert f and all(isinstance(x, Finding) and np.isfinite(x.measure) and x.measure > 0 for x in f)
    assert all(set(x.to_dict()) == {"oracle", "severity", "message", "measure", "elements", "kind"}
               for x in f)


def test_k_is_the_slack_for_containment():
    p = cube(0)
    faces = qhull_polygons(p)
    q = p.copy()
    q[0] *= 1 + 3e-6                # corner 0 pushed 3e-6 = 3ε out of three faces
    q = np.vstack([q, p[0]])
    base = dict(epsilon=1e-6, oracles=["containment"])
    faces_inner = [np.where(f == 0, 8, f) for f in faces]   # hull uses the unpushed copy
    assert check(q, faces_inner, k=2.0, **base)
    assert check(q, faces_inner, k=4.0, **base) == []


def test_strict_convexity_band_between_error_and_warning():
    """A square split along its diagonal into triangles A = (0,1,2) and B = (0,2,3), corner 1
    moved by h out of B's plane z = 0, closed by a pyramid below. Both centre distances are h/3
    (to first order), so s = h/3: h < 0 convex, h > 0 concave."""
    def verdict(h, eps=1e-3):
        p = np.array([[0, 0, 0], [1, 0, h], [1, 1, 0], [0, 1, 0], [0.5, 0.5, -1]], float)
        faces = [[0, 1, 2], [0, 2, 3], [1, 0, 4], [2, 1, 4], [3, 2, 4], [0, 3, 4]]
        assert check(p, faces, epsilon=eps, oracles=["integrity", "orientation"]) == []
        return {f.severity for f in check(p, faces, epsilon=eps, oracles=["convexity"])}

    eps = 1e-3
    assert verdict(0.0) == {"error"}                # exactly coplanar: an unmerged face
    assert verdict(-3 * 0.25 * eps) == {"error"}    # s = -0.25ε: clearly within the fat plane
    assert verdict(-3 * 0.75 * eps) == {"warning"}  # s = -0.75ε: in the judging band
    assert verdict(-3 * 2 * eps) == set()           # s = -2ε: convex
    assert verdict(3 * 2 * eps) == {"error"}        # s = +2ε: concave


def rotated_grid(n=10, a=0.3, b=0.5):
    g = np.array(np.meshgrid(*[np.arange(float(n))] * 3)).reshape(3, -1).T
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    return g @ (rx @ rz).T


def test_exact_hull_of_a_rotated_grid_is_a_correct_hull_in_weak_mode():
    """Its facets include slivers ~1e-15 wide; judged with their exact planes they are fine.
    (Strict mode may flag near-coplanar exact facets: a correct exact hull is no fat hull.)"""
    from qhlab.oracles import exact_hull

    p = rotated_grid()
    faces = exact_hull(p).faces
    errors = [f for f in check(p, faces, epsilon=None, convexity="weak") if f.severity == "error"]
    assert errors == []
    tris = qhull_triangles(p)
    assert [f for f in check(p, tris, epsilon=None, convexity="weak") if f.severity == "error"] == []


@pytest.mark.parametrize("machine_eps", [np.finfo(np.float32).eps, np.finfo(np.float64).eps])
def test_fat_hull_of_a_rotated_grid_is_quiet_though_the_exact_hull_is_finer(machine_eps):
    """DESIGN §5: the exact hull of a rotated grid has many more vertices than the 8 corners of
    a correct fat hull; two-sided containment with slack k·ε must accept the fat one."""
    from qhlab.oracles import exact_hull

    g = np.array(np.meshgrid(*[np.arange(10.0)] * 3)).reshape(3, -1).T
    p = rotated_grid()
    corners = [int(np.flatnonzero((g == c).all(1))[0]) for c in
               [[x, y, z] for x in (0, 9) for y in (0, 9) for z in (0, 9)]]
    quads = [np.array(corners)[f] for f in qhull_polygons(g[corners])]
    assert len(quads) == 6 and len(exact_hull(p).vertex_ids) > 8
    eps = 3 * np.abs(p).max(axis=0).sum() * machine_eps
    assert [f for f in check(p, quads, epsilon=eps) if f.severity == "error"] == []
    # and dropping one corner of the fat hull is still caught
    rest = [c for c in corners if c != corners[0]]
    broken = [np.array(rest)[f] for f in qhull_polygons(p[rest])]
    assert "lost_vertex" in fired(check(p, broken, epsilon=eps))


def test_coplanar_below_the_judging_floor_is_only_a_warning():
    """ε = 0 (the exact strategy): an exact hull's nearly coplanar facets cannot be told from
    coplanar at float64 resolution, so strict convexity warns instead of failing."""
    from qhlab.oracles import exact_hull

    p = rotated_grid()
    faces = exact_hull(p).faces
    at_zero = check(p, faces, epsilon=0.0)
    assert at_zero and {f.severity for f in at_zero} == {"warning"}
    assert {f.oracle for f in at_zero} == {"convexity"}
    at_talk = check(p, faces, epsilon=None)     # a claimed fat ε: unmerged facets are errors
    assert "convexity" in fired(at_talk)
    # concavity stays an error at ε = 0
    q = np.vstack([cube(0), [[0.0, 0.0, 0.2]]])
    assert "convexity" in fired(check(q, concave_tent(q, qhull_polygons(q), 8), epsilon=0.0))
