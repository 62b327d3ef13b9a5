"""Adapters: every hull the lab can judge, behind one call ``build(points) -> HullResult``.

An adapter also declares what its library promises (triangulated faces or convex polygons; output
vertices are input points or not), so the oracles judge it in the matching mode and no library is
flagged for what it never promised.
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


def _qhlab(strategy: str, precision: str, tolerance: float | None, **kw) -> Adapter:
    from qhlab.hull_impl import quickhull

    def build(points: np.ndarray) -> HullResult:
        h = quickhull(points, epsilon=strategy, precision=precision, tolerance=tolerance, **kw)
        return HullResult(h.status, list(h.faces), float(h.epsilon), h.dimension, h.message, h,
                          dict(h.stats))

    return Adapter("qhlab", False, True, build, strategy, precision)


def _user(spec: str) -> Adapter:
    try:
        _, module, func = spec.split(":", 2)
    except ValueError:
        raise ValueError(f"--impl {spec!r}: expected user:MODULE:FUNCTION") from None
    fn = getattr(importlib.import_module(module), func)

    def build(points: np.ndarray) -> HullResult:
        faces = [np.asarray(f, dtype=np.int64) for f in fn(np.ascontiguousarray(points, np.float64))]
        return HullResult("ok", faces, float("nan"))

    return Adapter(spec, True, True, build)


def get_adapter(name: str, *, strategy: str = "talk", precision: str = "float32",
                tolerance: float | None = None, options: dict | None = None) -> Adapter:
    """Return the adapter called ``name`` (see DESIGN §6)."""
    if name == "qhlab":
        return _qhlab(strategy, precision, tolerance, **(options or {}))
    if name.startswith("user:"):
        return _user(name)
    raise ValueError(f"unknown --impl {name!r}: expected qhlab, qhull, manifold3d, cgal or user:MODULE:FUNCTION")
