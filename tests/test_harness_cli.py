import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def cli(*args):
    return subprocess.run([sys.executable, "-m", "qhlab.harness.cli", *args], cwd=ROOT,
                          capture_output=True, text=True, env={"COLUMNS": "200", "PATH": "/usr/bin:/bin"})


def test_help_explains_every_command_and_fuzz_option():
    top = cli("--help").stdout
    for c in ("fuzz", "replay", "minimize", "show", "list"):
        assert c in top
    fz = cli("fuzz", "--help").stdout
    for opt in ("--seconds", "--jobs", "--seed", "--out", "--impl", "--generator", "--strategy",
                "--precision", "--cases", "--timeout", "--shrink-seconds"):
        assert opt in fz
    assert "resumes" in fz and "hang" in fz


def test_list_strategies_and_impls():
    s = cli("list", "strategies").stdout
    assert "talk" in s and "exact" in s and "float32" in s
    assert "user:MODULE:FUNCTION" in cli("list", "impls").stdout
    bad = cli("list", "colours")
    assert bad.returncode == 2 and "unknown list" in bad.stdout


def test_fuzz_bad_arguments_are_clear(tmp_path):
    p = cli("fuzz", "--out", str(tmp_path / "r"), "--jobs", "0", "--impl", "user:tests.fixtures.bad_hulls:good",
            "--case-source", "tests.fixtures.standins:draw_case", "--checker", "tests.fixtures.standins:check")
    assert p.returncode == 2 and "--jobs must be >= 1" in p.stdout
    p = cli("fuzz", "--out", str(tmp_path / "r"), "--impl", "user:nomodule")
    assert p.returncode == 2 and "user:MODULE:FUNCTION" in p.stdout


def test_fuzz_then_show(tmp_path):
    out = tmp_path / "r"
    p = cli("fuzz", "--out", str(out), "--cases", "6", "--seconds", "30", "--seed", "2",
            "--impl", "user:tests.fixtures.bad_hulls:good", "--no-report",
            "--case-source", "tests.fixtures.standins:draw_case", "--checker", "tests.fixtures.standins:check")
    assert p.returncode == 0, p.stdout + p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["cases"] == 6 and s["findings"] == 0 and s["impl"] == "user:tests.fixtures.bad_hulls:good"
    assert "6 cases" in cli("show", str(out)).stdout


def test_every_command_with_timeout_has_judge_timeout():
    for cmd in ("fuzz", "mutants", "compare", "leaderboard", "replay", "minimize"):
        h = cli(cmd, "--help").stdout
        assert "--timeout" in h and "--judge-timeout" in h, cmd


def test_every_campaign_command_has_self_check():
    for cmd in ("fuzz", "mutants", "compare", "leaderboard"):
        h = cli(cmd, "--help").stdout
        assert "--self-check" in h and "--no-self-check" in h, cmd


def test_fuzz_no_self_check_reaches_the_campaign(tmp_path):
    """--no-self-check keeps plain ``check``: the run's identity names it (a rerun with the
    other setting is not a resume of this one)."""
    import json

    common = ("--cases", "1", "--seconds", "30", "--jobs", "1", "--no-report", "--no-shrink",
              "--generator", "cube_surface")
    assert cli("fuzz", *common, "--out", str(tmp_path / "a")).returncode == 0
    assert cli("fuzz", *common, "--no-self-check", "--out", str(tmp_path / "b")).returncode == 0
    ident = {k: json.loads((tmp_path / k / "campaign.json").read_text()) for k in ("a", "b")}
    assert ident["a"]["checker"] == "qhlab.harness.mutants:check_self_check"
    assert ident["b"]["checker"] == "qhlab.oracles:check"


def test_fuzz_judge_timeout_reaches_the_workers(tmp_path):
    out = tmp_path / "r"
    common = ("--cases", "2", "--seconds", "30", "--jobs", "1", "--no-report",
              "--impl", "user:tests.fixtures.bad_hulls:good",
              "--case-source", "tests.fixtures.standins:draw_case")
    p = cli("fuzz", "--out", str(out), *common, "--checker", "tests.fixtures.standins:check",
            "--judge-timeout", "0")
    assert p.returncode == 2 and "--judge-timeout must be > 0" in p.stdout
    # the checker sleeps 1.5 s: past --judge-timeout, within --timeout (which bounds the build)
    p = cli("fuzz", "--out", str(out), *common, "--checker", "tests.fixtures.standins:check_slowly",
            "--timeout", "20", "--judge-timeout", "0.3")
    assert p.returncode == 0, p.stdout + p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["findings"] == 0 and s["unjudged"] == 2 and s["warnings_by_oracle"] == {"hang": 2}
    assert "2 not judged" in cli("show", str(out)).stdout
