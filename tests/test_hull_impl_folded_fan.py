"""Folded fan triangles (horizon.h folded_fan_edges): an eye a little over eps above its face,
beyond a horizon edge in projection and within eps of the plane across it, used to give a new
triangle facing into the hull; its edges passed every local convexity test, and from then on the
points it should have covered were judged against an inverted plane. The horizon is now widened
over such a face. Inputs from the large-case source (``draw_large_case``)."""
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
