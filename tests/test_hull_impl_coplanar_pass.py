"""The coplanar pass (hull_impl/include/qh/coplanar_pass.h): coplanar edges left by refused
merges are merged when the merged faces stay flat and absorb what they cover within 1.75 eps
(thick faces), and a hull within eps of a plane is reported degenerate. Inputs are campaign
cases (seed 7) and their minimized repros in tests/fixtures/hull_repros (`*-gray-zone-*`,
`*-flat-slab-*`); each ended `ok` with a strict convexity error before the pass."""
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from qhlab.generators.cases import draw_case
from qhlab.hull_impl import quickhull
from qhlab.oracles import check

sys.path.insert(0, os.path.dirname(__file__))
from test_hull_impl_checks import check_ok_hull  # noqa: E402

REPROS = Path(__file__).resolve().parent / "fixtures" / "hull_repros"


def errors(points, h):
    found = check(points, list(h.faces), epsilon=h.epsilon, hull=h, convexity="strict",
                  status=h.status, dimension=h.dimension)
    return [f"{f.oracle}: {f.message}" for f in found if f.severity == "error"]


GRAY_ZONE = [
    ("talk-float32-gray-zone-triangle_fan", "float32"),
    ("talk-float64-gray-zone-cube_surface", "float64"),
    ("talk-float64-gray-zone-polytope_edges", "float64"),
]


@pytest.mark.parametrize("name, precision", GRAY_ZONE)
@pytest.mark.parametrize("trace", [False, True])
def test_refused_coplanar_merges_are_resolved(name, precision, trace):
    """A coplanar edge the in-loop safety net refused is merged by the pass: strictly convex,
    every point within 2 eps, faces planar (the oracles' judgement)."""
    p = np.load(REPROS / f"{name}.npy")
    h = quickhull(p, epsilon="talk", precision=precision, trace=trace)
    check_ok_hull(p, h)
    assert errors(p, h) == []


@pytest.mark.parametrize("name, dimension", [("talk-float32-flat-slab-coincident_pairs", 2),
                                             ("talk-float32-flat-slab-polygon_ring", 1)])
def test_hull_within_eps_of_a_plane_is_degenerate(name, dimension):
    """A tetrahedron all of whose edges are coplanar (initial.h saw its fourth point > eps from
    the first three's plane, yet all lie within the thick bound of another plane) is flat input;
    the polygon_ring one (4 points, 5.9 x 2.1 x 1.4 eps) is even a needle: collinear."""
    p = np.load(REPROS / f"{name}.npy")
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "degenerate" and h.dimension == dimension, h.message
    assert h.faces == [] and h.mesh is None
    c = p - p.mean(axis=0)
    axes = np.linalg.svd(c)[2]
    if dimension == 2:
        outline = h.stats["outline"]
        assert sorted(outline) == h.vertex_ids.tolist() and len(outline) >= 3
        half_width = np.abs(c @ axes[-1]).max()
        assert half_width <= 2 * h.epsilon
    else:
        assert len(h.vertex_ids) == 2
        off_line = np.linalg.norm(c - np.outer(c @ axes[0], axes[0]), axis=1).max()
        assert off_line <= 2 * h.epsilon
    assert errors(p, h) == []


# (campaign seed, case index, precision): cases of `qhlab fuzz --seed 7` that ended ok with
# coplanar (unmerged) edges before the pass. Five of them (7-5, 7-78, 7-89 float32; 7-271,
# 7-549 float64) then kept a merged polygon with a reflex corner (5.1e3, 1.25e4, 2.0e4, 3.8e13
# and 3.5 eps) until coplanar merges leaving one were undone (merge.h kReflexMerge).
CAMPAIGN = [(7, 5, "float32"), (7, 56, "float32"), (7, 78, "float32"), (7, 785, "float32"),
            (7, 89, "float32"), (7, 161, "float32"), (7, 284, "float32"),
            (7, 271, "float64"), (7, 390, "float64"), (7, 549, "float64")]


@pytest.mark.parametrize("seed, index, precision", CAMPAIGN)
def test_campaign_cases_with_coplanar_edges_now_pass(seed, index, precision):
    """Judged by the oracles alone: several of these hulls have a polygon with a reflex corner
    from the main loop's merges (validate.h kReflexTol does not stop it; strict convexity reports
    it, those cases are marked), which the pass neither causes nor repairs."""
    case = draw_case(seed, index)
    h = quickhull(case.points, epsilon="talk", precision=precision)
    assert h.status in ("ok", "degenerate"), h.message
    assert errors(case.points, h) == [], case.generator


def test_pass_is_a_safety_net():
    """Off with the safety nets (a mutant's baseline is the talk's algorithm alone): the refused
    merge of the in-loop net is not there either, so the hull differs."""
    p = np.load(REPROS / "talk-float32-gray-zone-triangle_fan.npy")
    on = quickhull(p, precision="float32")
    off = quickhull(p, precision="float32", safety_nets=False)
    assert on.status == "ok" and errors(p, on) == []
    assert off.status in ("ok", "failed")


# seed-7 float32 cases where the pass rejects (and rolls back) dozens of trials before ending
ROLLBACK_HEAVY = [(7, 405), (7, 1029), (7, 1284), (7, 1482)]


@pytest.mark.parametrize("seed, index", ROLLBACK_HEAVY)
def test_rolled_back_trials_leave_a_valid_hull(seed, index):
    """A rejected trial restores the state exactly: the final self-check (topology, planarity,
    no conflict points) passes, and plain and trace mode build the same hull."""
    p = draw_case(seed, index).points
    plain = quickhull(p, epsilon="talk", precision="float32")
    traced = quickhull(p, epsilon="talk", precision="float32", trace=True)
    assert plain.status == traced.status == "ok", (plain.message, traced.message)
    assert [f.tolist() for f in plain.faces] == [f.tolist() for f in traced.faces]
    found = check(p, list(plain.faces), epsilon=plain.epsilon, hull=plain, convexity="strict")
    assert not [f for f in found if f.severity == "error" and f.oracle != "convexity"]


@pytest.mark.xfail(reason="known: the cap of a needle prism a few eps wide is a sliver whose "
                          "centroid lies within eps/2 of the side face's plane, and every merge "
                          "around it bends a face past 1.75 eps", strict=False)
def test_needle_prism_cap_is_not_left_coplanar():
    """6 points (minimized from seed 7, case 284): two at one end of a 63-unit needle, four at
    the other within ~9 eps; the hull is ok and contained but keeps one coplanar edge."""
    p = np.load(REPROS / "talk-float32-gray-zone-needle-cap-prism.npy")
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "ok"
    assert errors(p, h) == []


def test_pass_runs_on_large_hulls():
    """A 40k-point float32 sphere (~40k hull vertices): the pass used to be skipped beyond ~30k
    vertices (its whole-state rollback copy was too dear) and left its coplanar edges; with the
    undo log it merges them, and the rolled-back trials leave a valid hull (the final self-check
    and the strict oracles)."""
    rng = np.random.default_rng(0)
    p = rng.normal(size=(40000, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    h = quickhull(p)
    assert h.status == "ok", h.message
    assert h.stats["coplanar_merges"] > 0
    found = check(p, hull=h, epsilon=h.epsilon, oracles=["convexity", "planarity", "euler", "integrity"],
                  reference=False)
    assert [f.message for f in found if f.severity == "error"] == []


# (case index of `qhlab fuzz --seed 7`, dimension): clusters a few eps across in float32 (talk)
# that ended `ok` as a tetrahedron all of whose edges were coplanar; the thin-hull verdict
# (coplanar_pass.h kThinVerdict) calls them coincident, collinear or coplanar.
# (503, a uniform-cube needle, lies 1.502 eps from its principal line, just past the bound, on
# the hull vertices the build now keeps: its verdict is the plane, which the oracles accept.)
THIN_BLOBS = [(529, 0), (2869, 0), (450, 1), (2243, 1), (503, 2), (4769, 2), (668, 2)]


@pytest.mark.parametrize("index, dimension", THIN_BLOBS)
def test_blob_a_few_eps_across_is_degenerate(index, dimension):
    p = draw_case(7, index).points
    h = quickhull(p, epsilon="talk", precision="float32")
    assert h.status == "degenerate" and h.dimension == dimension, (h.status, h.message)
    assert len(h.vertex_ids) == {0: 1, 1: 2}.get(dimension, len(h.vertex_ids)) >= max(1, dimension)
    assert errors(p, h) == []


# (case index of `qhlab fuzz --seed 7`, precision), talk: gently curved caps (lens, polygon
# rings, clusters, fans) that ended `ok` with a coplanar edge (strict convexity error) because
# every merge across it deleted a vertex 2-3 eps above the merged plane or bent the face past
# 1.75 eps. The pass now merges either face with another nearly coplanar neighbour instead
# (coplanar_pass.h run_neighbours), which moves the face's centre off the edge.
CURVED = [(5120, "float32"), (1614, "float32"), (1069, "float32"), (4208, "float32"),
          (1103, "float32"), (6864, "float32"), (779, "float64"), (540, "float64")]


@pytest.mark.parametrize("index, precision", CURVED)
def test_curved_cap_coplanar_edge_is_resolved_by_a_neighbour_merge(index, precision):
    p = draw_case(7, index).points
    h = quickhull(p, epsilon="talk", precision=precision)
    assert h.status == "ok", h.message
    check_ok_hull(p, h)
    assert errors(p, h) == []


# Minimized from seed-7 talk/float32 campaign cases that ended `ok` with a coplanar (unmerged)
# edge: greedy point removal kept each input `ok` and clean under the strict oracles with the
# trial named (its stats counter > 0), and `ok` with a coplanar edge on the build before these
# trials (a84d878).
# (fixture, stats counter of the trial that resolves it)
REPARTITIONED = [
    # 12 of 105 points (case 1395): a bent polygon whose centroid sits within eps/2 of its
    # neighbour's plane; cut along a diagonal, both pieces are clearly convex to it and each other
    ("talk-float32-bent-polygon-split-triangle_fan", "coplanar_splits"),
    # 7 of 52 points (case 3207): merging the two faces leaves their common vertex with two
    # faces and notches the merged polygon; the third face at that vertex merged with them is flat.
    # Since a trial collapses the folded corner its own merge leaves (vertex_removal.h, called by
    # CoplanarPass::try_merge), the pairwise merge with that collapse resolves it first.
    ("talk-float32-three-face-group-lens", ("coplanar_groups", "folds_removed")),
    # 7 of 8 points (case 5640): the merge would delete a vertex whose third face is a quad; the
    # quad cut from that vertex keeps it, then the merge is clean
    ("talk-float32-split-then-merge-polygon_ring", "coplanar_splits"),
]


@pytest.mark.parametrize("name, counter", REPARTITIONED)
@pytest.mark.parametrize("trace", [False, True])
def test_coplanar_edge_resolved_by_repartition(name, counter, trace):
    """Group merges and polygon splits (coplanar_pass.h run_groups, run_splits,
    run_split_merges) leave a hull the strict oracles accept, in plain and trace mode alike."""
    p = np.load(REPROS / f"{name}.npy")
    h = quickhull(p, epsilon="talk", precision="float32", trace=trace)
    check_ok_hull(p, h)
    counters = counter if isinstance(counter, tuple) else (counter,)
    assert any(h.stats[c] > 0 for c in counters), {c: h.stats[c] for c in counters}
    assert errors(p, h) == []


def test_flatness_is_judged_on_the_input():
    """Seed 7, case 518 (a 20-point polygon ring in float32): merging the coplanar pair bends the
    merged hexagon 1.81 eps off its plane on the input -- within the planarity oracle's 2 eps,
    refused by the old 1.75-eps bound on the rounded coordinates, which left the edge."""
    p = draw_case(7, 518).points
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert h.stats["coplanar_merges"] > 0
    assert errors(p, h) == []


def test_split_trials_roll_back_cleanly():
    """Rejected split trials allocate face and edge slots past the bump pointers; the undo must
    return them: plain and trace builds (trace validates after every iteration) agree and the
    hull stays valid on inputs where many split trials are rejected (seed 7, cases 1395, 251)."""
    for index in (1395, 251):
        p = draw_case(7, index).points
        plain = quickhull(p, epsilon="talk", precision="float32")
        traced = quickhull(p, epsilon="talk", precision="float32", trace=True)
        assert plain.status == traced.status == "ok", (plain.message, traced.message)
        assert [f.tolist() for f in plain.faces] == [f.tolist() for f in traced.faces]
        check_ok_hull(p, plain)


# talk campaign cases (seed 7, case index, precision) the pass left with a coplanar edge while
# every trial that resolved it held a point 1.75-1.9 eps above a merged face on the rounded
# float32 coordinates (float32), or bent a face or held a point past 1.75 eps (float64).
# Measured as the containment oracle and the final containment pass measure them (the input
# point against the input-fitted and the output planes, coplanar_pass.h kThickOutsideInput),
# such points may stay within 1.9 eps; float64 bounds follow eps in ulps (kRound64).
NEAR_TWO = [(1306, "float32"), (4686, "float32"), (4408, "float32"), (2287, "float32"),
            (5064, "float32"), (6709, "float32"), (3560, "float32"), (27, "float64"),
            (838, "float64")]


def outside_eps(points, h):
    """Largest height of an input point above the reported planes, in eps (the final
    containment pass's measure)."""
    pl = np.asarray(h.planes)
    return float((np.asarray(points) @ pl[:, :3].T - pl[:, 3]).max() / h.epsilon)


@pytest.mark.parametrize("index, precision", NEAR_TWO)
def test_coplanar_edge_resolved_within_the_oracles_measures(index, precision):
    case = draw_case(7, index)
    h = quickhull(case.points, epsilon="talk", precision=precision)
    assert h.status == "ok", h.message
    check_ok_hull(case.points, h)
    assert errors(case.points, h) == [], case.generator
    assert outside_eps(case.points, h) <= 2


def test_absorbed_point_beyond_the_rounded_bound_stays_absorbed():
    """1306 (a 36-point triangle fan): the merge that resolves its coplanar edge leaves a point
    1.9 eps above the merged face in the output planes' measure (beyond the old 1.75 eps of the
    rounded coordinates); the containment pass leaves it absorbed instead of re-inserting it
    (which recreated the coplanar edge)."""
    case = draw_case(7, 1306)
    h = quickhull(case.points, epsilon="talk", precision="float32")
    assert h.stats["coplanar_merges"] >= 1
    assert 1.75 < outside_eps(case.points, h) <= 1.9 + 1e-6
    assert errors(case.points, h) == []


@pytest.mark.parametrize("index", [1284, 1451, 3398, 3617, 4651, 6673, 6727])
def test_trial_collapses_the_corner_its_merge_folds(index):
    """Seed 7, talk/float32 campaign cases (lenses, a triangle fan, a cone_disk, coincident pairs)
    that ended ``ok`` with a coplanar edge whose pairwise merge was refused for a seam corner
    2.4-680ε reflex (two nearly coplanar faces whose union is a dart). A trial now collapses
    that corner (vertex_removal.h remove_folds; the collapsed point may end up to kFoldTopTrial,
    1.75ε, above a changed face, and the trial measures it again as a point its faces absorb)
    before it is judged; the collapse's writes are in the trial's undo log, so a rejected trial
    restores edge heads too. The hulls end clean, and plain and trace builds agree."""
    assert_clean_in_plain_and_trace(draw_case(7, index).points, "folds_removed")


def assert_clean_in_plain_and_trace(p: np.ndarray, counter: str) -> None:
    """talk/float32: an ok hull the strict oracles accept, the trial named by its stats counter
    kept at least once, and a trace build with the same faces."""
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert h.stats[counter] >= 1
    assert errors(p, h) == []
    t = quickhull(p, epsilon="talk", precision="float32", trace=True)
    assert t.status == "ok", t.message
    assert [f.tolist() for f in t.faces] == [f.tolist() for f in h.faces]


def test_face_left_bent_past_the_final_bound_is_cut():
    """Seed 7 case 3660 (a float32 torus of 1800 points) ended "failed": a face 2.42ε bent at the
    final check (the loop lets faces bend up to 4ε between iterations). The final check now cuts
    such a face along a diagonal into two flat pieces (coplanar_pass.h run_bent) and runs the
    pass once more; the hull is ok and clean, in plain and trace mode alike."""
    assert_clean_in_plain_and_trace(draw_case(7, 3660).points, "coplanar_splits")


def test_trial_that_breaks_a_face_loop_is_rolled_back():
    """A 435-point lens (shrunk from the 2026-12-15 nightly, talk/float32): a coplanar-pass trial's
    merge left a face whose loop ran through another face's edges, and the trial was kept (its
    checks are geometric). The build ended "failed" at the final check; once trials collapsed
    folds, a later trial walked that loop forever (the nightly's "hang"). A trial now also checks
    the touched faces' half-edge structure (loops close through their own live edges, twins
    point back, no vertex twice) and is rolled back when it is broken. Run in a subprocess with
    a time bound, so a regression fails here instead of stalling the suite."""
    import subprocess

    code = ("import numpy as np, sys; from qhlab.hull_impl import quickhull; "
            f"p = np.load({str(REPROS / 'talk-float32-trial-breaks-a-loop-lens.npy')!r}); "
            "h = quickhull(p, epsilon='talk', precision='float32'); print(h.status); print(h.message)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    status = r.stdout.split("\n")[0]
    assert status == "ok", r.stdout
    p = np.load(REPROS / "talk-float32-trial-breaks-a-loop-lens.npy")
    h = quickhull(p, epsilon="talk", precision="float32")
    check_ok_hull(p, h)
    assert not [f for f in check(p, epsilon=h.epsilon, hull=h)
                if f.severity == "error" and f.oracle != "convexity"]
