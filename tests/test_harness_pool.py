import numpy as np
import pytest

from qhlab.harness.cells import Cell
from qhlab.harness.pool import WorkerPool

CHECK = "tests.fixtures.standins:check"


def run_all(pool, jobs):
    out, i = {}, 0
    while len(out) < len(jobs):
        while pool.idle and i < len(jobs):
            pool.submit(i, jobs[i])
            i += 1
        out.update(pool.poll(0.2))
    return [out[k] for k in range(len(jobs))]


def payload(n, fn, seed=0):
    return {"points": np.random.default_rng(seed).random((n, 3)),
            "cell": Cell(f"user:tests.fixtures.bad_hulls:{fn}").to_dict(), "checker": CHECK}


def test_crash_hang_and_error_become_results_and_workers_are_replaced():
    with WorkerPool(2, timeout=1.0) as pool:
        res = run_all(pool, [payload(10, "segfault_or_hang"), payload(14, "segfault_or_hang"),
                             payload(8, "raises"), payload(9, "segfault_or_hang"),
                             payload(11, "segfault_or_hang")])
        assert pool.respawns == 2
    crash, hang, error, ok1, ok2 = res
    assert crash["status"] == "crash" and "SIGSEGV" in crash["findings"][0]["message"]
    assert hang["status"] == "hang" and hang["findings"][0]["oracle"] == "hang"
    assert error["findings"][0]["oracle"] == "error" and "planted exception" in error["findings"][0]["message"]
    assert ok1["status"] == ok2["status"] == "ok" and ok1["findings"] == ok2["findings"] == []
    assert ok1["n_faces"] > 4


def test_checker_findings_come_back():
    with WorkerPool(1, timeout=5.0) as pool:
        pts = np.random.default_rng(5).uniform(-1, 1, (40, 3))
        pts[0] = [0.95, 0, 0]
        [r] = run_all(pool, [{"points": pts, "checker": CHECK,
                              "cell": Cell("user:tests.fixtures.bad_hulls:drops_far_point").to_dict()}])
    assert [f["oracle"] for f in r["findings"]] == ["containment"]


def test_bad_arguments():
    with pytest.raises(ValueError, match="jobs"):
        WorkerPool(0)
    with pytest.raises(ValueError, match="timeout"):
        WorkerPool(1, timeout=0)
