"""Oracle ``planarity``: every polygon is flat within the plane thickness.

dev_f = max over corners v of |n_f·(v − c_f)| (``geometry.face_bend``) with the face's plane
(geometry.py): its Newell plane through the centroid c_f, or its least-squares plane when that one
is flatter (``refit_bent_faces``: Newell's normal is ill-conditioned on needle polygons, and any
plane is a sound witness of flatness), or, where that is more than k·ε, the corners' distance from
their Chebyshev (minimax) plane when smaller (``minimax_bend``). dev > k·ε is an error (the
polygon is not a face of any fat hull); ε < dev ≤ k·ε is a warning (bent more than the nominal
thickness but within the slack that merging and re-fitting a plane can accumulate).
measure = dev/ε. Triangles are flat by construction.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .geometry import FacePlanes, centred, face_bend, tangent_frame
from .inputs import Polygons


def check_planarity(points: np.ndarray, polys: Polygons, fp: FacePlanes, eps: float,
                    k: float) -> list[Finding]:
    if polys.n_faces == 0 or (polys.sizes <= 3).all():
        return []
    dev = face_bend(points, polys, fp)
    dev[polys.sizes <= 3] = 0.0
    for f in np.flatnonzero(dev > k * eps):  # a linear program each: only where it can matter
        dev[f] = min(dev[f], minimax_bend(points[polys.flat[polys.offsets[f]:polys.offsets[f + 1]]],
                                          fp.normal[f]))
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


def minimax_bend(v: np.ndarray, n: np.ndarray) -> float:
    """How far the corners ``v`` are from their Chebyshev (minimax) plane near the unit normal
    ``n``: min over planes of the farthest corner's distance, by a linear program over the tilt
    (a, b) in the tangent frame of n and the offset d (heights h ≈ a·u + b·w + d, |residual| ≤ t,
    minimise t), then measured exactly as half the spread of the corners along the tilted normal.
    The Newell and least-squares planes through the centroid minimise other things than the
    farthest corner (a polygon whose corners span 3.3ε can have one 2.2ε off its least-squares
    plane); the minimax plane is the flatness itself."""
    from scipy.optimize import linprog

    rel = centred(v)
    t1, t2 = tangent_frame(n)
    u, w, h = rel @ t1, rel @ t2, rel @ n
    # scaled to the corners' extent so the program is well conditioned
    L = float(max(np.abs(u).max(), np.abs(w).max(), 1e-300))
    H = float(max(np.abs(h).max(), 1e-300))
    k = len(v)
    one = np.ones(k)
    A = np.vstack([np.column_stack([-u / L, -w / L, -one, -one]),
                   np.column_stack([u / L, w / L, one, -one])])
    r = linprog([0, 0, 0, 1], A_ub=A, b_ub=np.concatenate([-h / H, h / H]),
                bounds=[(None, None)] * 4, method="highs")
    best = 0.5 * float(h.max() - h.min())
    if r.status == 0:
        m = n - (r.x[0] * H / L) * t1 - (r.x[1] * H / L) * t2
        z = rel @ (m / np.linalg.norm(m))
        best = min(best, 0.5 * float(z.max() - z.min()))
    return best

