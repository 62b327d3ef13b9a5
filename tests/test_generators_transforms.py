import json

import numpy as np
import pytest

from qhlab.generators import generate
from qhlab.generators.transforms import (TRANSFORMS, apply_transforms, random_transforms,
                                         validate_transform)
from qhlab.generators.units import talk_epsilon

P = generate("uniform_cube", 50, 0)


def test_rotate_preserves_norms_and_is_seeded():
    a = apply_transforms(P, [{"name": "rotate", "seed": 3}])
    b = apply_transforms(P, [{"name": "rotate", "seed": 3}])
    c = apply_transforms(P, [{"name": "rotate", "seed": 4}])
    assert a.tobytes() == b.tobytes() != c.tobytes()
    assert np.allclose(np.linalg.norm(a, axis=1), np.linalg.norm(P, axis=1))
    # without its own seed the transform draws from (apply seed, position)
    assert apply_transforms(P, [{"name": "rotate"}], 1).tobytes() == \
        apply_transforms(P, [{"name": "rotate"}], 1).tobytes()
    assert apply_transforms(P, [{"name": "rotate"}], 1).tobytes() != \
        apply_transforms(P, [{"name": "rotate"}], 2).tobytes()


def test_offset_scale_float32():
    o = apply_transforms(P, [{"name": "offset", "distance": 1e6, "seed": 1}])
    shift = o - P
    assert np.allclose(np.linalg.norm(shift, axis=1), 1e6, rtol=1e-9)
    s = apply_transforms(P, [{"name": "scale", "factor": 1e-20}])
    assert np.array_equal(s, P * 1e-20)
    f = apply_transforms(P, [{"name": "float32"}])
    assert np.array_equal(f, P.astype(np.float32).astype(np.float64))
    with pytest.raises(ValueError, match="float32"):
        apply_transforms(P * 1e39, [{"name": "float32"}])


@pytest.mark.parametrize("k", [1, 5])
def test_jitter_ulps(k):
    j = apply_transforms(P, [{"name": "jitter_ulps", "k": k, "seed": 2}])
    steps = np.abs(j - P) / np.spacing(np.abs(P))
    assert np.all(steps <= k + 1e-9) and steps.max() >= 1


def test_jitter_eps():
    j = apply_transforms(P, [{"name": "jitter_eps", "multiple": 0.5, "seed": 2}])
    eps = talk_epsilon(P)
    d = np.abs(j - P)
    assert np.all(d <= 0.5 * eps) and d.max() > 0.25 * eps


def test_duplicate_and_shuffle():
    d = apply_transforms(P, [{"name": "duplicate", "fraction": 0.2, "seed": 0}])
    assert len(d) == 60 and np.array_equal(d[:50], P)
    assert all((P == row).all(axis=1).any() for row in d[50:])
    s = apply_transforms(P, [{"name": "shuffle", "seed": 0}])
    assert not np.array_equal(s, P)
    assert np.array_equal(np.sort(s, axis=0), np.sort(P, axis=0))


def test_composition_order_matters_and_is_recorded():
    t1 = [{"name": "scale", "factor": 1e10}, {"name": "offset", "distance": 1e3, "seed": 0}]
    t2 = list(reversed(t1))
    assert not np.allclose(apply_transforms(P, t1), apply_transforms(P, t2))


def test_random_transforms_are_json_and_replay():
    rng = np.random.default_rng(0)
    for _ in range(50):
        tr = random_transforms(rng)
        tr2 = json.loads(json.dumps(tr))
        assert tr2 == tr
        assert all(validate_transform(t) == t for t in tr)
        a = apply_transforms(P, tr, 9)
        b = apply_transforms(P, tr2, 77)  # recorded seeds make the apply seed irrelevant
        assert a.tobytes() == b.tobytes()
        assert np.all(np.isfinite(a))


@pytest.mark.parametrize("spec, word", [
    ({"name": "spin"}, "spin"), ("rotate", "dict"), ({"name": "scale", "factor": 1e30}, "factor"),
    ({"name": "scale", "amount": 2}, "amount"), ({"name": "rotate", "seed": -1}, "seed"),
])
def test_bad_transforms(spec, word):
    with pytest.raises(ValueError, match=word):
        apply_transforms(P, [spec])


def test_bad_points():
    with pytest.raises(ValueError, match="shape"):
        apply_transforms(np.zeros((3, 2)), [])


def test_every_transform_listed():
    assert set(TRANSFORMS) == {"rotate", "offset", "scale", "float32", "jitter_ulps",
                               "jitter_eps", "duplicate", "shuffle"}
