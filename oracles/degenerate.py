"""Oracle ``degenerate_status``: the ok/degenerate verdict agrees with the exact input.

- status "ok" (a 3-D hull) while the exact input is flat (exact dimension < 3): error, measure 1.
- status "degenerate" with claimed dimension d (2 when not given) while the exact input is thicker
  than k·ε in the sense of d: error, measure = thickness/ε. Thickness, computed on the exact hull
  vertices (all that matters for distances to a flat):
  * d = 2: half the minimum width over the principal axis of least spread and the (up to 64)
    exact facet normals best aligned with it — the deviation from the mid-plane in that direction.
    It can exceed the optimum (the true minimal width may be attained edge-to-edge), which is why
    the claim is only refuted beyond k·ε;
  * d = 1: max distance from the better of two lines: the principal line through the vertices'
    centroid, and the line through a (nearly) diametral pair of vertices (``diametral_pair``). On a
    blob a few ε across the principal axis is a poor fit: a 5.6ε × 4ε cluster whose every point
    lies within 1.89ε of its diameter's line measured 5.56ε from its principal line;
  * d = 0: max distance from the bounding-box centre or the diametral pair's midpoint, the
    nearer.
  Flagged only when the exact dimension exceeds d as well.
- status "failed": nothing to judge.

A library that never classifies its input (``detects_degenerate=False``: manifold3d, ``user:``
hulls; ``harness.adapters.Adapter.detects_degenerate``) makes no ok/degenerate claim, so it is
held to what it does return, not to a status it never gives:
- status "ok" on exactly flat input is no finding here: a flat (zero-volume) closed mesh is its
  answer to coplanar input, and the other oracles judge that mesh (it must be closed, contain
  every point, keep every exact vertex) as they judge any hull;
- status "degenerate" means it returned no hull (manifold3d's empty mesh; the adapter's dimension
  is only a float estimate, not the library's word): that is right only when the input has no
  3-D hull within k·ε, so it is judged as the weakest claim, dimension 2 — an error when the
  exact input is 3-D and thicker than k·ε, whatever dimension the estimate gave.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding

STATUSES = ("ok", "degenerate", "failed")
MAX_DIRECTIONS = 64


def diametral_pair(v: np.ndarray, rounds: int = 4) -> tuple[int, int]:
    """Indices of two rows of ``v`` (M ≥ 1) nearly as far apart as any two: the double-normal
    iteration (from the row farthest from the centroid, each step the row farthest from the last
    one), O(M) per step, keeping the farthest pair seen."""
    a = int(np.argmax(np.einsum("ij,ij->i", v - v.mean(axis=0), v - v.mean(axis=0))))
    best, pair = -1.0, (a, a)
    for _ in range(rounds):
        d = np.einsum("ij,ij->i", v - v[a], v - v[a])
        b = int(np.argmax(d))
        if d[b] <= best:
            break
        best, pair, a = float(d[b]), (a, b), b
    return pair


def _line_distance(v: np.ndarray, c: np.ndarray, u: np.ndarray) -> float:
    r = (v - c) - np.outer((v - c) @ u, u)
    return float(np.linalg.norm(r, axis=1).max())


def thickness(points: np.ndarray, exact, d: int) -> float:
    v = points[np.asarray(exact.vertex_ids, np.int64)]
    i, j = diametral_pair(v)
    if d <= 0:
        c = 0.5 * (v.min(axis=0) + v.max(axis=0))
        m = 0.5 * (v[i] + v[j])
        return float(min(np.linalg.norm(v - c, axis=1).max(), np.linalg.norm(v - m, axis=1).max()))
    c = v.mean(axis=0)
    _, _, vt = np.linalg.svd(v - c, full_matrices=False)
    if d == 1:
        t = _line_distance(v, c, vt[0])
        span = np.linalg.norm(v[j] - v[i])
        if span > 0:
            t = min(t, _line_distance(v, v[i], (v[j] - v[i]) / span))
        return t
    dirs = [vt[-1]]
    if len(exact.planes):
        # facet normals closest to the axis of least spread (a slab's big facets), at most
        # MAX_DIRECTIONS of them so a huge hull stays cheap
        normals = np.asarray(exact.planes)[:, :3]
        align = np.abs(normals @ vt[-1])
        take = np.argsort(-align)[:MAX_DIRECTIONS]
        dirs.extend(normals[take])
    dirs = np.asarray(dirs)
    proj = v @ dirs.T
    return float(0.5 * (proj.max(axis=0) - proj.min(axis=0)).min())


def check_degenerate_status(points: np.ndarray, status: str, dimension, eps: float, k: float,
                            exact, detects_degenerate: bool = True) -> list[Finding]:
    """``detects_degenerate``: whether the status is the library's own claim (module docstring)."""
    if status not in STATUSES:
        raise ValueError(f"status: expected one of {STATUSES}, got {status!r}")
    if exact is None or status == "failed":
        return []
    if not detects_degenerate:
        if status == "ok":
            return []
        dimension = 2  # no hull returned: right only for input flat within k·ε
    if status == "ok":
        if exact.dimension < 3:
            return [Finding("degenerate_status", "error",
                            f"status ok (3-D hull) but the exact input is {exact.dimension}-dimensional",
                            1.0, [], kind="ok_on_flat")]
        return []
    d = 2 if dimension is None else int(dimension)
    if d not in (0, 1, 2):
        raise ValueError(f"dimension: a degenerate result has dimension 0, 1 or 2, got {dimension!r}")
    if exact.dimension <= d:
        return []
    t = thickness(points, exact, d)
    if t > k * eps:
        return [Finding("degenerate_status", "error",
                        f"status degenerate (dimension {d}) but the exact input is "
                        f"{exact.dimension}-dimensional and {t / eps:.3g}ε thick (> {k:g}ε)",
                        t / eps, [int(i) for i in exact.vertex_ids[:16]],
                        kind="degenerate_on_solid")]
    return []
