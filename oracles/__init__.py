"""qhlab.oracles: the lab's verdicts on a hull (DESIGN §5, CONTRACTS.md).

``check`` is the single entry point. It judges any hull given as polygons (or triangles) of input
indices and returns a list of ``Finding``; empty means every oracle passed. One module per oracle
family states its invariant and tolerance: integrity.py (integrity, polygon), topology.py (euler,
vertex_degree), convexity.py, planarity.py, orientation.py, containment.py (containment,
lost_vertex, interior_vertex), degenerate.py (degenerate_status), epsilon.py (epsilon: the
reported plane thickness matches the hull's own strategy, when the hull names one). reference.py holds the exact
CGAL hull; quality.py the quality measures used by ``qhlab compare``.
"""
from __future__ import annotations

from typing import Iterable

import numpy as np

from .containment import check_containment, check_interior_vertex, check_lost_vertex, output_planes
from .convexity import check_convexity, check_reflex_corners
from .degenerate import STATUSES, check_degenerate_status
from .epsilon import check_epsilon
from .findings import ORACLES, SEVERITIES, Finding
from .geometry import face_planes, refit_bent_faces
from .inputs import as_epsilon, as_points, as_polygons
from .integrity import check_mesh, check_polygons, check_soup
from .orientation import check_orientation
from .planarity import check_planarity
from .reference import ExactHull, exact_hull, reference_faces
from .topology import check_euler, check_vertex_degree

__all__ = ["check", "Finding", "ORACLES", "SEVERITIES", "ExactHull", "exact_hull", "reference_faces",
           "quality", "resolve_reference"]


def resolve_reference(points: np.ndarray, reference="auto") -> ExactHull | None:
    """The exact hull to judge against: an ``ExactHull`` as given, the cached CGAL hull for
    ``"auto"``/``True`` (``"auto"`` gives None when the extension is not built), None for False."""
    if isinstance(reference, ExactHull):
        return reference
    if reference is False or reference is None:
        return None
    if reference not in ("auto", True):
        raise ValueError(f"reference: expected 'auto', True, False or an ExactHull, got {reference!r}")
    try:
        return exact_hull(points)
    except ImportError:
        if reference is True:
            raise
        return None


def check(points, faces=None, *, epsilon, hull=None, convexity: str = "strict", k: float = 2.0,
          status: str | None = None, dimension: int | None = None, reference="auto",
          oracles: Iterable[str] | None = None, detects_degenerate: bool = True) -> list[Finding]:
    """Judge a hull of ``points``.

    points: (N, 3) reals. faces: polygons or triangles of indices into ``points`` (list of
    sequences or (F, m) array), CCW seen from outside; defaults to ``hull.faces``.
    epsilon: the plane thickness the hull claims (input units); None = talk formula at float64;
    values below 3·S·DBL_EPSILON are raised to it (float64 judging resolution; ``exact`` → 0).
    hull: our ``Hull``; adds the half-edge checks of ``hull.mesh``, supplies status/dimension, and
    (when it has ``strategy``/``precision``) the ``epsilon`` oracle on the ε reported.
    convexity: "strict" (concave and coplanar-unmerged edges, polygons with a reflex corner) or
    "weak" (concave edges only; for triangulating libraries and exact facets).
    k: slack factor for containment, lost/interior vertex, planarity and reflex-corner errors and
    degenerate_status (default 2). status: "ok" | "degenerate" | "failed" (default
    ``hull.status`` or "ok"); for "degenerate" only ``degenerate_status`` runs, judged with
    ``dimension`` (0, 1, 2); for "failed" nothing does. reference: "auto" (CGAL when built), True,
    False, or an ``ExactHull``. oracles: restrict to these names (default all).
    detects_degenerate: False for a library that never says "degenerate" (manifold3d, ``user:``
    hulls): its "ok" on flat input is then no ``degenerate_status`` error (its flat mesh is judged
    by the other oracles) and its "degenerate" (an empty result) is judged as dimension 2,
    whatever ``dimension`` says (degenerate.py).
    Bad arguments raise ValueError.
    """
    p = as_points(points)
    eps_given, eps = as_epsilon(epsilon, p)
    if not (isinstance(k, (int, float)) and np.isfinite(k) and k >= 1):
        raise ValueError(f"k: expected a finite slack factor ≥ 1, got {k!r}")
    if convexity not in ("strict", "weak"):
        raise ValueError(f"convexity: expected 'strict' or 'weak', got {convexity!r}")
    if status is None:
        status = getattr(hull, "status", "ok") if hull is not None else "ok"
    if status not in STATUSES:
        raise ValueError(f"status: expected one of {STATUSES}, got {status!r}")
    if dimension is None and hull is not None:
        dimension = getattr(hull, "dimension", None)
    wanted = set(ORACLES if oracles is None else oracles)
    unknown = wanted - set(ORACLES)
    if unknown:
        raise ValueError(f"oracles: unknown names {sorted(unknown)}; expected some of {ORACLES}")
    if faces is None and hull is not None:
        faces = getattr(hull, "faces", None)
    if faces is None:
        if status == "ok":
            raise ValueError("faces: required for an ok hull (or pass hull=)")
        faces = []
    polys_all = as_polygons(faces)
    exact_needed = wanted & {"containment", "lost_vertex", "interior_vertex", "degenerate_status"}
    exact = resolve_reference(p, reference) if exact_needed and status != "failed" else None

    out: list[Finding] = []
    if status != "ok":
        if "degenerate_status" in wanted:
            out += check_degenerate_status(p, status, dimension, eps, k, exact,
                                           bool(detects_degenerate))
        return out

    n = len(p)
    poly_findings, valid = check_polygons(polys_all, n, p)
    if "polygon" in wanted:
        out += poly_findings
    polys = polys_all if valid.all() else polys_all.subset(valid)
    back = np.flatnonzero(valid)

    def on_faces(found: list[Finding]) -> list[Finding]:
        # face indices of findings judged on the valid subset, mapped back to `faces` (the mesh
        # check and the vertex-degree oracle name mesh edges/faces and vertices: not mapped)
        if not valid.all():
            for f in found:
                f.elements = [int(back[e]) for e in f.elements]
        return found

    if "integrity" in wanted:
        out += on_faces(check_soup(polys, n))
        mesh = getattr(hull, "mesh", None) if hull is not None else None
        if mesh is not None:
            out += check_mesh(mesh, polys_all, n)
    if "euler" in wanted:
        out += check_euler(polys)
    if "vertex_degree" in wanted:
        out += check_vertex_degree(polys)
    fp = refit_bent_faces(p, polys, face_planes(p, polys), eps)
    if "orientation" in wanted:
        out += on_faces(check_orientation(p, polys, fp, eps))
    if "convexity" in wanted:
        out += on_faces(check_convexity(polys, fp, n, eps, convexity, k, resolved=eps_given >= eps))
        if convexity == "strict":
            out += on_faces(check_reflex_corners(p, polys, fp, eps, k))
    if "planarity" in wanted:
        out += on_faces(check_planarity(p, polys, fp, eps, k))
    planes = (output_planes(p, polys, fp, k * eps)
              if polys.n_faces and {"containment", "lost_vertex"} & wanted else None)
    if "containment" in wanted:
        out += check_containment(p, polys, fp, eps, k, exact, planes)
    if "lost_vertex" in wanted:
        out += check_lost_vertex(p, polys, fp, eps, k, exact, planes)
    if "interior_vertex" in wanted:
        out += check_interior_vertex(p, polys, eps, k, exact)
    if "degenerate_status" in wanted:
        out += check_degenerate_status(p, status, dimension, eps, k, exact,
                                       bool(detects_degenerate))
    if "epsilon" in wanted and hull is not None:
        out += check_epsilon(p, eps_given, getattr(hull, "strategy", None),
                             getattr(hull, "precision", None))
    return out


from .quality import quality  # noqa: E402
