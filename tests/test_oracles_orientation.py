"""orientation's volume test: quiet on exact hulls thinner than rounding, firing on flipped hulls."""
from pathlib import Path

import numpy as np
import pytest

from qhlab.oracles import check
from qhlab.oracles.reference import available, reference_faces

CUBE = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float)
CUBE_FACES = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
# a tetrahedron a few subnormals thick (a minimized campaign case): its exact hull is 3-D, and
# its float signed volume rounds to -4.9e-324
SUBNORMAL_SLAB = np.array([[-2.0e-323, 1.5, 2.0], [3.0e-323, 1.5, -2.0],
                           [0.0, 1.5, 2.0], [4.0e-323, 2.0, -1.5]])
SUBNORMAL_SLAB[0, 1] = 1.5e-323


def orientation(points, faces):
    return [f for f in check(points, faces, epsilon=None, convexity="weak") if f.oracle == "orientation"]


def test_quiet_on_a_correct_cube():
    assert orientation(CUBE, CUBE_FACES) == []


def test_fires_on_a_cube_turned_inside_out():
    found = orientation(CUBE, [f[::-1] for f in CUBE_FACES])
    assert found and any("volume" in f.message for f in found)


@pytest.mark.skipif(not available(), reason="CGAL reference not built")
def test_quiet_on_the_exact_hull_of_a_slab_thinner_than_rounding():
    faces = reference_faces(SUBNORMAL_SLAB)
    assert len(faces) == 4
    assert orientation(SUBNORMAL_SLAB, faces) == []


REPROS = Path(__file__).resolve().parent / "fixtures" / "hull_repros"


@pytest.mark.skipif(not available(), reason="CGAL reference not built")
def test_centre_of_a_thin_hull_far_out_is_inside_it():
    """A cone_disk slab 3.4e-9 thick, 128 across and 4.8e5 out (277 points, the 2026-12-15
    nightly's exact/float32 repro): the plain float mean of its hull's vertices lies 5.8e-10 in
    front of the top cap, about the float64 judging ε there (our exact hull's top triangle was
    reported "1ε in front"); summed as offsets from one vertex the centre is 1.7e-9 inside, and
    the exact hull is judged outward."""
    p = np.load(REPROS / "exact-float32-inward-face-cone_disk.npy")
    faces = reference_faces(p)
    assert orientation(p, faces) == []


@pytest.mark.skipif(not available(), reason="CGAL reference not built")
def test_exact_hull_of_a_thin_hull_far_out_with_a_facet_flipped_fires():
    """The same hull with its top facet turned over: with the plain mean in front of that facet
    the flipped one measured the centre behind it, and went unseen."""
    p = np.load(REPROS / "exact-float32-inward-face-cone_disk.npy")
    faces = [list(f) for f in reference_faces(p)]
    top = int(np.argmax([p[f, 2].mean() for f in faces]))
    faces[top] = faces[top][::-1]
    found = orientation(p, faces)
    assert any(f.kind == "inward_face" and top in f.elements for f in found)
