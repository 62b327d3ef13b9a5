import numpy as np
import pytest
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st

from qhlab.generators import generate, list_families
from qhlab.generators.cases import make_points
from qhlab.generators.strategies import any_case, param_strategy, points_for, strategy_for

FAST = settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))


def _valid(case):
    p = case.points
    assert isinstance(p, np.ndarray) and p.dtype == np.float64
    assert p.ndim == 2 and p.shape[1] == 3 and p.shape[0] >= 1
    assert np.all(np.isfinite(p))
    again = make_points(case.generator, case.n, case.params, case.transforms, case.case_seed)
    assert again.tobytes() == p.tobytes()


@pytest.mark.parametrize("name", [f.name for f in list_families()])
def test_each_family_strategy_gives_valid_arrays(name):
    @settings(max_examples=8, deadline=None, suppress_health_check=list(HealthCheck))
    @given(strategy_for(name))
    def check(case):
        assert case.generator == name
        _valid(case)

    check()


@FAST
@given(any_case())
def test_any_case_with_transforms_is_valid(case):
    _valid(case)


@FAST
@given(points_for("triangle_fan"))
def test_points_for_gives_arrays(p):
    assert p.ndim == 2 and p.shape[1] == 3


def test_shrinks_to_smallest_n_and_defaults():
    fam = {f.name: f for f in list_families()}["cylinder"]
    c = find(strategy_for("cylinder"), lambda c: c.params["caps"],
             settings=settings(max_examples=500, database=None))
    assert c.n == fam.n_range[0] and c.case_seed == 0
    others = {k: v for k, v in c.params.items() if k != "caps"}
    assert others == {k: p.default for k, p in fam.params.items() if k != "caps"}
    assert c.points.tobytes() == generate("cylinder", c.n, 0, **c.params).tobytes()
    first = find(any_case(), lambda c: True, settings=settings(database=None))
    assert first.generator == list_families()[0].name and first.transforms == []


def test_log_param_shrinks_to_a_round_power_of_ten():
    p = {f.name: f for f in list_families()}["uniform_cube"].params["size"]
    v = find(param_strategy(p), lambda v: v != p.default, settings=settings(database=None))
    assert p.lo <= v <= p.hi and np.log10(v) == pytest.approx(round(np.log10(v)))


def test_unknown_family():
    with pytest.raises(ValueError, match="nope"):
        strategy_for("nope")
    with pytest.raises(ValueError, match="nope"):
        any_case(["nope"])


@FAST
@given(st.data())
def test_fan_bound_holds_for_any_drawn_params(data):
    """Property: whatever parameters the strategies draw, planar points stay within k·ε."""
    from qhlab.generators.families import fans
    from qhlab.generators.registry import get_family
    from qhlab.generators.units import DBL_EPSILON

    fam = get_family("triangle_fan")
    params = {pn: data.draw(param_strategy(p), label=pn) for pn, p in fam.params.items()}
    n = data.draw(st.integers(*fam.n_range), label="n")
    s = fans.triangle_fan_shape(n, data.draw(st.integers(0, 2**31 - 2)), **params)
    dist = np.abs(s.points[s.planar] @ s.normal - s.d)
    assert np.all(dist <= params["perturb_eps"] * s.epsilon + 16 * DBL_EPSILON * np.abs(s.points).max())
