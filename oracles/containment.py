"""Oracles ``containment``, ``lost_vertex`` and ``interior_vertex``: the output against the input
and the exact hull, two-sided and tolerance-aware (DESIGN §5).

out(p) = max over output faces of n_f·p − d_f (Newell planes), ex(p) = the exact hull's signed
distance (reference.py). With slack k (default 2):
- containment: every input point has out(p) ≤ k·ε. By convexity of out() the worst input point
  is an exact hull vertex, so when the reference is there only exact vertices are evaluated first,
  and all points only when that worst value exceeds k·ε (to list the offenders).
- lost_vertex: every exact hull vertex that is not an output vertex has out(v) ≤ k·ε (an extreme
  point dropped, or a face pulled inward, shows here).
- interior_vertex: every output vertex has ex(v) ≥ −k·ε, i.e. is not deeper than k·ε inside the
  exact hull (an interior point pushed in as an apex). Only for a 3-D exact hull; a vertex on the
  exact boundary is not flagged here (vertex_degree/convexity catch vertices left on edges).
measure = the worst element's distance in units of ε (> k by construction).
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .geometry import FacePlanes, max_plane_distance
from .inputs import Polygons


def outside_output(points: np.ndarray, polys: Polygons, fp: FacePlanes, query_ids: np.ndarray) -> np.ndarray:
    ok = fp.area > 0
    planes = fp.planes[ok]
    sub = polys.subset(ok) if not ok.all() else polys
    return max_plane_distance(points[query_ids], planes, points=points, polys=sub, query_ids=query_ids)


def check_containment(points, polys, fp, eps, k, exact=None) -> list[Finding]:
    if polys.n_faces == 0:
        return []
    tol = k * eps
    if exact is not None and len(exact.vertex_ids):
        worst = outside_output(points, polys, fp, np.asarray(exact.vertex_ids, np.int64)).max()
        if worst <= tol:
            return []
    ids = np.arange(len(points))
    dist = outside_output(points, polys, fp, ids)
    bad = dist > tol
    if not bad.any():
        return []
    off = ids[bad]
    return [Finding("containment", "error",
                    f"{len(off)} input point(s) more than {k:g}ε outside the hull (worst "
                    f"{dist[bad].max() / eps:.3g}ε): points {preview(off)}", dist[bad].max() / eps, off)]


def check_lost_vertex(points, polys, fp, eps, k, exact) -> list[Finding]:
    if polys.n_faces == 0 or exact is None:
        return []
    ev = np.asarray(exact.vertex_ids, np.int64)
    cand = ev[~np.isin(ev, polys.vertices(), assume_unique=True)]
    if len(cand) == 0:
        return []
    dist = outside_output(points, polys, fp, cand)
    bad = dist > k * eps
    if not bad.any():
        return []
    lost = cand[bad]
    return [Finding("lost_vertex", "error",
                    f"{len(lost)} exact hull vertex(es) more than {k:g}ε outside the hull (worst "
                    f"{dist[bad].max() / eps:.3g}ε): points {preview(lost)}", dist[bad].max() / eps, lost)]


def check_interior_vertex(points, polys, eps, k, exact) -> list[Finding]:
    if polys.n_faces == 0 or exact is None or exact.dimension != 3:
        return []
    verts = polys.vertices()
    # exact hull vertices are on the exact boundary by definition; test the others
    cand = verts[~np.isin(verts, np.asarray(exact.vertex_ids, np.int64), assume_unique=True)]
    if len(cand) == 0:
        return []
    depth = -exact.signed_distance(points[cand], points)
    bad = depth > k * eps
    if not bad.any():
        return []
    ids = cand[bad]
    return [Finding("interior_vertex", "error",
                    f"{len(ids)} hull vertex(es) more than {k:g}ε inside the exact hull (worst "
                    f"{depth[bad].max() / eps:.3g}ε deep): points {preview(ids)}", depth[bad].max() / eps, ids)]
