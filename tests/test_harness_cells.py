import numpy as np
import pytest

from qhlab.generators.units import talk_epsilon
from qhlab.harness.cells import Cell, signature


def test_signature_is_folder_safe_and_ordered():
    s = signature("convexity", Cell("user:pkg.mod:fn"), "fan/rotated")
    assert s == "convexity-user_pkg.mod_fn-----fan_rotated"
    assert "/" not in s and ":" not in s
    assert signature("crash", Cell("qhlab", "talk", "float32"), "cube") == "crash-qhlab-talk-float32-cube"


def test_peers_have_no_strategy():
    c = Cell("qhull", "talk", "float32")
    assert (c.strategy, c.precision) == ("-", "-")
    assert Cell.from_dict(Cell("qhlab", "exact", "float64").to_dict()).key == "qhlab|exact|float64"
    with pytest.raises(ValueError):
        Cell("")


def test_talk_epsilon_formula():
    p = np.array([[1.0, -2.0, 0.5], [-3.0, 1.0, 0.0]])
    assert talk_epsilon(p, "float64") == pytest.approx(3 * (3 + 2 + 0.5) * np.finfo(np.float64).eps)
    assert talk_epsilon(p, "float32") == pytest.approx(3 * 5.5 * np.finfo(np.float32).eps)
