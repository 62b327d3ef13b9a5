"""Bad and awkward input: every case gets a clear ValueError or a defined status."""
import os
import sys
import numpy as np
import pytest

from qhlab.hull_impl import quickhull
sys.path.insert(0, os.path.dirname(__file__))  # helpers live beside the tests
from test_hull_impl_checks import check_ok_hull  # noqa: E402

BOX = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float)


@pytest.mark.parametrize("bad, what", [
    (np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0], [0, 0, 1]]), "NaN or inf"),
    (np.array([[0, 0, np.inf], [1, 0, 0], [0, 1, 0], [0, 0, 1]]), "NaN or inf"),
    (np.array([[0, 0, -np.inf]]), "NaN or inf"),
    (np.zeros((5, 2)), "shape"),
    (np.zeros(3), "shape"),
    (np.zeros((4, 3, 1)), "shape"),
    (np.zeros((0, 3)), "empty"),
    ([], "shape"),
    (np.array([["a", "b", "c"]]), "real numbers"),
    ([["1", "2", "3"]], "real numbers"),
    ([[1, 2, None]], "real numbers"),
    ([[1, 2, 3], [4, 5]], "(N, 3)"),
    (np.ones((4, 3), dtype=complex), "real numbers"),
    (np.ones((4, 3), dtype=bool), "real numbers"),
    ("not points", "real numbers"),
])
def test_bad_points_raise_value_error(bad, what):
    with pytest.raises(ValueError, match=None) as exc:
        quickhull(bad)
    assert what in str(exc.value)


@pytest.mark.parametrize("kw, what", [
    ({"epsilon": "nope"}, "epsilon strategy"),
    ({"precision": "float16"}, "precision"),
    ({"epsilon": "absolute", "tolerance": -1.0}, "tolerance"),
    ({"epsilon": "absolute", "tolerance": float("nan")}, "tolerance"),
    ({"epsilon": "margin", "tolerance": "big"}, "tolerance"),
])
def test_bad_options_raise_value_error(kw, what):
    with pytest.raises(ValueError) as exc:
        quickhull(BOX, **kw)
    assert what in str(exc.value)


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_one_two_three_points(precision):
    h = quickhull([[1.0, 2.0, 3.0]], precision=precision)
    assert (h.status, h.dimension, h.vertex_ids.tolist()) == ("degenerate", 0, [0])
    assert h.faces == [] and h.mesh is None and h.planes.shape == (0, 4)
    h = quickhull([[0, 0, 0], [1, 1, 1]], precision=precision)
    assert (h.status, h.dimension, h.vertex_ids.tolist()) == ("degenerate", 1, [0, 1])
    h = quickhull([[0, 0, 0], [1, 0, 0], [0, 1, 0]], precision=precision)
    assert (h.status, h.dimension, h.vertex_ids.tolist()) == ("degenerate", 2, [0, 1, 2])


def test_all_duplicates_are_dimension_0():
    p = np.tile([[0.25, -3.0, 7.0]], (50, 1))
    h = quickhull(p)
    assert (h.status, h.dimension) == ("degenerate", 0)
    assert len(h.vertex_ids) == 1
    # with ulp jitter, still one point within epsilon
    p2 = p + np.random.default_rng(0).integers(-2, 3, p.shape) * np.spacing(p)
    assert quickhull(p2).dimension == 0


def test_collinear_keeps_the_two_extremes():
    t = np.array([0.5, 0.0, 1.0, 0.25, 0.75])
    p = np.c_[t, 2 * t, -t] + [1, 2, 3]
    h = quickhull(p)
    assert (h.status, h.dimension, h.vertex_ids.tolist()) == ("degenerate", 1, [1, 2])


def test_rotated_coplanar_grid_is_dimension_2_with_its_corners():
    g = np.stack(np.meshgrid(np.arange(5.0), np.arange(5.0), indexing="ij"), -1).reshape(-1, 2)
    p = np.c_[g, np.zeros(len(g))]
    q, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))
    p = p @ q.T + 10.0
    h = quickhull(p)
    assert (h.status, h.dimension) == ("degenerate", 2)
    assert h.vertex_ids.tolist() == [0, 4, 20, 24]
    assert sorted(h.stats["outline"]) == [0, 4, 20, 24]


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e-310, 4e-320])
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_extreme_magnitudes_are_rescaled(scale, precision):
    rng = np.random.default_rng(5)
    p = np.vstack([BOX, rng.random((50, 3))]) * scale
    h = quickhull(p, precision=precision)
    assert h.status == "ok", h.message
    assert len(h.faces) == 6 and h.vertex_ids.tolist() == list(range(8))
    assert np.isfinite(h.planes).all() and np.isfinite(h.epsilon)
    # epsilon is reported in input units: it underflows to 0 only when it is below the smallest
    # subnormal (the build itself ran on rescaled coordinates)
    assert h.epsilon > 0 or scale < 1e-300
    np.testing.assert_allclose(np.sort(np.abs(h.planes[:, 3])), np.sort([0, 0, 0, scale, scale, scale]), rtol=1e-6)
    if scale >= 1e-300:
        check_ok_hull(p, h)


@pytest.mark.parametrize("make", [
    lambda p: (p * 4).astype(np.int64),
    lambda p: (p * 4).astype(np.int32),
    lambda p: p.astype(np.float32),
    lambda p: np.asfortranarray(p),
    lambda p: np.repeat(p, 2, axis=0)[::2],
    lambda p: p.tolist(),
    lambda p: [tuple(r) for r in p.tolist()],
])
def test_any_real_dtype_and_memory_order(make):
    rng = np.random.default_rng(9)
    p = np.vstack([BOX, rng.random((30, 3)) * 0.9 + 0.05])
    h = quickhull(make(p))
    assert h.status == "ok", h.message
    assert len(h.faces) == 6 and h.vertex_ids.tolist() == list(range(8))


def test_input_is_not_modified():
    p = np.vstack([BOX, np.random.default_rng(1).random((20, 3))])
    before = p.copy()
    quickhull(p)
    np.testing.assert_array_equal(p, before)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_core_direct_call_still_rejects_non_finite(value):
    """The wrapper scans finiteness once and tells the core so; a direct core call scans itself."""
    from qhlab.hull_impl import _core
    pts = BOX.copy()
    pts[5, 1] = value
    with pytest.raises(ValueError, match="NaN or inf"):
        _core.build(pts)
    with pytest.raises(ValueError, match="first at row 5"):
        quickhull(pts)
