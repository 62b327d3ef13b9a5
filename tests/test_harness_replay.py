import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from qhlab.harness import corpus
from qhlab.harness.replay import entry_cell, replay

ROOT = Path(__file__).resolve().parent.parent
CHECK = "tests.fixtures.standins:check"


def make_corpus(tmp_path):
    pts = np.random.default_rng(0).uniform(-1, 1, (30, 3))
    pts[3] = [0.97, 0.1, 0.1]
    meta = {"signature": "containment-x", "checker": CHECK, "findings": []}
    bad = corpus.write_entry(tmp_path, pts, {**meta, "impl": "user:tests.fixtures.bad_hulls:drops_far_point"})
    good = corpus.write_entry(tmp_path, pts, {**meta, "signature": "fixed-x",
                                              "impl": "user:tests.fixtures.bad_hulls:good"})
    return bad, good


def test_replay_reports_still_failing_and_fixed(tmp_path):
    bad, good = make_corpus(tmp_path)
    out = {o.path: o for o in replay([tmp_path], jobs=2)}
    assert out[bad].still_failing and out[bad].oracles == ["containment"]
    assert not out[good].still_failing
    # an --impl override replays every entry against another hull
    assert not any(o.still_failing for o in replay([tmp_path], impl="user:tests.fixtures.bad_hulls:good"))


def test_entry_cell_defaults_and_overrides():
    assert entry_cell({"impl": "qhlab", "strategy": "qhull", "precision": "float32"}).key == "qhlab|qhull|float32"
    assert entry_cell({"impl": "qhull"}, impl="qhlab", precision="float32").key == "qhlab|talk|float32"
    assert entry_cell({"impl": "qhlab"}, impl="manifold3d").key == "manifold3d|-|-"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "qhlab.harness.cli", *args], cwd=ROOT,
                          capture_output=True, text=True)


def test_replay_cli_exit_codes(tmp_path):
    bad, good = make_corpus(tmp_path)
    p = cli("replay", str(good))
    assert p.returncode == 0 and "0 still failing, 1 fixed" in p.stdout
    p = cli("replay", str(tmp_path))
    assert p.returncode == 1 and "1 still failing, 1 fixed" in p.stdout
    p = cli("replay", str(tmp_path / "nothing"))
    assert p.returncode == 2 and "no such" in p.stdout


def test_minimize_cli_writes_smaller_case(tmp_path):
    pts = np.random.default_rng(1).uniform(-1, 1, (120, 3))
    pts[50] = [0.99, 0, 0]
    js = corpus.write_entry(tmp_path, pts, {"signature": "s", "checker": CHECK,
                                            "impl": "user:tests.fixtures.bad_hulls:drops_far_point"})
    p = cli("minimize", str(js), "--seconds", "20")
    assert p.returncode == 0, p.stdout + p.stderr
    mins = [e for e in corpus.list_entries(tmp_path) if corpus.load_entry(e)[1].get("minimized_from")]
    assert mins
    mp, meta = corpus.load_entry(mins[0])
    assert len(mp) <= 6 and (mp[:, 0] > 0.8).any() and meta["oracle"] == "containment"
    assert meta["kind"] == "point_outside"  # the defect kept: oracle, severity and kind


def test_pytest_plugin_makes_entries_tests(tmp_path):
    make_corpus(tmp_path)
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        "--qhlab-corpus", str(tmp_path), "--rootdir", str(ROOT),
                        str(ROOT / "tests" / "fixtures" / "__init__.py")],
                       cwd=ROOT, capture_output=True, text=True)
    assert "1 failed, 1 passed" in p.stdout, p.stdout + p.stderr
    assert "still fails under user:tests.fixtures.bad_hulls:drops_far_point" in p.stdout


def test_plugin_module_is_import_light():
    code = ("import sys; import qhlab.harness.pytest_plugin; "
            "bad = [m for m in ('numpy', 'qhlab.harness.campaign', 'rich', 'typer') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


PLANTED = '''
import numpy as np
import pytest
from scipy.spatial import ConvexHull


def hull(points):
    """Leaves the point of largest x out of the hull (a planted containment failure)."""
    rest = np.delete(np.arange(len(points)), int(np.argmax(points[:, 0])))
    return [rest[s] for s in ConvexHull(points[rest]).simplices]
'''


def test_replay_line_is_run_from_the_root_and_finds_a_user_hull_from_elsewhere(tmp_path):
    # a team's hull lives in its own folder, the campaign ran there and wrote elsewhere
    from qhlab.harness.campaign import CampaignConfig, run_campaign
    from qhlab.harness.cells import Cell

    team = tmp_path / "team"
    team.mkdir()
    (team / "planted_hull_x.py").write_text(PLANTED)
    run_campaign(CampaignConfig(out=tmp_path / "run", seed=1, cases=1, jobs=1, shrink=False,
                                report=False, cells=[Cell("user:planted_hull_x:hull")],
                                case_source="tests.fixtures.standins:draw_case", checker=CHECK,
                                sys_path=[str(team)]))
    [js] = (tmp_path / "run" / "corpus").rglob("*.json")
    line = __import__("json").loads(js.read_text())["replay"]
    assert line.startswith(".venv/bin/qhlab replay /")  # outside the checkout: absolute
    cmd = line.replace(".venv/bin/qhlab", f"{sys.executable} -m qhlab.harness.cli", 1)
    p = subprocess.run(cmd, shell=True, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 1, p.stdout + p.stderr
    assert "still failing" in p.stdout and "containment" in p.stdout  # not an import error


def test_replay_paths_are_relative_to_the_checkout_root_not_the_current_folder(tmp_path, monkeypatch):
    root = corpus.repo_root()
    assert root is not None and (root / "pyproject.toml").is_file()
    monkeypatch.chdir(tmp_path)
    assert corpus.replay_command(root / "corpus" / "s" / "a.json") == ".venv/bin/qhlab replay corpus/s/a.json"
    assert corpus.replay_command(tmp_path / "c" / "a.json").endswith(f" {tmp_path.resolve()}/c/a.json")


# --- executors ------------------------------------------------------------------------------------

SEGV_OR_HANG = "user:tests.fixtures.bad_hulls:segfault_or_hang"


def make_isolation_corpus(tmp_path):
    """Entries whose hull segfaults (N = 10), hangs (N = 14) or works (N = 9), and one failing."""
    rng = np.random.default_rng(0)
    paths = {}
    for n, name in ((10, "crash"), (14, "hang"), (9, "fine")):
        paths[name] = corpus.write_entry(tmp_path, rng.uniform(-1, 1, (n, 3)),
                                         {"signature": f"{name}-x", "checker": CHECK, "impl": SEGV_OR_HANG})
    paths["failing"], _ = make_corpus(tmp_path / "more")
    return paths


def outcomes_by_name(paths, **kw):
    got = {o.path: o for o in replay(list(set(p.parent.parent for p in paths.values())), jobs=2,
                                     timeout=2.0, **kw)}
    return {name: got[p] for name, p in paths.items()}


def check_isolated(out):
    assert out["crash"].status == "crash" and out["crash"].errors[0]["kind"] == "SIGSEGV"
    assert out["hang"].status == "hang" and out["hang"].errors[0]["kind"] == "timeout"
    assert not out["fine"].still_failing and out["fine"].status == "ok"
    assert out["failing"].oracles == ["containment"]


def test_replay_isolates_a_crash_and_a_hang_per_entry(tmp_path):
    check_isolated(outcomes_by_name(make_isolation_corpus(tmp_path)))


def test_replay_on_dask_gives_the_local_outcomes(tmp_path):
    pytest.importorskip("distributed")
    check_isolated(outcomes_by_name(make_isolation_corpus(tmp_path), executor="dask"))


def test_replay_and_minimize_executor_options_are_checked(tmp_path):
    bad, _ = make_corpus(tmp_path)
    for cmd in ("replay", "minimize"):
        assert "--executor" in cli(cmd, "--help").stdout and "--scheduler" in cli(cmd, "--help").stdout
        p = cli(cmd, str(bad), "--executor", "spark")
        assert p.returncode == 2 and "expected one of local, dask" in p.stdout, p.stdout + p.stderr
        p = cli(cmd, str(bad), "--scheduler", "tcp://127.0.0.1:1")
        assert p.returncode == 2 and "--scheduler needs --executor dask" in p.stdout
    with pytest.raises(ValueError, match="--jobs must be >= 1"):
        replay([tmp_path], jobs=0)


def test_minimize_on_dask_and_in_parallel_gives_the_local_case():
    pytest.importorskip("distributed")
    from qhlab.harness.cells import Cell
    from qhlab.harness.shrink import minimize_isolated
    from tests.fixtures.standins import two_kinds_case

    pts = two_kinds_case(1, 0).points
    run = lambda **kw: minimize_isolated(pts, Cell("user:tests.fixtures.bad_hulls:no_faces"),
                                         "convexity", kind="coplanar_edge", seconds=120,
                                         checker="tests.fixtures.standins:check_kinds", **kw)
    local, _ = run()
    dask, _ = run(executor="dask", jobs=2)
    assert len(local) == 2 and np.array_equal(local, dask)


def test_still_failing_as_recorded_means_the_same_oracle_and_kind():
    from qhlab.harness.cells import Cell
    from qhlab.harness.replay import ReplayOutcome

    coplanar = {"oracle": "convexity", "severity": "error", "kind": "coplanar_edge",
                "message": "1 coplanar (unmerged) edge(s): centre within ε/2 of the neighbour plane"}
    reflex = {"oracle": "convexity", "severity": "error", "kind": "reflex_corner",
              "message": "1 polygon(s) with a reflex corner"}
    cell = Cell("qhlab", "talk", "float32", None, ())
    sig = "convexity-qhlab-talk-float32-lens"
    same = ReplayOutcome(Path("a.json"), sig, cell, 9, "ok", [coplanar], "coplanar_edge")
    other_kind = ReplayOutcome(Path("a.json"), sig, cell, 9, "ok", [reflex], "coplanar_edge")
    older = ReplayOutcome(Path("a.json"), sig, cell, 9, "ok", [reflex], None)
    assert same.same_defect and same.still_failing
    assert other_kind.still_failing and not other_kind.same_defect
    assert older.same_defect  # an entry with no recorded kind: any kind of its oracle
    public = ReplayOutcome(Path("p.json"), "public-qhull-x", cell, 9, "ok", [reflex], None)
    assert public.same_defect
    fixed = ReplayOutcome(Path("a.json"), sig, cell, 9, "ok", [], "coplanar_edge")
    assert not fixed.still_failing and not fixed.same_defect


def test_an_entry_built_but_not_judged_is_neither_failing_nor_fixed(tmp_path):
    pts = np.random.default_rng(2).uniform(-1, 1, (20, 3))
    js = corpus.write_entry(tmp_path, pts, {"signature": "containment-slow", "findings": [],
                                            "checker": "tests.fixtures.standins:check_slowly",
                                            "impl": "user:tests.fixtures.bad_hulls:good"})
    (o,) = replay([js], timeout=20.0, judge_timeout=0.3)
    assert o.unjudged and not o.still_failing and not o.fixed and o.status == "ok"
    (o,) = replay([js], timeout=0.5, judge_timeout=10.0)  # time enough to judge: fixed
    assert o.fixed and not o.unjudged
    p = cli("replay", str(js), "--judge-timeout", "0.3")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "0 still failing, 0 fixed, 1 not judged" in p.stdout and "not judged" in p.stdout


def test_minimize_shrinks_a_failed_build_with_oracle_self_check(tmp_path):
    """A build that ends "failed" has no oracle finding (its status is the verdict), so minimize
    said "does not fail". With --oracle self_check it judges with the self-check checker (as
    qhlab mutants does), keeps builds that still fail, and writes that checker into the entries,
    so replay judges them the same way. Seed 7 case 1729 (a 378-point capsule, talk/float32)
    still ends "failed" ("repair left a face with fewer than 3 edges"); if a fix makes it ok,
    pick another failing build."""
    from qhlab.generators.cases import draw_case
    from qhlab.harness.mutants import SELF_CHECK_CHECKER
    from qhlab.hull_impl import quickhull

    pts = draw_case(7, 1729).points
    assert quickhull(pts, epsilon="talk", precision="float32").status == "failed"
    src = tmp_path / "case.npy"
    np.save(src, pts)
    cell = ("--impl", "qhlab", "--strategy", "talk", "--precision", "float32")
    p = cli("minimize", str(src), *cell, "--out", str(tmp_path / "c"), "--seconds", "60")
    assert p.returncode == 1 and "--oracle self_check" in p.stdout, p.stdout + p.stderr
    p = cli("minimize", str(src), *cell, "--oracle", "self_check", "--out", str(tmp_path / "c"),
            "--seconds", "60")
    assert p.returncode == 0, p.stdout + p.stderr
    mins = [e for e in corpus.list_entries(tmp_path / "c") if corpus.load_entry(e)[1].get("minimized_from")]
    small, meta = corpus.load_entry(mins[0])
    assert len(small) < len(pts) // 10
    assert meta["checker"] == SELF_CHECK_CHECKER and meta["kind"] == "failed_repair"
    assert quickhull(small, epsilon="talk", precision="float32").status == "failed"
    outcomes = replay([tmp_path / "c"], include_superseded=True)
    assert outcomes and all(o.still_failing for o in outcomes)
