"""Property tests: seed-addressed cases from the generators, hulled by ours, judged by the oracles.

Hypothesis picks (seed, index, precision); ``draw_case`` turns them into a degenerate point
cloud. Each hull runs in an isolated worker (a hull that segfaults or hangs fails the example
instead of killing or stalling the suite). Guarded: skipped until generators, hull and oracles
are all importable.
"""
import pytest
from hypothesis import assume, given, strategies as st

cases = pytest.importorskip("qhlab.generators.cases")
hull_impl = pytest.importorskip("qhlab.hull_impl")
oracles = pytest.importorskip("qhlab.oracles")
if not hasattr(hull_impl, "quickhull") or not hasattr(oracles, "check"):
    pytest.skip("hull or oracles not built yet", allow_module_level=True)

from qhlab.harness.cells import Cell  # noqa: E402
from qhlab.harness.pool import WorkerPool  # noqa: E402

TIMEOUT = 20.0


@pytest.fixture(scope="module")
def pool():
    with WorkerPool(1, timeout=TIMEOUT) as p:
        yield p


def isolated(pool, points, cell):
    pool.submit(0, {"points": points, "cell": cell.to_dict()})
    while True:
        got = pool.poll(0.5)
        if got:
            return got[0][1]


STRUCTURAL = {"integrity", "polygon", "euler", "vertex_degree", "orientation",
              "crash", "hang", "error"}


def errors_of(r, oracles=None):
    return [f for f in r["findings"] if f["severity"] == "error"
            and (oracles is None or f["oracle"] in oracles)]


def describe(case, seed, index, errors):
    return (f"draw_case({seed}, {index}) {case.generator} {case.params}: "
            + "; ".join(f"{f['oracle']}: {f['message']}" for f in errors))


@given(seed=st.integers(0, 2**31 - 1), index=st.integers(0, 10**6),
       precision=st.sampled_from(["float32", "float64"]))
def test_fat_plane_hulls_are_always_well_formed(pool, seed, index, precision):
    """Under ``talk`` the hull may be off by a tolerance (the campaigns measure that), but it
    never crashes, hangs or raises, and what it returns is a closed, consistently oriented
    polyhedron of convex polygons."""
    case = cases.draw_case(seed, index)
    r = isolated(pool, case.points, Cell("qhlab", "talk", precision))
    errors = errors_of(r, STRUCTURAL)
    assert not errors, describe(case, seed, index, errors) + f" ({precision})"


@given(seed=st.integers(0, 2**31 - 1), index=st.integers(0, 10**6))
def test_exact_strategy_passes_every_oracle(pool, seed, index):
    """With exact predicates (no fat planes) every oracle must pass, geometric ones included."""
    case = cases.draw_case(seed, index)
    r = isolated(pool, case.points, Cell("qhlab", "exact", "float64"))
    errors = errors_of(r)
    assert not errors, describe(case, seed, index, errors)


@given(seed=st.integers(0, 1000), index=st.integers(0, 1000))
def test_worker_judges_like_a_direct_check(pool, seed, index):
    """The harness worker reports exactly the oracles a direct ``check`` call reports."""
    case = cases.draw_case(seed, index)
    r = isolated(pool, case.points, Cell("qhlab", "exact", "float64"))
    assume(r["status"] not in ("crash", "hang"))  # the test above reports those
    h = hull_impl.quickhull(case.points, epsilon="exact", precision="float64")
    direct = oracles.check(case.points, h.faces, epsilon=h.epsilon, hull=h, convexity="strict",
                           status=h.status, dimension=h.dimension)
    assert sorted(f["oracle"] for f in r["findings"]) == sorted(f.oracle for f in direct)
    assert r["status"] == h.status
