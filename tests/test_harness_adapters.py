"""Adapters give correct hulls on easy input and expose each library's known behaviour."""
from __future__ import annotations

import importlib
import itertools
import sys
import types
from dataclasses import dataclass

import numpy as np
import pytest

from qhlab.harness.adapters import (affine_dimension, get_adapter, list_impls, map_to_inputs,
                                    orient_triangles)

CUBE = np.array(list(itertools.product([0.0, 2.0], repeat=3)))


def _cube_cloud(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.vstack([CUBE, rng.uniform(0.1, 1.9, size=(200, 3))])


def _ball(seed: int = 1, n: int = 300) -> np.ndarray:
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True) * rng.uniform(0, 1, size=(n, 1)) ** (1 / 3)


def _check_hull(points: np.ndarray, faces: list[np.ndarray], tol: float = 1e-9) -> set[int]:
    """Own numpy checks: closed, consistently wound outward, every point inside every face plane.

    Returns the set of vertex indices used by the faces.
    """
    assert faces, "no faces"
    centroid = points.mean(axis=0)
    directed = []
    for f in faces:
        f = np.asarray(f)
        assert len(f) >= 3
        a, b, c = points[f[0]], points[f[1]], points[f[2]]
        n = np.cross(b - a, c - a)
        assert np.linalg.norm(n) > 0, f"zero-area face {f}"
        n /= np.linalg.norm(n)
        assert n @ (a - centroid) > 0, f"face {f} is wound inward"
        d = points @ n - n @ a
        assert d.max() <= tol, f"point {int(d.argmax())} is {d.max():.3g} outside face {f}"
        directed += [(int(f[i]), int(f[(i + 1) % len(f)])) for i in range(len(f))]
    # Closed 2-manifold: every directed edge once, its reverse once.
    assert len(set(directed)) == len(directed)
    assert set(directed) == {(b, a) for a, b in directed}
    return {v for f in faces for v in np.asarray(f).tolist()}


def _vertex_points(points: np.ndarray, ids: set[int]) -> set[tuple]:
    return {tuple(points[i]) for i in ids}


def test_list_impls_names_every_adapter_with_a_description():
    impls = list_impls()
    assert {"qhlab", "qhull", "manifold3d", "cgal"} <= set(impls)
    assert any(k.startswith("user:") for k in impls)
    assert all(isinstance(v, str) and v and "\n" not in v for v in impls.values())


def test_unknown_impl_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown --impl"):
        get_adapter("nope")
    with pytest.raises(ValueError, match="user:MODULE:FUNCTION"):
        get_adapter("user:only_module")
    with pytest.raises(ValueError, match="cannot load"):
        get_adapter("user:qhlab_no_such_module:f")


@pytest.mark.parametrize("name", ["qhull", "qhull:QJ", "qhull:C-1e-6", "manifold3d"])
def test_peer_cube_is_the_eight_corners(name):
    p = _cube_cloud()
    a = get_adapter(name)
    r = a.build(p)
    assert r.status == "ok"
    ids = _check_hull(p, r.faces, tol=1e-9 if name != "qhull:QJ" else 1e-6)
    assert _vertex_points(p, ids) == {tuple(c) for c in CUBE}
    assert a.convexity == "weak" and a.vertices_are_inputs
    if name != "qhull:QJ":
        # The library's own facets (Qhull's from its Qt triangles, manifold3d's by face_id):
        # the cube's six squares.
        assert not a.triangulated and sorted(len(f) for f in r.faces) == [4] * 6
    else:
        # joggled: simplicial, every facet a triangle
        assert all(len(f) == 3 for f in r.faces) and len(r.faces) == 12


@pytest.mark.parametrize("name", ["qhull", "manifold3d"])
def test_peer_ball_is_a_correct_hull(name):
    from scipy.spatial import ConvexHull

    p = _ball()
    r = get_adapter(name).build(p)
    assert r.status == "ok"
    ids = _check_hull(p, r.faces)
    # Random points in general position: the extreme points are exactly Qhull's vertices.
    assert ids == set(ConvexHull(p).vertices.tolist())


def test_qhull_options_reach_qhull_and_set_its_tolerance():
    a = get_adapter("qhull", options="C-1e-3")
    assert a.name == "qhull:C-1e-3" and a.tolerance == pytest.approx(1e-3)
    assert get_adapter("qhull", options={"qhull_options": "QJ"}).name == "qhull:QJ"
    assert get_adapter("qhull").tolerance is None
    with pytest.raises(Exception, match="QH"):   # Qhull rejects an unknown option itself
        get_adapter("qhull:Qnonsense-option").build(_cube_cloud())


def test_qhull_flat_input_is_reported_degenerate_with_its_dimension():
    rng = np.random.default_rng(3)
    flat = np.c_[rng.uniform(size=(30, 2)), np.zeros(30)]
    r = get_adapter("qhull").build(flat)
    assert r.status == "degenerate" and r.dimension == 2
    assert "QH6154" in r.message
    line = np.outer(np.linspace(0, 1, 20), [1.0, 2.0, 3.0])
    r = get_adapter("qhull").build(line)
    assert r.status == "degenerate" and r.dimension == 1
    r = get_adapter("qhull").build(CUBE[:3])
    assert r.status == "degenerate" and r.dimension == 2 and "QH6214" in r.message


def test_qhull_joggle_builds_flat_input():
    rng = np.random.default_rng(3)
    flat = np.c_[rng.uniform(size=(30, 2)), np.zeros(30)]
    r = get_adapter("qhull:QJ").build(flat)
    assert r.status == "ok" and len(r.faces) > 0


def test_manifold_keeps_a_non_extreme_point_on_an_edge():
    # Found by a random search: (0,1,2) lies on the edge (0,0,2)-(0,2,2) and is no hull vertex.
    p = np.array([[2, 0, 0], [2, 1, 0], [0, 1, 2], [1, 2, 0], [0, 2, 2], [0, 0, 2], [1, 1, 0]],
                 dtype=float)
    r = get_adapter("manifold3d").build(p)
    assert r.status == "ok"
    used = {v for f in r.faces for v in f.tolist()}
    assert 2 in used                                   # the defect, visible through the adapter
    qh = get_adapter("qhull").build(p)
    assert 2 not in {v for f in qh.faces for v in f.tolist()}
    # Judged as manifold3d's own faces (face_id polygons) the kept point is a vertex of degree 2.
    check = _oracles()
    found = check(p, r.faces, epsilon=r.epsilon, convexity=get_adapter("manifold3d").convexity)
    deg = [f for f in found if f.oracle == "vertex_degree" and f.severity == "error"]
    assert deg and 2 in np.asarray(deg[0].elements).ravel().tolist()
    assert [f for f in check(p, qh.faces, epsilon=qh.epsilon, convexity="weak")
            if f.severity == "error"] == []


def test_manifold_collinear_input_gives_a_tetra_with_interior_points():
    p = np.outer(np.linspace(0, 1, 50), [1.0, 2.0, 3.0])
    r = get_adapter("manifold3d").build(p)
    used = {v for f in r.faces for v in f.tolist()}
    assert r.status == "ok" and len(r.faces) == 4 and len(used) == 4
    interior = used - {0, 49}
    assert interior, "expected manifold3d to keep interior points of the segment"


def test_manifold_single_point_shows_duplicated_vertices():
    r = get_adapter("manifold3d").build(np.array([[1.0, 2.0, 3.0]]))
    assert r.stats["duplicate_vertices"] > 0
    assert all(set(f.tolist()) == {0} for f in r.faces)


def test_map_to_inputs_exact_then_nearest():
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    idx, dist = map_to_inputs(p, np.array([[1.0, 0, 0], [0, 1.0 + 1e-9, 0]]))
    assert idx.tolist() == [1, 2]
    assert dist[0] == 0 and dist[1] == pytest.approx(1e-9)
    dup = np.array([[5.0, 5, 5], [1, 2, 3], [1, 2, 4], [1, 2, 3]])
    idx, dist = map_to_inputs(dup, np.array([[1.0, 2, 3], [1.0, 2, 4]]))
    assert idx.tolist() == [1, 2] and not dist.any()          # first occurrence, exact


def test_orient_triangles_flips_inward_ones():
    p = CUBE
    t = np.array([[0, 1, 3], [0, 2, 3]])          # the x = 0 face, split in two
    n = np.array([[-1.0, 0, 0], [-1.0, 0, 0]])
    out = orient_triangles(p, t, n)
    for tri in out:
        a, b, c = p[tri]
        assert np.cross(b - a, c - a) @ n[0] > 0


def test_orient_triangles_repairs_noisy_normals_by_topology():
    from scipy.spatial import ConvexHull

    from qhlab.harness.adapters import is_consistently_wound

    p = _ball(n=60)
    h = ConvexHull(p)
    normals = h.equations[:, :3].copy()
    normals[[3, 7, 11]] *= -1.0                    # three normals lie (as joggled ones can)
    out = orient_triangles(p, h.simplices, normals)
    assert is_consistently_wound(out)
    _check_hull(p, list(out))                      # and all wound outward


def test_qhull_joggle_is_consistently_wound_on_a_rotated_grid():
    from scipy.spatial.transform import Rotation

    from qhlab.harness.adapters import is_consistently_wound

    g = np.arange(4.0)
    grid = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    grid = grid @ Rotation.from_euler("xyz", [0.3, 0.5, 0.7]).as_matrix().T
    for seed in range(5):
        r = get_adapter("qhull:QJ").build(np.random.default_rng(seed).permutation(grid))
        assert is_consistently_wound(np.array(r.faces))


def test_affine_dimension():
    assert affine_dimension(np.zeros((5, 3))) == 0
    assert affine_dimension(np.outer(np.arange(5.0), [1, 1, 0])) == 1
    assert affine_dimension(np.c_[np.random.rand(9, 2), np.zeros(9)]) == 2
    assert affine_dimension(CUBE) == 3


def test_bad_points_are_value_errors():
    for name in ["qhull", "manifold3d"]:
        a = get_adapter(name)
        with pytest.raises(ValueError, match="shape"):
            a.build(np.zeros((4, 2)))
        with pytest.raises(ValueError, match="NaN"):
            a.build(np.array([[0, 0, np.nan]] * 4))


def _fake_reference(monkeypatch, **fns):
    import qhlab.oracles

    mod = types.ModuleType("qhlab.oracles.reference")
    for k, v in fns.items():
        setattr(mod, k, v)
    monkeypatch.setitem(sys.modules, "qhlab.oracles.reference", mod)
    monkeypatch.setattr(qhlab.oracles, "reference", mod, raising=False)


def _qhull_polys(points):
    from scipy.spatial import ConvexHull

    h = ConvexHull(points)
    return list(orient_triangles(points, h.simplices, h.equations[:, :3]))


def test_cgal_adapter_maps_reference_faces(monkeypatch):
    def fake(points):
        if np.ptp(points[:, 2]) == 0:
            return []                                   # the reference's answer for flat input
        return _qhull_polys(points)

    _fake_reference(monkeypatch, reference_faces=fake)
    a = get_adapter("cgal")
    # Polygons, but exact: near-coplanar faces are legitimately separate, so weak convexity.
    assert not a.triangulated and a.convexity == "weak" and a.tolerance == 0.0
    r = a.build(_cube_cloud())
    assert r.status == "ok" and np.isnan(r.epsilon) and len(r.faces) == 12
    flat = np.c_[np.random.default_rng(0).uniform(size=(9, 2)), np.zeros(9)]
    r = a.build(flat)
    assert r.status == "degenerate" and r.dimension == 2
    assert a.build(CUBE[:2]).status == "degenerate"


def test_cgal_adapter_uses_the_exact_dimension(monkeypatch):
    @dataclass
    class Exact:
        dimension: int
        faces: list

    def exact_hull(points):
        d = affine_dimension(points)
        return Exact(1 if d == 1 else d, _qhull_polys(points) if d == 3 else [])

    _fake_reference(monkeypatch, exact_hull=exact_hull, reference_faces=None)
    a = get_adapter("cgal")
    assert a.build(np.outer(np.arange(5.0), [1, 2, 3])).dimension == 1
    r = a.build(_cube_cloud())
    assert r.status == "ok" and len(r.faces) == 12 and all(f.dtype == np.int32 for f in r.faces)


def _real_reference():
    try:
        mod = importlib.import_module("qhlab.oracles.reference")
        return getattr(mod, "reference_faces")
    except (ImportError, AttributeError):
        pytest.skip("qhlab.oracles.reference.reference_faces is not built in this tree")


@pytest.mark.parametrize("cloud", ["cube", "ball"])
def test_cgal_adapter_on_the_real_reference(cloud):
    _real_reference()
    p = _cube_cloud() if cloud == "cube" else _ball()
    r = get_adapter("cgal").build(p)
    assert r.status == "ok"
    ids = _check_hull(p, r.faces)
    if cloud == "cube":
        assert _vertex_points(p, ids) == {tuple(c) for c in CUBE}
        assert len(r.faces) == 6          # merged coplanar polygons, not triangles


def test_qhlab_adapter_on_cube():
    try:
        from qhlab.hull_impl import quickhull  # noqa: F401
    except ImportError:
        pytest.skip("qhlab.hull_impl.quickhull is not built in this tree")
    p = _cube_cloud()
    a = get_adapter("qhlab", strategy="talk", precision="float64")
    r = a.build(p)
    assert r.status == "ok" and a.convexity == "strict"
    assert _vertex_points(p, _check_hull(p, r.faces, tol=1e-6)) == {tuple(c) for c in CUBE}


def test_user_adapter_calls_the_function(tmp_path, monkeypatch):
    (tmp_path / "qhlab_user_hull.py").write_text(
        "import numpy as np\n"
        "from scipy.spatial import ConvexHull\n"
        "def hull(p):\n"
        "    return ConvexHull(p).simplices\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    a = get_adapter("user:qhlab_user_hull:hull")
    r = a.build(_cube_cloud())
    assert r.status == "ok" and len(r.faces) == 12 and a.convexity == "weak"
    assert all(f.dtype == np.int32 for f in r.faces)


def test_peers_state_their_own_tolerance():
    from qhlab.harness.adapters import qhull_distround

    p = _cube_cloud() * 1000.0
    dr = qhull_distround(p)
    # DISTround for M = 2000, S = 6000: eps·(3·min(√3·2000, 6000)·1.01 + 2000)
    assert dr == pytest.approx(np.finfo(float).eps * (3 * np.sqrt(3) * 2000 * 1.01 + 2000))
    assert get_adapter("qhull").build(p).epsilon == pytest.approx(2 * dr)
    assert get_adapter("qhull:C-1e-3").build(p).epsilon == pytest.approx(1e-3)
    assert get_adapter("qhull:QJ").build(p).epsilon == pytest.approx(np.sqrt(3) * 30000 * dr)
    assert get_adapter("qhull:QJ1e-6").build(p).epsilon == pytest.approx(np.sqrt(3) * 1e-6)
    assert get_adapter("manifold3d").build(p).epsilon == pytest.approx(1e-7 * 2000)


def test_joggled_coplanar_vertices_stay_within_the_stated_joggle():
    # QJ makes coplanar grid points (face centres, edge midpoints) hull vertices; each must lie
    # within the stated epsilon of the true cube boundary; the centre (1,1,1) never may.
    g = np.arange(3.0)
    grid = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    r = get_adapter("qhull:QJ").build(grid)
    used = np.array(sorted({v for f in r.faces for v in f.tolist()}))
    assert len(used) > 8                        # joggle keeps non-extreme points: documented
    dist_to_boundary = np.minimum(grid[used], 2 - grid[used]).min(axis=1)
    assert dist_to_boundary.max() <= r.epsilon


def test_which_libraries_classify_degenerate_input():
    assert get_adapter("qhull").detects_degenerate
    assert get_adapter("cgal").detects_degenerate
    assert not get_adapter("manifold3d").detects_degenerate
    flat = np.c_[np.random.default_rng(5).uniform(size=(20, 2)), np.zeros(20)]
    r = get_adapter("manifold3d").build(flat)      # a zero-volume closed mesh, called ok
    assert r.status == "ok" and r.faces


# A coincident pair (points 0 and 3, 3e-14 apart): Qhull's Qt output has a zero-area triangle whose
# own plane is noise; judged as triangles it "failed" convexity by > 1e6 ε. Shrunk from a
# coincident_pairs campaign case.
COINCIDENT_PAIR = np.array([
    [-0.6540547536599336, -0.625576814025466, 0.4252834689575778],
    [-0.45106044957705477, 0.6862628375287756, 0.5706030044210776],
    [-0.8196834907850032, 0.5033370878943921, 0.27344240871617204],
    [-0.6540547536599053, -0.6255768140254399, 0.42528346895760066],
    [-0.7811096092527506, 0.40954287441366644, 0.4713198620364566]])


def _oracles():
    try:
        from qhlab.oracles import check
    except ImportError:
        pytest.skip("qhlab.oracles is not built in this tree")
    return check


def test_qhull_zero_area_triangles_are_merged_into_qhulls_facet():
    from scipy.spatial import ConvexHull

    check = _oracles()
    p = COINCIDENT_PAIR
    h = ConvexHull(p)
    tris = orient_triangles(p, h.simplices, h.equations[:, :3])
    a = get_adapter("qhull")
    r = a.build(p)
    as_triangles = check(p, list(tris), epsilon=r.epsilon, convexity="weak")
    assert any(f.oracle == "convexity" and f.measure > 1e6 for f in as_triangles)
    assert sorted(len(f) for f in r.faces) == [3, 3, 3, 3, 4]
    assert [f for f in check(p, r.faces, epsilon=r.epsilon, convexity=a.convexity)
            if f.severity == "error"] == []


def test_merge_coplanar_triangles_rebuilds_polygons_and_keeps_pinched_groups():
    from qhlab.harness.adapters import merge_coplanar_triangles

    # A square split in two (one shared equation) and a lone triangle.
    tris = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6]])
    eq = np.array([[0, 0, 1.0, -1], [0, 0, 1.0, -1], [1.0, 0, 0, -2]])
    out = merge_coplanar_triangles(tris, eq)
    assert sorted(map(len, out)) == [3, 4]
    quad = next(f for f in out if len(f) == 4).tolist()
    k = quad.index(0)
    assert quad[k:] + quad[:k] == [0, 1, 2, 3]                     # winding kept
    # Two triangles meeting only at vertex 0 (pinched boundary): kept as triangles.
    bow = np.array([[0, 1, 2], [0, 3, 4]])
    out = merge_coplanar_triangles(bow, np.array([[0, 0, 1.0, 0]] * 2))
    assert sorted(tuple(f) for f in out) == [(0, 1, 2), (0, 3, 4)]
    assert merge_coplanar_triangles(np.zeros((0, 3), int), np.zeros((0, 4))) == []


def test_qhull_is_judged_at_its_own_outer_minus_inner_width():
    from scipy.spatial import ConvexHull

    from qhlab.harness.adapters import (QH_WIDE_MAXOUTSIDE2, qhull_distround,
                                        qhull_judging_epsilon, qhull_planes_width)

    rng = np.random.default_rng(7)
    # A jittered cube surface far from the origin: Qhull merges, so its planes have width.
    p = rng.uniform(-1, 1, size=(400, 3))
    p[np.arange(400), rng.integers(0, 3, 400)] = rng.choice([-1.0, 1.0], 400)
    p = p * 1e6 + rng.uniform(-1, 1, size=p.shape) * 1e-9
    h = ConvexHull(p)
    outer, inner = qhull_planes_width(p, h.simplices, h.equations)
    d = h.equations[:, :3] @ p.T + h.equations[:, 3:]
    assert outer == pytest.approx(max(0.0, d.max())) and outer >= 0 >= inner
    r = get_adapter("qhull").build(p)
    dr = qhull_distround(p)
    assert r.epsilon == pytest.approx(max(2 * dr, outer - inner))
    assert r.stats["max_outside"] == outer and r.stats["min_vertex"] == inner
    # Beyond qh_WIDEmaxoutside2 Qhull would have raised itself: the width is capped there.
    assert qhull_judging_epsilon(p, "", 1e9 * dr, 0.0) == pytest.approx(QH_WIDE_MAXOUTSIDE2 * 2 * dr)
    assert qhull_judging_epsilon(p, "C-1e-3", 0.0, 0.0) == pytest.approx(1e-3)


def test_qhull_flat_verdict_is_at_most_two_dimensional():
    # 1e-10 thick, 1e6 from the origin: 3-D by the float estimate, flat within Qhull's DISTround
    # (≈ 1.4e-9). The adapter must still report a degenerate dimension (0..2) — it once said 3,
    # which the checker rejects — and leave the verdict to degenerate_status.
    rng = np.random.default_rng(11)
    thin = np.c_[rng.uniform(size=(40, 2)), rng.uniform(size=40) * 1e-10] + 1e6
    assert affine_dimension(thin) == 3
    r = get_adapter("qhull").build(thin)
    assert r.status == "degenerate" and r.dimension == 2 and "QH6154" in r.message


def test_qhull_coincident_points_raise_an_internal_error():
    # Qhull's own defect, kept visible: all-coincident input is an internal error (QH6421), not its
    # documented "initial simplex is flat" (QH6154). The harness turns the raise into an error finding.
    from qhlab.harness.worker import run_task

    with pytest.raises(Exception, match="QH6421"):
        get_adapter("qhull").build(np.zeros((4, 3)))
    res = run_task({"points": np.zeros((4, 3)), "cell": {"impl": "qhull", "strategy": "-",
                                                          "precision": "-"}})
    assert res["status"] == "error" and "QH6421" in res["findings"][0]["message"]


def test_peer_conversion_is_deferred_out_of_the_timed_build():
    # The harness times build() as the library's speed; the lab's conversion of the output runs
    # on first access to faces/epsilon/stats instead.
    from qhlab.harness.adapters import DeferredHullResult

    p = _cube_cloud()
    for name in ("qhull", "manifold3d"):
        r = get_adapter(name).build(p)
        assert isinstance(r, DeferredHullResult) and r.status == "ok" and r.dimension == 3
        assert r._value is None                       # nothing converted yet
        assert len(r.faces) in (6, 12) and r.epsilon > 0 and isinstance(r.stats, dict)
        assert r._value is not None


# Shrunk from a cube_surface case scaled to 2e13 (jittered 60 ulps): Qhull keeps point 7, which
# lies inside the face y = −2.06e13 (within the triangle 1-2-3 in that plane), as a vertex of
# the merged facet, and its Qt triangulation of that facet folds: simplex (3, 2, 7) is inverted
# with respect to the facet's own equation. scipy users who take normals from `simplices` get an
# inward triangle; Qhull's own facets (equations) are within its tolerance.
QT_FOLD = np.array([
    [18033849667089.906, -19897285218607.617, 20582523511152.113],
    [-20043551969151.402, -20582523511151.88, 15000627382251.469],
    [-13957654823000.34, -20582523511152.105, -15830465435738.1],
    [4253754867539.6514, -20582523511152.125, 19970341709036.363],
    [5395748207171.685, -20582523511151.785, -13932723453719.174],
    [-20582523511152.19, -7319329558873.902, 18443507391913.01],
    [15954509123393.953, -20582523511151.98, 15976524711596.38],
    [3405028084207.8906, -20582523511152.195, 19562130595404.996],
    [20582523511152.18, -224231329977.85147, -4985748153118.373]])


def test_qt_fold_is_judged_on_qhulls_facets_not_its_triangles():
    from scipy.spatial import ConvexHull

    from qhlab.harness.adapters import is_consistently_wound

    check = _oracles()
    p = QT_FOLD
    h = ConvexHull(p)
    tris = orient_triangles(p, h.simplices, h.equations[:, :3])
    assert is_consistently_wound(tris)
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    cr = np.cross(b - a, c - a)
    cos = np.einsum("ij,ij->i", cr, h.equations[:, :3]) / np.linalg.norm(cr, axis=1)
    assert (cos < -0.99).sum() == 1                   # one triangle folded over, wholly inverted
    ad = get_adapter("qhull")
    r = ad.build(p)
    as_triangles = {f.oracle for f in check(p, list(tris), epsilon=r.epsilon, convexity="weak")}
    assert "orientation" in as_triangles
    assert any(len(f) == 4 for f in r.faces)          # the folded facet, as Qhull's quad
    assert [f for f in check(p, r.faces, epsilon=r.epsilon, convexity=ad.convexity)
            if f.severity == "error"] == []
