"""Oracle ``degenerate_status``: the ok/degenerate verdict agrees with the exact input.

- status "ok" (a 3-D hull) while the exact input is flat (exact dimension < 3): error, measure 1.
- status "degenerate" with claimed dimension d (2 when not given) while the exact input is thicker
  than k·ε in the sense of d: error, measure = thickness/ε. Thickness, computed on the exact hull
  vertices (all that matters for distances to a flat):
  * d = 2: half the minimum width over the principal axis of least spread and the exact facet
    normals (all of them up to MAX_WIDTH_TESTS facet-vertex pairs, else the MAX_DIRECTIONS best
    aligned with that axis) — the deviation from the mid-plane in that direction;
  * d = 1: max distance from the better of two lines: the principal line through the vertices'
    centroid, and the line through a (nearly) diametral pair of vertices (``diametral_pair``). On a
    blob a few ε across the principal axis is a poor fit: a 5.6ε × 4ε cluster whose every point
    lies within 1.89ε of its diameter's line measured 5.56ε from its principal line;
  * d = 0: max distance from the bounding-box centre or the diametral pair's midpoint, the
    nearer.
  The best candidate (direction, line, centre) is then refined by a local derivative-free search
  (``_refined``). Every candidate is an actual witness, so the value is an upper bound of the true
  thickness (which may be attained edge-to-edge, between facet normals), never below it: the
  search only removes overestimates (five flat verdicts of our hull within 0.94-1.44ε of a line or
  plane measured 2.09-6.7ε on the candidates alone). The claim is refuted beyond k·ε.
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
from .geometry import tangent_frame

STATUSES = ("ok", "degenerate", "failed")
MAX_DIRECTIONS = 64
MAX_WIDTH_TESTS = 1 << 24  # facet normals x hull vertices for the width search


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
        c = c if np.linalg.norm(v - c, axis=1).max() <= np.linalg.norm(v - m, axis=1).max() else m
        return _refined(lambda x: float(np.linalg.norm(v - (c + x), axis=1).max()), np.zeros(3),
                        _extent(v))
    c = v.mean(axis=0)
    _, _, vt = np.linalg.svd(v - c, full_matrices=False)
    if d == 1:
        lines = [(c, vt[0])]
        span = np.linalg.norm(v[j] - v[i])
        if span > 0:
            lines.append((v[i], (v[j] - v[i]) / span))
        a, u = min(lines, key=lambda au: _line_distance(v, *au))
        t1, t2 = tangent_frame(u)
        L = max(span, _extent(v))

        def radius(x):
            w = u + (x[0] * t1 + x[1] * t2) / L
            return _line_distance(v, a + x[2] * t1 + x[3] * t2, w / np.linalg.norm(w))
        return _refined(radius, np.zeros(4), _line_distance(v, a, u))
    dirs = [vt[-1]]
    if len(exact.planes):
        # facet normals: all of them while that stays cheap (the minimum width of a polytope is
        # taken along a facet normal or across two edges), else those closest to the axis of
        # least spread (a slab's big facets)
        normals = np.asarray(exact.planes)[:, :3]
        if len(normals) * len(v) > MAX_WIDTH_TESTS:
            align = np.abs(normals @ vt[-1])
            normals = normals[np.argsort(-align)[:MAX_DIRECTIONS]]
        dirs.extend(normals)
    dirs = np.asarray(dirs)
    widths = np.empty(len(dirs))
    for k in range(0, len(dirs), 256):
        proj = v @ dirs[k:k + 256].T
        widths[k:k + 256] = proj.max(axis=0) - proj.min(axis=0)
    n = dirs[int(np.argmin(widths))]
    n = n / np.linalg.norm(n)
    t1, t2 = tangent_frame(n)
    L = _extent(v)

    def half_width(x):
        w = n + (x[0] * t1 + x[1] * t2) / L
        h = v @ (w / np.linalg.norm(w))
        return 0.5 * float(h.max() - h.min())
    return _refined(half_width, np.zeros(2), float(widths.min()) / 2)


def _extent(v: np.ndarray) -> float:
    return float(np.linalg.norm(v.max(axis=0) - v.min(axis=0))) or 1.0


def _refined(f, x0: np.ndarray, scale: float) -> float:
    """min(f(x0), f at a local minimum near x0): a derivative-free search (Nelder–Mead) over
    small moves of the witness (a point, a line, a slab direction), steps starting at ``scale``.
    Every value of f is the thickness of an actual witness, so the minimum found is still an
    upper bound of the true thickness; it only brings the estimate closer to it. Fuzz (talk,
    float32): five flat verdicts, within 0.94-1.44 ε of a line or a plane, measured 2.09-6.7 ε
    thick on the candidate lines and directions alone."""
    from scipy.optimize import minimize

    best = f(x0)
    if not best > 0 or not scale > 0:
        return best
    simplex = np.vstack([x0, x0 + scale * np.eye(len(x0))])
    r = minimize(f, x0, method="Nelder-Mead",
                 options={"initial_simplex": simplex, "maxfev": 200 * len(x0), "xatol": 1e-3 * scale,
                          "fatol": 1e-4 * best})
    return float(min(best, r.fun))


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
