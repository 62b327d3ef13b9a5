import json

import numpy as np
import pytest

from qhlab.harness.campaign import CampaignConfig, run_campaign
from qhlab.harness.cells import Cell
from qhlab.harness.executors import make_pool
from qhlab.harness.isolate import IsolatedRunner


def test_isolated_runner_survives_crash_and_hang():
    r = IsolatedRunner()
    cell = Cell("user:tests.fixtures.bad_hulls:segfault_or_hang").to_dict()
    pts = lambda n: np.random.default_rng(n).random((n, 3))
    try:
        ok = r.run({"points": pts(8), "cell": cell, "checker": "tests.fixtures.standins:check"}, 10)
        crash = r.run({"points": pts(10), "cell": cell}, 10)
        hang = r.run({"points": pts(14), "cell": cell}, 0.5)
        again = r.run({"points": pts(9), "cell": cell, "checker": "tests.fixtures.standins:check"}, 10)
    finally:
        r.close()
    assert ok["status"] == "ok" and again["status"] == "ok" and ok["findings"] == []
    assert crash["status"] == "crash" and "SIGSEGV" in crash["findings"][0]["message"]
    assert hang["status"] == "hang" and r.restarts == 2


def test_isolated_runner_blames_judging_not_the_hull():
    # as WorkerPool: once the child said "built", an overrun or a death is the judging's
    r = IsolatedRunner()
    cell = Cell("user:tests.fixtures.bad_hulls:good").to_dict()
    pts = np.random.default_rng(3).random((12, 3))
    job = lambda checker: {"points": pts, "cell": cell, "checker": f"tests.fixtures.standins:{checker}"}
    try:
        slow = r.run(job("check_slowly"), 20, judge_timeout=0.5)
        crashed = r.run(job("check_segfaults"), 20)
        finished = r.run(job("check_slowly"), 0.5, judge_timeout=10)  # judging has its own clock
        built_slowly = r.run({**job("check"), "cell": Cell("user:tests.fixtures.bad_hulls:slow_build")
                              .to_dict()}, 0.5, judge_timeout=60)
    finally:
        r.close()
    for res, oracle, kind in ((slow, "hang", "judge_timeout"), (crashed, "crash", "judge_crash")):
        (f,) = res["findings"]
        assert res["status"] == "ok" and res["n_faces"] > 4
        assert (f["oracle"], f["kind"], f["severity"]) == (oracle, kind, "warning")
    assert "SIGSEGV" in crashed["findings"][0]["message"]
    assert finished["status"] == "ok" and finished["findings"] == []
    assert built_slowly["status"] == "hang" and built_slowly["findings"][0]["severity"] == "error"
    assert r.restarts == 3


def test_unknown_executor_is_clear():
    with pytest.raises(ValueError, match="expected one of local, dask"):
        make_pool("spark", 1, 1.0, [])
    with pytest.raises(ValueError, match="--scheduler needs --executor dask"):
        CampaignConfig(out="x", scheduler="tcp://h:1", cells=[Cell("user:tests.fixtures.bad_hulls:good")],
                       case_source="tests.fixtures.standins:draw_case",
                       checker="tests.fixtures.standins:check").validate()


def test_dask_local_cluster_gives_the_same_campaign_as_local(tmp_path):
    pytest.importorskip("distributed")
    common = dict(seed=7, seconds=0, cases=16, jobs=2, timeout=2.0, shrink=False, report=False,
                  cells=[Cell("user:tests.fixtures.bad_hulls:segfault_or_hang")],
                  case_source="tests.fixtures.standins:draw_case",
                  checker="tests.fixtures.standins:check")
    a = run_campaign(CampaignConfig(out=tmp_path / "local", **common)).summary
    b = run_campaign(CampaignConfig(out=tmp_path / "dask", executor="dask", **common)).summary
    for k in ("cases", "findings", "signatures", "crashes", "hangs", "by_oracle"):
        assert a[k] == b[k], k
    assert a["crashes"] and a["hangs"]
    assert set(a["by_signature"]) == set(b["by_signature"])
    sigs = lambda d: sorted(p.name for p in (d / "corpus").iterdir())
    assert sigs(tmp_path / "local") == sigs(tmp_path / "dask")


def test_a_dask_worker_lost_mid_run_loses_no_finding(tmp_path):
    # a worker process is killed while it holds units: Dask re-runs them elsewhere (they are
    # seed-addressed and pure) and the campaign, which alone writes findings, records each once
    distributed = pytest.importorskip("distributed")
    import os
    import signal

    common = dict(seed=3, seconds=0, cases=24, jobs=2, timeout=5.0, shrink=False, report=False,
                  cells=[Cell("user:tests.fixtures.bad_hulls:slow_drops")],
                  case_source="tests.fixtures.standins:draw_case",
                  checker="tests.fixtures.standins:check")
    want = run_campaign(CampaignConfig(out=tmp_path / "local", **common)).summary
    assert want["findings"] > 0
    # (no Client of the test's own: a second Client in the campaign's process would share
    # futures' event loops with it, which is not what a real run does)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        pids = lambda: {n.process.process.pid for n in cluster.workers.values() if n.process}
        before = pids()
        killed = []

        def kill_one(progress: dict) -> None:
            if not killed and progress["tasks"] >= 4:
                victim = sorted(before)[0]
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        got = run_campaign(CampaignConfig(out=tmp_path / "dask", executor="dask",
                                          scheduler=cluster.scheduler_address, **common),
                           on_progress=kill_one).summary
        assert killed and killed[0] not in pids()  # it did die (the nanny started another)
    import sqlite3
    errs = sqlite3.connect(tmp_path / "dask" / "results.sqlite").execute(
        "SELECT message FROM findings WHERE oracle='error'").fetchall()
    for k in ("cases", "tasks", "findings", "signatures", "failed_cases", "by_oracle"):
        assert got[k] == want[k], (k, errs)  # errs: units Dask gave up on
    assert got["errors"] == 0  # no unit became a dask error
    assert set(got["by_signature"]) == set(want["by_signature"])


def test_mutants_on_dask_detect_what_local_detects(tmp_path):
    # the fixture's planted drop and its segfault: detection, oracle and case index agree
    pytest.importorskip("distributed")
    from pathlib import Path

    from qhlab.harness.mutants import MutantsConfig, run_mutants

    root = Path(__file__).resolve().parent.parent
    # a run stops at detection; the budget only has to cover a dask cluster starting under load
    common = dict(seconds_per_mutant=20.0, jobs=2, seed=1, mutants=["drop_far", "segfault"],
                  impl="user:tests.fixtures.mutant_hulls:hull", timeout=1.0, shrink=False,
                  report=False, sys_path=[str(root)], case_source="tests.fixtures.standins:draw_case",
                  checker="tests.fixtures.standins:check")
    with pytest.raises(ValueError, match="--scheduler needs --executor dask"):
        MutantsConfig(out=tmp_path / "x", scheduler="tcp://h:1", **common).validate()
    a = run_mutants(MutantsConfig(out=tmp_path / "l", **common)).outcomes
    b = run_mutants(MutantsConfig(out=tmp_path / "d", executor="dask", **common)).outcomes
    for m in common["mutants"]:
        assert a[m].detected and b[m].detected, m
        assert a[m].oracle == b[m].oracle, m
    assert b["segfault"].oracle == "crash"
