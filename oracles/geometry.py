"""Vectorised polygon geometry shared by the oracles (float64, numpy).

Face planes: a face whose corners are exactly coplanar (every triangle, every polygon of an exact
or exactly merged hull) gets its exact plane rounded once (``_cgal.exact_face_planes``), because a
float fit of a sliver is ill-conditioned and exact hulls of rounded inputs are full of slivers.
Other faces (bent polygons of fat hulls) use Newell's method about the face centroid (the talk's
"Face Merging: Newell Plane"; moving the polygon to the origin first keeps the normal accurate):
n = Σ (v_i − c) × (v_{i+1} − c), unit-normalised, d = n·c. |n_raw|/2 is the (vector) area.
Distances n·p − d are evaluated in float64; their rounding error is a few ulps of max|coord| (plus
the normal's own error times the distance along the face), which the ε floor of
``inputs.as_epsilon`` stays above. A face's own corners are measured from its centroid instead
(``face_bend``), where ε is only a few ulps of the coordinates: that rounding would be a sizeable
part of ε.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .inputs import Polygons, distinct

# Above this many (query × plane) pairs the dense evaluation switches to nearest-vertex candidates.
DENSE_LIMIT = 1_000_000
KNN = 8
CHUNK = 1 << 15


try:  # the same loop in C++ (no (Q, F) temporaries); numpy below when the extension is absent
    from ._cgal import max_plane_distance as _kernel
    from ._cgal import max_plane_distance_near as _near
    from ._cgal import exact_face_planes as _exact_planes
except ImportError:  # pragma: no cover
    _kernel = _near = _exact_planes = None


@dataclass
class FacePlanes:
    normal: np.ndarray    # (F, 3) unit (zero rows for zero-area faces)
    d: np.ndarray         # (F,)
    centroid: np.ndarray  # (F, 3) mean of the corners
    area: np.ndarray      # (F,)

    @property
    def planes(self) -> np.ndarray:
        return np.column_stack([self.normal, self.d])


def face_planes(points: np.ndarray, polys: Polygons) -> FacePlanes:
    """Newell planes of all faces at once. Faces must have valid indices (checked by ``polygon``)."""
    F = polys.n_faces
    if F == 0:
        z = np.zeros((0, 3))
        return FacePlanes(z, np.zeros(0), z, np.zeros(0))
    sizes = polys.sizes
    starts = polys.offsets[:-1]
    v = points[polys.flat]
    centroid = np.add.reduceat(v, starts, axis=0) / sizes[:, None]
    rel = v - np.repeat(centroid, sizes, axis=0)
    raw = np.add.reduceat(np.cross(rel, rel[polys.nxt]), starts, axis=0)
    length = np.linalg.norm(raw, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = np.where(length[:, None] > 0, raw / length[:, None], 0.0)
    d = np.einsum("ij,ij->i", normal, centroid)
    if _exact_planes is not None:
        ex_planes, ex = _exact_planes(points, polys.flat, polys.offsets)
        ex = ex.astype(bool)
        if ex.any():
            en = ex_planes[ex, :3]
            ed = ex_planes[ex, 3]
            # keep the polygon's own orientation where its Newell vector is well conditioned
            # (a non-convex planar polygon could give the triple the other orientation)
            extent = np.maximum.reduceat(np.einsum("ij,ij->i", rel, rel), starts)[ex]
            flip = (np.einsum("ij,ij->i", en, raw[ex]) < 0) & (length[ex] > 1e-6 * extent)
            en[flip] *= -1
            ed[flip] *= -1
            normal[ex] = en
            d[ex] = ed
    return FacePlanes(normal, d, centroid, 0.5 * length)


def refit_bent_faces(points: np.ndarray, polys: Polygons, fp: FacePlanes, tol: float) -> FacePlanes:
    """Replace the Newell plane of every polygon bent more than ``tol`` off it by its
    least-squares plane when that one is flatter (returns ``fp`` itself, updated in place).

    Newell's normal is a sum of cross products of corner offsets; on a needle or sliver polygon
    (two clusters of nearly coincident corners, as duplicates with ulp jitter produce) those
    cross products cancel and the float64 normal is tilted by ~DBL_EPSILON·L/w (L the length, w
    the width of the polygon), which shows as corners thousands of ε off a plane they are in fact
    within ε of. The smallest right singular vector of the centred corner matrix is the
    least-squares normal, but LAPACK's is accurate only to ~DBL_EPSILON in each component, i.e.
    up to DBL_EPSILON·L off in height across the polygon: where ε is a few ulps of the
    coordinates (float64 working precision) that is several ε (a 7-corner cube face 4273 units
    out: 5.5 ε off its SVD normal, 1.6 ε off the exact least-squares plane). So the normal is
    refined (``_refine_normal``), from the SVD's and from Newell's, and the flattest of the
    candidates is kept. Any plane is a sound witness of flatness. Invariant kept: a face's plane
    is never replaced by one its corners are farther from; orientation follows the Newell normal
    (or the area vector).
    """
    if polys.n_faces == 0:
        return fp
    sizes = polys.sizes
    dev = face_bend(points, polys, fp)
    for f in np.flatnonzero((sizes > 3) & (dev > tol)):
        v = points[polys.flat[polys.offsets[f]:polys.offsets[f + 1]]]
        c = v.mean(axis=0)
        rel = centred(v)  # as face_bend measures
        ref = fp.normal[f] if fp.area[f] > 0 else None
        svd = np.linalg.svd(rel)[2][-1]
        cands = [svd, _refine_normal(rel, svd)]
        if ref is not None:
            cands.append(_refine_normal(rel, ref))
        best, best_dev = None, dev[f]
        for n in cands:
            if n is None:
                continue
            if n @ (ref if ref is not None else svd) < 0:
                n = -n
            dn = np.abs(rel @ n).max()
            if dn < best_dev:
                best, best_dev = n, dn
        if best is not None:
            fp.normal[f] = best
            fp.d[f] = float(best @ c)
    return fp


def _refine_normal(rel: np.ndarray, n0: np.ndarray, steps: int = 2) -> np.ndarray | None:
    """The least-squares normal of centred corners ``rel`` near the unit normal ``n0``: heights
    h = rel·n0 fitted as a·u + b·w + e over the in-plane coordinates (u, w) of an orthonormal
    basis (t1, t2, n0), then n = n0 − a·t1 − b·t2, normalised; repeated ``steps`` times. The
    heights are tiny next to (u, w), so this well-conditioned 3-column fit is accurate where the
    SVD's smallest vector is not (its error is relative to the polygon's extent)."""
    n = np.asarray(n0, float)
    ln = np.linalg.norm(n)
    if not ln > 0:
        return None
    n = n / ln
    for _ in range(steps):
        t1, t2 = tangent_frame(n)
        A = np.column_stack([rel @ t1, rel @ t2, np.ones(len(rel))])
        coef, *_ = np.linalg.lstsq(A, rel @ n, rcond=None)
        if not np.all(np.isfinite(coef)):
            return None
        m = n - coef[0] * t1 - coef[1] * t2
        lm = np.linalg.norm(m)
        if not lm > 0:
            return None
        n = m / lm
    return n


def supporting_offsets(points: np.ndarray, polys: Polygons, fp: FacePlanes, cap: float) -> np.ndarray:
    """Offsets d'_f ≥ d_f of planes parallel to each face plane through its highest corner,
    raised by at most ``cap``: d'_f = d_f + min(max_v (n_f·v − d_f)⁺, cap).

    A fat hull's merged polygon has corners up to its bend on both sides of any plane fitted to
    it (the hull itself reports the supporting plane, hull_impl ``output_plane``). Distances of
    other points measured from the fitted middle plane overstate how far they stick out of the
    polygon by up to that bend; measured from the supporting plane they do not. The cap (k·ε,
    the planarity oracle's error threshold) keeps a badly bent polygon, which ``planarity``
    reports, from hiding a point far outside.
    """
    if polys.n_faces == 0:
        return fp.d.copy()
    up = np.maximum.reduceat(corner_distances(points, polys, fp), polys.offsets[:-1])
    return fp.d + np.clip(up, 0.0, cap)


def corner_distances(points: np.ndarray, polys: Polygons, fp: FacePlanes) -> np.ndarray:
    """Signed distance of every corner (slot of ``polys.flat``) to its own face plane."""
    fo = polys.face_of
    return np.einsum("ij,ij->i", points[polys.flat], fp.normal[fo]) - fp.d[fo]


def face_bend(points: np.ndarray, polys: Polygons, fp: FacePlanes) -> np.ndarray:
    """Per face, the largest distance of a corner from the face plane, measured from the face
    centroid: max |n·(v − c)| over the corners (the plane through c, which a Newell or
    least-squares plane is; an exact plane holds c within its rounding).

    Not as n·v − d: that rounds by an ulp of the coordinates' magnitude per corner, a quarter ε
    where ε is a few float64 ulps (a 16-corner fan face 3.6e-12 from the origin, ε 4 ulps,
    measured 2.08 ε bent that way and 1.93 ε centred). The offsets v − c are taken as
    (v − v₀) − mean(v − v₀) from the first corner v₀ (``centred_corners``): c itself, rounded to
    the coordinates, is off the corners' mean by up to half an ulp of them (a 13-corner cap 4114
    units out, ε 3 ulps: a sixth of ε)."""
    if polys.n_faces == 0:
        return np.zeros(0)
    h = np.einsum("ij,ij->i", centred_corners(points, polys), fp.normal[polys.face_of])
    return np.maximum.reduceat(np.abs(h), polys.offsets[:-1])


def tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors t1, t2 with (t1, t2, n) orthonormal, for a unit vector n."""
    t1 = np.cross(n, np.eye(3)[int(np.argmin(np.abs(n)))])
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def centred(v: np.ndarray) -> np.ndarray:
    """One face's corners ``v`` as offsets from their mean, the way ``centred_corners`` takes
    them for every face."""
    r = v - v[0]
    return r - r.mean(axis=0)


def centred_corners(points: np.ndarray, polys: Polygons) -> np.ndarray:
    """Every corner's offset from its face's mean corner, (v − v₀) − mean(v − v₀) with v₀ the
    face's first corner: exact differences for a face much smaller than its distance from the
    origin, so the offsets are accurate to the face's size, not the coordinates'."""
    starts = polys.offsets[:-1]
    fo = polys.face_of
    v = points[polys.flat]
    r = v - v[starts][fo]
    return r - (np.add.reduceat(r, starts, axis=0) / polys.sizes[:, None])[fo]


def _incidence(polys: Polygons) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertex → faces in CSR form: (vertex ids (V,), offsets (V+1,), faces)."""
    fo = polys.face_of
    order = np.argsort(polys.flat)
    verts, counts = distinct(polys.flat, return_counts=True)
    off = np.zeros(len(verts) + 1, np.int64)
    np.cumsum(counts, out=off[1:])
    return verts, off, fo[order].astype(np.int64)


def _ring_candidates(polys: Polygons, verts: np.ndarray, rows: np.ndarray, k: int) -> np.ndarray:
    """For queries that are polytope vertices (row ``rows`` of ``verts``): the vertex and up to
    k − 1 of its edge neighbours, padded with the vertex itself — i.e. its 2-ring of faces."""
    a, b = polys.flat, polys.flat[polys.nxt]
    order = np.argsort(a)
    n = int(max(a.max(), verts.max())) + 1
    row_of = np.full(n, -1, np.int64)
    row_of[verts] = np.arange(len(verts))
    b_rows = row_of[b[order]]
    counts = np.bincount(a, minlength=n)[verts]
    adj_off = np.r_[0, np.cumsum(counts)[:-1]]
    adj_end = adj_off + counts
    idx = adj_off[rows][:, None] + np.arange(k - 1)
    valid = idx < adj_end[rows][:, None]
    nb = np.where(valid, b_rows[np.minimum(idx, len(a) - 1)], rows[:, None])
    return np.column_stack([rows, nb])


def max_plane_distance(query: np.ndarray, planes: np.ndarray, *, points: np.ndarray | None = None,
                       polys: Polygons | None = None, query_ids: np.ndarray | None = None) -> np.ndarray:
    """max_f (n_f·q − d_f) for each query point: > 0 outside the polytope of the planes, and for
    points inside a convex polytope it is minus the distance to its boundary.

    Dense (all planes, C++ loop) while query × planes ≤ DENSE_LIMIT. Beyond that, when the
    polygons are given, each query is tested only against candidate faces: for a query that is
    itself a polytope vertex (``query_ids``) the faces of its 2-ring, otherwise the faces incident
    to its KNN nearest polytope vertices (scipy cKDTree). A subset can only *under*-estimate the
    maximum, so this never invents a violation; for a convex polytope the face attaining the
    maximum for a point near the surface is among the candidates except in contrived cases.
    """
    q = np.asarray(query, dtype=np.float64).reshape(-1, 3)
    P = np.ascontiguousarray(np.asarray(planes, dtype=np.float64).reshape(-1, 4))
    if len(P) == 0:
        return np.full(len(q), -np.inf)
    n, d = P[:, :3], P[:, 3]
    if len(q) * len(P) <= DENSE_LIMIT or polys is None or points is None:
        if _kernel is not None:
            return _kernel(q, P)
        out = np.empty(len(q))
        step = max(1, CHUNK // len(P))  # blocks that stay in cache
        for s in range(0, len(q), step):
            out[s:s + step] = (q[s:s + step] @ n.T - d).max(axis=1)
        return out
    verts, off, inc = _incidence(polys)
    k = min(KNN, len(verts))
    nb = np.empty((len(q), k), dtype=np.int64)
    is_v = np.zeros(len(q), bool)
    if query_ids is not None:
        query_ids = np.asarray(query_ids, np.int64)
        rows = np.clip(np.searchsorted(verts, query_ids), 0, len(verts) - 1)
        is_v = verts[rows] == query_ids
        if is_v.any():
            nb[is_v] = _ring_candidates(polys, verts, rows[is_v], k)
    if (~is_v).any():
        from scipy.spatial import cKDTree

        _, near = cKDTree(points[verts]).query(q[~is_v], k=k)
        nb[~is_v] = np.asarray(near, dtype=np.int64).reshape(-1, k)
    if _near is not None:
        return _near(q, P, nb, off, inc)
    out = np.full(len(q), -np.inf)
    for i in range(len(q)):  # pragma: no cover - numpy fallback without the extension
        fs = np.concatenate([inc[off[v]:off[v + 1]] for v in nb[i]])
        out[i] = (n[fs] @ q[i] - d[fs]).max()
    return out


def polyhedron_volume(points: np.ndarray, polys: Polygons, fp: FacePlanes | None = None) -> float:
    """Signed volume by the divergence theorem (positive for outward-oriented closed surfaces)."""
    if polys.n_faces == 0:
        return 0.0
    fp = fp or face_planes(points, polys)
    origin = points[polys.flat].mean(axis=0)
    return float(np.sum(fp.area * (fp.d - fp.normal @ origin)) / 3.0)
