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


def test_points_3d_draws_polygons_of_mixed_sizes():
    # a 4-gon beside triangles: matplotlib pads the ragged face array with uninitialised memory
    # and autoscaled over it; NaN or inf there raised "Axis limits cannot be NaN or Inf" (a
    # 20000-case campaign lost its report and exited 2 on 5 such hulls). What the padding holds
    # depends on the process's memory, so this guards the path; the report-level test below is
    # the deterministic one.
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1.0]]) * 400 + 1249.0
    faces = [[0, 3, 2, 1], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    for _ in range(20):  # the padding's contents vary from call to call
        uri = points_3d(p, faces, [4], [faces[0]], "pyramid", faces)
        assert uri.startswith("data:image/png")


def test_report_survives_a_figure_that_raises(tmp_path, monkeypatch):
    from qhlab.reports import figures, write_report
    from qhlab.reports.fixture import make_fixture_run

    def broken(*a, **k):
        raise ValueError("Axis limits cannot be NaN or Inf")

    run = make_fixture_run(tmp_path / "20260101T000000Z", seed=4)
    monkeypatch.setattr(figures, "points_3d", broken)
    html = write_report(run).read_text()
    assert "figure not drawn: ValueError: Axis limits cannot be NaN or Inf" in html
