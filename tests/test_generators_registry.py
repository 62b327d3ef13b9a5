import numpy as np
import pytest

from qhlab.generators import REGISTRY, Param, generate, list_families
from qhlab.generators.registry import register

CARD_FAMILIES = {"cylinder": {"segments", "caps", "tilt", "offset", "radius_ratio"},
                 "triangle_fan": {"perturb_eps"}, "polygon_ring": {"perturb_eps", "rings"},
                 "troublesome_hull": {"delta_eps"}, "clustered": {"radius_eps", "polytope"}}


def test_at_least_twenty_documented_families():
    fams = list_families()
    assert len(fams) >= 20
    for f in fams:
        assert f.description and f.degeneracy, f.name
        assert 1 <= f.n_range[0] <= f.n_range[1] <= 2000, f.name
        for pn, p in f.params.items():
            assert p.doc, (f.name, pn)
            p.validate(pn, p.default)  # defaults are in range


def test_card_families_have_their_knobs():
    for name, knobs in CARD_FAMILIES.items():
        assert knobs <= set(REGISTRY[name].params), name


def test_unknown_family():
    with pytest.raises(ValueError, match="nope"):
        generate("nope", 10, 0)


@pytest.mark.parametrize("kwargs, word", [
    ({"segments": 2}, "segments"),          # below range
    ({"segments": 3.5}, "segments"),        # not an integer
    ({"caps": 1}, "caps"),                  # not a bool
    ({"radius": -1.0}, "radius"),           # log param must be > lo
    ({"radius": float("nan")}, "radius"),
    ({"radius": "big"}, "radius"),
    ({"wobble": 1}, "wobble"),              # unknown
])
def test_bad_params_name_the_parameter(kwargs, word):
    with pytest.raises(ValueError, match=word):
        generate("cylinder", 40, 0, **kwargs)


def test_bad_choice_and_n_and_seed():
    with pytest.raises(ValueError, match="polytope"):
        generate("clustered", 40, 0, polytope="dodecahedron")
    with pytest.raises(ValueError, match="n "):
        generate("uniform_cube", 0, 0)
    with pytest.raises(ValueError, match="n must"):
        generate("uniform_cube", 5.0, 0)
    with pytest.raises(ValueError, match="seed"):
        generate("uniform_cube", 5, -1)
    with pytest.raises(ValueError, match="n = "):
        generate("uniform_cube", 10**9, 0)


def test_param_definition_errors():
    with pytest.raises(ValueError):
        Param(0, 1, "complex", 0, "x")
    with pytest.raises(ValueError):
        Param(None, None, "choice", "c", "x", ("a", "b"))
    with pytest.raises(ValueError, match="twice"):
        register("uniform_cube", description="d", degeneracy="d")(lambda n, seed: np.zeros((n, 3)))


def test_generate_fills_defaults_and_returns_contiguous_float64():
    p = generate("prism", 30, 3)
    assert p.dtype == np.float64 and p.flags.c_contiguous and p.shape == (30, 3)
    assert np.array_equal(p, generate("prism", 30, 3, k=6, radius=1.0, height=1.0, twist=0.0))


def test_describe_families_is_json():
    import json

    from qhlab.generators import describe_families

    d = json.loads(json.dumps(describe_families()))
    assert len(d) == len(list_families())
    cyl = next(x for x in d if x["name"] == "cylinder")
    assert cyl["params"]["segments"]["kind"] == "int" and cyl["degeneracy"]
