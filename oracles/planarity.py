"""Oracle ``planarity``: every polygon is flat within the plane thickness.

dev_f = max over corners v of |n_f·(v − c_f)| (``geometry.face_bend``) with the face's plane
(geometry.py): its Newell plane through the centroid c_f, or its least-squares plane when that one
is flatter (``refit_bent_faces``: Newell's normal is ill-conditioned on needle polygons, and any
plane is a sound witness of flatness). dev > k·ε is an error (the polygon is not a face of any
fat hull); ε < dev ≤ k·ε is a warning (bent more than the nominal thickness but within the slack that merging and re-fitting a
plane can accumulate). measure = dev/ε. Triangles are flat by construction.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .geometry import FacePlanes, face_bend
from .inputs import Polygons


def check_planarity(points: np.ndarray, polys: Polygons, fp: FacePlanes, eps: float,
                    k: float) -> list[Finding]:
    if polys.n_faces == 0 or (polys.sizes <= 3).all():
        return []
    dev = face_bend(points, polys, fp)
    dev[polys.sizes <= 3] = 0.0
    out = []
    bad = dev > k * eps
    warn = (dev > eps) & ~bad
    for mask, sev, what in ((bad, "error", f"more than {k:g}ε"), (warn, "warning", f"between ε and {k:g}ε")):
        ids = np.flatnonzero(mask)
        if len(ids):
            out.append(Finding("planarity", sev,
                               f"{len(ids)} polygon(s) bent {what} off their plane (worst "
                               f"{dev[ids].max() / eps:.3g}ε): faces {preview(ids)}",
                               dev[ids].max() / eps, ids, kind="bent_polygon"))
    return out
