"""Adapters: every hull the lab can judge, behind one call ``build(points) -> HullResult``.

An adapter also declares what its library promises, so the oracles judge it in the matching mode
and no library is flagged for what it never promised:

| name | faces | vertices are inputs | own ε (``HullResult.epsilon``) | says "degenerate" |
|---|---|---|---|---|
| ``qhlab`` | convex polygons | yes | its strategy's plane thickness | yes (its own check) |
| ``qhull`` / ``qhull:OPTS`` | its facets (polygons rebuilt from the Qt triangles) | yes | its outer−inner plane width, ≥ 2·DISTround (``C-x``: ≥ x; ``QJ``: joggle) | on QH6154 / QH6214 |
| ``manifold3d`` | its faces (``face_id`` groups of its triangles) | mapped back (nearest; recorded) | 1e-7·max|coord| | never |
| ``cgal`` | exact polygons | yes | none (NaN) | yes (exact dimension) |
| ``user:M:F`` | either | assumed | none (NaN) | never |

``Adapter.convexity`` is ``"weak"`` for triangulating libraries (coplanar triangles meet at flat
edges) and for the exact hull (faces a few ulps from coplanar are legitimately separate),
``"strict"`` for fat-plane polygons. A NaN epsilon means "judge me at the harness's default"
(``talk`` at float64).

Invariants of every ``HullResult`` with ``status == "ok"``: ``faces`` are int32 arrays of indices
into the points given to ``build``, each a polygon (a triangle for triangulating adapters) ordered
counter-clockwise seen from outside and consistently wound (every directed edge once). A library
error is raised (the harness turns it into an ``error`` finding) unless the library documents it
as "this input is degenerate" — Qhull's QH6154 "initial simplex is flat" and QH6214 "not enough
points" — in which case the adapter returns ``status="degenerate"`` with a float estimate of the
affine dimension (``affine_dimension``), and the ``degenerate_status`` oracle decides whether the
input really was. Bad points (wrong shape, NaN/inf, non-numeric) are a ``ValueError``.

Names (DESIGN §6): ``qhlab``, ``qhull`` (or ``qhull:OPTIONS``, e.g. ``qhull:QJ``), ``manifold3d``,
``cgal``, ``user:MODULE:FUNCTION``.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np


# "No tolerance of its own" is NaN, never 0: the harness judges a result at its finite epsilon, and
# judging at 0 would count every float rounding in the oracles' own plane arithmetic as a failure
# (seen as "2.9e13 ε outside" for the exact hull of a rotated grid). NaN → talk at float64.
NO_TOLERANCE = float("nan")


@dataclass
class HullResult:
    status: str
    faces: list[np.ndarray]
    epsilon: float
    dimension: int = 3
    message: str = ""
    hull: object | None = None
    stats: dict = field(default_factory=dict)


class DeferredHullResult(HullResult):
    """A ``HullResult`` whose ``faces``, ``epsilon``, ``message`` and ``stats`` are computed on
    first access by ``finish() -> (faces, epsilon, message, stats)``.

    The harness times ``Adapter.build`` as the library's build time (``cases.seconds``, the
    leaderboard's speed). The lab's own conversion of a peer's output (orienting and merging
    Qhull's triangles, measuring its plane width, mapping manifold3d's vertices back to input
    indices) is not the library's work; deferring it keeps it out of that measurement. Status
    and dimension are known at build time.
    """

    def __init__(self, status: str, dimension: int, hull: object | None,
                 finish: Callable[[], tuple]):
        self.status, self.dimension, self.hull = status, dimension, hull
        self._finish, self._value = finish, None

    def _get(self) -> tuple:
        if self._value is None:
            self._value = self._finish()
        return self._value

    faces = property(lambda self: self._get()[0])
    epsilon = property(lambda self: self._get()[1])
    message = property(lambda self: self._get()[2])
    stats = property(lambda self: self._get()[3])


@dataclass
class Adapter:
    name: str
    triangulated: bool
    vertices_are_inputs: bool
    build: Callable[[np.ndarray], HullResult]
    strategy: str = "-"
    precision: str = "-"
    tolerance: float | None = None   # fixed merge/joggle radius from options, input units; None: none
    description: str = ""
    # Whether the library itself classifies degenerate input (status "degenerate" + dimension).
    # When False the degenerate_status oracle has no claim to hold it to: the worker passes
    # check(detects_degenerate=False), so its "ok" on flat input (a zero-volume mesh) is judged by
    # the other oracles only, and its "degenerate" (an empty result) as the claim "dimension 2"
    # (oracles/degenerate.py).
    detects_degenerate: bool = True
    # Whether faces within the library's tolerance of coplanar are merged into one polygon (fat
    # planes). An exact hull merges only exactly coplanar faces, so an edge between two faces a
    # few ulps from coplanar is correct for it, not an unmerged defect.
    merges_near_coplanar: bool = True

    @property
    def convexity(self) -> str:
        """Convexity mode the oracles must use: ``strict`` only for polygon output with fat-plane
        merging; ``weak`` for triangulating libraries and for the exact hull."""
        return "strict" if (not self.triangulated and self.merges_near_coplanar) else "weak"


IMPLS: dict[str, str] = {
    "qhlab": "this lab's Quickhull (C++), fat planes per --strategy/--precision; convex polygons",
    "qhull": "scipy.spatial.ConvexHull (Qhull), its facets rebuilt from the Qt triangles; qhull:OPTIONS passes e.g. QJ or C-1e-6",
    "manifold3d": "manifold3d Manifold.hull_points → to_mesh64, its faces (face_id) mapped back to input indices",
    "cgal": "exact CGAL reference (convex_hull_3 or a Delaunay boundary, exact predicates), merged coplanar polygons",
    "user:MODULE:FUNCTION": "your callable: (N,3) float64 array → polygons or triangles of input indices",
}


def list_impls() -> dict[str, str]:
    """Adapter names with a one-line description each."""
    return dict(IMPLS)


def affine_dimension(points: np.ndarray, rel_tol: float = 1e-12) -> int:
    """Affine dimension (0..3) of ``points`` by singular values of the centred cloud.

    A direction counts when its singular value exceeds ``rel_tol`` × the bounding-box diagonal ×
    √N; this is a float estimate used only to label inputs a library declared degenerate.
    """
    p = np.asarray(points, np.float64)
    if len(p) == 0:
        return -1
    q = p - p.mean(axis=0)
    scale = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
    if scale == 0.0:
        return 0
    s = np.linalg.svd(q, compute_uv=False)
    return int(np.sum(s > rel_tol * scale * np.sqrt(len(p))))


def _directed_edges(tris: np.ndarray) -> np.ndarray:
    return np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])


def is_consistently_wound(tris: np.ndarray) -> bool:
    """True when no directed edge occurs twice (neighbours traverse shared edges oppositely)."""
    e = _directed_edges(np.asarray(tris, np.int64).reshape(-1, 3))
    if len(e) == 0:
        return True
    code = e[:, 0] * (int(e.max()) + 1) + e[:, 1]   # one int64 per directed edge (1-D unique is fast)
    return len(np.unique(code)) == len(code)


def orient_triangles(points: np.ndarray, tris: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Wind triangles CCW seen from outside, given each one's outward ``normals`` row.

    First per triangle: flip where (b−a)×(c−a) disagrees with the normal. For a sliver (or with
    Qhull's ``QJ``, whose normals belong to the joggled points, not these) that sign is noise, so
    when the result is not consistently wound the winding is propagated instead: from the
    triangle whose geometric test is most decisive, across shared edges (a neighbour must run a
    shared edge the other way), so the mesh's topology, not rounding, decides. Non-manifold edges
    stop the propagation; triangles it does not reach keep the geometric answer.
    """
    tris = np.asarray(tris, np.int64).reshape(-1, 3)
    if len(tris) == 0:
        return tris.astype(np.int32)
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    cross = np.cross(b - a, c - a)
    dots = np.einsum("ij,ij->i", cross, normals)
    wrong = dots < 0
    out = tris.copy()
    out[wrong, 1], out[wrong, 2] = tris[wrong, 2], tris[wrong, 1]
    if is_consistently_wound(out):
        return out.astype(np.int32)
    # Topological repair: undirected edge -> triangles using it.
    by_edge: dict[tuple[int, int], list[int]] = {}
    for t, (i, j, k) in enumerate(out.tolist()):
        for u, v in ((i, j), (j, k), (k, i)):
            by_edge.setdefault((min(u, v), max(u, v)), []).append(t)
    scale = np.linalg.norm(cross, axis=1) * np.linalg.norm(normals, axis=1)
    confidence = np.abs(dots) / np.where(scale > 0, scale, np.inf)
    done = np.zeros(len(out), bool)
    for seed in np.argsort(-confidence):
        if done[seed]:
            continue
        done[seed] = True
        stack = [int(seed)]
        while stack:
            t = stack.pop()
            i, j, k = out[t]
            for u, v in ((i, j), (j, k), (k, i)):
                users = by_edge[(min(u, v), max(u, v))]
                if len(users) != 2:
                    continue
                n = users[0] if users[1] == t else users[1]
                if done[n]:
                    continue
                row = out[n].tolist()
                # n must contain v→u; if it contains u→v, reverse it.
                if any(row[m] == u and row[(m + 1) % 3] == v for m in range(3)):
                    out[n, 1], out[n, 2] = out[n, 2], out[n, 1]
                done[n] = True
                stack.append(n)
    return out.astype(np.int32)


def _as_points(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    try:
        p = np.ascontiguousarray(p, np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"points must be numeric, got dtype {p.dtype}") from None
    if not np.isfinite(p).all():
        raise ValueError("points contain NaN or infinite coordinates")
    return p


# --- qhlab --------------------------------------------------------------------------------------

def _qhlab(strategy: str, precision: str, tolerance: float | None, **kw) -> Adapter:
    from qhlab.hull_impl import quickhull

    def build(points: np.ndarray) -> HullResult:
        h = quickhull(points, epsilon=strategy, precision=precision, tolerance=tolerance, **kw)
        return HullResult(h.status, list(h.faces), float(h.epsilon), h.dimension, h.message, h,
                          dict(h.stats))

    return Adapter("qhlab", False, True, build, strategy, precision, tolerance, IMPLS["qhlab"])


# --- qhull (scipy) ------------------------------------------------------------------------------

# Qhull errors that mean "the input has no 3-D hull" (qhull's own words, libqhull_r/user_r.h):
# QH6154 "initial simplex is flat" — all points coplanar/collinear/coincident within Qhull's
# roundoff; QH6214 "not enough points to construct initial simplex" — fewer than 4 points.
# Qhull promises this classification, so the adapter reports status "degenerate" and lets the
# degenerate_status oracle decide whether the input really was (a thin but 3-D input that Qhull
# calls flat is then a finding). Every other QH error is raised.
_QHULL_DEGENERATE = ("QH6154", "QH6214")


DBL_EPS = float(np.finfo(np.float64).eps)
QH_JOGGLE_DEFAULT = 30000.0  # qh_JOGGLEdefault, libqhull_r/user_r.h: joggle = this × DISTround


def qhull_distround(points: np.ndarray) -> float:
    """Qhull's DISTround for 3-D input (geom2_r.c qh_distround): ε·(3·min(√3·M, S)·1.01 + M),
    with M = max|coord| and S = Σ_axis max|coord| (DESIGN §4)."""
    a = np.abs(points).max(axis=0) if len(points) else np.zeros(3)
    m, sabs = float(a.max()), float(a.sum())
    return DBL_EPS * (3 * min(np.sqrt(3) * m, sabs) * 1.01 + m)


def _qhull_option_value(options: str, letter: str) -> float | None:
    """Value of the last ``<letter><number>`` option, e.g. ``C-1e-6`` → 1e-6, ``QJ1e-9`` → 1e-9."""
    val = None
    for tok in options.split():
        if tok.startswith(letter) and len(tok) > len(letter):
            try:
                val = abs(float(tok[len(letter):]))
            except ValueError:
                pass
    return val


def _qhull_tolerance(options: str) -> float | None:
    """A fixed radius stated in the options (``C-x``/``Cx`` merge, ``QJx`` joggle), else None."""
    return _qhull_option_value(options, "C") or _qhull_option_value(options, "QJ")


def qhull_epsilon(points: np.ndarray, options: str) -> float:
    """How far Qhull's output may be from the exact hull of the input, in input units.

    - default (pre-merge ``C-0``): 2·DISTround, Qhull's premerge centrum radius (the lab's
      ``qhull`` strategy at float64);
    - ``C-x``/``Cx``: max(x, 2·DISTround);
    - ``QJ``: √3·joggle with joggle = qh_JOGGLEdefault·DISTround, the first attempt's bound (Qhull
      multiplies it by 10 on each retry after a precision error; those retries are not visible
      through scipy); ``QJx``: √3·x.
    """
    dr = qhull_distround(points)
    if any(t.startswith("QJ") for t in options.split()):
        x = _qhull_option_value(options, "QJ")
        return float(np.sqrt(3) * (x if x is not None else QH_JOGGLE_DEFAULT * dr))
    c = _qhull_option_value(options, "C")
    e = float(max(c or 0.0, 2 * dr))
    return e if e > 0 else NO_TOLERANCE


def merge_coplanar_triangles(tris: np.ndarray, equations: np.ndarray) -> list[np.ndarray]:
    """A library's own facets back from its triangles: polygons of input indices.

    ``equations``: one key row (or value) per triangle; triangles with equal keys form one facet
    (Qhull: its ``equations`` rows; manifold3d: its ``face_id``).

    scipy always triangulates (``Qt``), and every triangle of one merged Qhull facet carries that
    facet's hyperplane (identical ``equations`` rows). Qt's triangles are an output artefact: Qhull
    documents that they may have zero area, and a zero-area triangle has no plane of its own, so an
    oracle measuring "concavity" against it reports noise (seen as 1e12–1e13 ε on coincident and
    duplicated points). Each group of triangles sharing an equation row is joined into the polygon
    bounded by its edges used once (wound like the triangles, which ``orient_triangles`` made
    consistent). A group whose boundary is not one simple cycle (a pinched vertex) keeps its
    triangles, so the result is always a closed, consistently wound mesh when the input was.
    """
    tris = np.asarray(tris, np.int64).reshape(-1, 3)
    if len(tris) == 0:
        return []
    keys = np.asarray(equations)
    keys = keys.reshape(len(tris), -1)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    group = np.asarray(group).ravel()
    order = np.argsort(group, kind="stable")
    cuts = np.flatnonzero(np.diff(group[order])) + 1
    sizes = np.bincount(group)
    # Simplicial facets (most of them on curved input) stay as they are, without a Python loop.
    out: list[np.ndarray] = list(tris[sizes[group] == 1].astype(np.int32))
    for members_idx in np.split(order, cuts):
        members = tris[members_idx]
        if len(members) == 1:
            continue
        directed = {(int(t[i]), int(t[(i + 1) % 3])) for t in members for i in range(3)}
        boundary = [(u, v) for u, v in directed if (v, u) not in directed]
        nxt: dict[int, int] = {}
        simple = True
        for u, v in boundary:
            if u in nxt:
                simple = False
                break
            nxt[u] = v
        loop: list[int] = []
        if simple and boundary:
            start = boundary[0][0]
            v = start
            while len(loop) <= len(boundary):
                loop.append(v)
                v = nxt.get(v, -1)
                if v == start or v < 0:
                    break
            simple = v == start and len(loop) == len(boundary)
        if simple and len(loop) >= 3:
            out.append(np.asarray(loop, np.int32))
        else:
            out.extend(t.astype(np.int32) for t in members)
    return out


QH_WIDE_MAXOUTSIDE2 = 1000.0  # qh_WIDEmaxoutside2 = 10·qh_WIDEmaxoutside, libqhull_r/user_r.h


def qhull_planes_width(points: np.ndarray, simplices: np.ndarray, equations: np.ndarray
                       ) -> tuple[float, float]:
    """Qhull's outer and inner plane offsets, recomputed from its own output.

    ``outer`` ≥ 0: the largest distance of an input point above any output facet's hyperplane
    (Qhull's qh.max_outside: every point lies below every facet's outer plane, qh_check_points);
    ``inner`` ≤ 0: the lowest a facet's own vertex lies below its hyperplane (qh.min_vertex). With
    ``Qt`` the triangles of one merged facet share its hyperplane (``equations`` rows), so a vertex
    of the merged facet is measured against it through the triangle that uses it. Qhull states
    that the exact hull lies between the inner and the outer planes (qh-impre.htm, "Imprecision in
    Qhull"); ``outer − inner`` is the width of that band. Evaluated in float64, in blocks of facets
    (O(N·F) work for the points outside the inscribed ball).
    """
    n, off = equations[:, :3], equations[:, 3]
    outer = 0.0
    if len(n):
        # Points inside the ball about the vertices' centroid that touches no facet plane are
        # below every plane: skip them. The rest in small blocks (the (block, F) temporaries stay
        # in cache; measured 15× faster than blocks of thousands at N = 2000).
        c = points[np.unique(simplices)].mean(axis=0)
        r_in = float(-(n @ c + off).max()) if len(n) else 0.0
        cand = points
        if r_in > 0:
            cand = points[np.linalg.norm(points - c, axis=1) >= r_in * (1 - 1e-9)]
        nt = np.ascontiguousarray(n.T)
        for s in range(0, len(cand), 32):
            v = cand[s:s + 32] @ nt
            v += off
            outer = max(outer, float(v.max()))
    own = np.einsum("fkj,fj->fk", points[simplices], n) + off[:, None]
    inner = min(0.0, float(own.min(initial=0.0)))
    return outer, inner


def qhull_judging_epsilon(points: np.ndarray, options: str, outer: float, inner: float) -> float:
    """The ε a Qhull result is judged at: what Qhull itself claims for this output.

    Rule: max(``qhull_epsilon`` (2·DISTround, or the option's radius), outer − inner), where
    outer/inner are the output's own plane offsets (``qhull_planes_width``). The outer−inner
    part is capped at qh_WIDEmaxoutside2 × 2·DISTround: beyond that Qhull would itself have
    stopped with a precision error (QH6298 "wide facet", qh_check_maxout), so a wider result is
    outside anything Qhull promises and is judged at the cap. A joggled run (``QJ``) is judged at
    its joggle bound as before (its equations belong to the joggled points).
    """
    base = qhull_epsilon(points, options)
    if any(t.startswith("QJ") for t in options.split()):
        return base
    dr = qhull_distround(points)
    width = min(outer - inner, QH_WIDE_MAXOUTSIDE2 * 2 * dr)
    e = max(base if np.isfinite(base) else 0.0, width)
    return float(e) if e > 0 else NO_TOLERANCE


def _qhull(options: str | None) -> Adapter:
    from scipy.spatial import ConvexHull, QhullError

    opts = (options or "").strip()
    name = "qhull" if not opts else f"qhull:{opts}"

    def build(points: np.ndarray) -> HullResult:
        p = _as_points(points)
        try:
            h = ConvexHull(p, qhull_options=opts or None)
        except QhullError as e:
            msg = str(e).strip()
            code = msg.split()[0] if msg else ""
            if code in _QHULL_DEGENERATE:
                # Qhull says "flat": at most 2-D. The float estimate may see a thin third
                # direction; the degenerate_status oracle judges that claim against the exact hull.
                return HullResult("degenerate", [], qhull_epsilon(p, opts),
                                  min(affine_dimension(p), 2),
                                  msg.splitlines()[0], None, {"qhull_error": code})
            raise
        def finish() -> tuple:
            tris = orient_triangles(p, h.simplices, h.equations[:, :3])
            faces = merge_coplanar_triangles(tris, h.equations)
            outer, inner = qhull_planes_width(p, h.simplices, h.equations)
            dr = qhull_distround(p)
            return (faces, qhull_judging_epsilon(p, opts, outer, inner), "",
                    {"n_vertices": int(len(h.vertices)), "n_faces": len(faces),
                     "volume": float(h.volume), "options": opts,
                     "max_outside": outer, "min_vertex": inner, "distround": dr,
                     "width_distround": (outer - inner) / dr if dr > 0 else None})

        return DeferredHullResult("ok", 3, h, finish)

    # Faces are Qhull's facets (polygons, ``merge_coplanar_triangles``). Judged in weak convexity:
    # Qhull merges facets only within its premerge centrum (≈ DISTround), narrower than the
    # outer−inner width it is judged at, so facets inside that width may legitimately stay apart.
    # A joggled run keeps triangles (QJ output is simplicial).
    return Adapter(name, False, True, build, tolerance=_qhull_tolerance(opts),
                   description=IMPLS["qhull"], merges_near_coplanar=False)


# --- manifold3d ---------------------------------------------------------------------------------

def map_to_inputs(points: np.ndarray, verts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the input point each output vertex is, and its distance (0 for an exact match).

    Exact coordinate match first (bitwise equal float64 triples, first occurrence); otherwise the
    nearest input point (scipy cKDTree). A non-zero distance means the library returned a vertex
    that is not an input point.
    """
    verts = np.ascontiguousarray(verts, np.float64).reshape(-1, 3)
    points = np.ascontiguousarray(points, np.float64).reshape(-1, 3)
    # Only rows whose x equals some output vertex's x can match (np.isin is a C sort-merge), so the
    # Python dict sees a handful of candidates, not the (possibly million-point) input.
    cand = np.flatnonzero(np.isin(points[:, 0], verts[:, 0])) if len(points) else np.array([], int)
    lookup: dict[bytes, int] = {}
    for i in cand.tolist():
        lookup.setdefault(points[i].tobytes(), i)
    idx = np.array([lookup.get(v.tobytes(), -1) for v in verts], dtype=np.int64)
    dist = np.zeros(len(verts))
    miss = idx < 0
    if miss.any():
        from scipy.spatial import cKDTree

        d, j = cKDTree(points).query(verts[miss])
        idx[miss], dist[miss] = j, d
    return idx.astype(np.int32), dist


def manifold_epsilon(points: np.ndarray) -> float:
    """manifold3d's own plane thickness for double input: 1e-7·max|coord| (DESIGN §4 ``scaled``).

    From manifold3d's quickhull.cpp (derived from akuukka/quickhull): ``defaultEps() = 1e-7`` and
    ``m_epsilon = epsilon * scale`` with ``scale`` the largest |coordinate| of the six extreme points.
    """
    e = 1e-7 * float(np.abs(points).max()) if len(points) else 0.0
    return e if e > 0 else NO_TOLERANCE   # all points at the origin: no scale, judge at talk


def _manifold() -> Adapter:
    import manifold3d

    def build(points: np.ndarray) -> HullResult:
        p = _as_points(points)
        if len(p) == 0:
            raise ValueError("manifold3d: no points")
        # to_mesh64, not to_mesh: to_mesh rounds vertices to float32 (DESIGN §6).
        mesh = manifold3d.Manifold.hull_points(p).to_mesh64()
        verts = np.asarray(mesh.vert_properties, np.float64)[:, :3]
        tris = np.asarray(mesh.tri_verts, np.int64).reshape(-1, 3)
        face_id = np.asarray(mesh.face_id, np.int64).ravel()

        def finish() -> tuple:
            idx, dist = map_to_inputs(p, verts)
            faces: list[np.ndarray] = []
            if len(tris):
                # manifold3d's own faces: its face_id groups its coplanar triangles. Judged as
                # those polygons, a non-extreme point it keeps on an edge shows as a vertex of
                # degree 2 (vertex_degree) instead of hiding among flat triangles.
                mapped = idx[tris]
                if len(face_id) == len(tris):
                    faces = merge_coplanar_triangles(mapped, face_id)
                else:
                    faces = list(mapped.astype(np.int32))
            off = int(np.count_nonzero(dist > 0))
            stats = {"n_mesh_vertices": int(len(verts)), "n_faces": len(faces),
                     "non_input_vertices": off, "max_vertex_offset": float(dist.max(initial=0.0)),
                     "duplicate_vertices": int(len(idx) - len(np.unique(idx)))}
            msg = f"{off} output vertices are not input points (nearest used)" if off else ""
            if not faces:
                msg = "manifold3d returned an empty mesh"
            return faces, manifold_epsilon(p), msg, stats

        if not len(tris):
            # manifold3d returns an empty mesh rather than saying why; it promises no dimension.
            return DeferredHullResult("degenerate", affine_dimension(p), None, finish)
        return DeferredHullResult("ok", 3, None, finish)

    # vertices_are_inputs: hull_points selects input points; map_to_inputs records any that are not.
    # manifold3d never says "degenerate": flat input comes back as a zero-volume closed mesh.
    # Faces are its face_id polygons; weak convexity, as its merge radius (1e-7·M) is not the ε
    # it is judged at (at least talk at float64).
    return Adapter("manifold3d", False, True, build, description=IMPLS["manifold3d"],
                   detects_degenerate=False, merges_near_coplanar=False)


# --- cgal (the exact reference) -----------------------------------------------------------------

def _cgal() -> Adapter:
    def build(points: np.ndarray) -> HullResult:
        p = _as_points(points)
        # Imported lazily: the reference extension is optional and slow to build.
        from qhlab.oracles import reference

        # The reference caches hulls per input and the oracles judging an earlier cell of the same
        # case may have filled it: drop this input's entry so the build time is CGAL's, not a hit.
        if hasattr(reference, "_cache") and hasattr(reference, "_key"):
            with reference._lock:
                reference._cache.pop(reference._key(p), None)
        if hasattr(reference, "exact_hull"):
            # The exact path: dimension decided with exact predicates (CGAL's own collinear branch
            # keeps wrong endpoints, DESIGN §5, so the reference decides dimension < 3 itself).
            h = reference.exact_hull(p)
            if h.dimension < 3:
                return HullResult("degenerate", [], NO_TOLERANCE, int(h.dimension),
                                  f"exact dimension {h.dimension}", None, {})
            faces = [np.asarray(f, np.int32) for f in h.faces]
            return HullResult("ok", faces, NO_TOLERANCE, 3, "", None, {"n_faces": len(faces)})
        # Only reference_faces(points) -> polygons ([] when flat): dimension is a float estimate.
        if len(p) < 4:
            return HullResult("degenerate", [], NO_TOLERANCE, affine_dimension(p),
                              f"{len(p)} points have no 3-D hull", None, {})
        try:
            faces = [np.asarray(f, np.int32) for f in reference.reference_faces(p)]
        except ValueError as e:
            if "degenerate" in str(e).lower() or "dimension" in str(e).lower():
                return HullResult("degenerate", [], NO_TOLERANCE, affine_dimension(p), str(e), None, {})
            raise
        if not faces:
            return HullResult("degenerate", [], NO_TOLERANCE, affine_dimension(p),
                              "reference returned no faces (input is flat)", None, {})
        return HullResult("ok", faces, NO_TOLERANCE, 3, "", None, {"n_faces": len(faces)})

    return Adapter("cgal", False, True, build, tolerance=0.0, description=IMPLS["cgal"],
                   merges_near_coplanar=False)


# --- user ---------------------------------------------------------------------------------------

def _user(spec: str, options: dict | None = None) -> Adapter:
    try:
        _, module, func = spec.split(":", 2)
    except ValueError:
        raise ValueError(f"--impl {spec!r}: expected user:MODULE:FUNCTION") from None
    if not module or not func:
        raise ValueError(f"--impl {spec!r}: expected user:MODULE:FUNCTION")
    try:
        fn = getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"--impl {spec!r}: cannot load {module}.{func}: {e}") from None
    if not callable(fn):
        raise ValueError(f"--impl {spec!r}: {module}.{func} is not callable")

    kwargs = dict(options or {})

    def build(points: np.ndarray) -> HullResult:
        faces = [np.asarray(f, dtype=np.int32).ravel()
                 for f in fn(_as_points(points), **kwargs)]
        return HullResult("ok", faces, float("nan"))

    # A user function may return triangles or polygons: judge it in the weaker (triangulated) mode.
    return Adapter(spec, True, True, build, description=IMPLS["user:MODULE:FUNCTION"],
                   detects_degenerate=False)


def get_adapter(name: str, *, strategy: str = "talk", precision: str = "float32",
                tolerance: float | None = None, options: dict | str | None = None) -> Adapter:
    """Return the adapter called ``name`` (see DESIGN §6 and ``list_impls``).

    ``options``: for ``qhlab``, extra ``quickhull`` keyword arguments (dict); for ``qhull``, Qhull
    option text (a string, or ``{"qhull_options": "..."}``), also writable as ``qhull:OPTIONS``;
    for ``user:MODULE:FUNCTION``, keyword arguments passed to the function on every call.
    ``strategy``/``precision``/``tolerance`` apply to ``qhlab`` only. A peer's ``HullResult.epsilon``
    is its own documented tolerance for that input (NaN when it has none): judge it with
    ``max(talk at float64, epsilon)`` so it is not flagged inside what it promised.
    """
    if name == "qhlab":
        if options is not None and not isinstance(options, dict):
            raise ValueError("qhlab options must be a dict of quickhull keyword arguments")
        return _qhlab(strategy, precision, tolerance, **(options or {}))
    if name == "qhull" or name.startswith("qhull:"):
        opts = name[len("qhull:"):] if name.startswith("qhull:") else ""
        if isinstance(options, dict):
            opts = (opts + " " + str(options.get("qhull_options", ""))).strip()
        elif isinstance(options, str):
            opts = (opts + " " + options).strip()
        return _qhull(opts)
    if name == "manifold3d":
        return _manifold()
    if name == "cgal":
        return _cgal()
    if name.startswith("user:"):
        if options is not None and not isinstance(options, dict):
            raise ValueError("user: options must be a dict of keyword arguments for the function")
        return _user(name, options)
    raise ValueError(f"unknown --impl {name!r}: expected qhlab, qhull, manifold3d, cgal or user:MODULE:FUNCTION")
