"""``qhlab mutants``: detection power measured on planted bugs.

The machinery is tested on a fixture hull with its own ``MUTANTS`` (tests/fixtures/mutant_hulls.py)
and the test stand-in case source/checker, so it runs in seconds; the tests at the end run the
real hull's mutants and skip while ``qhlab.hull_impl.MUTANTS`` is missing or empty.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from qhlab.harness.campaign import CampaignConfig, run_campaign
from qhlab.harness.cells import Cell, signature
from qhlab.harness.mutants import MutantsConfig, available_mutants, run_mutants

ROOT = Path(__file__).resolve().parent.parent
QHLAB = [sys.executable, "-m", "qhlab.harness.cli"]
FIXTURE = "user:tests.fixtures.mutant_hulls:hull"
STANDIN = dict(case_source="tests.fixtures.standins:draw_case",
               checker="tests.fixtures.standins:check")
CONTRACT_KEYS = {"detected", "seconds_to_detect", "oracle", "case"}


def fixture_cfg(out, mutants, **kw):
    base = dict(out=out, seconds_per_mutant=3.0, jobs=2, seed=1, mutants=mutants, impl=FIXTURE,
                timeout=1.0, shrink_seconds=3.0, report=False, sys_path=[str(ROOT)], **STANDIN)
    base.update(kw)
    return MutantsConfig(**base)


# --- cells carry adapter options ---------------------------------------------------------------

def test_cell_options_make_a_distinct_key_label_and_signature():
    base = Cell("qhlab", "talk", "float32")
    mut = Cell("qhlab", "talk", "float32", None, {"mutant": "skip_merge"})
    assert mut.options == (("mutant", "skip_merge"),)
    assert mut.label == "qhlab+mutant=skip_merge" and base.label == "qhlab"
    assert mut.key == "qhlab+mutant=skip_merge|talk|float32" != base.key
    assert signature("convexity", mut, "cube") == "convexity-qhlab+mutant=skip_merge-talk-float32-cube"
    assert "options" not in base.to_dict()
    assert Cell.from_dict(mut.to_dict()) == mut and hash(Cell.from_dict(mut.to_dict())) == hash(mut)
    with pytest.raises(ValueError, match="option 'mutant'"):
        Cell("qhlab", options={"mutant": [1, 2]})


def test_stop_when_ends_drawing_and_both_cells_run_every_case(tmp_path):
    seen = []

    def stop(i, results):
        seen.append((i, sorted(results)))
        return i == 2

    cells = [Cell(FIXTURE, options={"mutant": "drop_far"}), Cell(FIXTURE)]
    r = run_campaign(CampaignConfig(out=tmp_path / "run", seed=1, seconds=30, cases=50, jobs=1,
                                    cells=cells, timeout=2.0, shrink=False, report=False,
                                    sys_path=[str(ROOT)], stop_when=stop, **STANDIN))
    assert r.summary["stopped_at_case"] == 2
    assert r.cases == 3 and r.tasks == 6  # jobs=1: nothing was drawn after case 2
    assert all(keys == sorted(c.key for c in cells) for _, keys in seen)
    impls = {s.split("-")[1] for s in r.signatures}
    assert impls == {"user_tests.fixtures.mutant_hulls_hull+mutant=drop_far"}


# --- the mutants run ---------------------------------------------------------------------------

def test_mutants_json_contract_detection_and_clean_unmutated_hull(tmp_path):
    out = tmp_path / "m"
    res = run_mutants(fixture_cfg(out, ["drop_far", "harmless"], report=True))
    data = json.loads((out / "mutants.json").read_text())
    assert set(data) == {"drop_far", "harmless"}
    for rec in data.values():
        assert CONTRACT_KEYS <= set(rec)
        assert rec["doc"] and rec["cases_run"] >= 1
    d = data["drop_far"]
    assert d["detected"] is True and d["oracle"] == "containment"
    assert 0 < d["seconds_to_detect"] < 3.0 + 5
    entry = json.loads(Path(d["case"]).read_text())
    assert Path(d["case"]).parent.parent == out / "corpus"
    assert entry["options"] == {"mutant": "drop_far"} and entry["oracle"] == "containment"
    assert entry["case_index"] == d["case_index"]
    pts = np.load(Path(d["case"]).with_suffix(".npy"))
    assert (pts[:, 0] > 0.5).any() and len(pts) == d["case_points"]
    h = data["harmless"]
    assert h["detected"] is False and h["seconds_to_detect"] is None and h["case"] is None
    assert h["cases_run"] > d["cases_run"]  # ran its whole budget
    s = json.loads((out / "summary.json").read_text())
    assert {"cases", "findings", "signatures", "seconds", "impl", "seed"} <= set(s)
    assert s["unmutated"] == {"findings": 0, "signatures": [], "by_oracle": {}, "clean": True}
    assert s["detected"] == 1 and s["undetected"] == ["harmless"]
    assert res.unmutated_findings == 0
    # the unmutated hull ran exactly the cases the mutated one did, in the same campaign
    import sqlite3

    with sqlite3.connect(out / "runs" / "harmless" / "results.sqlite") as db:
        per = dict(db.execute("SELECT impl, COUNT(DISTINCT case_index) FROM cases GROUP BY impl"))
    assert len(per) == 2 and len(set(per.values())) == 1
    html = (out / "report.html").read_text()
    assert "mutants-table" in html and "drop_far" in html
    md = (out / "summary.md").read_text()
    assert "1 × containment" in md  # the detecting case, counted from the corpus


def test_minimized_case_still_separates_the_two_hulls(tmp_path):
    from qhlab.harness.replay import replay_points

    out = tmp_path / "m"
    rec = run_mutants(fixture_cfg(out, ["drop_far"])).outcomes["drop_far"]
    pts = np.load(Path(rec.case).with_suffix(".npy"))
    cfg = fixture_cfg(out, ["drop_far"])
    mutated, base = cfg.cells("drop_far")
    assert replay_points(pts, mutated, checker=cfg.checker)["findings"]
    assert not replay_points(pts, base, checker=cfg.checker)["findings"]
    assert json.loads(Path(rec.case).read_text())["role"] == "minimized"  # shrinking helped


def test_rerun_keeps_recorded_mutants_and_refuses_other_settings(tmp_path):
    out = tmp_path / "m"
    first = run_mutants(fixture_cfg(out, ["drop_far"])).outcomes["drop_far"]
    again = run_mutants(fixture_cfg(out, ["drop_far"])).outcomes["drop_far"]
    assert again == first
    with pytest.raises(ValueError, match="other settings"):
        run_mutants(fixture_cfg(out, ["drop_far"], seed=2))


def test_bad_settings_are_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="unknown mutant"):
        fixture_cfg(tmp_path, ["nope"]).validate()
    with pytest.raises(ValueError, match="seconds-per-mutant"):
        fixture_cfg(tmp_path, None, seconds_per_mutant=0).validate()
    with pytest.raises(ValueError, match="no mutants"):
        available_mutants("qhull")
    with pytest.raises(ValueError, match="MUTANTS"):
        available_mutants("user:tests.fixtures.standins:check")


def test_cli_crash_and_hang_mutants_are_findings_not_the_end(tmp_path):
    out = tmp_path / "m"
    r = subprocess.run(QHLAB + ["mutants", "--seconds-per-mutant", "6", "--jobs", "2", "--seed", "1",
                                "--out", str(out), "--impl", FIXTURE, "--mutant", "segfault",
                                "--mutant", "loop", "--timeout", "1", "--shrink-seconds", "2",
                                "--case-source", STANDIN["case_source"],
                                "--checker", STANDIN["checker"], "--no-report"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    data = json.loads((out / "mutants.json").read_text())
    assert data["segfault"]["detected"] and data["segfault"]["oracle"] == "crash"
    assert data["loop"]["detected"] and data["loop"]["oracle"] == "hang"
    assert "2/2 detected" in r.stdout


def test_cli_exits_nonzero_when_the_unmutated_hull_fails(tmp_path):
    out = tmp_path / "m"
    r = subprocess.run(QHLAB + ["mutants", "--seconds-per-mutant", "2", "--jobs", "2",
                                "--out", str(out), "--impl", "user:tests.fixtures.mutant_hulls:flaky",
                                # no case here should hang: a generous timeout keeps a
                                # loaded machine from turning a slow case into a hang finding
                                "--mutant", "harmless", "--timeout", "10", "--no-shrink",
                                "--case-source", STANDIN["case_source"],
                                "--checker", STANDIN["checker"], "--no-report"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "FAIL: the unmutated hull" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["unmutated"]["findings"] > 0 and not s["unmutated"]["clean"]
    assert s["unmutated"]["by_oracle"] == {"containment": s["unmutated"]["findings"]}
    assert json.loads((out / "mutants.json").read_text())["harmless"]["detected"] is False


# --- the real hull's mutants -------------------------------------------------------------------

def _hull_mutants() -> dict:
    try:
        from qhlab.hull_impl import MUTANTS
    except ImportError:
        return {}
    return dict(MUTANTS)


HULL_MUTANTS = _hull_mutants()
needs_hull_mutants = pytest.mark.skipif(
    not HULL_MUTANTS, reason="qhlab.hull_impl.MUTANTS is not importable (or empty) yet: the hull "
    "with planted bugs has not landed")


def _hull_run(tmp_path, name, **kw):
    if name not in HULL_MUTANTS:
        pytest.skip(f"the hull has no mutant {name!r}")
    base = dict(out=tmp_path / "m", seconds_per_mutant=30, mutants=[name], timeout=5,
                shrink_seconds=3, report=False)
    base.update(kw)
    res = run_mutants(MutantsConfig(**base))
    return res.outcomes[name], res


@needs_hull_mutants
def test_hull_crash_mutant_is_a_crash_finding(tmp_path):
    # Cylinder caps give horizons longer than the 24 edges the mutant needs to write past its
    # pool; on other families a mutated build can first differ from the unmutated one by its
    # disabled containment pass (a self_check or containment finding) before any long horizon.
    o, res = _hull_run(tmp_path, "horizon_overflow", generators=["cylinder"])
    assert o.detected and o.oracle == "crash", o


@needs_hull_mutants
def test_hull_hang_mutant_is_a_hang_finding(tmp_path):
    o, res = _hull_run(tmp_path, "merge_forever", timeout=2, shrink=False)
    assert o.detected and o.oracle == "hang", o


@needs_hull_mutants
@pytest.mark.parametrize("name, family", [
    # which case is detected first depends on the order two workers finish in; the hull's own
    # final check (self_check) catches unmerged non-convex edges and a scale-blind ε that is too
    # small, the oracles catch them when the hull says ok
    ("skip_merge", {"convexity", "self_check"}),
    ("drop_orphans", {"containment", "lost_vertex"}),
    ("absolute_epsilon", {"epsilon", "self_check"}),
    ("skip_validate", {"convexity", "planarity", "containment", "lost_vertex", "integrity",
                       "euler", "vertex_degree", "orientation", "interior_vertex"}),
])
def test_hull_mutant_is_detected_by_the_right_oracle_family(tmp_path, name, family):
    o, res = _hull_run(tmp_path, name)
    assert o.detected and o.oracle in family, (o.oracle, o.message)
    entry = json.loads(Path(o.case).read_text())
    assert entry["options"] == {"safety_nets": False, "mutant": name} and entry["impl"] == "qhlab"


def test_report_shows_the_case_relative_to_the_run_folder(tmp_path):
    from qhlab.reports import write_report

    out = tmp_path / "m"
    out.mkdir()
    (out / "mutants.json").write_text(json.dumps({"x": {
        "detected": True, "seconds_to_detect": 1.5, "oracle": "convexity",
        "case": str(out / "corpus" / "sig" / "abc.json")}}))
    html = write_report(out, history=False).read_text()
    assert "corpus/sig/abc.json" in html and str(tmp_path) not in html.split("mutants-table")[1]


def test_self_check_checker_turns_a_failed_status_into_a_finding():
    from types import SimpleNamespace

    from qhlab.harness.mutants import check_self_check
    from qhlab.oracles import check

    pts = np.random.default_rng(0).uniform(-1, 1, (20, 3))
    hull = SimpleNamespace(status="failed", message="final check: edge 3 is concave", faces=[],
                           mesh=None, dimension=-1)
    assert check(pts, [], epsilon=None, hull=hull, status="failed") == []
    found = check_self_check(pts, [], epsilon=None, hull=hull, status="failed", dimension=-1)
    assert [f["oracle"] for f in found] == ["self_check"]
    assert "edge 3 is concave" in found[0]["message"]
    from qhlab.harness.adapters import get_adapter

    ok = get_adapter("qhull").build(pts).faces
    assert check_self_check(pts, ok, epsilon=None, convexity="weak", status="ok") == []
    cfg = MutantsConfig(out=Path("x"))
    assert cfg.judge == "qhlab.harness.mutants:check_self_check"
    assert MutantsConfig(out=Path("x"), self_check=False).judge == "qhlab.oracles:check"


def test_detector_needs_an_error_oracle_the_unmutated_hull_passes():
    from qhlab.harness.mutants import _Detector

    mut, base = fixture_cfg(Path("x"), None).cells("drop_far")
    warn = {"oracle": "planarity", "severity": "warning", "message": "", "measure": 1.0}
    err = {"oracle": "convexity", "severity": "error", "message": "", "measure": 1.0}
    d = _Detector(mut, base)
    assert not d(0, {mut.key: {"findings": [warn]}, base.key: {"findings": []}})
    assert not d(1, {mut.key: {"findings": [err]}, base.key: {"findings": [err]}})
    assert d(2, {mut.key: {"findings": [warn, err]}, base.key: {"findings": [warn]}})
    assert d.hit["case_index"] == 2 and d.hit["findings"] == [err]
    # a new kind of failure counts even where the unmutated hull fails another oracle
    hang = {"oracle": "hang", "severity": "error", "message": "", "measure": 10.0}
    d = _Detector(mut, base)
    assert d(3, {mut.key: {"findings": [hang, err]}, base.key: {"findings": [err]}})
    assert d.hit["findings"] == [hang]


@needs_hull_mutants
def test_cli_lists_the_hull_mutants():
    r = subprocess.run(QHLAB + ["list", "mutants"], cwd=ROOT, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert all(name in r.stdout for name in HULL_MUTANTS)
