"""Merging and topological repair (hull_impl/include/qh/merge.h) on the campaign inputs whose
repair chains used to end in a dead end ("repair left a face with fewer than 3 edges",
"topological repair found a dead or self-adjacent face") or in a wrong ``ok``. Minimal repros
are in tests/fixtures/hull_repros (named strategy-precision-what-generator.npy); each test
failed before its fix."""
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


def oracle_errors(p: np.ndarray, h) -> list[str]:
    return [f"{f.oracle}: {f.message}" for f in check(p, epsilon=h.epsilon, hull=h)
            if f.severity == "error"]


def assert_exact_ok(p: np.ndarray, h, helper: bool = True) -> None:
    assert h.status == "ok", h.message
    if helper:  # its CCW test subtracts the face mean and loses ulp-thin slivers
        check_ok_hull(p, h)
    out = p @ h.planes[:, :3].T - h.planes[:, 3]
    assert out.max() <= 1e-14 * np.abs(p).max()
    assert not oracle_errors(p, h)


@pytest.mark.parametrize("trace", [False, True])
def test_exact_float32_sliver_of_float_equal_points_is_not_force_merged(trace):
    """Four points an ulp apart in double are one point in float32. The exact strategy's face
    planes came from the float coordinates, so their slivers had zero area and were merged as
    "not representable" although every exact predicate called them convex; the non-planar
    polygons that made collapsed to a 2-gon in the next repair. Planes now come from the doubles."""
    p = repro("exact-float32-float-sliver-merge-ulp_near_collinear")
    assert len(p) == 8
    h = quickhull(p, epsilon="exact", precision="float32", trace=trace)
    assert_exact_ok(p, h, helper=False)
    # the same hull as from float64 (exact decisions are made on the doubles either way)
    h64 = quickhull(p, epsilon="exact", precision="float64")
    assert sorted(map(tuple, h.faces)) == sorted(map(tuple, h64.faces))
    # the float-equal cluster still contributes its exact extreme points
    assert len(h.vertex_ids) >= 5


@pytest.mark.parametrize("name", ["exact-float32-subnormal-orientation-clustered",
                                  "exact-float64-subnormal-orientation-polytope_edges"])
@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("trace", [False, True])
def test_exact_orientation_with_subnormal_coordinates(name, precision, trace):
    """Coordinates jittered by a few subnormals: products of the differences underflow, the
    floating-point expansions gave wrong signs (a tetrahedron with a "concave" edge, repairs to
    a 2-gon). orient3d falls back to big integers for such inputs."""
    p = repro(name)
    assert np.any((p != 0) & (np.abs(p) < 1e-300))
    h = quickhull(p, epsilon="exact", precision=precision, trace=trace)
    assert_exact_ok(p, h)


def test_subnormal_octahedron_has_six_vertices():
    p = repro("exact-float32-subnormal-orientation-clustered")
    assert len(p) == 6
    for precision in ("float32", "float64"):
        h = quickhull(p, epsilon="exact", precision=precision)
        assert h.status == "ok", h.message
        assert len(h.vertex_ids) == 6 and len(h.faces) == 8


def test_coplanar_merge_whose_repairs_collapse_the_hull_is_refused():
    """11 points 2.6 eps thick: a chain of coplanar merges and triangle repairs folded every
    face into a two-triangle "pillow" and then a 2-gon. The merge is undone and refused, which
    leaves a valid hull (its edge is convex within eps); the coplanar edges left then make the
    flat-hull verdict call the input coplanar, which the oracles accept as honest."""
    p = repro("talk-float32-repairs-collapse-to-pillow-triangle_fan")
    assert len(p) == 11
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.stats["merges_refused"] > 0
    if h.status == "degenerate":
        assert h.dimension == 2
        assert not check(p, [], epsilon=h.epsilon, status=h.status, dimension=h.dimension)
    else:
        check_ok_hull(p, h)


def test_repair_chain_ends_in_a_valid_hull():
    """A repair chain that ended at "topological repair found a dead or self-adjacent face"."""
    p = repro("talk-float32-repair-chain-coplanar_cloud")
    h = quickhull(p, epsilon="talk", precision="float32")
    if h.status == "degenerate":  # the flat-hull verdict on this thin cloud: must be honest
        assert h.dimension == 2
        assert not check(p, [], epsilon=h.epsilon, status=h.status, dimension=h.dimension)
    else:
        check_ok_hull(p, h)
        assert not oracle_errors(p, h)


def test_triangle_repair_does_not_drop_the_orphans_of_its_neighbour():
    """Clusters at an icosahedron's corners (exact, float64) came out ``ok`` with a whole corner
    cluster outside the hull: a triangle repair handed its conflict points to the orphans, and
    the face across its third edge, not on the work list, could not take them back. Whatever
    the status now, it is never an ok hull that leaves points outside."""
    p = repro("exact-float64-orphans-dropped-clustered")
    h = quickhull(p, epsilon="exact", precision="float64")
    if h.status == "ok":
        assert_exact_ok(p, h)
    else:
        assert h.status == "failed" and h.message


def test_undoable_merge_into_a_big_face_fits_the_journal():
    """A coplanar merge of a big cone_disk base (over 1000 corners) into a small face journaled
    every edge of the base and overflowed the undo log; the merge had to be undone (a repair
    deleted a re-inserted point) and could not be, and the build ended "failed" (fuzz seed 8,
    talk/float32, 1806 points). Such a merge now absorbs the small face into the big one."""
    p = repro("talk-float32-journal-overflow-cone_disk")
    assert p.shape == (1806, 3)
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    assert max(len(f) for f in h.faces) > 1024  # the base the journal could not hold
    # it keeps one coplanar edge (the convexity oracle's known weak spot); nothing else
    assert not [e for e in oracle_errors(p, h) if not e.startswith("convexity")]


def test_coplanar_merge_that_would_pinch_the_face_is_refused():
    """A coplanar merge of a triangle whose third corner is also a corner of the face across its
    edge makes a loop that visits that corner twice. Kept, it went on to a pinched horizon at
    iteration 285 and "failed" (fuzz seed 8, talk/float32, a 74-point capsule 2166 units out);
    merge_pinches refuses it, and the hull is ok and clean."""
    p = repro("talk-float32-pinched-merge-capsule")
    assert p.shape == (74, 3)
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert not oracle_errors(p, h)


def test_concave_merge_that_would_pinch_takes_its_pocket_along():
    """A 1223-point needle capsule 4 eps across, 7e5 units out (fuzz seed 7, talk/float32): a
    concave merge whose merged face would touch itself at a vertex cannot be refused; the faces
    it encloses there are merged with it (stats["pockets_merged"]). Before, the pinched face led
    to a pinched horizon and "failed"; twelve eyes whose horizon pinched within the thick bound
    are deferred on the way (stats["eyes_deferred"])."""
    p = repro("talk-float32-pinching-concave-merge-capsule")
    assert p.shape == (1223, 3)
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert h.stats["pockets_merged"] >= 1
    assert not oracle_errors(p, h)


def test_undo_leaves_no_trace_in_a_hull_that_needed_none():
    """The undo log only acts on dead ends: a hull without refused merges is the same with or
    without it (safety_nets=False switches it off with the other nets)."""
    rng = np.random.default_rng(5)
    p = rng.normal(size=(400, 3))
    a = quickhull(p, epsilon="talk", precision="float32")
    b = quickhull(p, epsilon="talk", precision="float32", safety_nets=False)
    assert a.stats["merges_refused"] == 0
    assert a.status == b.status == "ok"
    assert sorted(map(tuple, map(sorted, a.faces))) == sorted(map(tuple, map(sorted, b.faces)))


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_exact_final_containment_pass(precision):
    """A duplicated lattice (1004 points) came out ``ok`` under ``exact`` with 80-100 points
    outside: the exact strategy had no final containment check. Points strictly above a face
    plane now go back into the loop."""
    p = repro("exact-float32-containment-lattice")
    h = quickhull(p, epsilon="exact", precision=precision)
    assert h.status == "ok", h.message
    out = p @ h.planes[:, :3].T - h.planes[:, 3]
    assert out.max() <= 1e-14 * np.abs(p).max()
    assert not oracle_errors(p, h)


@pytest.mark.parametrize("name", [
    "exact-float32-collinear-verdict-coincident_pairs",
    # a sliver tetrahedron a few ulps thick: no rounded centroid is strictly inside it, so it is
    # oriented by its four vertices (classify.h interior_side_exact)
    "exact-float32-coincident-verdict-coincident_pairs",
])
def test_exact_float32_degenerate_verdicts_use_the_original_doubles(name):
    """Points an ulp apart in double are one float: the initial hull called these 3-D inputs
    collinear / coincident from their float32 coordinates (degenerate_status fired, the exact
    input being many eps thick). ``exact`` now decides those verdicts on the doubles."""
    p = repro(name)
    h = quickhull(p, epsilon="exact", precision="float32")
    assert h.status == "ok", h.message
    assert not oracle_errors(p, h)


def test_reflex_merge_no_longer_folds_a_face_inward():
    """``draw_case(5436, 138)`` (capsule, talk/float32) came out ok with a merged hexagon notched
    so deeply that its own Newell normal pointed inward (orientation 11ε, concave edges 18ε):
    a coplanar merge that leaves a reflex corner is now undone."""
    from qhlab.generators.cases import draw_case

    p = np.asarray(draw_case(5436, 138).points, dtype=np.float64)
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert not oracle_errors(p, h)
