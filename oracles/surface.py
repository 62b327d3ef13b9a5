"""Distance of points to the output *surface* (not to its face planes), for the containment
oracles' second stage.

max_f (n_f·p − d_f) is the distance outside a polytope only when the polytope is convex. A
triangulated fat hull (Qhull's ``Qt`` output splits a merged, slightly bent facet into triangles,
some of them slivers) is convex only within ε, and a sliver's plane, extended across the whole
hull, is tilted enough to put points that are well inside the surface many ε "outside" it. So a
point the plane test flags is judged again against the surface itself:

- d_s(p) = min over faces of the Euclidean distance from p to the polygon (fan triangles);
- inside(p) by the winding number (sum of signed solid angles of the fan triangles, van Oosterom
  and Strackee, IEEE Trans. Biomed. Eng. 30(2), 1983), only for closed surfaces;
- refined out(p) = 0 when p is inside and farther than ``tol`` from the surface, else
  min(plane value, d_s(p)).

Invariants: for a convex output every refined value equals the plane value whenever that exceeds
``tol`` (outside a convex polytope the Euclidean distance is ≥ the largest plane distance, and the
winding number says outside), so convex hulls are judged exactly as before; a point farther than
``tol`` from the surface has a winding number well away from the 2π threshold, so the inside test
is well conditioned where it is used. float64 throughout; errors are a few ulps of max|coord|.
"""
from __future__ import annotations

import numpy as np

from .inputs import Polygons

CHUNK = 1 << 18  # query × triangle pairs per block
#: At most this many query × triangle pairs are refined per call; flagged points beyond it keep
#: their plane value (the stricter judgement), so a badly broken hull stays quick to judge.
BUDGET = 20_000_000


def fan_triangles(polys: Polygons) -> np.ndarray:
    """(T, 3) corner indices: each polygon as the fan from its first corner."""
    starts = polys.offsets[:-1]
    sizes = polys.sizes
    reps = np.maximum(sizes - 2, 0)
    f = np.repeat(np.arange(polys.n_faces), reps)
    j = np.arange(reps.sum()) - np.repeat(np.cumsum(reps) - reps, reps) + 1
    a = polys.flat[starts[f]]
    b = polys.flat[starts[f] + j]
    c = polys.flat[starts[f] + j + 1]
    return np.column_stack([a, b, c])


def is_closed(polys: Polygons, n_points: int) -> bool:
    """Every directed edge has exactly one reverse (a closed, consistently oriented surface)."""
    twin, single = polys.pairs(n_points)
    return bool(len(twin)) and bool((twin >= 0).all() and single.all())


def _segment_distance(p, a, b):
    ab = b - a
    t = np.einsum("qtk,qtk->qt", p - a, ab) / np.maximum(np.einsum("qtk,qtk->qt", ab, ab), np.finfo(float).tiny)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def _block(q, A, B, C):
    """Distances (Q, T) to triangles and solid angles (Q, T) for one block."""
    p = q[:, None, :]
    a, b, c = A[None], B[None], C[None]
    n = np.cross(B - A, C - A)[None]
    nn = np.broadcast_to(np.einsum("tk,tk->t", n[0], n[0]), (len(q), len(A)))
    ap = p - a
    with np.errstate(invalid="ignore", divide="ignore"):
        # barycentric test of the projection on the plane
        u = np.einsum("qtk,qtk->qt", np.cross(B - A, ap), n) / nn      # weight of C
        v = np.einsum("qtk,qtk->qt", np.cross(ap, C - A), n) / nn      # weight of B
        inside = (nn > 0) & (u >= 0) & (v >= 0) & (u + v <= 1)
        plane = np.abs(np.einsum("qtk,qtk->qt", ap, n)) / np.sqrt(nn)
    edge = np.minimum(np.minimum(_segment_distance(p, a, b), _segment_distance(p, b, c)),
                      _segment_distance(p, c, a))
    dist = np.where(inside, plane, edge)
    # signed solid angle of each triangle seen from p
    ra, rb, rc = a - p, b - p, c - p
    la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (ra, rb, rc))
    num = np.einsum("qtk,qtk->qt", ra, np.cross(rb, rc))
    den = (la * lb * lc + np.einsum("qtk,qtk->qt", ra, rb) * lc + np.einsum("qtk,qtk->qt", ra, rc) * lb
           + np.einsum("qtk,qtk->qt", rb, rc) * la)
    omega = 2.0 * np.arctan2(num, den)
    return dist, omega


def surface_distance(points: np.ndarray, polys: Polygons, query: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance to the surface, winding number in units of 4π) for each query point."""
    q = np.asarray(query, np.float64).reshape(-1, 3)
    tri = fan_triangles(polys)
    A, B, C = points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]]
    dist = np.full(len(q), np.inf)
    wind = np.zeros(len(q))
    if len(tri) == 0:
        return dist, wind
    step = max(1, CHUNK // len(tri))
    for s in range(0, len(q), step):
        d, w = _block(q[s:s + step], A, B, C)
        dist[s:s + step] = d.min(axis=1)
        wind[s:s + step] = w.sum(axis=1) / (4 * np.pi)
    return dist, wind


def refine_outside(points: np.ndarray, polys: Polygons, query: np.ndarray, plane_value: np.ndarray,
                   tol: float) -> np.ndarray:
    """Plane values above ``tol`` judged again against the surface (module docstring)."""
    out = np.array(plane_value, dtype=np.float64, copy=True)
    hit = np.flatnonzero(out > tol)
    if len(hit) == 0 or polys.n_faces == 0:
        return out
    n_tri = max(1, int(np.maximum(polys.sizes - 2, 0).sum()))
    hit = hit[np.argsort(-out[hit], kind="stable")][:max(1, BUDGET // n_tri)]  # worst first
    d, w = surface_distance(points, polys, np.asarray(query, np.float64).reshape(-1, 3)[hit])
    closed = is_closed(polys, len(points))
    # CCW-from-outside faces give winding −1 inside with this sign convention; accept either sign
    inside = closed & (np.abs(w) > 0.5) & (d > tol)
    out[hit] = np.where(inside, 0.0, np.minimum(out[hit], d))
    return out
