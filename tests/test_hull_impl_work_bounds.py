"""Work bounds of the build on large degenerate inputs (counters, not timings: speed is measured
by bench/). Inputs come from the large-case source, ``draw_large_case``."""
from qhlab.generators.cases import draw_large_case
from qhlab.hull_impl import quickhull


def test_needle_far_off_origin_does_not_repartition_its_coplanar_points_forever():
    """A 147k-point capsule 0.5 wide and 96 long, 5e5 off the origin, in float32: eps (~0.3) is
    comparable to its radius, so a few merged faces hold nearly every point as coplanar. Deleting
    such a face re-tested all of them: 26k iterations x 42k orphans (1.1e9, ~17 s; Qhull 0.05 s).
    A big visible face's coplanar points are now dropped (mesh.h dump_visible)."""
    c = draw_large_case(7, 43)
    assert c.generator == "capsule" and len(c.points) > 100_000
    h = quickhull(c.points)
    assert h.status == "ok", h.message
    assert h.stats["orphans"] < 100 * len(c.points), h.stats["orphans"]


def _heights(p, h):
    """Every point's height above the hull's highest plane (numpy, every pair, in chunks)."""
    import numpy as np

    planes = np.asarray(h.planes)
    chunks = [(p[a:a + 4096] @ planes[:, :3].T - planes[:, 3]).max(axis=1) for a in range(0, len(p), 4096)]
    return np.concatenate(chunks)


def _heights_eps(p, h):
    """_heights in eps."""
    return _heights(p, h) / h.epsilon


def _assert_contained_by_the_walk(p, h, vertices=True):
    """ok, every point within the final bound (2 eps, with room for the rounding of p @ n), and
    judged by the containment check's walk (walk.h) on every pass, not by a sample. Without
    `vertices`, hull vertices are left out: a vertex can be above the extended plane of a face
    it is not near (the oracles measure its distance to the hull, not to planes)."""
    import numpy as np

    assert h.status == "ok", h.message
    worst = _heights_eps(p, h)
    if not vertices:
        worst = np.delete(worst, np.asarray(h.vertex_ids))
    assert worst.max() <= 2 + 1e-6, (worst.max(), int((worst > 2).sum()))
    assert h.stats["contain_partial"] == 0, h.stats
    assert h.stats["contain_walked"] > 0, h.stats


def test_gross_loss_on_a_large_hull_is_not_returned_as_ok():
    """A 20k-point float32 cone 0.004 across (the large cone_disk case of seed 11, index 307, at
    20k points): the main loop once lost most of its points, and the containment pass, which
    checked every point only while points x faces <= 2^24, returned the hull as ok with 93 % of
    the points up to 8e4 eps outside. Beyond that bound every point is now judged by a walk on
    the hull's face graph, so whatever is returned ok is contained."""
    from qhlab.generators.cases import make_points

    c = draw_large_case(11, 307)
    p = make_points(c.generator, 20_000, c.params, c.transforms, c.case_seed)
    h = quickhull(p)
    if h.status == "ok":
        _assert_contained_by_the_walk(p, h)
    else:
        assert h.status == "failed" and "containment" in h.message, h.message


def test_large_capsule_ok_is_contained():
    """The 2026-12-15 nightly's 15242-point float32 capsule came out ok with 95 points up to
    11.7 eps outside: beyond 2^24 plane tests the containment pass judged only the
    repair-deleted points and a sample. The walk judges every point the prefilter kept, and the
    build re-inserts those more than 2 eps out."""
    c = draw_large_case(20261215, 482)
    assert c.generator == "capsule" and len(c.points) == 15242
    h = quickhull(c.points)
    _assert_contained_by_the_walk(c.points, h)
    assert h.stats["contain_reinserted"] > 0, h.stats


def test_containment_walk_crosses_a_face_with_many_edges():
    """A flat float32 torus (the nightly's case 69, 11966 points): its caps border the faces of
    its rim (193 edges), so a walk across a cap compares all of them. Before the walk it ended
    failed."""
    c = draw_large_case(20261215, 69)
    assert c.generator == "torus"
    h = quickhull(c.points)
    _assert_contained_by_the_walk(c.points, h)
    assert max(len(f) for f in h.faces) >= 100


def test_thin_prism_walk_starts_near_the_point():
    """A 97k-point float32 prism, a thin slab (the 2026-12-15 shortened nightly's large case
    697): from the cube map's face, the walk for point 7739 ended on a cap face 85 eps above
    it, a local maximum of the ratio, while the point was 2.35 eps above a side face 7 steps
    away; the hull came out ok with it outside. Walks now start from a face whose centroid
    shares the point's grid cell (walk.h FaceGraph::near_face). With the walk fixed the hull
    came out ok with every point inside but two edges 3.28 eps concave (the convexity oracle
    reports them); the final check judges edges in the fitted planes now and fails it, after the
    containment pass accepted every point (a containment failure comes first)."""
    c = draw_large_case(2026121503, 697)
    assert c.generator == "prism" and len(c.points) > 90_000
    h = quickhull(c.points)
    if h.status == "failed":
        assert "is concave in their fitted planes" in h.message, h.message
        return
    _assert_contained_by_the_walk(c.points, h, vertices=False)


def test_small_hulls_judge_every_point_against_every_plane():
    """Below 2^24 plane tests the check takes every pair: every point that is not a vertex is
    judged on every pass, and no walk is needed."""
    import numpy as np

    p = np.random.default_rng(3).normal(size=(2000, 3))
    h = quickhull(p)
    assert h.status == "ok"
    assert h.stats["contain_walked"] == 0 and h.stats["contain_partial"] == 0
    assert h.stats["contain_tested"] >= len(p) - len(h.vertex_ids)


def test_exact_merge_test_into_a_big_planar_face_costs_what_the_edge_needs():
    """A 994-point cone over a circle (fuzz seed 8, case 2373), exact: every circle point merges
    into the disk, a polygon of up to 993 vertices. The exact merge test compared every vertex of
    the disk against each neighbour's plane for each of the disk's edges, O(k^2) per point:
    3.3e8 exact tests (3 s; the campaign's 10 s hang limit under load). Two exactly planar faces
    are now judged by their reference triples (merge.h exact_edge_side)."""
    from qhlab.generators.cases import draw_case
    from qhlab.oracles import exact_hull

    c = draw_case(8, 2373)
    assert c.generator == "cone_disk" and len(c.points) == 994
    h = quickhull(c.points, epsilon="exact", precision="float64")
    assert h.status == "ok", h.message
    # O(k) per point now (3.0e6 = 3 per edge of the disk per point), not O(k^2)
    assert h.stats["exact_tests"] < 10 * len(c.points) ** 2, h.stats["exact_tests"]
    assert sorted(int(i) for i in h.vertex_ids) == sorted(int(i) for i in exact_hull(c.points).vertex_ids)
    assert max(len(f) for f in h.faces) == 993


def test_exact_large_hull_judges_every_point():
    """`exact` beyond 2^24 plane tests: the walk over the double planes names the faces a point is
    near, and orient3d decides on those (the pass used to check nothing at that size)."""
    import numpy as np

    p = np.random.default_rng(1).normal(size=(200_000, 3))
    h = quickhull(p, epsilon="exact")
    assert h.status == "ok", h.message
    assert h.stats["contain_partial"] == 0 and h.stats["contain_walked"] > 0, h.stats
    assert _heights(p, h).max() <= 1e-12 * np.abs(p).max()
