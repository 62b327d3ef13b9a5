"""Every run appends one row to the history database; signatures are new once, then known."""
from __future__ import annotations

import sqlite3

from qhlab.reports import write_report
from qhlab.reports.fixture import make_fixture_run
from qhlab.reports.history import (default_history_path, load_history, record_run,
                                   run_signatures)


def test_runs_append_and_signatures_become_known(tmp_path):
    hist = tmp_path / "history.sqlite"
    a = make_fixture_run(tmp_path / "runs" / "A", seed=1, started=1000.0)
    b = make_fixture_run(tmp_path / "runs" / "B", seed=1, started=2000.0)   # same findings
    ra = record_run(a, hist)
    rb = record_run(b, hist)
    sigs = run_signatures(a)
    assert sigs and run_signatures(b) == sigs
    assert (ra.new_signatures, ra.known_signatures) == (len(sigs), 0)
    assert (rb.new_signatures, rb.known_signatures) == (0, len(sigs))
    runs = load_history(hist)
    assert [r.run_id for r in runs] == ["A", "B"]
    assert runs[0].cases == 96 and runs[0].cases_per_s > 0


def test_recording_a_run_twice_does_not_duplicate_it(tmp_path):
    hist = tmp_path / "h.sqlite"
    a = make_fixture_run(tmp_path / "A", seed=2)
    record_run(a, hist)
    again = record_run(a, hist)
    assert len(load_history(hist)) == 1
    assert again.new_signatures == again.signatures   # not "known" from its own earlier row
    con = sqlite3.connect(hist)
    assert con.execute("SELECT COUNT(*) FROM history_signatures").fetchone()[0] == again.signatures
    con.close()


def test_write_report_appends_to_default_history_and_plots_trend(tmp_path, monkeypatch):
    monkeypatch.delenv("QHLAB_HISTORY", raising=False)
    runs = tmp_path / "runs"
    for i, stamp in enumerate(["20260101T000000Z", "20260102T000000Z", "20260103T000000Z"]):
        d = make_fixture_run(runs / stamp, seed=i, started=1000.0 + i, strategies=("talk", "exact"),
                             cases_per_cell=8, with_mutants=False)
        html = write_report(d).read_text()
    assert default_history_path(d) == runs / "history.sqlite"
    hist = load_history(runs / "history.sqlite")
    assert [r.run_id for r in hist] == ["20260101T000000Z", "20260102T000000Z", "20260103T000000Z"]
    assert 'id="history"' in html and "History (3 runs)" in html
    assert html.count('alt="history trends" src="data:image/png;base64,') == 1


def test_history_path_from_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("QHLAB_HISTORY", str(tmp_path / "elsewhere.sqlite"))
    assert default_history_path(tmp_path / "runs" / "x") == tmp_path / "elsewhere.sqlite"
    assert load_history(tmp_path / "none.sqlite") == []


def test_warnings_are_not_signatures_in_the_history(tmp_path):
    run = make_fixture_run(tmp_path / "runs" / "W", seed=1, started=1000.0)
    before = run_signatures(run)
    con = sqlite3.connect(run / "results.sqlite")
    con.execute("INSERT INTO findings(run_id, case_index, oracle, severity, message, signature, new)"
                " VALUES ('W', 0, 'planarity', 'warning', 'bent by 1.5 eps', 'planarity-only-a-warning', 0)")
    con.commit()
    con.close()
    assert run_signatures(run) == before and "planarity-only-a-warning" not in before
