"""Quality measures of a hull against the exact one (``qhlab compare``).

quality(points, faces, epsilon, reference=None, k=2.0) -> dict:
- exact_faces, exact_vertices: size of the exact hull (facets are maximal coplanar polygons;
  0 faces when the input is flat).
- containment_eps: worst out(p) over input points, in units of ε, clipped at 0 (0 = every point
  inside or on the output); containment_mean_eps: mean of the clipped out(v)/ε over exact hull
  vertices; containment_abs: the worst in input units. All three are None when there are no
  output faces (a degenerate result). out(p) is the ``containment`` oracle's own measure
  (``containment.containment_distances``): the same face planes (Newell, least squares for a
  polygon bent more than ε when flatter: ``geometry.refit_bent_faces``), measured from each
  face's supporting plane (through its highest corner, raised at most k·ε), refined against the
  surface above k·ε; so containment_eps > k exactly when ``check`` reports a containment error,
  and then equals its ``measure``. (By convexity the worst input point is an exact hull vertex,
  so exact vertices are evaluated first, all points only when one is above k·ε.)
- volume_rel_err: (V_output − V_exact)/V_exact, signed. Output vertices are input points, so a
  convex output is never larger: the error is ≤ 0 (up to rounding) and shows vertices swallowed
  by fat planes or dropped. None when the exact volume is 0 (flat input).
- slivers: number of output faces whose inradius-like width 2·area/perimeter is below 1e-3 times
  their longest edge (SLIVER_RATIO), or below ε — faces too thin to give stable contact normals.
- lost: number of exact hull vertices more than k·ε outside the output by that measure (as
  ``lost_vertex``, but counting exact vertices that are output vertices too, which are never
  outside).
ε is the same judged value as in ``check`` (raised to the float64 floor). Faces that fail the
``polygon`` oracle are left out of every measure; an index out of range is a ValueError.
"""
from __future__ import annotations

import numpy as np

from .containment import containment_distances, output_planes
from .geometry import face_planes, polyhedron_volume, refit_bent_faces
from .inputs import as_epsilon, as_points, as_polygons, from_lists
from .integrity import check_polygons

SLIVER_RATIO = 1e-3


def exact_volume(points: np.ndarray, exact) -> float:
    if exact.dimension < 3:
        return 0.0
    return polyhedron_volume(points, from_lists(exact.faces))


def quality(points, faces, epsilon, reference=None, k: float = 2.0) -> dict:
    from . import resolve_reference

    p = as_points(points)
    _, eps = as_epsilon(epsilon, p)
    polys = as_polygons(faces)
    if polys.n_faces and ((polys.flat < 0) | (polys.flat >= len(p))).any():
        raise ValueError("faces: index out of range")
    if polys.n_faces:  # measure the usable polygons (check() reports the others under `polygon`)
        _, valid = check_polygons(polys, len(p), p)
        polys = polys.subset(valid) if not valid.all() else polys
    exact = resolve_reference(p, True if reference is None else reference)
    # the containment oracle's planes (check(): refit_bent_faces of the Newell planes)
    fp = refit_bent_faces(p, polys, face_planes(p, polys), eps)
    ok = fp.area > 0
    sub = polys.subset(ok) if not ok.all() else polys
    vids = np.asarray(exact.vertex_ids, np.int64)
    if sub.n_faces:
        planes = output_planes(p, polys, fp, k * eps)
        ids, dist = containment_distances(p, polys, fp, eps, k, exact, planes)
        worst = float(np.clip(dist, 0, None).max()) if len(dist) else 0.0
        out = dist if ids is vids or np.array_equal(ids, vids) else dist[vids]
        mean = float(np.clip(out, 0, None).mean()) if len(out) else 0.0
    else:  # no 3-D output (degenerate or empty): containment is undefined
        out = np.zeros(0)
        worst = mean = None
    v_exact = exact_volume(p, exact)
    v_out = polyhedron_volume(p, sub) if sub.n_faces else 0.0
    slivers = 0
    if polys.n_faces:
        a, b = p[polys.flat], p[polys.flat[polys.nxt]]
        el = np.linalg.norm(b - a, axis=1)
        starts = polys.offsets[:-1]
        per = np.add.reduceat(el, starts)
        longest = np.maximum.reduceat(el, starts)
        width = 2 * fp.area / np.where(per > 0, per, 1.0)
        slivers = int(np.sum((width < SLIVER_RATIO * longest) | (width < eps)))
    return {
        "exact_faces": len(exact.faces) if exact.dimension == 3 else 0,
        "exact_vertices": int(len(vids)),
        "containment_eps": None if worst is None else worst / eps,
        "containment_mean_eps": None if mean is None else mean / eps,
        "containment_abs": worst,
        "volume_rel_err": float((v_out - v_exact) / v_exact) if v_exact > 0 else None,
        "slivers": slivers,
        "lost": int(np.sum(out > k * eps)),
    }
