"""Regression cases for hull defects found by the lab's campaigns (minimal repros in
tests/fixtures/hull_repros, named strategy-precision-what-generator.npy; the campaign entries
themselves are in corpus/). Each test failed before its fix."""
import glob
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from qhlab.hull_impl import quickhull
from qhlab.oracles import check

sys.path.insert(0, os.path.dirname(__file__))
from test_hull_impl_checks import check_ok_hull  # noqa: E402

HERE = Path(__file__).resolve().parent
REPROS = HERE / "fixtures" / "hull_repros"
CORPUS = HERE.parent / "corpus"


def repro(name: str) -> np.ndarray:
    return np.load(REPROS / f"{name}.npy")


def error_findings(points: np.ndarray, h) -> list:
    """The oracles' error findings on hull h of points."""
    return [f for f in check(points, epsilon=h.epsilon, hull=h) if f.severity == "error"]


def outside_eps(points: np.ndarray, h) -> float:
    """Largest distance of an input point above the hull's own planes, in units of h.epsilon."""
    d = points @ h.planes[:, :3].T - h.planes[:, 3]
    return float(d.max() / h.epsilon)


def least_squares_offset(points: np.ndarray, face: np.ndarray) -> float:
    q = points[face] - points[face].mean(axis=0)
    return float(np.linalg.svd(q, compute_uv=False)[-1] if len(face) > 3 else 0.0)


MERGE_DROPS_EYE = [
    ("talk-float32-merge-drops-eye-uniform_ball", "talk", "float32"),
    ("talk-float32-merge-drops-eye-capsule", "talk", "float32"),
    ("talk-float64-merge-drops-eye-polytope_edges", "talk", "float64"),
    ("talk-float64-merge-drops-eye-duplicates", "talk", "float64"),
    ("absolute-float32-merge-drops-eye-prism", "absolute", "float32"),
]


@pytest.mark.parametrize("name, strategy, precision", MERGE_DROPS_EYE)
@pytest.mark.parametrize("trace", [False, True])
def test_merge_does_not_drop_an_eye_above_the_fat_plane(name, strategy, precision, trace):
    """An eye 2-6 eps above a face used to be merged back into it and deleted by the repair,
    ending 2-6 eps outside the hull."""
    p = repro(name)
    h = quickhull(p, epsilon=strategy, precision=precision, trace=trace)
    check_ok_hull(p, h)
    assert outside_eps(p, h) <= 1.0 + 1e-6


def test_plain_and_trace_mode_agree():
    """Trace mode validated every iteration and failed where plain mode returned ok with a lost
    point; both now enforce the same invariants and give the same answer."""
    p = repro("talk-float32-trace-mode-fails-where-plain-is-ok")
    plain = quickhull(p, epsilon="talk", precision="float32")
    traced = quickhull(p, epsilon="talk", precision="float32", trace=True)
    assert plain.status == traced.status
    assert all(t["valid"] for t in traced.trace[:-1])
    if plain.status == "ok":
        check_ok_hull(p, plain)
        assert [f.tolist() for f in plain.faces] == [f.tolist() for f in traced.faces]
    else:  # an honest verdict, never an ok hull with a point outside
        assert plain.faces == [] and plain.message


def test_exact_duplicate_is_not_a_second_vertex():
    p = repro("talk-float32-duplicate-point-zero-length-edge-coincident_pairs")
    assert np.array_equal(p[0], p[1])
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert not {0, 1} <= set(h.vertex_ids.tolist())
    for f in h.faces:  # no zero-length edge
        q = p[f]
        assert (np.linalg.norm(q - np.roll(q, -1, axis=0), axis=1) > 0).all()


def test_merged_face_stays_within_2eps_of_its_best_plane():
    p = repro("talk-float32-merged-face-bent-over-2eps-cospherical")
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert max(least_squares_offset(p, f) for f in h.faces) <= 2 * h.epsilon
    assert h.stats["max_vertex_offset_eps"] <= 2.0


def test_exact_float32_judges_the_original_doubles():
    """exact/float32 ran orient3d on float-rounded input and claimed epsilon 0 about it."""
    p = repro("exact-float32-rounded-input-reported-eps0-cone_disk")
    assert not np.array_equal(p, p.astype(np.float32).astype(np.float64))
    h = quickhull(p, epsilon="exact", precision="float32")
    assert h.status == "ok" and h.epsilon == 0.0
    out = p @ h.planes[:, :3].T - h.planes[:, 3]
    assert out.max() <= 1e-14 * np.abs(p).max()


@pytest.mark.parametrize("name, precision", [
    ("exact-float32-collinear-lost-vertex-box_grid", "float32"),
    ("exact-float64-collinear-lost-vertex-prism", "float64"),
    ("exact-float64-collinear-bent-face-lattice", "float64"),
])
def test_exact_with_collinear_triples(name, precision):
    """Exactly collinear reference triples made orient3d 0 for every point (all "coplanar")."""
    p = repro(name)
    h = quickhull(p, epsilon="exact", precision=precision)
    assert h.status == "ok", h.message
    out = p @ h.planes[:, :3].T - h.planes[:, 3]
    assert out.max() <= 1e-14 * np.abs(p).max()
    for f in h.faces:  # "merged exactly coplanar" faces really are flat
        assert least_squares_offset(p, f) <= 1e-12 * np.abs(p).max()


def test_far_below_float_resolution_is_failed_not_ok():
    """absolute/float32 with a merge radius 7500x below float32 resolution cannot keep its promise:
    it must say so instead of returning points 1957 eps outside as ok."""
    p = repro("absolute-float32-below-float-resolution-gaussian")
    h = quickhull(p, epsilon="absolute", precision="float32")
    assert h.status == "failed" or outside_eps(p, h) <= 2.0


def test_jolt_hull_04_is_quick_and_honest():
    """Shipped public entry that hung under load: the hull itself is milliseconds."""
    files = sorted(glob.glob(str(CORPUS / "public-jrouwe_JoltPhysics_samples_ConvexHullTest_04" / "*.npy")))
    if not files:
        pytest.skip("shipped corpus not present")
    p = np.load(files[0])
    for precision in ("float32", "float64"):
        h = quickhull(p, epsilon="talk", precision=precision)
        assert h.stats["seconds"] < 1.0
        if h.status == "ok":
            check_ok_hull(p, h)
        elif h.status == "degenerate":  # the flat-input verdict (1.8 eps half-thick in float32)
            assert h.dimension == 2
            assert not check(p, [], epsilon=h.epsilon, status=h.status, dimension=h.dimension)
        else:
            assert h.status == "failed" and h.message


def kept_entries():
    for j in sorted(CORPUS.glob("*-qhlab-*/*.json")):
        meta = json.loads(j.read_text())
        if meta.get("impl") == "qhlab" and meta.get("generator") != "public":
            yield pytest.param(j, id=meta["signature"])


@pytest.mark.parametrize("entry", list(kept_entries()))
def test_kept_campaign_findings_build_ok_hulls(entry):
    meta = json.loads(entry.read_text())
    p = np.load(entry.with_suffix(".npy"))
    h = quickhull(p, epsilon=meta["strategy"], precision=meta["precision"], tolerance=meta.get("tolerance"))
    assert h.status == "ok", h.message
    if meta["strategy"] != "exact":
        check_ok_hull(p, h)
    else:
        out = p @ h.planes[:, :3].T - h.planes[:, 3]
        assert out.max() <= 1e-14 * np.abs(p).max()


def test_exact_ulp_near_collinear_kettner_has_the_exact_vertices():
    # found by the nightly profile: a cluster a few ulps across at (0.5, 0.5, 0), and far points
    # (18, 6, +-1), (24, 24, 0). Newell about the centroid gave a real polygon of the cluster and
    # a far point a zero normal; the forced merges folded faces and a repair deleted (24, 24, 0).
    from qhlab.generators.cases import draw_case
    from qhlab.oracles import exact_hull

    p = draw_case(1000, 7893).points
    h = quickhull(p, epsilon="exact", precision="float64")
    assert h.status == "ok", h.message
    assert sorted(int(i) for i in h.vertex_ids) == sorted(int(i) for i in exact_hull(p).vertex_ids)


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_exact_sliver_tetrahedron_thinner_than_an_ulp_is_oriented_by_its_vertices(precision):
    # coincident pairs on a sphere: one pair an ulp apart in y, so the initial tetrahedron is
    # thinner than an ulp of its coordinates and its rounded centroid lies on a face's plane;
    # this ended "failed: face 0 does not face outward (exact)"
    from qhlab.generators.cases import draw_case
    from qhlab.oracles import exact_hull

    p = draw_case(7, 399).points
    assert np.ptp(p[:2], axis=0).max() < 1e-15  # the ulp pair
    h = quickhull(p, epsilon="exact", precision=precision)
    assert h.status == "ok", h.message
    assert sorted(int(i) for i in h.vertex_ids) == sorted(int(i) for i in exact_hull(p).vertex_ids)
    assert not [f for f in check(p, hull=h, epsilon=h.epsilon) if f.severity == "error"]


@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("seed,index", [(146, 594), (7, 1422), (8, 704), (8, 1056)])
def test_exact_coplanar_outline_is_the_exact_polygon(seed, index, precision):
    # exactly coplanar input: the outline was the 2-D hull of points projected in working
    # precision onto a rounded basis, so it dropped corners an ulp apart (146/594: 2 of 3 points,
    # an ulp-near-collinear third point also gave a zero normal and faces on vertex -1) or kept
    # points that are not corners (8/1056: 9 for 4); 7/1422 in float32 had 1 point for 8
    from qhlab.generators.cases import draw_case
    from qhlab.oracles import exact_hull

    p = draw_case(seed, index).points
    h = quickhull(p, epsilon="exact", precision=precision)
    x = exact_hull(p)
    assert (h.status, h.dimension) == ("degenerate", 2) == ("degenerate", x.dimension), h.message
    corners = lambda ids: sorted(set(map(tuple, p[list(ids)].tolist())))  # noqa: E731
    assert corners(h.vertex_ids) == corners(x.vertex_ids)
    assert len(h.vertex_ids) == len(corners(h.vertex_ids))  # one index per corner


@pytest.mark.parametrize("name", ["talk-float32-containment-cycle-cone_disk",
                                  "talk-float32-containment-cycle-clustered"])
def test_containment_is_judged_on_the_unrounded_input(name):
    """An 11-point cone and a 24-point cluster (campaign seed 7, cases 349 and 5100): the loop
    deleted the same points in every containment round, and the last round let one stay 1.97 eps
    outside by its float-rounded coordinates -- 2.0-2.07 eps by the input's, which the
    containment oracle measures. The pass now measures the unrounded input point, so the point
    is protected from optional merges (past 2 eps) and ends inside."""
    p = repro(name)
    h = quickhull(p)
    check_ok_hull(p, h)
    bad = [f for f in check(p, h.faces, hull=h, epsilon=h.epsilon) if f.severity == "error"]
    assert not bad, [f.message for f in bad]


def test_float64_sliver_plane_is_not_all_cancellation():
    """242 points on the edges of a rotated cube 2145 across, jittered 2.4 eps (campaign seed 7,
    talk/float64, case 149). A triangle of three points within 4 eps of one cube edge, 563 units
    long, had a long double Newell normal so far off that an eye on the same edge, 4.9 eps below
    the triangle's exact plane, tested 3.6e9 eps above it; the fan over that face folded into
    the hull and the build ended failed with a point 3e8 eps outside. Such planes now come from
    exactly rounded cross products (stats["exact_planes"])."""
    from qhlab.generators.cases import draw_case

    p = draw_case(7, 149).points
    h = quickhull(p, precision="float64")
    assert h.status == "ok", h.message
    assert h.stats["exact_planes"] > 0
    check_ok_hull(p, h)
    # Two edges at a 7-corner face bent 1.43 eps lie in the oracle's coplanar band (centre 0.22
    # and 0.30 eps inside the neighbour's plane): where a face is bent by more than the band, the
    # band depends on which of its planes within the bend is taken, and the oracles' least-squares
    # refinement takes another than before. Every other oracle is clean.
    bad = [f for f in check(p, h.faces, hull=h, epsilon=h.epsilon)
           if f.severity == "error" and f.kind != "coplanar_edge"]
    assert not bad, [f.message for f in bad]
    # float coordinates multiply exactly in double: the float32 build never needs them
    assert quickhull(p, precision="float32").stats["exact_planes"] == 0


def test_eye_on_a_horizon_corner_is_not_a_second_vertex():
    """A duplicated cylinder (campaign seed 8, talk/float64, case 7081): the copy of cap corner 50
    was the eye of a 30-edge horizon through 50 itself, beyond the faces around the eye's own
    face that the coincidence test looked at, and the "ok" hull had two vertices at one point
    (a zero-length edge: the oracles saw a hole, Euler 1 and vertices in one face). An eye on a
    horizon corner is now dropped like any eye on a vertex, and validate() rejects a zero-length
    edge."""
    from qhlab.generators.cases import draw_case

    p = draw_case(8, 7081).points
    h = quickhull(p, precision="float64")
    assert h.status == "ok", h.message
    check_ok_hull(p, h)
    used = np.unique(np.concatenate([np.asarray(f) for f in h.faces]))
    assert len(np.unique(p[used], axis=0)) == len(used)  # one vertex per point
    bad = {f.oracle for f in check(p, h.faces, hull=h, epsilon=h.epsilon) if f.severity == "error"}
    assert not bad & {"integrity", "euler", "vertex_degree", "polygon"}, bad


def test_far_off_origin_polygons_are_not_called_slivers():
    """A 483-point cone_disk 0.018 across, 6.9e5 off the origin (campaign seed 8, talk/float64,
    case 19212). The sliver test bounded a point's distance by the coordinates' magnitude, not
    the input's extent, so every polygon over ~50 corners took exact cross products; with the
    coplanar pass refitting the disk's plane for every edge it measured, the build took 25 s, a
    "hang" under the campaign's limit. (Its speed is measured, not timed here.)"""
    from qhlab.generators.cases import draw_case

    p = draw_case(8, 19212).points
    h = quickhull(p, precision="float64")
    assert h.status == "ok", h.message
    assert h.stats["exact_planes"] == 0
    check_ok_hull(p, h)


@pytest.mark.parametrize("index", [3210, 7980, 13578, 17258, 17398])
def test_containment_pass_measures_by_the_oracles_planes(index):
    """Campaign seed 8, talk/float32: "ok" hulls, each with one point 2.00-2.02 eps outside for
    the containment oracle and within 2 eps of the output planes (Newell normals on the rounded
    coordinates). The containment pass also measures by the planes the oracle fits (least
    squares for a bent polygon, on the unrounded input) and re-inserts a point above one of them
    by 1.9 eps."""
    from qhlab.generators.cases import draw_case

    p = draw_case(8, index).points
    h = quickhull(p)
    assert h.status == "ok", h.message
    bad = [f for f in check(p, h.faces, hull=h, epsilon=h.epsilon)
           if f.severity == "error" and f.oracle in ("containment", "lost_vertex")]
    assert not bad, [f.message for f in bad]


@pytest.mark.parametrize("name", ["talk-float32-forced-point-stays-recorded-cylinder",
                                  "talk-float32-forced-point-stays-recorded-lens"])
def test_point_forced_back_leaves_its_old_face(name):
    """7-point shrinks of seed 7 cases 1252 (cylinder) and 4621 (lens): the final containment pass
    forced a point back onto one face while it was still a coplanar record of another, and that
    record outlived the point's becoming a vertex (a later eye that is already a vertex pinches
    the surface: case 4621 ended "failed" with Euler characteristic 0). The pass now removes the
    other records (mesh.h drop_other_records), and validate() checks that no hull vertex is a
    recorded point, so a traced build marks the iteration where the record would stay."""
    p = repro(name)
    plain = quickhull(p, epsilon="talk", precision="float32")
    traced = quickhull(p, epsilon="talk", precision="float32", trace=True)
    assert traced.status == "ok", traced.message
    check_ok_hull(p, plain)
    assert [f.tolist() for f in plain.faces] == [f.tolist() for f in traced.faces]
    assert not error_findings(p, plain)


def test_campaign_case_with_a_recorded_vertex_is_ok():
    """Seed 7 case 4621 (a lens of 813 points), whole: "failed" (Euler characteristic 0) once the
    coplanar pass's trials collapsed folds, because a vertex recorded on a face became an eye."""
    from qhlab.generators.cases import draw_case

    p = draw_case(7, 4621).points
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    assert not error_findings(p, h)


@pytest.mark.parametrize("name", [
    "exact-float32-inward-face-cone_disk",
    pytest.param("exact-float32-reflex-corner-cone_disk", marks=pytest.mark.xfail(
        reason="known: `exact` on a float32 cone_disk with subnormal z jitter merges faces that "
               "are not exactly coplanar into a 5-gon with a reflex corner (the 2026-12-15 "
               "nightly); the final check now fails it rather than return it ok", strict=True)),
])
def test_exact_cone_disk_is_clean(name):
    """277 and 11 points, shrunk by the lab from the 2026-12-15 nightly (exact/float32, cone_disk).
    The 277-point slab (3.4e-9 thick, 4.8e5 out) was reported with a face "1 eps" inward: the
    orientation oracle's plain float mean of the vertices, not the hull (its centre is exactly
    1.7e-9 behind that face; tests/test_oracles_orientation.py). The 11-point one stays visible
    until `exact` is fixed."""
    p = repro(name)
    h = quickhull(p, epsilon="exact", precision="float32")
    assert h.status == "ok", h.message
    assert not error_findings(p, h)


def test_eye_with_a_pinched_horizon_is_deferred():
    """A 551-point sphere 2.9e6 units out (fuzz seed 8, talk/float32) had an eye 1.3 eps above
    the two faces it sees, whose visible set touched itself at a vertex: the talk's pinched
    horizon, and the build "failed". Within 1.75 eps of every face it sees, such an eye is left
    out (stats["eyes_deferred"]) and judged by the final containment check like every point."""
    p = np.load(REPROS / "talk-float32-pinched-horizon-sphere.npy")
    assert p.shape == (551, 3)
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert h.stats["eyes_deferred"] >= 1
    assert not [f for f in check(p, epsilon=h.epsilon, hull=h) if f.severity == "error"]


def test_final_check_judges_leftover_records_by_the_reported_planes():
    """Fuzz seed 1, case 6671 (talk/float32, an 1841-point lens 3e3 units across, 12% duplicated):
    after the containment rounds 7 re-inserted points sat 1.76-2.02 eps above one face's float
    working plane, within 2 eps of its reported plane (the containment pass's measure, which
    had let them stay), and the final check failed the build with "still has conflict point".
    It now asks what the containment pass asks: within 2 eps of the reported plane."""
    from qhlab.generators.cases import draw_case

    p = np.asarray(draw_case(1, 6671).points)
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert not error_findings(p, h)


@pytest.mark.parametrize("index", [256, 1292])
def test_no_room_to_reinsert_names_the_point(index):
    """Fuzz seed 10 (talk/float32): two cylinder slabs 4-6 eps thick and 1e6 eps wide, whose
    containment rounds re-insert the same points until the record buffer is full, ended
    "conflict buffer full", a message that says nothing about the hull. A point that finds no
    room stays where it is and is judged as the final check judges: the build is ok when it is
    within 2 eps, and otherwise fails naming the point and how far out it lies."""
    from qhlab.generators.cases import draw_case

    p = np.asarray(draw_case(10, index).points)
    h = quickhull(p, epsilon="talk", precision="float32")
    assert "buffer" not in h.message
    if h.status == "failed":
        assert "eps outside face" in h.message and "no room to re-insert it" in h.message, h.message
    else:
        check_ok_hull(p, h)


@pytest.mark.xfail(strict=True, reason=(
    "known: long triangles ~20 eps wide on a capsule 40 eps across, 1.4e6 units out, have planes "
    "that disagree across an edge (-175 eps one way, +3.4 the other); the mandatory concave "
    "merges then bend an 8-gon 6.7 eps at iteration 9"))
def test_concave_merges_on_a_needle_capsule_stay_flat():
    """13 points shrunk from a 5378-point capsule (nightly large case 625 of seed 2026121505,
    talk/float32), one of the five large builds that still end "failed" with a face bent during
    the loop."""
    p = repro("talk-float32-concave-merges-bend-capsule")
    assert p.shape == (13, 3)
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    assert not error_findings(p, h)


@pytest.mark.xfail(strict=True, reason=(
    "known: an eye the containment pass re-inserts against a thin face's fitted plane (10.5 eps "
    "above it) lies 129 eps below the face's working Newell plane; left out as an inverted eye, "
    "the hull keeps an edge 11.6 eps concave in the fitted planes, which validate() measures "
    "within eps on the working ones; the final check's convexity test now fails the build"))
def test_a_thin_face_whose_planes_disagree_leaves_no_concave_edge():
    """15 points shrunk from a 3041-point polygon ring (nightly large case 819 of seed 2026121505,
    talk/float32). Before the inverted-fold rule the build failed bent 1734 eps; the full input is
    ok now with one coplanar edge. The shrunk one ended ok with the concave edge until the final
    check judged edges in the fitted planes (quickhull.h convex_in_input)."""
    p = repro("talk-float32-ok-with-concave-edge-polygon_ring")
    assert p.shape == (15, 3)
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    assert h.stats["eyes_inverted"] >= 1
    assert not error_findings(p, h)


@pytest.mark.parametrize("seed,index,precision", [(9, 6055, "float64"), (8, 4020, "float64")])
def test_face_flat_by_its_chebyshev_plane_ends_ok(seed, index, precision):
    """A 124-point prism and a 346-point polygon ring (campaign seeds 9 and 8) ended "failed": "a
    face vertex lies 2.06 / 2.51 eps off its face plane", its least-squares plane through the
    centroid, and no diagonal cut the face into flat pieces. By its Chebyshev plane the face is
    within 2 eps (validate.h, newell.h chebyshev_bend), which the planarity oracle takes as its
    witness too: the builds are ok, every point within 2 eps of every reported plane, and every
    oracle but the coplanar-edge band (the bent face's neighbours) is clean."""
    from qhlab.generators.cases import draw_case

    p = draw_case(seed, index).points
    h = quickhull(p, precision=precision)
    assert h.status == "ok", h.message
    check_ok_hull(p, h)
    bad = [f for f in check(p, h.faces, hull=h, epsilon=h.epsilon)
           if f.severity == "error" and f.kind != "coplanar_edge"]
    assert not bad, [f.message for f in bad]


def test_chebyshev_acceptance_keeps_a_build_failed_when_a_plane_cuts_off_a_point():
    """An 880-point prism 18 eps thick (campaign seed 1, float32, case 4191): its bent face is
    within 1.47 eps of its Chebyshev plane, but a sliver triangle's reported plane, extended,
    has a point 5.6 eps above it (the containment pass accepts it within 2 eps of the surface,
    by a corner). The final check does not turn such a build ok."""
    from qhlab.generators.cases import draw_case

    h = quickhull(draw_case(1, 4191).points)
    assert h.status == "failed"
    assert "only by its Chebyshev plane" in h.message and "above the reported plane" in h.message



def test_float64_verdict_at_2eps_is_settled_exactly():
    """An 8-point sphere of coincident pairs (campaign seed 7, case 5467, talk/float64): its
    builds cycled five containment rounds and ended ok with point 2 measured 1.985 eps out in
    double, 2.056 eps out of its triangle's exact plane (eps is 12 ulps of the coordinates there,
    a double evaluation rounds by about one). Settled exactly (quickhull.h accurate_height), the
    point is beyond 2 eps, the re-insertion protects it, and the hull ends with it inside."""
    from qhlab.generators.cases import draw_case

    p = draw_case(7, 5467).points
    h = quickhull(p, precision="float64")
    assert h.status == "ok", h.message
    check_ok_hull(p, h)
    assert not error_findings(p, h)


@pytest.mark.parametrize("seed,index", [(7, 5362), (7, 3188), (1, 6691)])
def test_reflex_polygon_is_cut_into_convex_pieces(seed, index):
    """Three float32 builds (campaign seeds 7 and 1) ended ok with a polygon corner 2.00-4.02 eps
    reflex in the polygon's fitted plane: a twisted quad 2.6 eps bent on a cylinder 4 eps across,
    a capsule and an icosphere. The final check measures corners as the convexity oracle does
    (coplanar_pass.h fitted_reflex) and cuts such a face along a diagonal into convex pieces."""
    from qhlab.generators.cases import draw_case

    p = draw_case(seed, index).points
    h = quickhull(p)
    assert h.status == "ok", h.message
    assert h.stats["reflex_cuts"] >= 1
    check_ok_hull(p, h)
    assert not error_findings(p, h)


def test_reflex_polygon_no_diagonal_cuts_convex_fails():
    """A 304-point twisted prism slab (campaign seed 9, case 6666, float32) ended ok with a face
    67 eps reflex and 39 coplanar edges around it; no diagonal cuts it into flat convex pieces,
    so the build fails, naming the face and the corner."""
    from qhlab.generators.cases import draw_case

    h = quickhull(draw_case(9, 6666).points)
    assert h.status == "failed"
    assert "is not convex at vertex" in h.message and "eps reflex in its fitted plane" in h.message


def test_edge_concave_in_the_fitted_planes_fails_the_build():
    """The same 15 points: validate() measures the edge on the working planes, within eps; judged
    as the convexity oracle judges it (fitted planes on the unrounded input), it is 11.6 eps
    concave, and the build fails rather than return it ok."""
    p = repro("talk-float32-ok-with-concave-edge-polygon_ring")
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "failed"
    assert "is concave in their fitted planes on the unrounded input" in h.message


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_exact_polygon_off_its_plane_fails_the_build(precision):
    """The 11-point `exact` cone_disk above (subnormal z jitter, |z| <= 1e-323): its build merges
    faces that are not exactly coplanar (a 5-gon in float32, a quad in float64) and returned it
    ok, the 5-gon reflex in its plane. The final check tests every polygon that lost the exact
    planarity flag, corner by corner, and fails the build."""
    p = repro("exact-float32-reflex-corner-cone_disk")
    h = quickhull(p, epsilon="exact", precision=precision)
    assert h.status == "failed"
    assert "is not planar (exact)" in h.message


@pytest.mark.parametrize("strategy,index,what", [
    ("extent", 713, "by its unrounded coordinates"),       # 11-point troublesome_hull, ok 2.3 eps out
    ("extent", 60, "after float32 rounding only"),         # 60-point capsule called collinear
    ("extent", 1215, "after float32 rounding only"),       # 7 duplicates, eps 0, called coincident
    ("absolute", 227, "on the unrounded input"),           # 14-point ball, a face bent 2.04 eps
])
def test_eps_below_float32_resolution_fails_rather_than_mislead(strategy, index, what):
    """Where a strategy's eps is below the float32 rounding of the input (`extent` and `absolute`
    far off the origin; campaign seed 7), the working points cannot show what the input does:
    these builds ended ok with a point or a bent face past 2 eps, or degenerate on a solid, all
    refuted by the oracles on the unrounded input. The final check (and the flat verdict) judge
    the unrounded input there and fail, saying why."""
    from qhlab.generators.cases import draw_case

    h = quickhull(draw_case(7, index).points, epsilon=strategy, precision="float32")
    assert h.status == "failed"
    assert what in h.message and "float32" in h.message, h.message


def test_eps_above_float32_resolution_judges_only_the_working_points():
    """The same 11-point input with `talk`, whose eps is six times float32's rounding: no point
    moves a quarter eps, nothing is judged again, and the build is ok and clean."""
    from qhlab.generators.cases import draw_case

    p = draw_case(7, 713).points
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok", h.message
    assert not error_findings(p, h)
