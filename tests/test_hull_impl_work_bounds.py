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


def test_gross_loss_on_a_large_hull_is_not_returned_as_ok():
    """A 20k-point float32 cone 0.004 across (the large cone_disk case of seed 11, index 307, at
    20k points): the main loop loses most of its points, and the containment pass, which checks
    every point only while points x faces <= 2^24, used to return the hull as ok with 93 % of the
    points up to 8e4 eps outside. Beyond the bound it now also checks an even sample, so the hull
    is either repaired or honestly failed; whatever is returned ok is contained."""
    import numpy as np
    from qhlab.generators.cases import make_points

    c = draw_large_case(11, 307)
    p = make_points(c.generator, 20_000, c.params, c.transforms, c.case_seed)
    h = quickhull(p)
    if h.status == "ok":
        planes = np.asarray(h.planes)
        worst = (p @ planes[:, :3].T - planes[:, 3]).max(axis=1)
        assert (worst <= 2 * h.epsilon).mean() > 0.999, worst.max() / h.epsilon
    else:
        assert h.status == "failed" and "containment" in h.message, h.message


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
