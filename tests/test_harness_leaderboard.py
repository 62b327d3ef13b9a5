"""Leaderboard: identical cases on several hulls, judged by the same oracles, in a table and report.

Budgets are tiny (a handful of cases): CI is a 2-core machine.
"""
from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from qhlab.harness.campaign import CampaignConfig
from qhlab.harness.cells import Cell
from qhlab.harness.leaderboard import (DEFAULT_IMPLS, build_leaderboard, leaderboard_cells,
                                       parse_impl, run_leaderboard)

ROOT = Path(__file__).resolve().parent.parent


def cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "qhlab.harness.cli", *args], cwd=cwd,
                          capture_output=True, text=True,
                          env={"COLUMNS": "220", "PATH": "/usr/bin:/bin"})


def _stack():
    try:
        from qhlab.generators.cases import draw_case  # noqa: F401
        from qhlab.hull_impl import quickhull  # noqa: F401
        from qhlab.oracles import reference
    except ImportError as e:
        pytest.skip(f"the full stack is not built in this tree: {e}")
    if not reference.available():
        pytest.skip("the CGAL reference is not built")


def test_impl_names_map_to_cells():
    assert parse_impl("qhlab") == Cell("qhlab", "talk", "float64")
    assert parse_impl("qhlab", "exact", "float32") == Cell("qhlab", "exact", "float32")
    assert parse_impl("qhlab:scaled") == Cell("qhlab", "scaled", "float64")
    assert parse_impl("qhlab:margin:float32", tolerance=1e-3) == Cell("qhlab", "margin", "float32", 1e-3)
    assert parse_impl("qhull:QJ") == Cell("qhull:QJ", "-", "-")
    assert parse_impl("cgal").key == "cgal|-|-"
    for bad in ("", "qhlab:", "qhlab:a:b:c", "qhlab::float32"):
        with pytest.raises(ValueError):
            parse_impl(bad)


def test_default_impls_and_repeats():
    cells = leaderboard_cells(None)
    assert list(cells) == list(DEFAULT_IMPLS) == ["qhlab", "qhull", "manifold3d", "cgal"]
    both = leaderboard_cells(["qhlab", "qhlab:exact:float64", "qhull"])
    assert [c.key for c in both.values()] == ["qhlab|talk|float64", "qhlab|exact|float64", "qhull|-|-"]
    with pytest.raises(ValueError, match="repeats"):
        leaderboard_cells(["qhlab", "qhlab:talk:float64"])
    with pytest.raises(ValueError, match="repeats"):
        leaderboard_cells(["qhull", "qhull"])


def test_planted_bad_hull_ranks_below_a_good_one(tmp_path):
    # Stand-in cases and checker: the leaderboard logic alone, independent of the hull stack.
    names = {"good": Cell("user:tests.fixtures.bad_hulls:good"),
             "bad": Cell("user:tests.fixtures.bad_hulls:drops_far_point")}
    cfg = CampaignConfig(out=tmp_path / "lb", seed=3, seconds=0, cases=16, jobs=2,
                         cells=list(names.values()), shrink=False, report=False,
                         case_source="tests.fixtures.standins:draw_case",
                         checker="tests.fixtures.standins:check")
    res, data = run_leaderboard(cfg, names)
    on_disk = json.loads((tmp_path / "lb" / "leaderboard.json").read_text())
    assert on_disk["impls"].keys() == {"good", "bad"} and on_disk["order"] == ["good", "bad"]
    good, bad = data["impls"]["good"], data["impls"]["bad"]
    assert good["cases"] == bad["cases"] == data["cases"] == res.cases == 16
    assert data["identical_inputs"] is True
    assert good["failed_cases"] == 0 < bad["failed_cases"]
    assert bad["failures"]["containment"] == bad["failed_cases"]
    assert bad["rates"]["any"]["lo"] <= bad["failed_cases"] / 16 <= bad["rates"]["any"]["hi"]
    # the counts are the database's own
    db = sqlite3.connect(tmp_path / "lb" / "results.sqlite")
    n_bad = db.execute("SELECT COUNT(*) FROM cases WHERE impl=? AND n_findings>0",
                       (names["bad"].impl,)).fetchone()[0]
    assert n_bad == bad["failed_cases"]
    # speed: same-run ratio to the first name when qhull is absent
    assert data["speed_reference"] == "good" and good["speed_ratio"] == pytest.approx(1.0)
    assert bad["speed_ratio"] > 0 and good["seconds_per_point"] > 0
    # a rebuilt table from the same folder is the same
    assert build_leaderboard(tmp_path / "lb", names)["impls"]["bad"]["failed_cases"] == bad["failed_cases"]


def test_names_must_match_the_cells(tmp_path):
    cfg = CampaignConfig(out=tmp_path / "x", cells=[Cell("qhull")], cases=1, seconds=0)
    with pytest.raises(ValueError, match="names"):
        run_leaderboard(cfg, {"cgal": Cell("cgal")})


def test_cli_leaderboard_compares_four_impls_on_identical_inputs(tmp_path):
    _stack()
    out = tmp_path / "lb"
    r = cli("leaderboard", "--cases", "10", "--seconds", "0", "--jobs", "2", "--no-shrink",
            "--out", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    data = json.loads((out / "leaderboard.json").read_text())
    # JSON keys are written sorted; "order" keeps the command line's
    assert data["order"] == ["qhlab", "qhull", "manifold3d", "cgal"] and len(data["impls"]) == 4
    assert data["identical_inputs"] and data["cases"] == 10
    assert {c["cases"] for c in data["impls"].values()} == {10}
    for name, c in data["impls"].items():
        assert {"failed_cases", "failures", "crashes", "hangs", "errors", "rates",
                "seconds_per_case", "seconds_per_point", "speed_ratio", "judged_at"} <= set(c)
        assert c["seconds_per_case"] > 0
    assert data["impls"]["qhull"]["speed_ratio"] == pytest.approx(1.0)
    assert data["impls"]["qhull"]["convexity"] == "weak" == data["impls"]["cgal"]["convexity"]
    assert data["impls"]["qhlab"]["strategy"] == "talk" and data["impls"]["qhlab"]["precision"] == "float64"
    db = sqlite3.connect(out / "results.sqlite")
    per_impl = db.execute("SELECT impl, GROUP_CONCAT(case_index) FROM (SELECT impl, case_index FROM"
                          " cases ORDER BY case_index) GROUP BY impl").fetchall()
    assert len(per_impl) == 4 and len({idx for _, idx in per_impl}) == 1   # same case indices
    html = (out / "report.html").read_text()
    assert 'id="leaderboard"' in html
    for name in data["impls"]:
        assert name in html
    assert "identical cases per hull" in r.stdout


def test_cli_leaderboard_rejects_bad_names(tmp_path):
    r = cli("leaderboard", "--cases", "1", "--impl", "nope", "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and "unknown --impl" in r.stdout
    r = cli("leaderboard", "--cases", "1", "--impl", "qhull", "--impl", "qhull",
            "--out", str(tmp_path / "y"))
    assert r.returncode == 2 and "repeats" in r.stdout


def test_fuzz_finds_a_manifold3d_signature_minimized_and_replayable(tmp_path):
    _stack()
    out = tmp_path / "fm"
    r = cli("fuzz", "--impl", "manifold3d", "--generator", "lattice", "--cases", "30",
            "--seconds", "0", "--shrink-seconds", "4", "--out", str(out), "--no-report")
    assert r.returncode == 0, r.stdout + r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["signatures"] >= 1
    minimized = [p for p in (out / "corpus").glob("*/*.json")
                 if json.loads(p.read_text())["role"] == "minimized"]
    assert minimized, "no minimized entry"
    meta = json.loads(minimized[0].read_text())
    assert meta["impl"] == "manifold3d" and meta["n_points"] <= meta["shrink"]["original_points"]
    rep = cli("replay", str(minimized[0]), "--impl", "manifold3d")
    assert rep.returncode == 1, rep.stdout            # still failing: reproduced


@pytest.mark.parametrize("impl", ["qhull", "cgal"])
def test_fuzz_runs_to_completion_on_peers(tmp_path, impl):
    _stack()
    out = tmp_path / impl
    r = cli("fuzz", "--impl", impl, "--cases", "12", "--seconds", "0", "--no-shrink",
            "--out", str(out), "--no-report")
    assert r.returncode == 0, r.stdout + r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["cases"] == 12 and summary["impl"] == impl
    assert summary["crashes"] == 0 and summary["hangs"] == 0
