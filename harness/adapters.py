"""Adapters: every hull the lab can judge, behind one call ``build(points) -> HullResult``.

An adapter also declares what its library promises (triangulated faces or convex polygons; output
vertices are input points or not; its own tolerance), so the oracles judge it in the matching mode
(``Adapter.convexity``: ``"weak"`` for triangulating libraries, whose coplanar triangles meet at
exactly flat edges) and no library is flagged for what it never promised.

Invariants of every ``HullResult`` with ``status == "ok"``: ``faces`` are int32 arrays of indices
into the points given to ``build``, each a polygon (a triangle for triangulating adapters) ordered
counter-clockwise seen from outside. A library error is raised (the harness turns it into an
``error`` finding) unless the library documents it as "this input is degenerate", in which case the
adapter returns ``status="degenerate"`` with the affine dimension of the input (see ``_qhull``).

Names (DESIGN §6): ``qhlab``, ``qhull`` (or ``qhull:OPTIONS``, e.g. ``qhull:QJ``), ``manifold3d``,
``cgal``, ``user:MODULE:FUNCTION``.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np


@dataclass
class HullResult:
    status: str
    faces: list[np.ndarray]
    epsilon: float
    dimension: int = 3
    message: str = ""
    hull: object | None = None
    stats: dict = field(default_factory=dict)


@dataclass
class Adapter:
    name: str
    triangulated: bool
    vertices_are_inputs: bool
    build: Callable[[np.ndarray], HullResult]
    strategy: str = "-"
    precision: str = "-"
    tolerance: float | None = None   # the library's own merge/joggle radius, input units; None: none
    description: str = ""

    @property
    def convexity(self) -> str:
        """Convexity mode the oracles must use: ``weak`` for triangulating libraries."""
        return "weak" if self.triangulated else "strict"


IMPLS: dict[str, str] = {
    "qhlab": "this lab's Quickhull (C++), fat planes per --strategy/--precision; convex polygons",
    "qhull": "scipy.spatial.ConvexHull (Qhull 2020.2), triangulated (Qt); qhull:OPTIONS passes e.g. QJ or C-1e-6",
    "manifold3d": "manifold3d Manifold.hull_points → to_mesh64, triangles mapped back to input indices",
    "cgal": "exact CGAL convex_hull_3 reference (exact predicates), merged coplanar polygons",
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


def orient_triangles(points: np.ndarray, tris: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Flip each triangle whose winding disagrees with its outward ``normals`` row (CCW outside)."""
    tris = np.asarray(tris, np.int64).reshape(-1, 3)
    if len(tris) == 0:
        return tris.astype(np.int32)
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    wrong = np.einsum("ij,ij->i", np.cross(b - a, c - a), normals) < 0
    out = tris.copy()
    out[wrong, 1], out[wrong, 2] = tris[wrong, 2], tris[wrong, 1]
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


def _qhull_tolerance(options: str) -> float | None:
    """The merge radius in a ``C-x``/``Cx`` option, else None (QJ joggle is relative, not stated)."""
    for tok in options.split():
        if tok[:1] == "C" and len(tok) > 1:
            try:
                return abs(float(tok[1:]))
            except ValueError:
                pass
    return None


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
                return HullResult("degenerate", [], float("nan"), affine_dimension(p),
                                  msg.splitlines()[0], None, {"qhull_error": code})
            raise
        tris = orient_triangles(p, h.simplices, h.equations[:, :3])
        faces = [t for t in tris]
        return HullResult("ok", faces, float("nan"), 3, "", h,
                          {"n_vertices": int(len(h.vertices)), "n_faces": len(faces),
                           "volume": float(h.volume), "options": opts})

    return Adapter(name, True, True, build, tolerance=_qhull_tolerance(opts),
                   description=IMPLS["qhull"])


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
        idx, dist = map_to_inputs(p, verts)
        faces = [t for t in idx[tris].astype(np.int32)] if len(tris) else []
        off = int(np.count_nonzero(dist > 0))
        stats = {"n_mesh_vertices": int(len(verts)), "n_faces": len(faces),
                 "non_input_vertices": off, "max_vertex_offset": float(dist.max(initial=0.0)),
                 "duplicate_vertices": int(len(idx) - len(np.unique(idx)))}
        msg = f"{off} output vertices are not input points (nearest used)" if off else ""
        if not faces:
            # manifold3d returns an empty mesh rather than saying why; it promises no dimension.
            return HullResult("degenerate", [], float("nan"), affine_dimension(p),
                              "manifold3d returned an empty mesh", None, stats)
        return HullResult("ok", faces, float("nan"), 3, msg, None, stats)

    # vertices_are_inputs: hull_points selects input points; map_to_inputs records any that are not.
    return Adapter("manifold3d", True, True, build, description=IMPLS["manifold3d"])


# --- cgal (the exact reference) -----------------------------------------------------------------

def _cgal() -> Adapter:
    def build(points: np.ndarray) -> HullResult:
        p = _as_points(points)
        # Imported lazily: the reference extension is optional and slow to build.
        from qhlab.oracles.reference import reference_faces

        if len(p) < 4:
            return HullResult("degenerate", [], 0.0, affine_dimension(p),
                              f"{len(p)} points have no 3-D hull", None, {})
        # Dimension < 3 is the reference's to decide exactly (CGAL's own collinear branch keeps
        # wrong endpoints, DESIGN §5, so reference_faces reports it); a ValueError that says
        # "degenerate"/"dimension" becomes status degenerate, with a float estimate of the dimension.
        try:
            faces = [np.asarray(f, np.int32) for f in reference_faces(p)]
        except ValueError as e:
            if "degenerate" in str(e).lower() or "dimension" in str(e).lower():
                return HullResult("degenerate", [], 0.0, affine_dimension(p), str(e), None, {})
            raise
        if not faces:
            return HullResult("degenerate", [], 0.0, affine_dimension(p),
                              "reference returned no faces", None, {})
        return HullResult("ok", faces, 0.0, 3, "", None, {"n_faces": len(faces)})

    return Adapter("cgal", False, True, build, tolerance=0.0, description=IMPLS["cgal"])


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
                 for f in fn(np.ascontiguousarray(points, np.float64), **kwargs)]
        return HullResult("ok", faces, float("nan"))

    # A user function may return triangles or polygons: judge it in the weaker (triangulated) mode.
    return Adapter(spec, True, True, build, description=IMPLS["user:MODULE:FUNCTION"])


def get_adapter(name: str, *, strategy: str = "talk", precision: str = "float32",
                tolerance: float | None = None, options: dict | str | None = None) -> Adapter:
    """Return the adapter called ``name`` (see DESIGN §6 and ``list_impls``).

    ``options``: for ``qhlab``, extra ``quickhull`` keyword arguments (dict); for ``qhull``, Qhull
    option text (a string, or ``{"qhull_options": "..."}``), also writable as ``qhull:OPTIONS``;
    for ``user:MODULE:FUNCTION``, keyword arguments passed to the function on every call.
    ``strategy``/``precision``/``tolerance`` apply to ``qhlab`` only; peers have no fat planes.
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
