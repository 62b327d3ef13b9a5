import json

import numpy as np
import pytest

from qhlab.generators import get_family
from qhlab.generators.cases import LARGE_N, Case, draw_case, draw_cases, draw_large_case, make_points


def test_draw_case_is_pure_and_replays():
    for i in range(150):
        a = draw_case(7, i)
        b = draw_case(7, i)
        assert a.recipe() == b.recipe() and a.points.tobytes() == b.points.tobytes()
        r = json.loads(json.dumps(a.recipe()))
        again = make_points(r["generator"], r["n"], r["params"], r["transforms"], r["case_seed"])
        assert again.tobytes() == a.points.tobytes()
        assert a.points.dtype == np.float64 and a.points.shape[1] == 3
        assert np.all(np.isfinite(a.points))
        lo, hi = get_family(a.generator).n_range
        assert lo <= a.n <= hi


def test_cases_vary_with_seed_and_index():
    gens = {draw_case(1, i).generator for i in range(200)}
    assert len(gens) >= 15
    assert draw_case(1, 0).points.tobytes() != draw_case(2, 0).points.tobytes()
    assert any(draw_case(1, i).transforms for i in range(20))


def test_family_filter_and_no_transforms():
    cs = draw_cases(3, 10, 30, families=["cylinder", "prism"], transforms=False)
    assert len(cs) == 30 and {c.generator for c in cs} <= {"cylinder", "prism"}
    assert all(c.transforms == [] for c in cs)
    assert [c.recipe() for c in cs[5:]] == [c.recipe() for c in draw_cases(3, 15, 25, ["cylinder", "prism"], False)]


@pytest.mark.parametrize("kwargs, word", [
    ({"seed": -1, "index": 0}, "seed"), ({"seed": 0, "index": 1.5}, "index"),
    ({"seed": 0, "index": 0, "families": ["nope"]}, "nope"),
    ({"seed": 0, "index": 0, "families": []}, "families"),
    ({"seed": 0, "index": 0, "families": "cylinder"}, "families"),
])
def test_bad_arguments(kwargs, word):
    with pytest.raises(ValueError, match=word):
        draw_case(**kwargs)


def test_make_points_validates():
    with pytest.raises(ValueError, match="segments"):
        make_points("cylinder", 10, {"segments": 1}, [], 0)
    assert isinstance(draw_case(0, 0), Case)


def test_large_cases_scale_n_and_replay():
    """draw_large_case: the recipe of draw_case with n in LARGE_N, rebuilt by make_points (what
    corpus replay calls), pure in (seed, index)."""
    for i in range(12):
        small, big = draw_case(7, i), draw_large_case(7, i)
        assert (big.generator, big.params, big.case_seed) == (small.generator, small.params, small.case_seed)
        assert LARGE_N[0] <= big.n <= LARGE_N[1]
        r = big.recipe()
        assert make_points(r["generator"], r["n"], r["params"], r["transforms"], r["case_seed"]).tobytes() \
            == big.points.tobytes() == draw_large_case(7, i).points.tobytes()
    with pytest.raises(ValueError):
        draw_large_case(-1, 0)
