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
                           f"above the neighbour plane; faces {preview(faces)}", (worst - eps) / eps, faces))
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
                                   f"neighbour plane; faces {preview(faces)}", (worst + eps) / eps, faces))
    return out
