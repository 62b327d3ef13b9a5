"""Builds that cycled until the iteration limit or ended with points 2-3 eps outside after the
containment rounds (hull_impl/include/qh/quickhull.h: containment_pass, flat_input_verdict;
merge.h connect_edges). Inputs are fuzz cases (seed 7, talk/float32) under
tests/fixtures/hull_repros; each test failed before its fix (status "failed")."""
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from qhlab.hull_impl import quickhull
from qhlab.oracles import check

sys.path.insert(0, os.path.dirname(__file__))
from test_hull_impl_checks import check_ok_hull  # noqa: E402

REPROS = Path(__file__).resolve().parent / "fixtures" / "hull_repros"


def repro(name: str) -> np.ndarray:
    return np.load(REPROS / f"{name}.npy")


def errors(p: np.ndarray, h) -> list[str]:
    if h.status == "ok":
        found = check(p, epsilon=h.epsilon, hull=h)
    else:
        found = check(p, [], epsilon=h.epsilon, status=h.status, dimension=h.dimension)
    return [f"{f.oracle}: {f.message}" for f in found if f.severity == "error"]


@pytest.mark.parametrize("name, n", [("talk-float32-livelock-thin-lens", 18),
                                     ("talk-float32-livelock-thin-box_grid", 26)])
def test_slab_thinner_than_the_fat_planes_is_coplanar(name, n):
    """A lens (18 points) and a grid (26) about 2 eps thick: every edge tests coplanar, each
    eye's fan merges straight back, and the containment rounds re-inserted the same points until
    "iteration limit reached". Every input point lies within 1.9 eps of one plane, so the
    result is degenerate, dimension 2, which the degenerate_status oracle accepts."""
    p = repro(name)
    assert len(p) == n
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "degenerate", h.message
    assert h.dimension == 2
    assert "coplanar within" in h.message
    assert len(h.vertex_ids) >= 3 and h.faces == []
    assert not errors(p, h)
    # the outline is a polygon of input points whose plane the whole input stays near
    q = p[h.vertex_ids] - p[h.vertex_ids].mean(axis=0)
    n_ = np.linalg.svd(q)[2][-1]
    assert np.ptp((p - p.mean(axis=0)) @ n_) <= 2 * 2 * h.epsilon


def test_flat_verdict_is_only_claimed_along_the_least_squares_normal():
    """A ring a few eps across with an apex 12 eps away (a needle): rounded to float32 the ring
    is within 1.5 eps of a plane through the axis, but along the input's least-squares normal it
    is 6 eps half-thick, and the degenerate_status oracle measures there. An intermediate version
    of the flat verdict called it coplanar; it must stay a 3-D hull."""
    p = repro("talk-float32-needle-not-flat-polygon_ring")
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    check_ok_hull(p, h)
    assert not errors(p, h)


@pytest.mark.parametrize("trace", [False, True])
def test_eye_deleted_by_the_same_merge_every_round_stays_a_vertex(trace):
    """Three pairs of points (6 in all) 7 eps apart: the eye, 2.7 eps above a face, was deleted
    by the same coplanar merge's repair in each of the 10 containment rounds and the build
    failed with it outside. From its third re-insertion on, an optional merge may not delete it
    (that merge is undone), and the hull is ok and contains every point."""
    p = repro("talk-float32-reinserted-eye-deleted-again-coincident_pairs")
    assert len(p) == 6
    h = quickhull(p, epsilon="talk", precision="float32", trace=trace)
    assert h.status == "ok", h.message
    assert 2 in h.vertex_ids
    check_ok_hull(p, h)
    assert not errors(p, h)
    assert h.stats["merges_refused"] > 0


@pytest.mark.parametrize("name", ["talk-float32-livelock-sphere", "talk-float32-livelock-prism"])
def test_point_put_back_once_is_not_put_back_forever(name):
    """Hulls 2-3 eps thick (a 29-point sphere, a 36-point prism) whose containment rounds kept
    re-inserting points 1-2 eps outside, each merged away again, until the iteration limit. A
    point re-inserted once and again within 1.75 eps stays where it is; the builds end with
    every oracle satisfied. The prism's points all lie within 0.71 eps of one plane, so "flat"
    (degenerate, dimension 2) is as right an answer for it as a thin solid: since coplanar
    merges that would leave a reflex corner are refused before they are made (merge.h
    seam_reflex), its build gives that answer."""
    p = repro(name)
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status in ("ok", "degenerate"), h.message
    if h.status == "ok":
        check_ok_hull(p, h)
    else:
        assert h.dimension == 2 and name.endswith("prism")
    assert not errors(p, h)
    assert h.stats["iterations"] < 4 * len(p) + 16


def test_face_inward_on_the_unrounded_input_is_not_ok():
    """A 142-point cylinder (qhull/float32) whose refused merges left a sliver quad folded by
    ~3 eps: in the float-rounded coordinates it faced outward, on the input it faces 86 eps
    inward, and the hull came out ok with points 87 eps outside. The final check measures
    orientation on the unrounded input as the orientation oracle does (the build failed there);
    with the flat-input verdict at 1.9 eps this 1.8 eps thin cylinder is now degenerate first.
    Whatever the status, it is never an ok hull the oracles reject."""
    p = repro("qhull-float32-inward-sliver-quad-cylinder")
    h = quickhull(p, epsilon="qhull", precision="float32")
    assert h.status != "failed" or h.message
    assert not errors(p, h)
    if h.status == "ok":
        check_ok_hull(p, h)
