import contextlib
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from qhlab.harness.campaign import CampaignConfig, run_campaign
from qhlab.harness.cells import Cell

ROOT = Path(__file__).resolve().parent.parent
QHLAB = [sys.executable, "-m", "qhlab.harness.cli"]
STANDIN = ["--case-source", "tests.fixtures.standins:draw_case",
           "--checker", "tests.fixtures.standins:check"]


def cfg(out, fn, **kw):
    base = dict(out=out, seed=1, seconds=60, cases=30, jobs=2, timeout=1.0, shrink_seconds=5,
                cells=[Cell(f"user:tests.fixtures.bad_hulls:{fn}")], report=False,
                case_source="tests.fixtures.standins:draw_case",
                checker="tests.fixtures.standins:check")
    base.update(kw)
    return CampaignConfig(**base)


def rows(out, sql):
    with sqlite3.connect(out / "results.sqlite") as db:
        return db.execute(sql).fetchall()


def test_campaign_survives_segfaults_and_hangs(tmp_path):
    out = tmp_path / "run"
    r = run_campaign(cfg(out, "segfault_or_hang", shrink=False))
    ns = [len(np.asarray(__import__("tests.fixtures.standins", fromlist=["x"]).draw_case(1, i).points))
          for i in range(30)]
    want_crash = sum(n % 5 == 0 for n in ns)
    want_hang = sum(n % 5 != 0 and n % 7 == 0 for n in ns)
    assert want_crash and want_hang  # the fixture seed exercises both
    s = json.loads((out / "summary.json").read_text())
    assert s["cases"] == 30 == r.cases
    assert (s["crashes"], s["hangs"]) == (want_crash, want_hang)
    assert {"cases", "findings", "signatures", "seconds", "impl", "seed"} <= set(s)
    statuses = dict(rows(out, "SELECT status, COUNT(*) FROM cases GROUP BY status"))
    assert statuses["ok"] == 30 - want_crash - want_hang  # cases after each crash still checked
    for sig, d in s["by_signature"].items():
        assert d["corpus"], sig  # one corpus entry per new signature
        meta = json.loads(Path(d["corpus"][0]).read_text())
        assert meta["signature"] == sig and meta["findings"][0]["oracle"] in ("crash", "hang")


def test_planted_failure_is_minimized_and_replay_command_reproduces(tmp_path):
    out = tmp_path / "run"
    run_campaign(cfg(out, "drops_far_point", cases=2, case_source="tests.fixtures.standins:big_case"))
    entries = [json.loads(p.read_text()) for p in (out / "corpus").rglob("*.json")]
    mins = [e for e in entries if e["minimized_from"]]
    assert mins, entries
    for m in mins:
        orig = [e for e in entries if e["sha1"] == m["minimized_from"]]
        assert orig and orig[0]["n_points"] == 300
        assert m["n_points"] <= 10  # much smaller than the 300-point original
        p = subprocess.run(m["replay"], shell=True, cwd=ROOT, capture_output=True, text=True,
                           env={**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"})
        assert p.returncode == 1, p.stdout + p.stderr
        assert "still failing" in p.stdout and "containment" in p.stdout


def test_crash_case_is_shrunk_in_isolated_workers(tmp_path):
    out = tmp_path / "run"
    run_campaign(cfg(out, "crash_on_far_point", cases=1, jobs=1,
                     case_source="tests.fixtures.standins:big_case"))
    [m] = [json.loads(p.read_text()) for p in (out / "corpus").rglob("*.json")
           if json.loads(p.read_text())["minimized_from"]]
    assert m["findings"][0]["oracle"] == "crash" and m["n_points"] == 1


def test_rerun_with_other_seed_refuses(tmp_path):
    out = tmp_path / "run"
    run_campaign(cfg(out, "segfault_or_hang", cases=2, shrink=False))
    with pytest.raises(ValueError, match="different campaign"):
        run_campaign(cfg(out, "segfault_or_hang", cases=2, seed=2, shrink=False))
    with pytest.raises(ValueError, match="MODULE:FUNCTION|cannot load"):
        run_campaign(cfg(tmp_path / "x", "good", checker="nope"))


def finding_files(out):
    return {p.name: p.read_bytes() for p in (out / "findings").glob("*.json")}


def test_kill_9_loses_no_finding_and_rerun_resumes(tmp_path):
    import psutil

    out, ref = tmp_path / "run", tmp_path / "ref"
    args = ["fuzz", "--seconds", "120", "--cases", "60", "--jobs", "2", "--seed", "5",
            "--impl", "user:tests.fixtures.bad_hulls:slow_drops", "--timeout", "5",
            "--no-shrink", "--no-report", *STANDIN]
    proc = subprocess.Popen([*QHLAB, *args, "--out", str(out)], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    t0 = time.monotonic()
    while len(list((out / "findings").glob("*.json"))) < 4:
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() - t0 < 60
        time.sleep(0.05)
    children = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = finding_files(out)
    recorded = rows(out, "SELECT COUNT(DISTINCT case_index) FROM cases")[0][0]
    assert 0 < recorded < 60
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive  # no orphaned workers keep running
    # resume: the same command, the same folder
    subprocess.run([*QHLAB, *args, "--out", str(out)], cwd=ROOT, check=True, capture_output=True)
    subprocess.run([*QHLAB, *args, "--out", str(ref)], cwd=ROOT, check=True, capture_output=True)
    after = finding_files(out)
    assert set(before) <= set(after)  # nothing written before the kill was lost
    assert rows(out, "SELECT COUNT(*), COUNT(DISTINCT case_index) FROM cases") == [(60, 60)]
    assert rows(out, "SELECT COUNT(*) FROM runs")[0][0] == 2
    key = "SELECT case_index, oracle, signature FROM findings ORDER BY case_index"
    assert rows(out, key) == rows(ref, key)  # the resumed campaign = an uninterrupted one
    assert set(after) == set(finding_files(ref))
    s = json.loads((out / "summary.json").read_text())
    assert s["cases"] == 60 and s["findings"] == len(rows(ref, key))


def test_case_source_error_is_a_finding_and_campaign_goes_on(tmp_path):
    out = tmp_path / "run"
    r = run_campaign(cfg(out, "good", cases=6, case_source="tests.fixtures.standins:flaky_source"))
    assert r.cases == 6
    [(idx, oracle, msg)] = rows(out, "SELECT case_index, oracle, message FROM findings")
    assert idx == 3 and oracle == "error" and "planted generator bug" in msg


def recorded_cases(out) -> int:
    db = out / "results.sqlite"
    if not db.exists():  # connecting would create an empty file under the campaign's feet
        return 0
    try:
        with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30)) as con:
            return con.execute("SELECT COUNT(*) FROM cases").fetchone()[0]
    except sqlite3.OperationalError:  # the campaign has not created its tables yet
        return 0


def test_sigterm_stops_cleanly_with_summary_and_resumes(tmp_path):
    out = tmp_path / "run"
    args = [*QHLAB, "fuzz", "--seconds", "120", "--cases", "200", "--jobs", "1", "--seed", "2",
            "--impl", "user:tests.fixtures.bad_hulls:slow_drops", "--no-shrink", "--no-report",
            "--out", str(out), *STANDIN]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while recorded_cases(out) < 3:
        assert time.monotonic() - t0 < 60 and proc.poll() is None
        time.sleep(0.05)
    proc.terminate()
    stdout, _ = proc.communicate(timeout=30)
    s = json.loads((out / "summary.json").read_text())
    assert s["interrupted"] and 3 <= s["cases"] < 200 and "resume" in stdout
    # no case row was committed without its findings (the interrupt may land mid-transaction)
    assert rows(out, "SELECT COUNT(*) FROM cases WHERE n_findings > 0") == rows(
        out, "SELECT COUNT(DISTINCT case_id) FROM findings WHERE severity='error'")
    # rerunning into the same folder resumes: two more cases, none run twice
    more = [a if a != "200" else str(s["cases"] + 2) for a in args]
    subprocess.run(more, cwd=ROOT, capture_output=True, text=True, timeout=120, check=True)
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["cases"] == s2["tasks"] == s["cases"] + 2 and not s2["interrupted"] and s2["runs"] == 2


def test_warnings_are_recorded_but_never_signatures(tmp_path):
    out = tmp_path / "run"
    r = run_campaign(cfg(out, "good", cases=5, checker="tests.fixtures.standins:check_with_warning"))
    s = r.summary
    assert s["findings"] == 0 and s["signatures"] == 0 and s["warnings"] == 5
    assert not (out / "corpus").exists() or not list((out / "corpus").rglob("*.json"))
    assert rows(out, "SELECT MAX(n_findings) FROM cases") == [(0,)]


@pytest.mark.parametrize("checker, oracle, kind", [("check_slowly", "hang", "judge_timeout"),
                                                   ("check_segfaults", "crash", "judge_crash")])
def test_a_hull_built_but_not_judged_is_a_warning_never_shrunk(tmp_path, checker, oracle, kind):
    # the hull builds at once; the checker overruns judge_timeout (or crashes): the task is
    # stored with the build's status and a warning, and is no signature, corpus entry or shrink
    out = tmp_path / "run"
    r = run_campaign(cfg(out, "good", cases=2, jobs=1, timeout=20.0, judge_timeout=0.3,
                         checker=f"tests.fixtures.standins:{checker}"))
    s = r.summary
    assert s["cases"] == 2 and s["findings"] == 0 and s["signatures"] == 0
    assert s["failed_cases"] == 0 and s["hangs"] == 0 and s["crashes"] == 0
    assert s["warnings"] == 2 and s["warnings_by_oracle"] == {oracle: 2} and s["unjudged"] == 2
    assert s["unfinished_shrinks"] == [] and r.new_signatures == []
    assert not (out / "corpus").exists() or not list((out / "corpus").rglob("*.json"))
    assert rows(out, "SELECT status, n_findings, n_faces > 4 FROM cases") == [("ok", 0, 1)] * 2
    assert rows(out, "SELECT oracle, severity, new, corpus_path FROM findings") == \
        [(oracle, "warning", 0, None)] * 2
    # the findings/ file keeps the points and the result with its explicit kind
    files = sorted((out / "findings").glob("*.json"))
    assert len(files) == 2
    for js in files:
        (f,) = json.loads(js.read_text())["result"]["findings"]
        assert (f["oracle"], f["kind"], f["severity"]) == (oracle, kind, "warning")
        assert js.with_suffix(".npy").exists()
    runs = rows(out, "SELECT config FROM runs")
    assert json.loads(runs[0][0])["judge_timeout"] == 0.3


def test_corpus_entry_keeps_failing_faces_and_minimized_messages(tmp_path):
    out = tmp_path / "run"
    run_campaign(cfg(out, "drops_far_point", cases=1, case_source="tests.fixtures.standins:big_case"))
    metas = {m["role"]: m for m in (json.loads(p.read_text()) for p in (out / "corpus").rglob("*.json"))}
    for m in metas.values():
        assert m["faces"] and all(max(f) < m["n_points"] for f in m["faces"])
    assert metas["minimized"]["findings"] != metas["original"]["findings"]  # its own message


def test_shrinking_is_bounded_after_drawing_stops(tmp_path):
    # every case hangs: each shrink trial costs the whole timeout; all shrinking must end
    # within shrink_seconds of the last case, leaving unstarted signatures resumable
    out = tmp_path / "run"
    t0 = time.monotonic()
    r = run_campaign(cfg(out, "segfault_or_hang", cases=12, timeout=0.5, shrink_seconds=1.5))
    took = time.monotonic() - t0
    assert r.summary["hangs"] > 0 and r.summary["crashes"] > 0
    assert took < 12 * 0.5 + 1.5 + 4  # cases (worst case all hang) + one shrink bound + slack


def test_failed_build_is_a_self_check_finding_stored_shrunk_and_replayed(tmp_path):
    """A build that ends "failed" (our hull's own self-check tripped, no hull) is a break like
    any other: by default the campaign judges with the self-check checker, so it is a
    ``self_check`` finding of the failure's class, written to findings/ and the corpus (with
    that checker recorded), shrunk while the build still fails, and replay still fails on it.
    --no-self-check only counts it. If a fix makes seed 7 case 1729 ok, pick another failing
    build for ``standins.failing_build_case``."""
    from qhlab.harness.replay import replay
    from qhlab.harness.worker import SELF_CHECK_CHECKER
    from qhlab.hull_impl import quickhull
    from tests.fixtures.standins import failing_build_case

    pts = failing_build_case(1, 0).points
    assert quickhull(pts, epsilon="talk", precision="float32").status == "failed"
    out = tmp_path / "run"
    c = CampaignConfig(out=out, seed=1, cases=1, jobs=1, cells=[Cell("qhlab", "talk", "float32")],
                       case_source="tests.fixtures.standins:failing_build_case",
                       shrink_seconds=20, report=False)
    assert c.checker == SELF_CHECK_CHECKER
    run_campaign(c)
    s = json.loads((out / "summary.json").read_text())
    assert s["findings"] == 1 and s["signatures"] == 1, s
    assert rows(out, "SELECT status FROM cases") == [("failed",)]
    assert rows(out, "SELECT oracle, severity FROM findings") == [("self_check", "error")]
    files = list((out / "findings").glob("*.json"))
    assert len(files) == 1
    found = json.loads(files[0].read_text())["result"]["findings"]
    assert [(f["oracle"], f["kind"]) for f in found] == [("self_check", "failed_repair")]
    metas = [json.loads(p.read_text()) for p in (out / "corpus").rglob("*.json")]
    assert {m["role"] for m in metas} == {"original", "minimized"}
    assert all(m["checker"] == SELF_CHECK_CHECKER and m["kind"] == "failed_repair" for m in metas)
    small = next(m for m in metas if m["role"] == "minimized")
    assert small["shrink"]["points"] < len(pts)
    outcomes = replay([out / "corpus"], include_superseded=True)
    assert len(outcomes) == 2 and all(o.still_failing for o in outcomes)

    plain = tmp_path / "plain"
    run_campaign(CampaignConfig(out=plain, seed=1, cases=1, jobs=1, self_check=False,
                                cells=[Cell("qhlab", "talk", "float32")],
                                case_source="tests.fixtures.standins:failing_build_case",
                                report=False))
    assert json.loads((plain / "summary.json").read_text())["findings"] == 0
    assert rows(plain, "SELECT status FROM cases") == [("failed",)]
    assert not list((plain / "findings").glob("*.json"))
