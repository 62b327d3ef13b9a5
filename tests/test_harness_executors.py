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
