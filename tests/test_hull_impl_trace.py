"""trace=True: one record per iteration, each validated; mesh arrays are consistent."""
import os
import sys
import numpy as np
import pytest

from qhlab.hull_impl import quickhull
sys.path.insert(0, os.path.dirname(__file__))  # helpers live beside the tests
from test_hull_impl_checks import check_ok_hull  # noqa: E402


def test_trace_records_every_iteration():
    rng = np.random.default_rng(3)
    p = rng.normal(size=(300, 3))
    h = quickhull(p, trace=True)
    check_ok_hull(p, h)
    assert len(h.trace) == h.stats["iterations"] > 0
    keys = {"iteration", "eye", "horizon", "new_faces", "merges", "repairs", "valid", "message"}
    for k, t in enumerate(h.trace):
        assert set(t) == keys and t["iteration"] == k and t["valid"] and t["message"] == ""
        assert len(t["horizon"]) == t["new_faces"] >= 3
        assert 0 <= t["eye"] < len(p) and t["eye"] not in t["horizon"]
    assert sum(t["merges"] for t in h.trace) == h.stats["merges"]
    # the last eye of a convex-position input is a hull vertex
    assert h.trace[-1]["eye"] in h.vertex_ids


def test_trace_off_is_none_and_same_hull():
    rng = np.random.default_rng(4)
    p = rng.random((500, 3))
    a, b = quickhull(p), quickhull(p, trace=True)
    assert a.trace is None
    assert [f.tolist() for f in a.faces] == [f.tolist() for f in b.faces]


def test_stats_and_pool_bounds():
    rng = np.random.default_rng(5)
    p = rng.random((1000, 3))
    h = quickhull(p)
    s = h.stats
    for k in ["iterations", "merges", "repairs", "horizon_edges", "pool_bytes", "seconds", "faces", "vertices"]:
        assert k in s
    assert s["faces"] == len(h.faces) and s["vertices"] == len(h.vertex_ids)
    # one pool sized from N: half-edges 2x(2x(3N-6)), faces 2x(2N-4), plus per-point arrays
    assert 12 * len(p) * 4 * 5 < s["pool_bytes"] < 1200 * len(p) + 100_000
    # mesh: face_edge loops reproduce faces (checked in check_ok_hull), E = 2 x edges
    assert len(h.mesh["edge_tail"]) == sum(len(f) for f in h.faces)


def test_merge_options_give_valid_hulls():
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    p = np.vstack([np.c_[np.cos(t), np.sin(t), np.zeros(40)], np.c_[np.cos(t), np.sin(t), np.ones(40)]])
    for kw in [dict(merge_larger=False), dict(keep_plane=True), dict(merge_larger=False, keep_plane=True)]:
        h = quickhull(p, precision="float64", **kw)
        if h.status == "ok":
            check_ok_hull(p, h)
            assert len(h.faces) == 42
        else:
            assert h.status == "failed" and h.message


@pytest.mark.parametrize("index", [26, 444, 1232])
def test_an_invalid_iteration_is_recorded_and_the_build_goes_on(index):
    """Fuzz seed 7, talk/float32 (a 'duplicates' cloud, a box grid, a coplanar cloud): an
    iteration leaves a face facing inward for a while, which a later merge or widened horizon
    covers; plain mode returns a clean 'ok'. Trace mode used to end such a build at that
    iteration ('failed', or 'degenerate' by the flat verdict of a failed build): 23 of 3000
    builds of that set. The record now says where the invariant first broke, and the build runs
    on to the same answer as plain mode."""
    from qhlab.generators.cases import draw_case

    p = np.asarray(draw_case(7, index).points)
    plain, traced = quickhull(p), quickhull(p, trace=True)
    assert traced.status == plain.status == "ok"
    assert [f.tolist() for f in plain.faces] == [f.tolist() for f in traced.faces]
    np.testing.assert_array_equal(plain.planes, traced.planes)
    check_ok_hull(p, traced)
    bad = [t for t in traced.trace if not t["valid"]]
    assert bad and all(t["message"] for t in bad)
    its = [t["iteration"] for t in traced.trace]
    assert its == sorted(set(its)) and its[-1] > bad[0]["iteration"]  # it went on past it
