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
