"""Epsilon strategies: each formula as documented (DESIGN.md §4), and each gives valid hulls."""
import os
import sys
import numpy as np
import pytest

from qhlab.hull_impl import STRATEGIES, quickhull
sys.path.insert(0, os.path.dirname(__file__))  # helpers live beside the tests
from test_hull_impl_checks import check_ok_hull  # noqa: E402

F32, F64 = float(np.finfo(np.float32).eps), float(np.finfo(np.float64).eps)


def points():
    rng = np.random.default_rng(2)
    return np.vstack([rng.random((200, 3)) * [2, 3, 4] - [1, 1, 1], [[2.0, -4.0, 3.0]]])


def expected(name, em, tol):
    p = points()
    M = np.abs(p).max()
    S = np.abs(p).max(axis=0).sum()
    diag = np.linalg.norm(p.max(axis=0) - p.min(axis=0))
    return {
        "talk": 3 * S * em,
        "qhull": 2 * em * (3 * min(np.sqrt(3) * M, S) * 1.01 + M),
        "extent": 3 * em * diag,
        "scaled": (1e-4 if em == F32 else 1e-7) * M,
        "absolute": tol,
        "margin": max(3 * S * em, tol),
        "exact": 0.0,
    }[name]


@pytest.mark.parametrize("precision, em", [("float32", F32), ("float64", F64)])
@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_epsilon_formula_and_valid_hull(name, precision, em):
    p = points()
    default_tol = {"absolute": 1e-4, "margin": 1e-3}.get(name, 1e-4)
    h = quickhull(p, epsilon=name, precision=precision)
    assert h.strategy == name and h.precision == precision
    assert h.epsilon == pytest.approx(expected(name, em, default_tol), rel=1e-6, abs=0)
    if name == "exact":
        assert h.status == "ok"
        # exact predicates run on the original doubles in both precisions (epsilon 0 is a claim
        # about the input as given, not about its float32 rounding)
        out = p @ h.planes[:, :3].T - h.planes[:, 3]
        assert out.max() <= 1e-14 * np.abs(p).max()
    else:
        check_ok_hull(p, h)


def test_tolerance_sets_absolute_and_margin():
    p = points()
    assert quickhull(p, epsilon="absolute", tolerance=0.01).epsilon == pytest.approx(0.01)
    assert quickhull(p, epsilon="margin", tolerance=0.02).epsilon == pytest.approx(0.02)
    tiny = quickhull(p, epsilon="margin", tolerance=1e-30)
    assert tiny.epsilon == pytest.approx(quickhull(p, epsilon="talk").epsilon)
    # the tolerance is ignored by the relative strategies
    assert quickhull(p, tolerance=5.0).epsilon == quickhull(p).epsilon


def test_large_absolute_tolerance_merges_more():
    rng = np.random.default_rng(4)
    p = rng.normal(size=(2000, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    fine = quickhull(p, epsilon="talk")
    coarse = quickhull(p, epsilon="absolute", tolerance=0.02)
    # a merge radius far above rounding on a curved surface: merged faces cut the sphere, and
    # points swallowed by merges end up to a few radii outside (a quality measure, not a bug)
    check_ok_hull(p, coarse, k=6.0)
    assert len(coarse.vertex_ids) < len(fine.vertex_ids) / 2
    assert coarse.stats["merges"] > fine.stats["merges"]


def test_exact_keeps_coplanar_faces_exact_and_merges_them():
    """Points on the faces of an axis-aligned box are exactly coplanar: exact merges them all."""
    rng = np.random.default_rng(7)
    box = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], float)
    f = rng.integers(0, 9, (300, 3)) / 8.0
    f[np.arange(300), rng.integers(0, 3, 300)] = rng.integers(0, 2, 300)
    p = np.vstack([box, f])
    h = quickhull(p, epsilon="exact", precision="float64")
    assert h.status == "ok" and len(h.faces) == 6 and h.vertex_ids.tolist() == list(range(8))
    assert h.epsilon == 0.0


def test_exact_sees_a_one_ulp_bump_that_fat_planes_absorb():
    box = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], float)
    bump = np.array([[0.5, 0.5, np.nextafter(1.0, 2.0)]])
    p = np.vstack([box, bump])
    assert len(quickhull(p, epsilon="talk", precision="float64").faces) == 6
    h = quickhull(p, epsilon="exact", precision="float64")
    assert h.status == "ok" and 8 in h.vertex_ids.tolist() and len(h.faces) == 9
