"""The exact reference hull (CGAL, exact predicates, ``_cgal`` extension).

``exact_hull(points)`` treats the float64 inputs as exact rationals and returns an ``ExactHull``:
- ``dimension``: 0, 1, 2 or 3 (affine dimension of the input, decided with exact predicates);
- ``vertex_ids``: sorted input indices of the extreme points (of a set of coincident points only
  the smallest index appears);
- ``faces``: maximal coplanar facets as polygons of input indices, CCW seen from outside, with no
  collinear corners. dimension 2: the polygon and its reverse (two-sided); dimension < 2: none;
- ``planes``: (F, 4) unit outward n and d (n·x = d), from exact rationals rounded once, so each
  plane is within a few ulps of the true one and ``signed_distance`` is correct to a few ulps of
  max|coord| — far below the ε floor (3·S·DBL_EPSILON) the oracles judge at.

How it is built (``method``): ``"auto"`` (default) runs CGAL's ``convex_hull_3``, after an exact
Akl–Toussaint thinning on big inputs, unless a sample predicts a large exactly planar face with
many corners (a ring of a torus, a cylinder's rim), on which ``convex_hull_3`` is quadratic; then
the boundary of a ``Delaunay_triangulation_3`` (see cgal/reference.cpp for the measurements).
``"quickhull"`` and ``"delaunay"`` force one construction on every point. All three give the same
exact hull; ``ExactHull.method`` names the one that ran and ``filtered`` how many points the
thinning proved interior.

Results are cached per input within a process (key: sha1 of the float64 bytes), so several oracles
and ``quality`` share one CGAL call. The C++ call releases the GIL.
"""
from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .geometry import max_plane_distance
from .inputs import as_points, from_lists

CACHE_SIZE = 32
_cache: "OrderedDict[bytes, ExactHull]" = OrderedDict()
_lock = threading.Lock()


@dataclass(frozen=True)
class ExactHull:
    dimension: int
    vertex_ids: np.ndarray
    faces: list
    planes: np.ndarray
    method: str = ""      # CGAL construction that ran: "quickhull", "delaunay"; "" when dimension < 3
    filtered: int = 0     # points the exact interior filter dropped before it

    def signed_distance(self, query, points=None) -> np.ndarray:
        """max over facets of n·q − d: > 0 outside, −(distance to the boundary) inside (dim 3).
        For dimension 2 this is |distance to the plane| (two-sided). Pass ``points`` (the input)
        to allow the nearest-vertex speed-up on big hulls (see geometry.max_plane_distance)."""
        polys = from_lists(self.faces) if (points is not None and self.faces) else None
        return max_plane_distance(np.asarray(query, float).reshape(-1, 3), self.planes,
                                  points=points, polys=polys)


def available() -> bool:
    """True when the ``_cgal`` extension is built."""
    try:
        from . import _cgal  # noqa: F401
    except ImportError:
        return False
    return True


def _key(p: np.ndarray) -> bytes:
    return hashlib.sha1(p.tobytes()).digest() + p.shape[0].to_bytes(8, "little")


METHODS = ("auto", "quickhull", "delaunay")


def exact_hull(points, *, method: str = "auto") -> ExactHull:
    """Exact convex hull of ``points`` ((N, 3) reals); ValueError on bad input or an unknown
    ``method`` (one of ``METHODS``)."""
    if method not in METHODS:
        raise ValueError(f"method: expected one of {METHODS}, got {method!r}")
    p = as_points(points)
    key = _key(p) + method.encode()
    with _lock:
        hit = _cache.get(key)
        if hit is not None:
            _cache.move_to_end(key)
            return hit
    from . import _cgal

    r = _cgal.exact_hull(p, method)
    off, idx = r["face_offsets"], r["face_index"]
    faces = [idx[off[i]:off[i + 1]].copy() for i in range(len(off) - 1)]
    for f in faces:
        f.setflags(write=False)
    vids, planes = r["vertex_ids"], r["planes"]
    vids.setflags(write=False)
    planes.setflags(write=False)
    h = ExactHull(int(r["dimension"]), vids, faces, planes, str(r["method"]), int(r["filtered"]))
    with _lock:
        _cache[key] = h
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
    return h


def reference_faces(points) -> list[np.ndarray]:
    """The exact hull's faces (polygons of input indices, CCW outside); [] when the input is flat
    (dimension < 3). Lets the harness run CGAL as an implementation under test."""
    h = exact_hull(points)
    return [np.array(f, dtype=np.int32) for f in h.faces] if h.dimension == 3 else []


def clear_cache() -> None:
    with _lock:
        _cache.clear()
