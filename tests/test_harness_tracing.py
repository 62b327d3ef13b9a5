"""harness/tracing.py and ``qhlab show ENTRY --trace``: where a build of our hull first broke."""
import subprocess
import sys
from pathlib import Path

import numpy as np

from qhlab.harness import corpus
from qhlab.harness.tracing import summarize, trace_build
from qhlab.hull_impl import quickhull

ROOT = Path(__file__).resolve().parent.parent


def cli(*args):
    return subprocess.run([sys.executable, "-m", "qhlab.harness.cli", *args], capture_output=True,
                          text=True, cwd=ROOT)


def test_summarize_finds_the_first_invalid_record():
    rec = lambda k, ok: {"iteration": k, "eye": k, "horizon": [1, 2, 3], "new_faces": 3,
                         "merges": 0, "repairs": 0, "valid": ok, "message": "" if ok else f"bad {k}"}
    s = summarize([rec(0, True), rec(1, False), rec(2, True), rec(3, False)], "ok", "")
    assert (s["iterations"], s["invalid"]) == (4, 2)
    assert s["first_invalid"]["iteration"] == 1 and s["last"]["iteration"] == 3
    assert summarize(None, "hang", "x") == {"status": "hang", "message": "x", "iterations": 0,
                                            "invalid": 0, "first_invalid": None, "last": None}


def test_trace_build_matches_the_plain_build_and_says_where_it_broke():
    """A real failing build (standins.failing_build_case: fuzz seed 7, case 1729): the traced
    rebuild in its child process ends with the plain build's status and message, and names the
    first iteration that left the hull invalid, at or before the one that failed."""
    from tests.fixtures.standins import failing_build_case

    pts = failing_build_case(1, 0).points
    plain = quickhull(pts, epsilon="talk", precision="float32")
    r = trace_build(pts, "talk", "float32")
    assert (r["status"], r["message"]) == (plain.status, plain.message) and r["status"] == "failed"
    assert r["invalid"] >= 1 and r["first_invalid"]["message"]
    assert r["first_invalid"]["iteration"] <= r["last"]["iteration"]
    assert r["iterations"] > 0


def test_trace_build_reports_bad_input_as_the_hulls_error():
    p = np.zeros((5, 3))
    p[2, 1] = np.nan
    r = trace_build(p)
    assert r["status"] == "error" and "ValueError" in r["message"] and "NaN" in r["message"]


def test_trace_build_reports_a_hang_instead_of_waiting():
    r = trace_build(np.random.default_rng(0).normal(size=(200_000, 3)), timeout=0.01)
    assert r["status"] == "hang" and "within" in r["message"]


def test_show_trace_on_an_entry(tmp_path):
    from tests.fixtures.standins import failing_build_case

    pts = failing_build_case(1, 0).points
    js = corpus.write_entry(tmp_path / "c", pts, {"signature": "self_check-x", "impl": "qhlab",
                                                  "strategy": "talk", "precision": "float32",
                                                  "findings": [], "oracle": "self_check"})
    p = cli("show", str(js), "--trace")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "first invalid" in p.stdout and "left the hull invalid" in p.stdout
    peer = corpus.write_entry(tmp_path / "d", pts, {"signature": "convexity-qhull", "impl": "qhull",
                                                    "strategy": "-", "precision": "-",
                                                    "findings": [], "oracle": "convexity"})
    p = cli("show", str(peer), "--trace")
    assert p.returncode == 2 and "only our hull" in p.stdout
