"""Folded fan triangles (horizon.h folded_fan_edges): an eye a little over eps above its face,
beyond a horizon edge in projection and within eps of the plane across it, used to give a new
triangle facing into the hull; its edges passed every local convexity test, and from then on the
points it should have covered were judged against an inverted plane. The horizon is now widened
over such a face. An inverted triangle (facing against the visible face it replaces) widens a
little further, else its eye is left out. Inputs from the large-case source (``draw_large_case``)."""
import numpy as np
import pytest

from qhlab.generators.cases import draw_large_case, make_points
from qhlab.hull_impl import quickhull
from qhlab.oracles import check


def cone_points(n: int) -> np.ndarray:
    c = draw_large_case(11, 307)  # a float32 cone 0.004 across and 0.8 long
    assert c.generator == "cone_disk"
    return c.points if n == len(c.points) else make_points(c.generator, n, c.params, c.transforms, c.case_seed)


def worst_outside_eps(p: np.ndarray, h, sample: int = 8192) -> float:
    """Largest height above the hull's own planes, in eps, of the input points (of an even
    sample of ``sample`` of them for larger inputs: 79k points x 4k faces would be a 2.5 GB
    matrix; the loss this guards against put 93% of the points outside)."""
    q = p[:: max(1, len(p) // sample)]
    return float((q @ h.planes[:, :3].T - h.planes[:, 3]).max() / h.epsilon)


@pytest.mark.parametrize("n", [20_000, 78_794])
def test_thin_cone_keeps_every_point_inside(n):
    """At 79k points an eye 1.35 eps above a long sliver face folded two fan triangles at
    iteration 6253; by the end 93% of the points lay up to 8e4 eps outside, and only the
    containment pass's sample turned the build into "failed". At 20k the same happened earlier."""
    p = cone_points(n)
    h = quickhull(p)
    assert h.status == "ok", h.message
    assert h.stats["horizons_widened"] > 0
    assert worst_outside_eps(p, h) <= 2.0
    if n > 50_000:
        return  # the oracles' exact reference of 79k points costs ~12 s; the 20k run has it
    errors = {f.oracle for f in check(p, h.faces, hull=h, epsilon=h.epsilon) if f.severity == "error"}
    # coplanar edges left on the cone's long faces are the coplanar pass's concern (convexity)
    assert not errors & {"containment", "lost_vertex", "integrity", "euler", "orientation", "polygon"}, errors


def test_a_fold_over_a_face_the_eye_is_far_below_is_not_widened():
    """On a float32 torus (campaign seed 7, case 1309) an eye 393 eps above its face folded a fan
    triangle over a neighbour it was 0.16 eps above; widening over that neighbour folded the fan
    over faces the eye lies 1e4 eps below, and the build failed with a vertex 148 eps off its
    face. Such a cascade is not followed: the talk's horizon is kept."""
    from qhlab.generators.cases import draw_case

    p = draw_case(7, 1309).points
    h = quickhull(p)
    assert h.status == "ok", h.message
    assert worst_outside_eps(p, h) <= 2.0


def test_folds_on_a_hull_a_few_eps_across_are_not_widened():
    """A 378-point float32 gaussian cluster (campaign seed 7, case 1764) is a few eps across:
    every fan triangle's plane passes within a fraction of eps of the interior point, so the fold
    test says nothing there (the centroid was 0.2 eps above); widening on it ended the build with
    an inverted face. A fold needs the interior point more than eps above the triangle."""
    import os
    import sys

    from qhlab.generators.cases import draw_case

    sys.path.insert(0, os.path.dirname(__file__))
    from test_hull_impl_checks import check_ok_hull

    p = draw_case(7, 1764).points
    h = quickhull(p)
    check_ok_hull(p, h)
    assert not [f for f in check(p, h.faces, hull=h, epsilon=h.epsilon) if f.severity == "error"]


@pytest.mark.parametrize("seed, index, precision, needle", [
    (1, 6897, "float32", "2.0"),   # a 1000-point rotated, jittered lattice
    (8, 3097, "float64", "2.8"),   # 674 points on the edges of an icosahedron
])
def test_a_needle_fold_does_not_stop_the_widening_of_a_real_one(seed, index, precision, needle):
    """In the same fan, a real fold (the eye 0.4-0.9 eps above the neighbour) and a needle
    triangle whose smallest altitude is a few eps (``needle`` eps) and whose rounding-noise plane
    tests folded over a face the eye is 1.5-3.8 eps below. The needle's fold used to end the
    widening, the real fold stayed, and the merges grew the inverted triangle into a face bent
    3e5 eps (lattice) or 9e13 eps (icosahedron): "failed". The needle is now passed over
    (horizon.h kNeedleAltitude) and the widening fixes the real fold."""
    from qhlab.generators.cases import draw_case

    p = np.asarray(draw_case(seed, index).points)
    h = quickhull(p, epsilon="talk", precision=precision)
    assert h.status == "ok", h.message
    assert h.stats["horizons_widened"] > 0
    assert worst_outside_eps(p, h) <= 2.0
    assert not [f for f in check(p, h.faces, hull=h, epsilon=h.epsilon) if f.severity == "error"]


# 17 points of a float32 polytope_edges octahedron (nightly large case 592 of seed 2026121505,
# shrunk): an eye beyond its face's edge, a few eps above that face's plane extended and more
# than 4 eps below the face it lies over. The talk's horizon glued an inverted triangle there,
# and at iteration 12 the merges had bent a face 5e5 eps ("failed").
INVERTED_EYE = np.array([
    [1.7496226355433464e-02, 1.9653296847918930e-17, -2.6128794997930527e-03],
    [6.7210337147116661e-03, 1.3235175050795078e-02, -1.5292436000891030e-04],
    [-7.6697780750691891e-03, -4.0531679987907410e-03, -8.3861649036407471e-03],
    [1.6328008845448494e-02, 1.6998955325936294e-17, -3.7811696529388428e-03],
    [9.9291075021028519e-03, -2.0833210434721720e-17, -1.0180083103477955e-02],
    [2.4227147377277818e-17, 1.8078485503792763e-02, -2.0306515507400036e-03],
    [2.6085112040163949e-05, -2.0083084702491760e-02, -2.4723712170799526e-17],
    [7.1942391514312476e-05, -2.2586428014833987e-17, -2.0037170499563217e-02],
    [1.9065642729401588e-02, 1.0434974683448672e-03, -3.0107173996500816e-17],
    [-1.6380604730828404e-17, -1.9426394253969193e-02, -6.8272708449512720e-04],
    [1.7801182344555855e-02, -1.1350106215104461e-03, -1.1730071855708957e-03],
    [-2.8084422922510595e-17, 2.0661983580794185e-04, -1.9902471452951431e-02],
    [2.8384252800606191e-04, -2.1964968874984123e-17, -1.9825335592031479e-02],
    [9.0431440621614456e-03, -1.1065966449677944e-02, 2.5432137771530766e-17],
    [-1.2781029033630397e-17, -1.2178509496152401e-02, -7.9306075349450111e-03],
    [-2.6553536601801555e-17, -1.8550075590610504e-02, -1.5591422561556101e-03],
    [-2.1914367098361254e-03, -6.2444568611681461e-03, -1.1673277243971825e-02],
])


def test_an_eye_whose_cone_is_inverted_is_left_out():
    """An inverted fan triangle (horizon.h kInvertedWiden: its normal more than 120 degrees from
    the visible face's) over a face the eye is more than 4 eps below: the eye is left out
    (quickhull.h leave_inverted_eye) and the final containment check judges it."""
    h = quickhull(INVERTED_EYE)
    assert h.status == "ok", h.message
    assert h.stats["eyes_inverted"] >= 1
    assert worst_outside_eps(INVERTED_EYE, h) <= 2.0
    assert not [f for f in check(INVERTED_EYE, h.faces, hull=h, epsilon=h.epsilon) if f.severity == "error"]
    traced = quickhull(INVERTED_EYE, trace=True)  # trace mode takes the same path
    assert (traced.status, len(traced.faces)) == (h.status, len(h.faces))


@pytest.mark.parametrize("index, generator, stat, bent", [
    (823, "clustered", "eyes_inverted", "8e5"),          # 14024 points, clusters 4 eps across
    (134, "coplanar_cloud", "eyes_inverted", "1e3"),     # 7736 points a few ulps off one plane
    (592, "polytope_edges", "horizons_widened", "7e5"),  # 16711 points on an octahedron's edges
])
def test_inverted_cones_no_longer_bend_large_hulls(index, generator, stat, bent):
    """Nightly large cases (seed 2026121505, talk/float32) that ended "failed" with a face bent
    ``bent`` eps during the loop, grown by merges from an inverted fan triangle. Now each is a
    clean hull: the fold widened over a neighbour the eye is within 4 eps below, or the eye
    left out where it is farther below (``stat`` counts the one that happened)."""
    c = draw_large_case(2026121505, index)
    assert c.generator == generator
    h = quickhull(c.points)
    assert h.status == "ok", h.message
    assert h.stats[stat] > 0
    assert worst_outside_eps(c.points, h) <= 2.0
    assert not [f for f in check(c.points, h.faces, hull=h, epsilon=h.epsilon) if f.severity == "error"]
