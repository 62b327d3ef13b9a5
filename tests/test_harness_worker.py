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


# --- the "built" progress message ---------------------------------------------------------------

PTS = np.random.default_rng(1).uniform(-1, 1, (30, 3))
GOOD = Cell("user:tests.fixtures.bad_hulls:good").to_dict()


def test_on_built_gets_the_build_summary_before_the_checker_runs():
    from tests.fixtures import standins

    standins.LOG.clear()
    seen = []
    r = run_task({"points": PTS, "cell": GOOD, "checker": "tests.fixtures.standins:check_logs"},
                 on_built=lambda summary: seen.append(summary) or standins.LOG.append("built"))
    assert standins.LOG == ["built", "check"]
    (summary,) = seen
    assert set(summary) == set(worker.BUILD_KEYS)
    assert summary == {k: r[k] for k in worker.BUILD_KEYS} and summary["status"] == "ok"


def test_no_built_message_when_the_build_raises():
    seen = []
    r = run_task({"points": PTS[:10], "cell": Cell("user:tests.fixtures.bad_hulls:raises").to_dict()},
                 on_built=seen.append)
    assert seen == [] and r["findings"][0]["oracle"] == "error"


def test_a_worker_process_sends_built_then_its_result():
    import multiprocessing as mp
    import os
    import sys

    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=True)
    proc = ctx.Process(target=worker.worker_main, daemon=True,
                       args=(child, {"parent_pid": os.getpid(), "sys_path": list(sys.path)}))
    proc.start()
    child.close()
    try:
        parent.send(("t1", {"points": PTS, "cell": GOOD, "checker": "tests.fixtures.standins:check"}))
        assert parent.poll(60)
        tid, progress = parent.recv()
        assert tid == "t1" and isinstance(progress, worker.Progress) and progress.event == "built"
        assert progress.summary["status"] == "ok" and progress.summary["n_faces"] > 4
        tid, result = parent.recv()
        # the final message keeps its (task_id, result dict) shape
        assert tid == "t1" and isinstance(result, dict) and result["findings"] == []
        assert {k: result[k] for k in worker.BUILD_KEYS} == progress.summary
        parent.send(None)
        proc.join(10)
        assert proc.exitcode == 0
    finally:
        if proc.is_alive():
            proc.kill()
        parent.close()
