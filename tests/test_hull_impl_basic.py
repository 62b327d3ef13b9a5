"""Core shapes through the Python API: box, ball, k-gon prism, octahedron on its edges."""
import numpy as np
import pytest

from qhlab.hull_impl import quickhull
from tests.test_hull_impl_checks import check_ok_hull

BOX = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float)


def ball(n, seed=0):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    return p * rng.random(n)[:, None] ** (1 / 3)


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_box_with_interior_points_is_six_quads(precision):
    rng = np.random.default_rng(1)
    p = np.vstack([rng.random((500, 3)), BOX])
    h = quickhull(p, precision=precision)
    check_ok_hull(p, h)
    assert len(h.faces) == 6 and len(h.vertex_ids) == 8
    assert sorted(len(f) for f in h.faces) == [4] * 6
    assert h.vertex_ids.tolist() == list(range(500, 508))


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_ball_is_a_valid_hull_of_expected_size(precision):
    p = ball(5000)
    h = quickhull(p, precision=precision)
    check_ok_hull(p, h)
    expected = 4.48 * np.sqrt(len(p))
    assert 0.5 * expected < len(h.vertex_ids) < 2 * expected


@pytest.mark.parametrize("k", [3, 5, 8, 17, 40])
def test_k_gon_prism_has_k_plus_2_faces(k):
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    ring = np.c_[np.cos(t), np.sin(t)]
    p = np.vstack([np.c_[ring, np.zeros(k)], np.c_[ring, np.ones(k)]])
    h = quickhull(p)
    check_ok_hull(p, h)
    assert len(h.faces) == k + 2
    assert sum(len(f) == k for f in h.faces) >= 2 and sum(len(f) == 4 for f in h.faces) >= k


def test_octahedron_with_points_on_its_edges():
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    pts = [v]
    for i in range(6):
        for j in range(i + 1, 6):
            if np.dot(v[i], v[j]) == 0:  # an edge of the octahedron
                s = np.linspace(0, 1, 7)[1:-1, None]
                pts.append(v[i] * (1 - s) + v[j] * s)
    p = np.vstack(pts)
    h = quickhull(p)
    check_ok_hull(p, h)
    assert len(h.faces) == 8 and h.vertex_ids.tolist() == list(range(6))
