"""Oracles ``euler`` and ``vertex_degree``: the combinatorics of a convex polyhedron.

Invariants (exact; ``measure`` is the size of the violation as a count):
- euler: with V the vertices used by the faces, E the distinct undirected edges and F the faces,
  V − E + F = 2 (a sphere), E ≤ 3V − 6 and F ≤ 2V − 4 (equality for triangulated hulls).
- vertex_degree: every vertex used by the faces lies in ≥ 3 faces (the talk's topological
  invariant). A vertex left on an edge between two faces has degree 2.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .inputs import Polygons, distinct


def n_undirected_edges(polys: Polygons) -> int:
    """Number of distinct undirected edges {a, b} of the polygons."""
    a, b = polys.flat, polys.flat[polys.nxt]
    n = int(max(a.max(), b.max())) + 1 if len(a) else 1
    return len(distinct(np.minimum(a, b) * n + np.maximum(a, b)))


def check_euler(polys: Polygons) -> list[Finding]:
    if polys.n_faces == 0:
        return []
    V = len(polys.vertices())
    E = n_undirected_edges(polys)
    F = polys.n_faces
    out = []
    chi = V - E + F
    if chi != 2:
        out.append(Finding("euler", "error", f"V - E + F = {V} - {E} + {F} = {chi}, expected 2",
                           abs(chi - 2), [], kind="characteristic"))
    if E > 3 * V - 6:
        out.append(Finding("euler", "error", f"E = {E} > 3V - 6 = {3 * V - 6}", E - (3 * V - 6), [],
                           kind="too_many_edges"))
    if F > 2 * V - 4:
        out.append(Finding("euler", "error", f"F = {F} > 2V - 4 = {2 * V - 4}", F - (2 * V - 4), [],
                           kind="too_many_faces"))
    return out


def check_vertex_degree(polys: Polygons) -> list[Finding]:
    if polys.n_faces == 0:
        return []
    verts, deg = distinct(polys.flat, return_counts=True)
    low = deg < 3
    if not low.any():
        return []
    ids = verts[low]
    return [Finding("vertex_degree", "error",
                    f"{len(ids)} vertex(es) in fewer than 3 faces (min {int(deg.min())}): {preview(ids)}",
                    int(3 - deg.min()), ids, kind="low_degree")]
