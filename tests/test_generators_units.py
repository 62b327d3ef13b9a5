import numpy as np
import pytest

from qhlab.generators.units import DBL_EPSILON, FLT_EPSILON, talk_epsilon, ulp


def test_talk_epsilon_formula():
    p = np.array([[1.0, -2.0, 0.5], [-3.0, 1.0, 0.25]])
    assert talk_epsilon(p) == pytest.approx(3 * (3.0 + 2.0 + 0.5) * FLT_EPSILON, rel=1e-15)
    assert talk_epsilon(p, "float64") == pytest.approx(3 * 5.5 * DBL_EPSILON, rel=1e-15)


def test_talk_epsilon_bad_input():
    with pytest.raises(ValueError, match="precision"):
        talk_epsilon(np.zeros((2, 3)), "float16")
    with pytest.raises(ValueError, match="shape"):
        talk_epsilon(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="NaN"):
        talk_epsilon(np.array([[np.nan, 0, 0]]))


def test_ulp():
    assert ulp(1.0) == DBL_EPSILON
    assert ulp(1.0, "float32") == FLT_EPSILON
    assert ulp(0.5) == DBL_EPSILON / 2
