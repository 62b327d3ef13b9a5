"""Oracle ``epsilon``: a hull's reported plane thickness against DESIGN §4's formulas."""
from types import SimpleNamespace

import numpy as np
import pytest

from qhlab.oracles import check
from qhlab.oracles.epsilon import FACTOR, check_epsilon, expected_epsilon

FLT, DBL = float(np.finfo(np.float32).eps), float(np.finfo(np.float64).eps)


def pts(scale=1.0, offset=0.0):
    return np.random.default_rng(3).uniform(-1, 1, (50, 3)) * scale + offset


def test_formulas_match_the_design_table():
    p = np.array([[1.0, -2.0, 0.5], [-3.0, 1.0, 0.0], [0.0, 0.0, 4.0]])
    M, S = 4.0, 3.0 + 2.0 + 4.0
    diag = float(np.linalg.norm([4.0, 3.0, 4.0]))
    assert expected_epsilon(p, "talk", "float32") == pytest.approx(3 * S * FLT)
    assert expected_epsilon(p, "qhull", "float64") == pytest.approx(
        2 * DBL * (3 * min(np.sqrt(3) * M, S) * 1.01 + M))
    assert expected_epsilon(p, "extent", "float64") == pytest.approx(3 * DBL * diag)
    assert expected_epsilon(p, "scaled", "float32") == pytest.approx(1e-4 * M)
    assert expected_epsilon(p, "scaled", "float64") == pytest.approx(1e-7 * M)
    assert expected_epsilon(p, "exact", "float64") == 0.0
    assert expected_epsilon(p, "absolute", "float32") is None
    assert expected_epsilon(p, "nope", "float32") is None


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
@pytest.mark.parametrize("strategy", ["talk", "qhull", "extent", "scaled"])
def test_right_epsilon_passes_wrong_one_fails(strategy, scale):
    p = pts(scale, offset=3 * scale)
    want = expected_epsilon(p, strategy, "float32")
    assert check_epsilon(p, want * (1 + 1e-6), strategy, "float32") == []
    for bad in (want / 1000, want * 1000, want * FACTOR * 1.01):
        f = check_epsilon(p, bad, strategy, "float32")
        assert [x.oracle for x in f] == ["epsilon"] and f[0].severity == "error"
        assert f[0].measure > FACTOR


def test_scale_blind_epsilon_is_caught_on_small_and_large_inputs():
    for scale in (1e-4, 1e4):
        p = pts(scale)
        assert check_epsilon(p, 3 * 3.0 * FLT, "talk", "float32")  # the unit-scale value


def test_exact_margin_absolute_and_unknown():
    p = pts()
    assert check_epsilon(p, 0.0, "exact", "float64") == []
    assert check_epsilon(p, 1e-9, "exact", "float64")
    talk = expected_epsilon(p, "talk", "float32")
    assert check_epsilon(p, 1e-3, "margin", "float32") == []      # tolerance above talk: fine
    assert check_epsilon(p, talk / 10, "margin", "float32")        # below talk: broken max()
    assert check_epsilon(p, 123.0, "absolute", "float32") == []   # the caller's tolerance
    assert check_epsilon(p, 123.0, None, None) == []               # a peer names no strategy


def test_check_runs_it_only_for_a_hull_that_names_its_strategy():
    from scipy.spatial import ConvexHull

    from qhlab.harness.adapters import orient_triangles

    p = pts()
    h = ConvexHull(p)
    faces = list(orient_triangles(p, h.simplices, h.equations[:, :3]))
    hull = SimpleNamespace(status="ok", strategy="talk", precision="float64", mesh=None)
    right = expected_epsilon(p, "talk", "float64")
    assert "epsilon" not in {f.oracle for f in check(p, faces, epsilon=right, hull=hull,
                                                     convexity="weak")}
    assert "epsilon" in {f.oracle for f in check(p, faces, epsilon=right * 1e3, hull=hull,
                                                 convexity="weak")}
    assert "epsilon" not in {f.oracle for f in check(p, faces, epsilon=right * 1e3,
                                                     convexity="weak")}
