"""Validation and flattening of what the oracles are given.

Points become a C-contiguous (N, 3) float64 array; faces (polygons or triangles of input indices, as
a list of sequences or an (F, m) integer array) become a CSR pair ``flat`` (all indices, int64) and
``offsets`` (F + 1). Bad input raises ``ValueError`` naming what is wrong. Index *values* are not
judged here: out-of-range or repeated indices are findings of the ``polygon`` oracle.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DBL_EPSILON = float(np.finfo(np.float64).eps)


def as_points(points) -> np.ndarray:
    """(N, 3) finite float64 array, N ≥ 1, or ValueError."""
    try:
        p = np.asarray(points)
    except Exception as e:  # ragged nested lists and the like
        raise ValueError(f"points: cannot be read as an array ({e})") from None
    if p.dtype == object or not (np.issubdtype(p.dtype, np.number) or p.dtype == bool):
        raise ValueError(f"points: expected real numbers, got dtype {p.dtype}")
    if np.issubdtype(p.dtype, np.complexfloating):
        raise ValueError("points: complex values are not coordinates")
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points: expected shape (N, 3), got {p.shape}")
    if p.shape[0] == 0:
        raise ValueError("points: need at least one point")
    p = np.ascontiguousarray(p, dtype=np.float64)
    if not np.isfinite(p).all():
        raise ValueError("points: NaN or infinite coordinate")
    return p


@dataclass
class Polygons:
    """Faces in CSR form. Face f is ``flat[offsets[f]:offsets[f+1]]``."""

    flat: np.ndarray      # int64 indices
    offsets: np.ndarray   # int64, length F + 1
    nxt: np.ndarray       # slot of the next corner in the same face (cyclic)
    cache: dict = field(default_factory=dict, repr=False, compare=False)  # derived arrays

    @property
    def n_faces(self) -> int:
        return len(self.offsets) - 1

    @property
    def sizes(self) -> np.ndarray:
        return np.diff(self.offsets)

    @property
    def face_of(self) -> np.ndarray:
        return np.repeat(np.arange(self.n_faces), self.sizes)

    def pairs(self, n_points: int) -> tuple[np.ndarray, np.ndarray]:
        """(twin, single): for each half-edge slot the slot of its reverse (b, a) or -1, and
        whether its directed edge (a, b) occurs only once. Computed once per Polygons."""
        hit = self.cache.get("pairs")
        if hit is None:
            # Sort half-edges by (undirected edge, direction): a directed edge and its reverse
            # become neighbours, equal directed edges become equal neighbours. No binary search.
            a, b = self.flat, self.flat[self.nxt]
            key = (np.minimum(a, b) * n_points + np.maximum(a, b)) * 2 + (a > b)
            order = np.argsort(key)
            ks = key[order]
            m = len(ks)
            same = ks[1:] == ks[:-1]
            single_sorted = np.ones(m, bool)
            single_sorted[1:] &= ~same
            single_sorted[:-1] &= ~same
            # the reverse of sorted position i sits at i + 1 (forward) or i - 1 (backward)
            twin_sorted = np.full(m, -1, np.int64)
            if m > 1:
                fwd = np.flatnonzero((ks[1:] == ks[:-1] + 1) & (ks[:-1] % 2 == 0))
                twin_sorted[fwd] = order[fwd + 1]
                twin_sorted[fwd + 1] = order[fwd]
            single = np.empty(m, bool)
            single[order] = single_sorted
            twin = np.empty(m, np.int64)
            twin[order] = twin_sorted
            hit = self.cache["pairs"] = (twin, single)
        return hit

    def vertices(self) -> np.ndarray:
        """Sorted distinct indices used by the faces (indices must be valid, ≥ 0)."""
        hit = self.cache.get("vertices")
        if hit is None:
            hit = self.cache["vertices"] = distinct(self.flat)
        return hit

    def face(self, f: int) -> np.ndarray:
        return self.flat[self.offsets[f]:self.offsets[f + 1]]

    def subset(self, keep: np.ndarray) -> "Polygons":
        """The faces where ``keep`` is True, in order (indices of the result are renumbered)."""
        keep = np.asarray(keep, bool)
        return from_lists([self.face(f) for f in np.flatnonzero(keep)])


def distinct(x: np.ndarray, return_counts: bool = False):
    """Sorted distinct values (np.unique by sorting; several times faster on int arrays)."""
    s = np.sort(x)
    if len(s) == 0:
        return (s, np.zeros(0, np.int64)) if return_counts else s
    start = np.flatnonzero(np.r_[True, s[1:] != s[:-1]])
    if not return_counts:
        return s[start]
    return s[start], np.diff(np.r_[start, len(s)])


def _cyclic_next(offsets: np.ndarray) -> np.ndarray:
    sizes = np.diff(offsets)
    m = int(offsets[-1])
    nxt = np.arange(1, m + 1, dtype=np.int64)
    ends = offsets[1:][sizes > 0] - 1
    nxt[ends] = offsets[:-1][sizes > 0]
    return nxt


def from_lists(faces) -> Polygons:
    arrs = [np.asarray(f).reshape(-1) for f in faces]
    sizes = np.array([len(a) for a in arrs], dtype=np.int64)
    offsets = np.zeros(len(arrs) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    flat = np.concatenate(arrs).astype(np.int64) if arrs and offsets[-1] else np.zeros(0, np.int64)
    return Polygons(flat, offsets, _cyclic_next(offsets))


def as_polygons(faces) -> Polygons:
    """Polygons from a list of index sequences or an (F, m) integer array, or ValueError."""
    if faces is None:
        raise ValueError("faces: expected polygons of input indices, got None")
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        if faces.size and not np.issubdtype(faces.dtype, np.integer):
            raise ValueError(f"faces: indices must be integers, got dtype {faces.dtype}")
        F, m = faces.shape
        offsets = np.arange(F + 1, dtype=np.int64) * m
        return Polygons(faces.astype(np.int64).ravel(), offsets, _cyclic_next(offsets))
    try:
        arrs = [f if isinstance(f, np.ndarray) else np.asarray(f) for f in faces]
    except TypeError:
        raise ValueError("faces: expected a sequence of index sequences") from None
    except ValueError as e:
        raise ValueError(f"faces: cannot read a face as indices ({e})") from None
    if not arrs:
        return from_lists([])
    ndims = np.array([a.ndim for a in arrs])
    if (ndims != 1).any():
        i = int(np.flatnonzero(ndims != 1)[0])
        raise ValueError(f"faces[{i}]: expected a 1-D sequence of indices, got shape {arrs[i].shape}")
    sizes = np.array([a.shape[0] for a in arrs], dtype=np.int64)
    offsets = np.zeros(len(arrs) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    flat = np.concatenate(arrs) if offsets[-1] else np.zeros(0, np.int64)
    if flat.size and not np.issubdtype(flat.dtype, np.integer):
        ok = np.issubdtype(flat.dtype, np.floating) and np.isfinite(flat).all() and (flat == np.round(flat)).all()
        if not ok:
            i = next(i for i, a in enumerate(arrs) if a.size and not np.issubdtype(a.dtype, np.integer))
            raise ValueError(f"faces[{i}]: indices must be integers, got dtype {arrs[i].dtype}")
    return Polygons(flat.astype(np.int64), offsets, _cyclic_next(offsets))


def talk_epsilon(points: np.ndarray, machine_eps: float = DBL_EPSILON) -> float:
    """The talk's plane thickness 3·(max|x| + max|y| + max|z|)·ε_m."""
    return float(3.0 * np.abs(points).max(axis=0).sum() * machine_eps)


def as_epsilon(epsilon, points: np.ndarray) -> tuple[float, float]:
    """(ε given, ε used). ε used = max(ε, 3·S·DBL_EPSILON): float64 evaluation of the oracles'
    own plane distances is only trustworthy above about that resolution, so a smaller ε (the
    ``exact`` strategy reports 0) is raised to it. ``None`` means the talk's formula at float64."""
    if epsilon is None:
        eps = talk_epsilon(points)
    else:
        try:
            eps = float(epsilon)
        except (TypeError, ValueError):
            raise ValueError(f"epsilon: expected a real number, got {epsilon!r}") from None
        if not np.isfinite(eps) or eps < 0:
            raise ValueError(f"epsilon: expected a finite value ≥ 0, got {epsilon!r}")
    floor = talk_epsilon(points)
    return eps, max(eps, floor, np.finfo(np.float64).tiny)
