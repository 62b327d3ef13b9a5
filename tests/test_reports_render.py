"""The report renders from a fixture run folder, embeds its figures and shows compare.json's numbers."""
from __future__ import annotations

import base64
import json
import re
from html.parser import HTMLParser

import pytest

from qhlab.reports import write_report
from qhlab.reports.fixture import make_fixture_run
from qhlab.reports.render import fmt_rate, fmt_seconds
from qhlab.reports.stats import wilson_interval


class _Tables(HTMLParser):
    """Collect every <table id=...> as a list of rows of cell texts."""

    def __init__(self):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self._table = None
        self._row = None
        self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = a.get("id", f"t{len(self.tables)}")
            self.tables[self._table] = []
        elif tag == "tr" and self._table:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(" ".join("".join(self._cell).split()))
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[self._table].append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _tables(html: str) -> dict[str, list[list[str]]]:
    p = _Tables()
    p.feed(html)
    return p.tables


def _by_first_column(table: list[list[str]]) -> tuple[list[str], dict[str, dict[str, str]]]:
    head = table[0]
    return head, {r[0]: dict(zip(head, r)) for r in table[1:]}


@pytest.fixture(scope="module")
def compare_run(tmp_path_factory):
    d = make_fixture_run(tmp_path_factory.mktemp("runs") / "20260101T000000Z", seed=4)
    out = write_report(d, history=d.parent / "history.sqlite")
    return d, out.read_text(encoding="utf-8")


def test_report_is_written_beside_a_markdown_summary(compare_run):
    d, html = compare_run
    assert (d / "report.html").exists() and (d / "summary.md").exists()
    assert html.startswith("<!doctype html>") and html.rstrip().endswith("</html>")
    assert not list(d.glob(".*.tmp")), "temporary files left behind"


def test_report_embeds_valid_png_figures_and_needs_no_network(compare_run):
    _, html = compare_run
    uris = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    # heatmap + 5 comparison figures + one drawing per signature + history
    assert len(uris) >= 7
    for u in uris:
        assert base64.b64decode(u)[:8] == b"\x89PNG\r\n\x1a\n"
    assert not re.search(r'(src|href)="https?://', html), "report must not load anything remote"


def test_strategy_table_matches_compare_json(compare_run):
    d, html = compare_run
    compare = json.loads((d / "compare.json").read_text())["strategies"]
    head, rows = _by_first_column(_tables(html)["compare-table"])
    assert list(rows) == list(compare)
    for name, cell in compare.items():
        row = rows[name]
        assert int(row["cases"]) == cell["cases"]
        assert int(row["failed"]) == cell["failed_cases"]
        assert row["rate"] == f"{100 * cell['failed_cases'] / cell['cases']:.1f}%"
        lo, hi = wilson_interval(cell["failed_cases"], cell["cases"])
        assert row["Wilson 95 %"] == f"[{100 * lo:.1f}, {100 * hi:.1f}]%"
        assert row["time / case"] == fmt_seconds(cell["seconds_per_case"])
    head, orows = _by_first_column(_tables(html)["compare-oracles"])
    assert set(orows) == {o for c in compare.values() for o in c["failures"]}
    for oracle, row in orows.items():
        for name, cell in compare.items():
            assert int(row[name].split()[0]) == cell["failures"].get(oracle, 0)


def test_quality_table_matches_compare_json(compare_run):
    d, html = compare_run
    compare = json.loads((d / "compare.json").read_text())["strategies"]
    head, rows = _by_first_column(_tables(html)["compare-quality"])
    for name, cell in compare.items():
        mean, worst = rows["containment_eps"][name].split(" / ")
        assert float(mean) == pytest.approx(cell["quality"]["containment_eps"]["mean"], rel=1e-2)
        assert float(worst) == pytest.approx(cell["quality"]["containment_eps"]["max"], rel=1e-2)


def test_heatmap_totals_match_results_sqlite(compare_run):
    import sqlite3

    d, html = compare_run
    con = sqlite3.connect(d / "results.sqlite")
    want = dict(con.execute("SELECT strategy, SUM(n_findings > 0) FROM cases GROUP BY strategy"))
    con.close()
    _, rows = _by_first_column(_tables(html)["cell-totals"])
    assert {k: int(v["failed"]) for k, v in rows.items()} == want


def test_every_signature_has_a_section_with_its_replay_command(compare_run):
    d, html = compare_run
    sigs = sorted(p.name for p in (d / "corpus").iterdir())
    assert sigs
    for sig in sigs:
        assert f'id="sig-{sig}"' in html
        entry = json.loads(next((d / "corpus" / sig).glob("*.json")).read_text())
        assert entry["replay"] in html
        assert entry["findings"][0]["message"] in html


def test_mutants_table(compare_run):
    d, html = compare_run
    mutants = json.loads((d / "mutants.json").read_text())
    _, rows = _by_first_column(_tables(html)["mutants-table"])
    assert set(rows) == set(mutants)
    for name, m in mutants.items():
        assert rows[name]["detected"] == ("yes" if m["detected"] else "NO")
        if m["detected"]:
            assert rows[name]["seconds to detect"] == fmt_seconds(m["seconds_to_detect"])


def test_markdown_summary_matches_compare_json(compare_run):
    d, _ = compare_run
    md = (d / "summary.md").read_text()
    compare = json.loads((d / "compare.json").read_text())["strategies"]
    for name, cell in compare.items():
        line = next(l for l in md.splitlines() if l.startswith(f"| {name} |"))
        assert f"| {cell['cases']} | {cell['failed_cases']} | {fmt_rate(cell['failed_cases'], cell['cases'])} |" in line
    assert "signatures)" in md


def test_leaderboard_run_renders_impl_table(tmp_path):
    impls = ("qhull", "qhlab", "manifold3d", "cgal")
    d = make_fixture_run(tmp_path / "lb", impls=impls, kind="leaderboard", with_mutants=False)
    board = json.loads((d / "leaderboard.json").read_text())
    (d / "leaderboard.json").write_text(json.dumps(board, sort_keys=True))   # JSON order ≠ run order
    html = write_report(d, history=False).read_text()
    tables = _tables(html)
    _, rows = _by_first_column(tables["leaderboard-table"])
    board = json.loads((d / "leaderboard.json").read_text())["impls"]
    assert list(rows) == list(impls)            # in the run's order, qhlab matched to qhlab/talk/…
    for name in impls:
        assert int(rows[name]["cases"]) == board[name]["cases"]
    assert "mutants-table" not in tables and "compare-table" not in tables
    assert 'id="history"' not in html


def test_minimal_fuzz_folder_renders(tmp_path):
    d = tmp_path / "fuzz"
    d.mkdir()
    (d / "summary.json").write_text(json.dumps({"cases": 10, "findings": 0, "signatures": 0,
                                                "seconds": 2.0, "impl": "qhlab", "seed": 1}))
    html = write_report(d, history=False).read_text()
    assert "No findings" in html and ">10<" in html


def test_message_text_is_escaped(tmp_path):
    d = make_fixture_run(tmp_path / "esc", strategies=("talk",), cases_per_cell=8, seed=1)
    sig = next((d / "corpus").iterdir())
    j = next(sig.glob("*.json"))
    entry = json.loads(j.read_text())
    entry["replay"] = "qhlab replay <script>alert(1)</script>"
    j.write_text(json.dumps(entry))
    html = write_report(d, history=False).read_text()
    assert "<script>" not in html and "&lt;script&gt;" in html


def test_bad_run_folders_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        write_report(tmp_path / "missing", history=False)
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no run files"):
        write_report(tmp_path / "empty", history=False)
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "summary.json").write_text("{}")
    (tmp_path / "bad" / "compare.json").write_text('{"cells": []}')
    with pytest.raises(ValueError, match="compare.json"):
        write_report(tmp_path / "bad", history=False)
    (tmp_path / "bad" / "compare.json").write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        write_report(tmp_path / "bad", history=False)


def test_at_a_glance_names_the_cells_that_fail_least_and_run_fastest(compare_run):
    d, html = compare_run
    compare = json.loads((d / "compare.json").read_text())["strategies"]
    best = min(compare, key=lambda k: (compare[k]["failed_cases"] / compare[k]["cases"], k))
    fastest = min(compare, key=lambda k: compare[k]["seconds_per_case"])
    verdict = re.search(r'<ul class="verdict" id="compare-verdict">(.*?)</ul>', html, re.S).group(1)
    assert f"fewest failures: {best} (" in verdict
    assert f"fastest: {fastest} (" in verdict


def test_warning_findings_get_no_signature_section(tmp_path):
    import sqlite3

    d = make_fixture_run(tmp_path / "w", strategies=("talk",), cases_per_cell=8, seed=1,
                         with_mutants=False)
    con = sqlite3.connect(d / "results.sqlite")
    con.execute("INSERT INTO findings(run_id, case_id, case_index, oracle, severity, message,"
                " signature, new) VALUES ('w', 1, 0, 'planarity', 'warning', 'bent', "
                "'planarity-qhlab-talk-float32-cube', 0)")
    con.commit()
    con.close()
    html = write_report(d, history=False).read_text()
    assert 'id="sig-planarity-qhlab-talk-float32-cube"' not in html


def test_axis_scale_follows_the_data():
    import numpy as np

    from qhlab.reports.figures import _auto_scale

    assert _auto_scale(np.array([1.0, 2.0, 5.0]))[0] == "linear"
    assert _auto_scale(np.array([1e-9, 1.0, 5e9]))[0] == "log"
    assert _auto_scale(np.array([-0.6, 1e-16, -0.2]))[0] == "abslog"
    assert _auto_scale(np.array([0.0, 0.0]))[0] == "linear"


def test_unjudged_hulls_are_shown_apart_from_failures(tmp_path):
    run = make_fixture_run(tmp_path / "run", with_mutants=False)
    summary = json.loads((run / "summary.json").read_text())
    write_report(run, history=False)
    assert "not judged" not in (run / "report.html").read_text()  # nothing to say: no card
    (run / "summary.json").write_text(json.dumps({**summary, "unjudged": 3}))
    html = write_report(run, history=False).read_text()
    assert re.search(r"<b>3</b><span>not judged</span>", html)
    md = (run / "summary.md").read_text()
    assert "3 hull(s) built but not judged" in md and "--judge-timeout" in md


def test_signatures_beyond_the_drawing_cap_render_without_a_figure(tmp_path, monkeypatch):
    """A campaign with more signatures than MAX_DRAWN_SIGNATURES (the 2026-12-15 nightly had 53
    of 40) crashed the report: the template asked the undrawn signatures for a figure error they
    did not have. They are listed with a note instead."""
    import qhlab.reports.render as render

    d = make_fixture_run(tmp_path / "many", strategies=("talk",), cases_per_cell=8, seed=1,
                         with_mutants=False)
    assert any((d / "corpus").iterdir())
    monkeypatch.setattr(render, "MAX_DRAWN_SIGNATURES", 0)
    html = write_report(d, history=False).read_text()
    assert "figure not drawn: only the first 0 signatures are" in html
    assert 'class="sig"' in html
