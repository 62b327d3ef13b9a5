"""Oracle ``orientation``: faces are CCW seen from outside, so normals point outward.

With c the mean of all hull vertices (strictly inside any non-flat convex polytope; summed as
offsets from one vertex, which keeps it accurate far off the origin), a face whose
plane has c more than ε in front of it (n_f·c − d_f > ε) points inward: error, measure = s/ε.
The signed volume V (divergence theorem) must not be negative beyond what a hull ε thick can
account for: V < −ε·A (A the total face area) is an error, measure = −V/(ε·A). A hull thinner than
ε (an exact hull of nearly flat input, say) may legitimately have |V| below rounding.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .geometry import FacePlanes
from .inputs import Polygons


def check_orientation(points: np.ndarray, polys: Polygons, fp: FacePlanes, eps: float) -> list[Finding]:
    if polys.n_faces == 0:
        return []
    # the mean as v0 + mean(v - v0): far off the origin the plain mean rounds by ~ulp(sum)/n per
    # addition (a cone_disk slab 3.4e-9 thick, 4.8e5 out: its float mean lay 5.8e-10 above the
    # top face, the exact centre 1.7e-9 below)
    v = points[polys.vertices()]
    c = v[0] + (v - v[0]).mean(axis=0)
    out = []
    with np.errstate(invalid="ignore"):  # zero-area faces have NaN normals; they never count
        s = fp.normal @ c - fp.d
        inward = (s > eps) & (fp.area > 0)
    if inward.any():
        ids = np.flatnonzero(inward)
        out.append(Finding("orientation", "error",
                           f"{len(ids)} face(s) facing inward (hull centre {s[ids].max() / eps:.3g}ε in "
                           f"front): faces {preview(ids)}", s[ids].max() / eps, ids,
                           kind="inward_face"))
    # faces of zero area (coincident or collinear corners) have no normal and add no volume
    sized = (fp.area > 0) & np.isfinite(fp.normal).all(axis=1) & np.isfinite(fp.d)
    vol = float(np.sum(fp.area[sized] * (fp.d[sized] - fp.normal[sized] @ c)) / 3.0)
    slack = eps * float(np.sum(fp.area[sized]))
    if not vol >= -slack:  # also catches NaN
        measure = -vol / slack if slack > 0 else float("inf")
        out.append(Finding("orientation", "error",
                           f"signed volume {vol:.6g} is negative beyond ε·area ({slack:.3g})",
                           measure, [], kind="negative_volume"))
    return out
