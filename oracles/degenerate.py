"""Oracle ``degenerate_status``: the ok/degenerate verdict agrees with the exact input.

- status "ok" (a 3-D hull) while the exact input is flat (exact dimension < 3): error, measure 1.
- status "degenerate" with claimed dimension d (2 when not given) while the exact input is thicker
  than k·ε in the sense of d: error, measure = thickness/ε. Thickness, computed on the exact hull
  vertices (all that matters for distances to a flat):
  * d = 2: half the minimum width over the principal axis of least spread and the (up to 64)
    exact facet normals best aligned with it — the deviation from the mid-plane in that direction.
    It can exceed the optimum (the true minimal width may be attained edge-to-edge), which is why
    the claim is only refuted beyond k·ε;
  * d = 1: max distance from the principal line through the vertices' centroid;
  * d = 0: max distance from the bounding-box centre.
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


def thickness(points: np.ndarray, exact, d: int) -> float:
    v = points[np.asarray(exact.vertex_ids, np.int64)]
    if d <= 0:
        c = 0.5 * (v.min(axis=0) + v.max(axis=0))
        return float(np.linalg.norm(v - c, axis=1).max())
    c = v.mean(axis=0)
    _, _, vt = np.linalg.svd(v - c, full_matrices=False)
    if d == 1:
        r = (v - c) - np.outer((v - c) @ vt[0], vt[0])
        return float(np.linalg.norm(r, axis=1).max())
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
