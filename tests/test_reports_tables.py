"""Cell tables from results.sqlite agree with the fixture's compare.json / leaderboard.json."""
from __future__ import annotations

import json
import sqlite3

import pytest

from qhlab.reports.fixture import make_fixture_run
from qhlab.reports.tables import cells_from_results


def _approx(d):
    if isinstance(d, dict):
        return {k: _approx(v) for k, v in d.items()}
    return pytest.approx(d) if isinstance(d, float) else d


def test_strategy_cells_match_compare_json(tmp_path):
    d = make_fixture_run(tmp_path / "c", seed=3, with_mutants=False)
    want = json.loads((d / "compare.json").read_text())["strategies"]
    got = cells_from_results(d / "results.sqlite", by="strategy")
    assert list(got) == list(want)
    assert got == _approx(want)


def test_impl_cells_match_leaderboard_json(tmp_path):
    impls = ("qhlab", "qhull", "manifold3d")
    d = make_fixture_run(tmp_path / "l", impls=impls, with_mutants=False)
    want = json.loads((d / "leaderboard.json").read_text())["impls"]
    assert cells_from_results(d / "results.sqlite", by="impl") == _approx(want)
    assert list(cells_from_results(d / "results.sqlite", by="cell")) == ["qhlab/talk/float32",
                                                                          "qhull", "manifold3d"]


def test_statuses_and_multi_oracle_cases_are_counted_once(tmp_path):
    d = make_fixture_run(tmp_path / "s", strategies=("talk",), cases_per_cell=4, with_mutants=False)
    con = sqlite3.connect(d / "results.sqlite")
    con.execute("UPDATE cases SET status = 'crash' WHERE case_index = 0")
    con.execute("UPDATE cases SET status = 'hang', n_findings = 1 WHERE case_index = 1")
    cid = con.execute("SELECT id FROM cases WHERE case_index = 1").fetchone()[0]
    for oracle in ("hang", "hang", "euler"):
        con.execute("INSERT INTO findings(run_id, case_id, case_index, oracle, signature)"
                    " VALUES ('s', ?, 1, ?, 'x')", (cid, oracle))
    con.commit()
    con.close()
    c = cells_from_results(d / "results.sqlite", by="strategy")["talk"]
    assert c["crashes"] == 1 and c["hangs"] == 1
    con = sqlite3.connect(d / "results.sqlite")
    timed = con.execute("SELECT SUM(seconds), COUNT(*) FROM cases WHERE status NOT IN"
                        " ('crash', 'hang')").fetchone()
    con.close()
    assert c["seconds_per_case"] == pytest.approx(timed[0] / timed[1])   # hangs are not timed
    assert c["failures"]["hang"] == 1          # two findings of one case count one case
    assert all(v <= c["cases"] for v in c["failures"].values())


def test_warnings_are_counted_apart_from_failures(tmp_path):
    d = make_fixture_run(tmp_path / "w", strategies=("talk",), cases_per_cell=4, with_mutants=False)
    before = cells_from_results(d / "results.sqlite", by="strategy")["talk"]
    con = sqlite3.connect(d / "results.sqlite")
    cid = con.execute("SELECT id FROM cases WHERE case_index = 2").fetchone()[0]
    con.execute("INSERT INTO findings(run_id, case_id, case_index, oracle, severity, signature)"
                " VALUES ('w', ?, 2, 'planarity', 'warning', 'p')", (cid,))
    con.commit()
    con.close()
    after = cells_from_results(d / "results.sqlite", by="strategy")["talk"]
    assert after["warnings"] == {"planarity": 1}
    assert after["failures"] == before["failures"] and "planarity" not in after["failures"]


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        cells_from_results(tmp_path / "none.sqlite")
    d = make_fixture_run(tmp_path / "b", strategies=("talk",), cases_per_cell=2, with_mutants=False)
    with pytest.raises(ValueError, match="by must be"):
        cells_from_results(d / "results.sqlite", by="colour")
