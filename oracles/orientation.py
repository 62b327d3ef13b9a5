"""Oracle ``orientation``: faces are CCW seen from outside, so normals point outward.

With c the mean of all hull vertices (strictly inside any non-flat convex polytope), a face whose
plane has c more than ε in front of it (n_f·c − d_f > ε) points inward: error, measure = s/ε.
The signed volume (divergence theorem) must be positive: error otherwise, measure = 1.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .geometry import FacePlanes
from .inputs import Polygons


def check_orientation(points: np.ndarray, polys: Polygons, fp: FacePlanes, eps: float) -> list[Finding]:
    if polys.n_faces == 0:
        return []
    c = points[polys.vertices()].mean(axis=0)
    s = fp.normal @ c - fp.d
    out = []
    inward = (s > eps) & (fp.area > 0)
    if inward.any():
        ids = np.flatnonzero(inward)
        out.append(Finding("orientation", "error",
                           f"{len(ids)} face(s) facing inward (hull centre {s[ids].max() / eps:.3g}ε in "
                           f"front): faces {preview(ids)}", s[ids].max() / eps, ids))
    vol = float(np.sum(fp.area * (fp.d - fp.normal @ c)) / 3.0)
    if not vol > 0:
        out.append(Finding("orientation", "error", f"signed volume {vol:.6g} is not positive", 1.0, []))
    return out
