"""orientation's volume test: quiet on exact hulls thinner than rounding, firing on flipped hulls."""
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
