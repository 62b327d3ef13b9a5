import json

import pytest

from qhlab.harness.campaign import CampaignConfig
from qhlab.harness.cells import Cell
from qhlab.harness.compare import build_compare, run_compare, wilson


def test_wilson_interval_brackets_rate():
    w = wilson(3, 10)
    assert w["rate"] == 0.3 and 0.1 < w["lo"] < 0.3 < w["hi"] < 0.61
    z = wilson(0, 50)
    assert z["lo"] == 0.0 and 0 < z["hi"] < 0.08
    assert wilson(0, 0) is None


def test_compare_runs_identical_cases_per_cell(tmp_path):
    # two peer "strategies" stand in for ours until the hull lands: a good and a planted-bad hull
    cells = [Cell("user:tests.fixtures.bad_hulls:good"),
             Cell("user:tests.fixtures.bad_hulls:drops_far_point")]
    # a budget in cases, not seconds: under load a 2 s budget drew too few cases to compare
    cfg = CampaignConfig(out=tmp_path / "cmp", seed=4, seconds=120, cases=12, jobs=2, cells=cells,
                         shrink=False, report=False, case_source="tests.fixtures.standins:draw_case",
                         checker="tests.fixtures.standins:check")
    res, data = run_compare(cfg)
    on_disk = json.loads((tmp_path / "cmp" / "compare.json").read_text())
    assert on_disk["strategies"].keys() == data["strategies"].keys()
    assert set(data["strategies"]) == {c.impl for c in cells}  # labels: the part that varies
    db, dbb = (data["strategies"][c.impl] for c in cells)
    assert build_compare(tmp_path / "cmp", cells[:1])["strategies"][cells[0].impl]["cases"] == db["cases"]
    assert db["cases"] == dbb["cases"] == res.cases == 12  # identical case counts per cell
    assert db["failed_cases"] == 0 and dbb["failed_cases"] > 0
    assert dbb["failures"]["containment"] == dbb["failed_cases"]
    assert dbb["rates"]["any"]["lo"] <= dbb["failed_cases"] / dbb["cases"] <= dbb["rates"]["any"]["hi"]
    assert db["seconds_per_case"] > 0 and db["seconds_per_point"] > 0


def _ours():
    try:
        from qhlab.hull_impl import quickhull  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.skipif(not _ours(), reason="hull_impl not built yet")
def test_compare_our_strategies_on_real_cases(tmp_path):
    cfg = CampaignConfig(out=tmp_path / "cmp", seed=1, seconds=0, cases=4, jobs=2,
                         cells=[Cell("qhlab", "talk", "float32"), Cell("qhlab", "exact", "float64")],
                         shrink=False, report=False)
    res, data = run_compare(cfg)
    assert set(data["strategies"]) == {"talk/float32", "exact/float64"}
    assert {c["cases"] for c in data["strategies"].values()} == {4}
    assert any(c["quality"] for c in data["strategies"].values())


@pytest.mark.skipif(not _ours(), reason="hull_impl not built yet")
def test_compare_cli_writes_compare_json(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "c"
    p = subprocess.run([sys.executable, "-m", "qhlab.harness.cli", "compare", "--cases", "3",
                        "--seconds", "0", "--strategy", "talk", "--strategy", "qhull",
                        "--no-shrink", "--no-report", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    data = json.loads((out / "compare.json").read_text())
    assert set(data["strategies"]) == {"talk", "qhull"} and data["cases"] == 3
    assert "talk" in p.stdout and "rate [95% CI]" in p.stdout
