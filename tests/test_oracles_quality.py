"""quality(): measures against the exact hull."""
from __future__ import annotations

import numpy as np
import pytest

from qhlab.oracles import quality

try:
    from .test_oracles_cases import ball, cube, dropped_extreme, qhull_polygons, qhull_triangles
except ImportError:
    from test_oracles_cases import ball, cube, dropped_extreme, qhull_polygons, qhull_triangles

KEYS = {"exact_faces", "exact_vertices", "containment_eps", "containment_mean_eps", "containment_abs",
        "volume_rel_err", "slivers", "lost"}


def test_correct_hull_is_perfect():
    p = cube(40)
    q = quality(p, qhull_polygons(p), 1e-6)
    assert set(q) == KEYS
    assert q["exact_faces"] == 6 and q["exact_vertices"] == 8
    assert q["containment_eps"] < 1e-3 and q["lost"] == 0 and q["slivers"] == 0
    assert abs(q["volume_rel_err"]) < 1e-12


def test_dropped_corner_is_lost_and_loses_volume():
    p = cube(40)
    lost, faces = dropped_extreme(p)
    q = quality(p, faces, 1e-6)
    assert q["lost"] == 1
    assert q["containment_abs"] > 0.05 and q["containment_eps"] == pytest.approx(q["containment_abs"] / 1e-6)
    assert q["containment_mean_eps"] == pytest.approx(q["containment_eps"] / 8)
    assert q["volume_rel_err"] < -0.001


def test_hull_within_tolerance_of_a_slightly_larger_exact_hull():
    p = cube(0)
    pts = np.vstack([p * (1 + 1e-3), p])            # exact hull: the larger cube
    faces = [f + 8 for f in qhull_polygons(p)]       # output: the inner cube, 1e-3 inside
    q = quality(pts, faces, 1e-2)
    assert q["volume_rel_err"] == pytest.approx((1 + 1e-3) ** -3 - 1, rel=1e-6)
    assert q["containment_eps"] == pytest.approx(0.1, rel=1e-6) and q["lost"] == 0
    assert quality(pts, faces, 1e-4)["lost"] == 8


def test_slivers_counted():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, 0.5, 1e-5], [0.3, 0.3, -1]], float)
    faces = qhull_triangles(p)
    q = quality(p, faces, 1e-9)
    assert q["slivers"] >= 1
    assert quality(ball(), qhull_triangles(ball()), 1e-9)["slivers"] < len(qhull_triangles(ball()))


def test_bad_faces_raise():
    with pytest.raises(ValueError):
        quality(cube(0), [np.array([0, 1, 99])], 1e-6)


def test_degenerate_result_has_no_containment_numbers():
    flat = np.column_stack([np.random.default_rng(0).uniform(-1, 1, (20, 2)), np.zeros(20)])
    q = quality(flat, [], 1e-6)
    assert q["containment_eps"] is None and q["volume_rel_err"] is None
    assert q["exact_faces"] == 0 and q["exact_vertices"] >= 3 and q["lost"] == 0


def test_invalid_polygons_are_left_out_not_a_crash():
    p = cube(0)
    faces = qhull_polygons(p)
    q = quality(p, faces + [[], [0, 0], [1]], 1e-6)
    assert q["lost"] == 0 and q["containment_eps"] < 1e-3


def bent_box(lift: float, above: float):
    """A unit box whose top quad is bent (corner 6 raised by ``lift``) and one input point
    ``above`` the top quad's centroid, outside the output (which leaves it out)."""
    b = lift
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1 + b],
                  [0, 1, 1], [0.5, 0.5, 1 + b / 4 + above]], dtype=np.float64)
    faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    return p, faces


def newell_only(p, faces, eps):
    """The old quality figure: plain Newell planes through the face centroids."""
    from qhlab.oracles.geometry import face_planes
    from qhlab.oracles.inputs import as_polygons

    fp = face_planes(p, as_polygons(faces))
    return float(max(0.0, (p[8] @ fp.normal.T - fp.d).max()) / eps)


@pytest.mark.parametrize("above", [6e-3, 2.8e-3])
def test_containment_eps_is_the_containment_oracles_measure_on_a_bent_polygon(above):
    from qhlab.oracles import check

    eps = 1e-3
    p, faces = bent_box(4.4e-3, above)   # the top quad's corners are 1.1ε off its plane
    q = quality(p, faces, eps)
    found = [f for f in check(p, faces, epsilon=eps, oracles=["containment"])]
    old = newell_only(p, faces, eps)
    if above == 6e-3:    # outside by either measure: the figure is the oracle's measure
        assert found and q["containment_eps"] == pytest.approx(found[0].measure, rel=1e-12)
        assert q["lost"] == 1
    else:                # inside the supporting plane's k·ε: no finding, and the figure agrees
        assert not found and q["containment_eps"] <= 2.0
        assert old > 2.0  # the plain Newell plane would have called it outside
        assert q["lost"] == 0
    assert abs(old - q["containment_eps"]) > 0.5  # the two plane choices do disagree here
    assert q["containment_abs"] == pytest.approx(q["containment_eps"] * eps)
