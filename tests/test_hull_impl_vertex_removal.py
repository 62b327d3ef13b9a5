"""Removal of folded vertices (hull_impl/include/qh/vertex_removal.h): an eye within ε of an old
face but inside its outline makes a sliver folded over that face; the larger-face merge pass must
merge it (its own plane calls the edge concave), which leaves the eye as a reflex polygon corner
hundreds to thousands of ε deep. The corner vertex is now collapsed into a neighbour.

The repros under tests/fixtures/hull_repros (talk-float32-folded-vertex-*.npy) are campaign cases
(seed 7: lens 197 and 870 points, fuzzy_cube 1845) shrunk while the build before the collapse
still ended ``ok`` with a "reflex polygon corner" error and the build after it is clean; each
test failed before the change. Since the horizon widens over a face a folded fan triangle covers
(horizon.h folded_fan_edges), most of these folds are no longer made at all: the tests accept
either way out, a fold prevented (stats horizons_widened) or removed (folds_removed)."""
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
FOLDED = ["talk-float32-folded-vertex-lens", "talk-float32-folded-vertex-lens-2",
          "talk-float32-folded-vertex-fuzzy_cube"]


def repro(name: str) -> np.ndarray:
    return np.load(REPROS / f"{name}.npy")


def errors(p: np.ndarray, h) -> list[str]:
    return [f"{f.oracle}: {f.message}" for f in check(p, epsilon=h.epsilon, hull=h)
            if f.severity == "error"]


def reflex_depth(p: np.ndarray, h) -> float:
    """The convexity oracle's deepest reflex corner over all faces, in units of the hull's ε."""
    from qhlab.oracles.convexity import corner_reflex_depth
    from qhlab.oracles.geometry import face_planes
    from qhlab.oracles.inputs import as_polygons

    polys = as_polygons(h.faces)
    return float(corner_reflex_depth(p, polys, face_planes(p, polys)).max() / h.epsilon)


@pytest.mark.parametrize("name", FOLDED)
@pytest.mark.parametrize("trace", [False, True])
def test_folded_vertex_is_removed(name, trace):
    p = repro(name)
    assert 8 <= len(p) <= 12
    h = quickhull(p, epsilon="talk", precision="float32", trace=trace)
    check_ok_hull(p, h)
    assert h.stats["folds_removed"] + h.stats["horizons_widened"] >= 1
    assert not errors(p, h)
    assert reflex_depth(p, h) <= 1.0


@pytest.mark.parametrize("name", FOLDED)
def test_removed_vertex_stays_within_eps_of_the_hull(name):
    """The collapsed vertex is not a hull vertex any more, yet every point (it included) is at
    most ε above every face plane the hull reports (DESIGN §4's containment, the hull's own
    invariant; the oracle allows 2ε)."""
    p = repro(name)
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    if h.stats["folds_removed"]:
        assert len(h.vertex_ids) < len(p)
    out = p @ h.planes[:, :3].T - h.planes[:, 3]
    assert out.max() <= h.epsilon * (1 + 1e-6)


@pytest.mark.parametrize("name", FOLDED)
def test_without_safety_nets_nothing_is_collapsed(name):
    """The collapse is a safety net beyond the talk: off with safety_nets=False (the mutants'
    baseline must differ from its mutant by the planted bug alone) and under a mutant."""
    p = repro(name)
    assert quickhull(p, epsilon="talk", precision="float32", safety_nets=False).stats["folds_removed"] == 0
    assert quickhull(p, epsilon="talk", precision="float32", mutant="skip_repair").stats["folds_removed"] == 0


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_exact_never_collapses(precision):
    """``exact`` merges only exactly coplanar faces: it has no fold and the pass stays off."""
    p = repro(FOLDED[0])
    h = quickhull(p, epsilon="exact", precision=precision)
    assert h.status == "ok", h.message
    assert h.stats["folds_removed"] == 0
    assert not errors(p, h)


@pytest.mark.parametrize("index", [367, pytest.param(941, marks=pytest.mark.xfail(strict=True, reason=(
    "known: no reflex corner is left, but widening an inverted fold over a face the eye is 2.2 eps "
    "below (horizon.h kInvertedWiden) leaves one coplanar edge (1.09 eps) where the talk's horizon "
    "left none"))), 2071, 4713, 5707])
def test_campaign_cases_end_without_reflex_corners(index):
    """Whole campaign cases (seed 7, talk/float32) that ended ``ok`` with a reflex polygon corner
    400-8000ε deep: now clean by the oracles, the fold prevented or removed."""
    from qhlab.generators.cases import draw_case

    p = draw_case(7, index).points
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    assert h.stats["folds_removed"] + h.stats["horizons_widened"] >= 1
    assert not errors(p, h)


def test_fold_hidden_behind_a_coplanar_edge_is_collapsed():
    """With the widened horizon the lens fixture makes no fold, but its last iteration leaves a
    coplanar edge between a quad and a triangle whose merge would put their shared corner 3e4 ε
    inside the merged outline (so merge_one undoes it) while that corner is 1.3 ε above the
    triangle on its own. The corner is collapsed and the pair merged: no coplanar edge, no
    reflex corner, and the collapsed point is within ε of every face plane."""
    p = repro(FOLDED[0])
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert h.stats["horizons_widened"] >= 1
    assert h.stats["folds_removed"] >= 1
    assert len(h.vertex_ids) < len(p)
    assert not errors(p, h)
    out = p @ h.planes[:, :3].T - h.planes[:, 3]
    assert out.max() <= h.epsilon * (1 + 1e-6)


def test_hidden_fold_collapse_is_a_safety_net():
    """Off with safety_nets=False (like every safety net): nothing is collapsed."""
    p = repro(FOLDED[0])
    h = quickhull(p, epsilon="talk", precision="float32", safety_nets=False)
    assert h.stats["folds_removed"] == 0


def test_deep_fold_is_collapsed_with_its_vertex_up_to_kfoldtop_above():
    """An 11-point shrink of a campaign case (seed 7 case 4713, polytope_edges on an icosahedron,
    994 points) whose mandatory merge left a reflex corner over 1000ε deep: every collapse of the
    corner vertex put it 1.06ε above a changed face, past the ε a collapse allowed, so the hull
    ended ``ok`` with the corner. A fold deeper than kFoldDeep (64ε) may now leave its vertex up
    to kFoldTop (1.5ε) above: it is collapsed, repartitioned, and the final hull is clean and
    contains every point within ε."""
    p = repro("talk-float32-deep-fold-polytope_edges")
    assert len(p) == 11
    for trace in (False, True):
        h = quickhull(p, epsilon="talk", precision="float32", trace=trace)
        check_ok_hull(p, h)
        assert h.stats["folds_removed"] >= 1
        assert not errors(p, h)
        assert reflex_depth(p, h) <= 1.0
        out = p @ h.planes[:, :3].T - h.planes[:, 3]
        assert out.max() <= h.epsilon * (1 + 1e-6)
    assert quickhull(p, epsilon="talk", precision="float32", safety_nets=False).stats["folds_removed"] == 0


def test_sliver_along_a_sharp_edge_leaves_no_reflex_corner():
    """10 points (the lab's minimizer on seed 7 case 4713, polytope_edges on an icosahedron, while
    the deep-fold collapse was not yet made; it shrank to another cause of the same finding):
    points jittered 3.5ε about two faces of the icosahedron and their shared edge. A polygon of
    points on the edge gets a plane 1905ε off its neighbour's centroid, the concave merge with
    it keeps point 0 (just inside the edge) as a corner 2e4 ε deep, and the collapse finds no
    neighbour that keeps point 0 within 1.5ε of the changed faces. The final check's convexity
    test cuts that polygon along a diagonal into convex pieces (quickhull.h reflex_free)."""
    p = repro("talk-float32-sliver-edge-reflex-polytope_edges")
    assert len(p) == 10
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    assert h.stats["reflex_cuts"] >= 1
    assert not errors(p, h)
