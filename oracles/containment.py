"""Oracles ``containment``, ``lost_vertex`` and ``interior_vertex``: the output against the input
and the exact hull, two-sided and tolerance-aware (DESIGN §5).

out(p) = max over output faces of n_f·p − d'_f, ex(p) = the exact hull's signed distance
(reference.py). n_f is the face's plane normal (exact for exactly coplanar corners, else Newell,
refitted by least squares when that is flatter: geometry.refit_bent_faces) and d'_f the offset of
the parallel plane through the face's highest corner, raised by at most k·ε above the fitted plane
(geometry.supporting_offsets): a merged polygon of a fat hull is bent by up to its planarity
deviation, and points are judged against the polygon, not against a plane through its middle.
Triangles and exactly planar polygons have d'_f = d_f. A point above k·ε by the planes is judged
again against the surface itself (surface.refine_outside): inside a closed output and farther than
k·ε from it → not outside; else the smaller of the plane value and its distance to the surface. This
only changes non-convex outputs (a triangulated fat hull's slivers, whose extended planes cut
through the hull); for convex ones the plane value stands. With slack k (default 2):
- containment: every input point has out(p) ≤ k·ε. By convexity of out() the worst input point
  is an exact hull vertex, so when the reference is there only exact vertices are evaluated first,
  and all points only when that worst value exceeds k·ε (to list the offenders).
- lost_vertex: every exact hull vertex that is not an output vertex has out(v) ≤ k·ε (an extreme
  point dropped, or a face pulled inward, shows here).
- interior_vertex: every output vertex has ex(v) ≥ −k·ε, i.e. is not deeper than k·ε inside the
  exact hull (an interior point pushed in as an apex). Only for a 3-D exact hull; a vertex on the
  exact boundary is not flagged here (vertex_degree/convexity catch vertices left on edges).
measure = the worst element's distance in units of ε (> k by construction).
On flat input (exact dimension < 3; an ``ok`` result then is a zero-volume surface, e.g. a
library that never says "degenerate" returning a two-sided polygon) face planes cannot see a point
beside the output in the input's own plane, so containment and lost_vertex measure out(p) as the
distance to the output surface instead (``is_flat``).
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .geometry import FacePlanes, max_plane_distance, supporting_offsets
from .heights import settle_near
from .inputs import Polygons
from .surface import refine_outside, surface_distance


def output_planes(points: np.ndarray, polys: Polygons, fp: FacePlanes,
                  cap: float = 0.0) -> tuple[np.ndarray, Polygons]:
    """The supporting planes (n_f, d'_f) of the faces with area, d'_f raised by at most ``cap``
    (geometry.supporting_offsets), and those faces: what out() is evaluated against. Built once
    per check and shared by containment and lost_vertex."""
    ok = fp.area > 0
    d_sup = supporting_offsets(points, polys, fp, cap)
    planes = np.column_stack([fp.normal, d_sup])[ok]
    return planes, (polys.subset(ok) if not ok.all() else polys)


def outside_output(points: np.ndarray, planes: tuple[np.ndarray, Polygons],
                   query_ids: np.ndarray, threshold: float | None = None) -> np.ndarray:
    """max over faces of n_f·p − d'_f for the query points (``planes`` from output_planes); values
    within float64 rounding of ``threshold`` settled exactly (heights.settle_near)."""
    pl, sub = planes
    q = points[query_ids]
    out = max_plane_distance(q, pl, points=points, polys=sub, query_ids=query_ids)
    if threshold is not None:
        out = settle_near(points, sub, pl, q, out, threshold)
    return out


def containment_distances(points, polys, fp, eps, k, exact=None, planes=None
                          ) -> tuple[np.ndarray, np.ndarray]:
    """The containment oracle's out(p), as ``(ids, dist)`` for the points it evaluates: with the
    exact hull, its vertices when none of them is above k·ε by the supporting planes (the worst
    input point is one of them, and none needs refining); otherwise every input point, values
    above k·ε refined against the surface. ``fp`` are the oracle's face planes
    (``geometry.refit_bent_faces`` of ``face_planes``), ``planes`` their ``output_planes`` with
    cap k·ε when already built. ``quality.containment_eps`` reads the same numbers, so a quality
    figure and a containment verdict on one hull agree."""
    tol = k * eps
    if is_flat(exact):
        ev = np.asarray(exact.vertex_ids, np.int64)
        dist = surface_distance(points, polys, points[ev])[0]
        if len(ev) and dist.max() <= tol:
            return ev, dist
        ids = np.arange(len(points))
        return ids, surface_distance(points, polys, points)[0]
    planes = planes if planes is not None else output_planes(points, polys, fp, tol)
    if exact is not None and len(exact.vertex_ids):
        ev = np.asarray(exact.vertex_ids, np.int64)
        dist = outside_output(points, planes, ev, tol)
        if dist.max() <= tol:
            return ev, dist
    ids = np.arange(len(points))
    return ids, refine_outside(points, polys, points, outside_output(points, planes, ids, tol), tol)


def is_flat(exact) -> bool:
    """Is the exact input flat (dimension < 3)? An output of it is then at best a zero-volume
    surface in the input's plane, and a point beside that surface *in* the plane is 0 from every
    face plane (both sides' planes are the input's plane): out(p) is then the distance to the
    output surface itself (surface.surface_distance), not a plane value."""
    return exact is not None and exact.dimension < 3 and len(exact.vertex_ids) > 0


def check_containment(points, polys, fp, eps, k, exact=None, planes=None) -> list[Finding]:
    if polys.n_faces == 0:
        return []
    tol = k * eps
    ids, dist = containment_distances(points, polys, fp, eps, k, exact, planes)
    bad = dist > tol
    if not bad.any():
        return []
    off = ids[bad]
    return [Finding("containment", "error",
                    f"{len(off)} input point(s) more than {k:g}ε outside the hull (worst "
                    f"{dist[bad].max() / eps:.3g}ε): points {preview(off)}", dist[bad].max() / eps, off,
                    kind="point_outside")]


def check_lost_vertex(points, polys, fp, eps, k, exact, planes=None) -> list[Finding]:
    if polys.n_faces == 0 or exact is None:
        return []
    ev = np.asarray(exact.vertex_ids, np.int64)
    cand = ev[~np.isin(ev, polys.vertices(), assume_unique=True)]
    if len(cand) == 0:
        return []
    if is_flat(exact):
        dist = surface_distance(points, polys, points[cand])[0]
    else:
        planes = planes if planes is not None else output_planes(points, polys, fp, k * eps)
        dist = refine_outside(points, polys, points[cand],
                              outside_output(points, planes, cand, k * eps), k * eps)
    bad = dist > k * eps
    if not bad.any():
        return []
    lost = cand[bad]
    return [Finding("lost_vertex", "error",
                    f"{len(lost)} exact hull vertex(es) more than {k:g}ε outside the hull (worst "
                    f"{dist[bad].max() / eps:.3g}ε): points {preview(lost)}", dist[bad].max() / eps, lost,
                    kind="vertex_outside")]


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
                    f"{depth[bad].max() / eps:.3g}ε deep): points {preview(ids)}", depth[bad].max() / eps, ids,
                    kind="vertex_inside")]
