"""Point-over-plane heights settled exactly where rounding could decide a verdict.

A containment verdict compares max_f (n_f·p − d'_f) with k·ε. Evaluated in float64 that height
rounds by a few ulps of the coordinates (the products, the subtraction, and the plane's own
rounded coefficients), which is a tenth of ε or more where ε is itself a few ulps (float64
``talk``: 3–12 ulps). An 8-point input of duplicates with 47-ulp jitter measured 2.011 ε out of a
hull's triangle in float64 and is 1.998 ε out of it exactly.

``settle_near`` re-evaluates exactly (in integers: every double is an integer multiple of
2^-1074), the heights within rounding of a threshold:
- a face whose corners are exactly coplanar (every triangle) by its exact plane: the height is
  N·(p − a)/|N| with N the exact cross product of three of its corners, rounded once at the end;
- any other face (a bent polygon, whose plane is a fit) by its given normal taken as exact, with
  d'_f recomputed exactly as the height of its highest corner (``geometry.supporting_offsets``)
  unless the cap held it lower.
The float value stands elsewhere. The work is bounded (``MAX_EXACT`` point-face pairs per call);
past the bound the remaining points keep their float values.
"""
from __future__ import annotations

import math

import numpy as np

from .inputs import Polygons

# How far a float64 height can be off its exact value, in units of (|p|_1 + |d|): 8 units of
# roundoff (2^-53) of the terms summed -- the evaluation rounds 4 times, and the plane's
# coefficients were rounded once each.
ROUNDING = 2.0 ** -50
MAX_EXACT = 20_000


def rounding_band(q: np.ndarray, d_abs: float) -> np.ndarray:
    """The width within which a float64 height of each query point q (rows) over planes with
    |d| ≤ d_abs may differ from its exact value."""
    return ROUNDING * (np.abs(q).sum(axis=1) + d_abs)


def settle_near(points: np.ndarray, polys: Polygons, planes: np.ndarray, query: np.ndarray,
                values: np.ndarray, threshold: float) -> np.ndarray:
    """``values`` (max over ``planes`` of the float heights of the ``query`` rows) with those
    within rounding of ``threshold`` replaced by the exact maximum. ``planes`` (F, 4) are the rows
    (n_f, d'_f) of the faces of ``polys``, in order."""
    if len(values) == 0 or len(planes) == 0 or not np.isfinite(threshold):
        return values
    d_abs = float(np.abs(planes[:, 3]).max())
    band = rounding_band(query, d_abs)
    close = np.flatnonzero(np.abs(values - threshold) <= band)
    if len(close) == 0:
        return values
    out = values.copy()
    fit = _FacePlanesExact(points, polys, planes, _scale(points, planes, query))
    budget = MAX_EXACT
    # nearest the threshold first: where the budget ends, the least certain are settled
    for i in close[np.argsort(np.abs(values[close] - threshold))]:
        h = planes[:, :3] @ query[i] - planes[:, 3]
        cand = np.flatnonzero(h >= threshold - band[i])
        if len(cand) > budget:
            break
        budget -= len(cand)
        rest = np.delete(h, cand)
        top = rest.max() if len(rest) else -np.inf
        q = fit.at(query[i])
        for f in cand:
            top = max(top, fit.height(int(f), q))
        out[i] = top
    return out


# Every double is an integer multiple of 2^-1074, and the doubles of one call of a power 2^-S
# (S from their exponents, ``_scale``): scaled by 2^S they are exact Python ints, whose sums and
# products are exact and, for one call's usual range of exponents, small (far cheaper than
# Fractions, which reduce by a gcd after every operation).
def _scale(*arrays: np.ndarray) -> int:
    """The smallest S ≥ 0 with every value of the arrays an integer multiple of 2^-S."""
    low = min(int((np.frexp(a)[1] - 53).min()) for a in arrays if a.size)
    return max(0, -low)


def _fixed(x: float, scale: int) -> int:
    p, q = float(x).as_integer_ratio()  # q = 2^k, k <= scale by _scale
    return p << (scale - (q.bit_length() - 1))


def _sqrt_ratio(t: int, nn: int, exp: int) -> float:
    """sqrt(t / nn) · 2^exp for ints t ≥ 0, nn > 0, rounded once or twice (relative ~1.5 ulp)."""
    if t == 0:
        return 0.0
    s = t.bit_length() - nn.bit_length()
    s -= s % 2
    r = t / (nn << s) if s >= 0 else (t << -s) / nn
    return math.ldexp(math.sqrt(r), s // 2 + exp)


class _FacePlanesExact:
    """Exact planes of the faces of one call, built on first use, in fixed point (_fixed at
    one scale for the points, the query and the planes' coefficients)."""

    def __init__(self, points: np.ndarray, polys: Polygons, planes: np.ndarray, scale: int):
        self.points, self.polys, self.planes, self.S = points, polys, planes, scale
        self.memo: dict[int, tuple] = {}
        self.fixed: dict[int, tuple[int, int, int]] = {}

    def at(self, x: np.ndarray) -> tuple[int, int, int]:
        return (_fixed(x[0], self.S), _fixed(x[1], self.S), _fixed(x[2], self.S))

    def point(self, v: int) -> tuple[int, int, int]:
        r = self.fixed.get(v)
        if r is None:
            r = self.fixed[v] = self.at(self.points[v])
        return r

    def plane(self, f: int) -> tuple:
        """('exact', A, N, N·N) with N the exact normal of three corners, oriented like the
        given normal, or ('given', n, d'), n at scale 2^S and d' at 2^2S."""
        r = self.memo.get(f)
        if r is not None:
            return r
        ids = self.polys.flat[self.polys.offsets[f]:self.polys.offsets[f + 1]]
        c = [self.point(int(v)) for v in ids]
        n = self.at(self.planes[f, :3])
        i, j = _widest_pair(self.points[ids])
        A = c[0]
        N = _cross(_sub(c[i], A), _sub(c[j], A))
        if any(N) and all(_dot(N, _sub(v, A)) == 0 for v in c):
            if _dot(N, n) < 0:
                N = (-N[0], -N[1], -N[2])
            r = ("exact", A, N, _dot(N, N))
        else:
            d_given = _fixed(self.planes[f, 3], self.S) << self.S
            top = max(_dot(n, v) for v in c)
            # the cap held d' below the highest corner by more than rounding: keep it
            q0 = self.points[ids[0]]
            slack = ROUNDING * (float(np.abs(q0).sum()) + abs(float(self.planes[f, 3])))
            cap_held = (top - d_given) / (1 << 2 * self.S) > slack
            r = ("given", n, d_given if cap_held else top)
        self.memo[f] = r
        return r

    def height(self, f: int, q: tuple[int, int, int]) -> float:
        r = self.plane(f)
        if r[0] == "exact":
            _, A, N, NN = r
            num = _dot(N, _sub(q, A))  # scale 2^3S; |N| at 2^2S
            h = _sqrt_ratio(num * num, NN, -self.S)
            return h if num >= 0 else -h
        _, n, d = r
        return (_dot(n, q) - d) / (1 << 2 * self.S)


def _sub(u, v):
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _widest_pair(corners: np.ndarray) -> tuple[int, int]:
    """Corners i, j whose triangle with corner 0 has the largest float area (a well-shaped triple
    of the polygon; the exact test decides coplanarity anyway). A bounded search on big faces."""
    m = len(corners)
    if m <= 3:
        return 1, min(2, m - 1)
    rel = corners - corners[0]
    best, arg = -1.0, (1, 2)
    for i in range(1, m, max(1, m // 16)):
        cr = np.cross(rel[i], rel[1:])
        a = np.einsum("ij,ij->i", cr, cr)
        k = int(np.argmax(a))
        if a[k] > best:
            best, arg = float(a[k]), (i, k + 1)
    return arg
