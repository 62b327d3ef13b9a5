"""Oracle ``convexity``: every edge is convex, as the talk defines it.

For an edge between faces f and g, with face planes (Newell, see geometry.py) and face centres
c = mean of the corners: s_fg = n_f·c_g − d_f and s_gf = n_g·c_f − d_g, s = max(s_fg, s_gf).
The edge is convex iff s < −ε (both centres below the other face's plane by more than ε);
concave if s > ε; coplanar if −ε ≤ s ≤ ε.

- concave (s > ε): error in both modes. measure = (s − ε)/ε, how far past the +ε threshold.
- ``strict`` also flags coplanar edges (an unmerged face, which the talk's invariant forbids):
  error when s ≥ −ε/k (the centres are clearly inside each other's fat plane), warning when
  −ε ≤ s < −ε/k. The band is judging slack: the hull computed s with its own planes (often in
  float32, whose rounding is a sizeable fraction of ε), the oracle recomputes Newell planes in
  float64, so an edge the hull found just convex may measure just coplanar here.
  measure = (s + ε)/ε, how far past the −ε threshold.
  When the claimed ε is below the float64 judging floor (``inputs.as_epsilon``; e.g. the ``exact``
  strategy's 0), "coplanar" only means "convex by less than float64 can resolve", so those edges
  are warnings, never errors.
- ``weak`` (for libraries that triangulate): only concave edges.
Edges not shared by exactly two faces are left to ``integrity``.

Polygon convexity (``check_reflex_corners``, ``strict`` mode only): the edge test above compares
face *centres*, and planarity measures flatness only, so neither sees a merged polygon that is
flat but L-shaped or notched. Per corner, in the face's own plane (the FacePlanes normal; corners
off the plane by their bend are projected out), depth = how far the corner lies on the inner side
of the line through its two neighbours (``corner_reflex_depth``). Per polygon the worst corner:
depth > k·ε is an error ("reflex polygon corner"), ε < depth ≤ k·ε a warning (a fat-plane hull's
merged polygon may legitimately have corners within its thickness of straight, and nearly
collinear corners jitter by ε either way), ≤ ε nothing. measure = depth/ε.
Reported under ``convexity`` because it is the polygon half of the same invariant (faces of a
convex polytope are convex polygons; ``polygon`` is about indices). Strict only, for the reason
``weak`` exists: weak mode accepts faces that are *pieces* of a polytope face (triangles, exact
facets a few ulps from coplanar), and a notched piece whose notch is filled by a coplanar piece is
the same surface, as correct as the triangles (e.g. Qhull's Qt fold: a facet keeps a vertex lying
inside it, its outline rebuilt from Qt triangles is an arrowhead, the notch is a coplanar facet).
In strict mode every face must be a whole face, hence convex.
Triangles and zero-area faces are skipped.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .geometry import FacePlanes
from .inputs import Polygons

MODES = ("strict", "weak")


def edge_face_pairs(polys: Polygons, n_points: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Faces on both sides of each manifold edge: (f, g, slot of the f-side half-edge)."""
    a, b = polys.flat, polys.flat[polys.nxt]
    fo = polys.face_of
    twin, single = polys.pairs(n_points)
    take = (twin >= 0) & single & (a < b)
    take[take] &= single[twin[take]]
    slots = np.flatnonzero(take)
    return fo[slots], fo[twin[slots]], slots


def check_convexity(polys: Polygons, fp: FacePlanes, n_points: int, eps: float,
                    mode: str = "strict", k: float = 2.0, resolved: bool = True) -> list[Finding]:
    """``resolved``: False when ε was raised to the float64 floor (see module docstring)."""
    if mode not in MODES:
        raise ValueError(f"convexity: expected 'strict' or 'weak', got {mode!r}")
    if polys.n_faces < 2:
        return []
    f, g, slots = edge_face_pairs(polys, n_points)
    ok = (fp.area[f] > 0) & (fp.area[g] > 0)
    f, g, slots = f[ok], g[ok], slots[ok]
    s_fg = np.einsum("ij,ij->i", fp.normal[f], fp.centroid[g]) - fp.d[f]
    s_gf = np.einsum("ij,ij->i", fp.normal[g], fp.centroid[f]) - fp.d[g]
    s = np.maximum(s_fg, s_gf)
    out = []
    concave = s > eps
    if concave.any():
        faces = np.unique(np.concatenate([f[concave], g[concave]]))
        worst = float(s[concave].max())
        out.append(Finding("convexity", "error",
                           f"{int(concave.sum())} concave edge(s), worst centre {worst / eps:.3g}ε "
                           f"above the neighbour plane; faces {preview(faces)}", (worst - eps) / eps, faces,
                           kind="concave_edge"))
    if mode == "strict":
        flat = (s >= -eps) & ~concave
        clear = flat & (s >= -eps / k)
        clear_sev = "error" if resolved else "warning"
        for mask, sev, what in ((clear, clear_sev, f"within ε/{k:g} of"), (flat & ~clear, "warning", "within ε of")):
            if mask.any():
                faces = np.unique(np.concatenate([f[mask], g[mask]]))
                worst = float(s[mask].max())
                out.append(Finding("convexity", sev,
                                   f"{int(mask.sum())} coplanar (unmerged) edge(s): centre {what} the "
                                   f"neighbour plane; faces {preview(faces)}", (worst + eps) / eps, faces,
                                   kind="coplanar_edge"))
    return out


def corner_reflex_depth(points: np.ndarray, polys: Polygons, fp: FacePlanes) -> np.ndarray:
    """Per corner (slot of ``polys.flat``): how far it lies on the inner side of the line through
    its two neighbours, in the face's own plane (``fp.normal``); ≤ 0 for a convex or straight
    corner, 0 for triangles and zero-area faces.

    With a, b, c the previous, this and the next corner and n the face normal, the turn
    t = ((b − a) × (c − b))·n is twice the signed area of triangle abc, positive for a left
    (convex) turn of a polygon that is CCW seen from outside. depth = −t / L with L the longest side
    of abc: for an ordinary corner L = |c − a| and depth is the distance of b from line ac; where
    a side at b is longer (a spike, a ≈ c) it is the smallest height of abc instead, which never
    overstates the distance of b from the line and stays ≤ |c − a| when the neighbours nearly
    coincide (b is then on the polygon's convex hull, not inside it). Differences are taken before
    the products, so float64 rounding is a few DBL_EPSILON·L, below the ε floor.
    """
    if polys.n_faces == 0:
        return np.zeros(0)
    prv = np.empty_like(polys.nxt)
    prv[polys.nxt] = np.arange(len(polys.nxt))
    b = points[polys.flat]
    u = b - b[prv]           # a → b
    w = b[polys.nxt] - b     # b → c
    fo = polys.face_of
    turn = np.einsum("ij,ij->i", np.cross(u, w), fp.normal[fo])
    side = np.sqrt(np.maximum.reduce([np.einsum("ij,ij->i", x, x) for x in (u, w, u + w)]))
    with np.errstate(invalid="ignore", divide="ignore"):
        depth = np.where(side > 0, -turn / side, 0.0)
    depth[(polys.sizes <= 3)[fo] | (fp.area[fo] <= 0)] = 0.0
    return depth


def check_reflex_corners(points: np.ndarray, polys: Polygons, fp: FacePlanes, eps: float,
                         k: float = 2.0) -> list[Finding]:
    """``convexity`` findings for polygons with a reflex corner (module docstring; ``check`` calls
    it in strict mode only, the function itself judges any polygons)."""
    if polys.n_faces == 0 or (polys.sizes <= 3).all():
        return []
    worst = np.maximum.reduceat(corner_reflex_depth(points, polys, fp), polys.offsets[:-1])
    bad = worst > k * eps
    warn = (worst > eps) & ~bad
    out = []
    for mask, sev, what in ((bad, "error", f"more than {k:g}ε"), (warn, "warning", f"between ε and {k:g}ε")):
        ids = np.flatnonzero(mask)
        if len(ids):
            out.append(Finding("convexity", sev,
                               f"{len(ids)} polygon(s) with a reflex polygon corner {what} inside the "
                               f"line through its neighbours (worst {worst[ids].max() / eps:.3g}ε): "
                               f"faces {preview(ids)}", float(worst[ids].max() / eps), ids,
                               kind="reflex_corner"))
    return out
