"""Figures of minimized cases draw at any magnitude (a report must never die on its input)."""
from __future__ import annotations

import base64
import warnings

import numpy as np
import pytest

from qhlab.reports.figures import points_3d

RNG = np.random.default_rng(1)
CASES = {
    "far_off_origin": RNG.random((8, 3)) * 1e-3 + 1e20,
    "huge": RNG.random((8, 3)) * 1e300,
    "tiny": RNG.random((8, 3)) * 1e-300,
    "double_range": np.array([[1e308, 1e308, -1e308], [-1e308, 1e308, 1e308], [0, 0, 0.0]]),
    "one_point": np.zeros((3, 3)),
    "unit": RNG.random((8, 3)),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_points_3d_draws_any_magnitude(name):
    # these inputs used to raise "Axis limits cannot be NaN or Inf" and end `qhlab fuzz` with
    # exit code 2 after its results were written
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        uri = points_3d(CASES[name], [[0, 1, 2]], [1], [[0, 1, 2]], name)
    png = base64.b64decode(uri.split(",", 1)[1]) if uri.startswith("data:") else base64.b64decode(uri)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
