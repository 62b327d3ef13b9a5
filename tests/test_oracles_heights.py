"""Heights within float64 rounding of the containment threshold, settled exactly
(oracles/heights.py): a point 1.998ε above a triangle's exact plane that float64 measures 2.011ε
out is contained, and one ulp farther out it is not."""
from __future__ import annotations

from fractions import Fraction

import numpy as np

from qhlab.oracles import check
from qhlab.oracles.heights import rounding_band, settle_near
from qhlab.oracles.inputs import as_polygons

# Eight duplicates with 47-ulp jitter (campaign seed 9, case 6407, talk/float64) and our hull of
# them. Point 1 is the only one near a face: 1.998ε above triangle [0, 5, 2].
POINTS = np.array([
    [-3.3174288470427095e-16, 9.97240230194885e-16, 1.6583869237140178e-15],
    [2.893317704517813e-15, -8.232493520167234e-17, -1.1413734002120559e-15],
    [-1.352971372889725e-15, -4.367308614847607e-16, 1.2658845996984738e-15],
    [2.210492724120824e-15, -1.4829096946466587e-15, 1.5506869983339152e-15],
    [-3.3174288470426903e-16, 9.972402301948794e-16, 1.6583869237140077e-15],
    [2.8933177045178366e-15, -8.232493520167154e-17, -1.141373400212059e-15],
    [-1.352971372889716e-15, -4.3673086148476155e-16, 1.2658845996984756e-15],
    [2.2104927241208315e-15, -1.4829096946466687e-15, 1.5506869983339028e-15]])
FACES = [[2, 5, 7], [2, 3, 0], [3, 7, 5, 0], [0, 5, 2], [3, 2, 7]]
EPS = 4.0198606595954906e-30
TRI = [0, 5, 2]


def exact_height(p: np.ndarray, tri, q) -> float:
    a, b, c = ([Fraction(float(x)) for x in p[v]] for v in tri)
    q = [Fraction(float(x)) for x in q]
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    num = sum(n[k] * (q[k] - a[k]) for k in range(3))
    return float(num) / float(np.sqrt(float(sum(x * x for x in n))))


def float_height(p: np.ndarray, tri, q) -> float:
    a, b, c = p[tri]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    return float(n @ q - n @ a)


def containment(p):
    return [f for f in check(p, FACES, epsilon=EPS, oracles=["containment", "lost_vertex"])
            if f.severity == "error"]


def test_fixture_is_where_float64_rounding_decides():
    ex = exact_height(POINTS, TRI, POINTS[1]) / EPS
    assert 1.99 < ex < 2.0
    # the plain evaluation is off by more than the distance to the threshold
    assert abs(float_height(POINTS, TRI, POINTS[1]) / EPS - ex) > 2.0 - ex


def test_point_just_inside_2eps_exactly_is_contained():
    assert containment(POINTS) == []


def test_point_one_ulp_farther_out_fires():
    p = POINTS.copy()
    a, b, c = p[TRI]
    n = np.cross(b - a, c - a)
    k = int(np.argmax(np.abs(n)))
    p[1, k] = np.nextafter(p[1, k], np.sign(n[k]) * np.inf)
    ex = exact_height(p, TRI, p[1]) / EPS
    assert ex > 2.0
    got = containment(p)
    assert {f.oracle for f in got} == {"containment", "lost_vertex"}
    assert all(f.elements == [1] for f in got)
    assert abs(got[0].measure - ex) < 1e-6


def test_settle_near_leaves_values_away_from_the_threshold():
    a, b, c = POINTS[TRI]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    planes = np.array([[*n, n @ a]])
    sub = as_polygons([TRI])
    q = POINTS[[1, 3]]
    vals = q @ n - n @ a
    # threshold far from both values: nothing changes, not even by rounding
    out = settle_near(POINTS, sub, planes, q, vals, 100 * EPS)
    assert np.array_equal(out, vals)
    # at 2 eps: point 1 (within the band) is settled to its exact height, point 3 is left
    band = rounding_band(q, abs(planes[0, 3]))
    assert abs(vals[0] - 2 * EPS) <= band[0] and abs(vals[1] - 2 * EPS) > band[1]
    out = settle_near(POINTS, sub, planes, q, vals, 2 * EPS)
    assert out[0] == exact_height(POINTS, TRI, POINTS[1]) and out[1] == vals[1]
