"""Bad input to the oracles is a clear ValueError, never a crash; accepted shapes of faces."""
from __future__ import annotations

import numpy as np
import pytest

from qhlab.oracles import check
from qhlab.oracles.inputs import as_epsilon, as_polygons, talk_epsilon

try:
    from .test_oracles_cases import cube, qhull_polygons, qhull_triangles
except ImportError:
    from test_oracles_cases import cube, qhull_polygons, qhull_triangles

P = cube(0)
F = qhull_polygons(P)


@pytest.mark.parametrize("points, what", [
    (np.zeros((0, 3)), "at least one"), (np.zeros((5, 2)), "shape"), ([[0, 0, np.nan]], "NaN"),
    ([["a", "b", "c"]], "real numbers"), ([[1, 2, 3], [4, 5]], "points"), (np.zeros((2, 3), complex), "complex"),
])
def test_bad_points(points, what):
    with pytest.raises(ValueError, match=what):
        check(points, F, epsilon=1e-6)


@pytest.mark.parametrize("kw, what", [
    (dict(epsilon=-1.0), "epsilon"), (dict(epsilon=float("nan")), "epsilon"), (dict(epsilon="x"), "epsilon"),
    (dict(epsilon=1e-6, convexity="loose"), "convexity"), (dict(epsilon=1e-6, k=0.5), "k"),
    (dict(epsilon=1e-6, status="weird"), "status"), (dict(epsilon=1e-6, oracles=["nope"]), "oracles"),
    (dict(epsilon=1e-6, status="degenerate", dimension=3), "dimension"),
    (dict(epsilon=1e-6, reference="maybe"), "reference"),
])
def test_bad_arguments(kw, what):
    faces = [] if kw.get("status") == "degenerate" else F
    with pytest.raises(ValueError, match=what):
        check(P, faces, **kw)


@pytest.mark.parametrize("faces, what", [
    ([[0.5, 1, 2]], "integers"), ([np.zeros((2, 2), int)], "1-D"), (None, "faces"), (5, "faces"),
])
def test_bad_faces(faces, what):
    with pytest.raises(ValueError, match=what):
        check(P, faces, epsilon=1e-6)


def test_faces_as_array_lists_and_floats_agree():
    tris = qhull_triangles(P)
    arr = np.array(tris)
    as_list = [list(map(int, t)) for t in tris]
    as_float = [np.asarray(t, float) for t in tris]
    for faces in (arr, as_list, as_float):
        assert check(P, faces, epsilon=None, convexity="weak") == []
    a, b = as_polygons(arr), as_polygons(as_list)
    assert (a.flat == b.flat).all() and (a.offsets == b.offsets).all()


def test_epsilon_floor_and_default():
    assert as_epsilon(None, P)[1] == talk_epsilon(P)
    assert as_epsilon(0.0, P) == (0.0, talk_epsilon(P))
    assert as_epsilon(1.0, P) == (1.0, 1.0)
    # the exact strategy's 0 is judged at the floor, so a correct hull is quiet
    assert check(P, F, epsilon=0.0) == []


def test_any_memory_order_and_dtype():
    p32 = np.asfortranarray(P.astype(np.float32))
    assert check(p32, F, epsilon=None) == []
    assert check(P.astype(int), F, epsilon=None) == []
