"""run_task: adapters' promises reach the checker (``detects_degenerate``), findings carry kinds."""
from __future__ import annotations

import numpy as np
import pytest

from qhlab.harness import worker
from qhlab.harness.cells import Cell
from qhlab.harness.worker import run_task

FLAT = np.column_stack([np.random.default_rng(3).uniform(-1, 1, (40, 2)), np.zeros(40)])


def oracles(result):
    return {f["oracle"] for f in result["findings"] if f["severity"] == "error"}


def test_a_library_that_never_says_degenerate_is_not_charged_for_its_flat_ok(monkeypatch):
    pytest.importorskip("manifold3d")
    cell = Cell("manifold3d", "-", "-")
    r = run_task({"points": FLAT, "cell": cell.to_dict()})
    assert r["status"] == "ok" and r["findings"] == []
    # the same output judged as if manifold3d classified its input: "ok" is then a wrong claim
    monkeypatch.setattr(worker._adapter(cell), "detects_degenerate", True)
    r = run_task({"points": FLAT, "cell": cell.to_dict()})
    assert oracles(r) == {"degenerate_status"}
    assert r["findings"][0]["kind"] == "ok_on_flat"


def test_a_classifying_library_keeps_its_degenerate_verdict():
    r = run_task({"points": FLAT, "cell": Cell("qhull", "-", "-").to_dict()})
    assert r["status"] == "degenerate" and r["findings"] == []


def test_a_checker_without_the_newer_keywords_still_works():
    pytest.importorskip("manifold3d")
    cell = Cell("manifold3d", "-", "-").to_dict()
    r = run_task({"points": FLAT, "cell": cell, "checker": "tests.fixtures.standins:check_old_call"})
    # called the old way (no detects_degenerate): judged as before, no checker error
    assert oracles(r) == {"degenerate_status"}
    assert worker._accepts(lambda p, f, *, epsilon, **kw: [], "detects_degenerate")
    assert not worker._accepts(lambda p, f, *, epsilon: [], "detects_degenerate")


def test_harness_findings_have_kinds():
    r = run_task({"points": np.random.default_rng(0).random((10, 3)),
                  "cell": Cell("user:tests.fixtures.bad_hulls:raises").to_dict()})
    (f,) = r["findings"]
    assert f["oracle"] == "error" and f["kind"] == "RuntimeError"
