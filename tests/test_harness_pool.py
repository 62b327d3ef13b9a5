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


# --- building vs judging: who is blamed when the time or the process runs out ----------------

SLOW_CHECK = "tests.fixtures.standins:check_slowly"      # sleeps 1.5 s, then judges
SEGV_CHECK = "tests.fixtures.standins:check_segfaults"   # SIGSEGVs its own process


def good(n=9, checker=CHECK, fn="good", seed=0):
    return {**payload(n, fn, seed), "checker": checker}


def results_of(pool, jobs):
    """``run_all``, also checking that ``poll`` only ever returned final results (progress
    messages are not results): one dict with findings per task."""
    got, i = [], 0
    while len(got) < len(jobs):
        while pool.idle and i < len(jobs):
            pool.submit(i, jobs[i])
            i += 1
        got += pool.poll(0.2)
    assert sorted(tid for tid, _ in got) == list(range(len(jobs)))
    assert all(isinstance(r, dict) and "findings" in r and "status" in r for _, r in got)
    return [r for _, r in sorted(got, key=lambda tr: tr[0])]


def test_judging_past_judge_timeout_is_a_warning_with_the_build_summary():
    with WorkerPool(1, timeout=20.0, judge_timeout=0.5) as pool:
        slow, after = results_of(pool, [good(checker=SLOW_CHECK), good(n=12)])
        assert pool.respawns == 1  # the stuck worker was replaced ...
    assert after["status"] == "ok" and after["findings"] == []  # ... and the next task ran
    # the build's own summary: the hull was built (and quickly); only the judging overran
    assert slow["status"] == "ok" and slow["dimension"] == 3 and slow["n_faces"] > 4
    assert slow["n_vertices"] > 4 and slow["epsilon"] is not None and slow["seconds"] < 5.0
    (f,) = slow["findings"]
    assert (f["oracle"], f["kind"], f["severity"]) == ("hang", "judge_timeout", "warning")
    assert "built in" in f["message"] and "(status ok)" in f["message"]
    assert "within 0.5 s" in f["message"] and "not judged" in f["message"]
    assert "faces" not in slow  # no error finding, so no failing hull to keep


def test_a_checker_that_segfaults_is_a_judge_crash_warning_with_the_build_status():
    with WorkerPool(1, timeout=20.0) as pool:
        crashed, after = results_of(pool, [good(checker=SEGV_CHECK), good(n=12)])
        assert pool.respawns == 1
    assert after["status"] == "ok" and after["findings"] == []
    assert crashed["status"] == "ok" and crashed["n_faces"] > 4
    (f,) = crashed["findings"]
    assert (f["oracle"], f["kind"], f["severity"]) == ("crash", "judge_crash", "warning")
    assert "SIGSEGV" in f["message"] and "not judged" in f["message"]


def test_a_slow_build_is_still_a_hang_error_whatever_the_judge_timeout():
    import time

    t0 = time.monotonic()
    with WorkerPool(1, timeout=0.5, judge_timeout=60.0) as pool:
        hang, after = results_of(pool, [good(fn="slow_build"), good(n=12)])
        assert pool.respawns == 1
    assert time.monotonic() - t0 < 30  # bounded by timeout, not by the long judge_timeout
    assert after["status"] == "ok"
    assert hang["status"] == "hang" and hang["dimension"] == -1
    (f,) = hang["findings"]
    assert (f["oracle"], f["kind"], f["severity"]) == ("hang", "timeout", "error")
    assert f["message"] == "no result within 0.5 s; worker killed"


def test_a_build_crash_is_still_a_crash_error():
    with WorkerPool(1, timeout=5.0) as pool:
        (crash,) = results_of(pool, [good(n=10, fn="segfault_or_hang")])
    (f,) = crash["findings"]
    assert crash["status"] == "crash"
    assert (f["oracle"], f["kind"], f["severity"]) == ("crash", "SIGSEGV", "error")


def test_a_judge_timeout_longer_than_timeout_lets_a_slow_checker_finish():
    # the checker takes 1.5 s, three times the build's timeout: judging has its own clock
    with WorkerPool(1, timeout=0.5, judge_timeout=10.0) as pool:
        (r,) = results_of(pool, [good(checker=SLOW_CHECK)])
        assert pool.respawns == 0
    assert r["status"] == "ok" and r["findings"] == [] and r["n_faces"] > 4


def test_judge_timeout_defaults_to_timeout_and_must_be_positive():
    with WorkerPool(1, timeout=3.0) as pool:
        assert pool.judge_timeout == 3.0
    with pytest.raises(ValueError, match="judge_timeout"):
        WorkerPool(1, timeout=1.0, judge_timeout=-1)


def test_unjudged_messages_derive_the_kinds_they_carry():
    # older or other code paths (files without ``kind``) derive the same kinds from the words
    from qhlab.harness.pool import judge_crash_result, judge_timeout_result
    from qhlab.oracles.findings import derive_kind

    built = {"status": "degenerate", "dimension": 2, "seconds": 3.82, "n_vertices": 5,
             "n_faces": 0, "epsilon": 1e-6}
    for r in (judge_timeout_result(built, 60.0), judge_crash_result(built, -11)):
        (f,) = r["findings"]
        assert derive_kind(f["oracle"], f["message"]) == f["kind"], f["message"]
        assert r["status"] == "degenerate" and r["seconds"] == 3.82 and r["quality"] is None
    (f,) = judge_timeout_result(built, 60.0)["findings"]
    assert f["message"] == ("built in 3.82 s (status degenerate); judging did not finish within "
                            "60 s, worker killed: this hull was not judged")
