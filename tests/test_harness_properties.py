"""Property tests: seed-addressed cases from the generators, hulled by ours, judged by the oracles.

Hypothesis picks (seed, index); ``draw_case`` turns them into a degenerate point cloud. Guarded:
skipped until generators, hull and oracles are all importable.
"""
import pytest
from hypothesis import given, strategies as st

cases = pytest.importorskip("qhlab.generators.cases")
hull_impl = pytest.importorskip("qhlab.hull_impl")
oracles = pytest.importorskip("qhlab.oracles")
if not hasattr(hull_impl, "quickhull") or not hasattr(oracles, "check"):
    pytest.skip("hull or oracles not built yet", allow_module_level=True)


@given(seed=st.integers(0, 2**31 - 1), index=st.integers(0, 10**6),
       precision=st.sampled_from(["float32", "float64"]))
def test_drawn_cases_pass_every_oracle_under_talk(seed, index, precision):
    case = cases.draw_case(seed, index)
    h = hull_impl.quickhull(case.points, epsilon="talk", precision=precision)
    if h.status == "failed":
        pytest.fail(f"{case.generator} {case.params}: hull failed: {h.message}")
    found = oracles.check(case.points, h.faces, epsilon=h.epsilon, hull=h, convexity="strict",
                          status=h.status, dimension=h.dimension)
    errors = [f for f in found if getattr(f, "severity", "error") == "error"]
    assert not errors, f"{case.generator} {case.params}: " + "; ".join(
        f"{f.oracle}: {f.message}" for f in errors)


@given(st.data())
def test_worker_run_task_matches_direct_check(data):
    """The harness worker judges a case exactly like a direct call of the oracles."""
    from qhlab.harness.cells import Cell
    from qhlab.harness.worker import run_task

    case = cases.draw_case(data.draw(st.integers(0, 1000)), data.draw(st.integers(0, 1000)))
    r = run_task({"points": case.points, "cell": Cell().to_dict()})
    h = hull_impl.quickhull(case.points, epsilon="talk", precision="float32")
    direct = oracles.check(case.points, h.faces, epsilon=h.epsilon, hull=h, convexity="strict",
                           status=h.status, dimension=h.dimension)
    assert sorted(f["oracle"] for f in r["findings"]) == sorted(f.oracle for f in direct)
    assert r["status"] == h.status
