"""Near-coplanar fans: triangle fans and polygon rings on a plane, each point pushed off the plane
by a chosen multiple of ε (the talk's ε of the unperturbed shape, see ``generators.units``), and the
talk's "troublesome hull". This is the structure that makes a float Quickhull build non-convex
edges between faces that should have been merged.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..registry import Param, register
from ..units import talk_epsilon
from ._common import PRECISION_PARAM_DOC, plane_frame, rng_for, unit_vectors

THEME = "fans"


@dataclass
class PlanarShape:
    """A generated near-planar shape and the plane it was built on (n·x = d, |n| = 1).
    ``planar`` masks the rows that lie on the plane up to ``±perturb_eps · epsilon``;
    ``epsilon`` is the talk's ε of the unperturbed shape."""

    points: np.ndarray
    normal: np.ndarray
    d: float
    epsilon: float
    planar: np.ndarray


def _perturb(rng: np.random.Generator, k: int, amount: float, mode: str) -> np.ndarray:
    """Signed displacements along the normal, |·| ≤ amount. ``uniform``: U[-a, a]; ``alternate``:
    +a, -a, +a, ... (the fan's edges alternate convex/concave); ``same``: all +a."""
    if mode == "uniform":
        return rng.uniform(-amount, amount, k)
    if mode == "alternate":
        return amount * np.where(np.arange(k) % 2 == 0, 1.0, -1.0)
    return np.full(k, amount)


def _place(rng: np.random.Generator, local2d: np.ndarray, plane_offset: float, apex_height: float,
           perturb_eps: float, mode: str, precision: str) -> PlanarShape:
    """Put 2-D points on a seeded plane at distance ``plane_offset`` from the origin; optional apex
    ``apex_height`` below the plane's centre; perturb the planar points along the normal."""
    normal = unit_vectors(rng, 1)[0]
    u, v, nrm = plane_frame(normal)
    centre = nrm * plane_offset
    pts = centre + local2d[:, :1] * u + local2d[:, 1:2] * v
    planar = np.ones(len(pts), dtype=bool)
    if apex_height > 0:
        pts = np.vstack([pts, centre - apex_height * nrm])
        planar = np.append(planar, False)
    eps = talk_epsilon(pts, precision)
    k = int(planar.sum())
    pts[planar] += _perturb(rng, k, perturb_eps * eps, mode)[:, None] * nrm
    return PlanarShape(pts, nrm, float(nrm @ centre), eps, planar)


FAN_PARAMS = {
    "perturb_eps": Param(0.0, 20.0, "float", 0.0, "max distance off the plane, in multiples of ε"),
    "mode": Param(None, None, "choice", "uniform", "how points leave the plane",
                  ("uniform", "alternate", "same")),
    "radius": Param(1e-3, 1e3, "log", 1.0, "radius of the fan/ring in its plane"),
    "plane_offset": Param(0.0, 1e5, "float", 0.0, "distance of the plane from the origin"),
    "apex": Param(0.0, 10.0, "float", 1.0,
                  "apex below the plane at apex·radius (0 = no apex: a flat, degenerate input)"),
    "precision": Param(None, None, "choice", "float32", PRECISION_PARAM_DOC, ("float32", "float64")),
}


def triangle_fan_shape(n: int, seed: int, *, perturb_eps: float, mode: str, radius: float,
                       plane_offset: float, apex: float, precision: str) -> PlanarShape:
    """Centre point plus a ring of ``n - 1 - (apex > 0)`` (≥ 3) points at seeded angles."""
    rng = rng_for(seed)
    k = max(3, n - 1 - (apex > 0))
    ang = np.sort(rng.uniform(0.0, 2.0 * np.pi, k))
    local = np.vstack([[0.0, 0.0], radius * np.column_stack([np.cos(ang), np.sin(ang)])])
    return _place(rng, local, plane_offset, apex * radius, perturb_eps, mode, precision)


@register("triangle_fan", description="fan of triangles around a centre point, on a plane ± k·ε",
          degeneracy="near-coplanar fan: faces that must merge, edges that flip convex/concave",
          params=FAN_PARAMS, n_range=(5, 300), theme=THEME)
def triangle_fan(n: int, seed: int, **params) -> np.ndarray:
    return triangle_fan_shape(n, seed, **params).points


def polygon_ring_shape(n: int, seed: int, *, rings: int, perturb_eps: float, mode: str,
                       radius: float, plane_offset: float, apex: float,
                       precision: str) -> PlanarShape:
    """``rings`` concentric regular k-gons, k = max(3, (n - (apex > 0)) // rings), radii
    radius·(i+1)/rings, each ring rotated by a seeded phase."""
    rng = rng_for(seed)
    k = max(3, (n - (apex > 0)) // rings)
    parts = []
    for i in range(rings):
        ang = rng.uniform(0.0, 2.0 * np.pi) + 2.0 * np.pi * np.arange(k) / k
        rr = radius * (i + 1) / rings
        parts.append(rr * np.column_stack([np.cos(ang), np.sin(ang)]))
    return _place(rng, np.concatenate(parts), plane_offset, apex * radius, perturb_eps, mode,
                  precision)


@register("polygon_ring", description="concentric regular polygon rings on a plane ± k·ε",
          degeneracy="near-coplanar rings: many points on one face, regular-polygon symmetry ties",
          params={"rings": Param(1, 8, "int", 1, "number of concentric rings"), **FAN_PARAMS},
          n_range=(4, 400), theme=THEME)
def polygon_ring(n: int, seed: int, **params) -> np.ndarray:
    return polygon_ring_shape(n, seed, **params).points


def coplanar_cloud_shape(n: int, seed: int, *, perturb_eps: float, mode: str, radius: float,
                         plane_offset: float, apex: float, precision: str) -> PlanarShape:
    """``n - (apex > 0)`` points uniform in a disk of ``radius`` on a seeded plane."""
    rng = rng_for(seed)
    k = max(3, n - (apex > 0))
    r = radius * np.sqrt(rng.random(k))
    a = rng.uniform(0.0, 2.0 * np.pi, k)
    local = np.column_stack([r * np.cos(a), r * np.sin(a)])
    return _place(rng, local, plane_offset, apex * radius, perturb_eps, mode, precision)


@register("coplanar_cloud", description="random points in a disk on a plane ± k·ε (optional apex)",
          degeneracy="a flat cloud: dimension-2 detection, or one face with many near-coplanar points",
          params=FAN_PARAMS, n_range=(4, 1000), theme=THEME)
def coplanar_cloud(n: int, seed: int, **params) -> np.ndarray:
    return coplanar_cloud_shape(n, seed, **params).points


@dataclass
class TroublesomeHull:
    """The talk's troublesome hull. Rows: 0..2 = A, B, C (front face, z = 0), 3 = D (fan centre,
    raised by delta_eps·ε toward the eye), 4 = E (back apex), 5 = P (the eye point). The fan faces
    are F1 = ABD, F2 = BCD, F3 = CAD; P is above the planes of F1 and F3 and below that of F2, by
    at least ``margin`` (input units)."""

    points: np.ndarray
    fans: tuple[tuple[int, int, int], ...]
    epsilon: float
    margin: float


def troublesome_hull_shape(size: float, delta_eps: float, precision: str) -> TroublesomeHull:
    """Construction: D sits at the centroid of ABC, raised by δ. At the point A + s·(D - A) of the
    plane, the planes of F1 and F3 are s·δ above z = 0 and that of F2 is (3 - 2s)·δ (barycentric
    weight of D, linear along AD); the eye P at s = 1/4 and height 1.375·δ is 1.125·δ above the
    first two and below the third (before the planes' tiny slope, which only shrinks that by
    a factor ≈ 1 - O(δ²/size²))."""
    a = np.array([size, 0.0, 0.0])
    b = np.array([-size / 2.0, size * np.sqrt(3.0) / 2.0, 0.0])
    c = np.array([-size / 2.0, -size * np.sqrt(3.0) / 2.0, 0.0])
    centroid = (a + b + c) / 3.0
    e = centroid + np.array([0.0, 0.0, -size])
    base = np.vstack([a, b, c, centroid, e])
    eps = talk_epsilon(base, precision)
    delta = delta_eps * eps
    d = centroid + np.array([0.0, 0.0, delta])
    s = 0.25
    p = a + s * (centroid - a) + np.array([0.0, 0.0, 1.375 * delta])
    pts = np.vstack([a, b, c, d, e, p])
    return TroublesomeHull(pts, ((0, 1, 3), (1, 2, 3), (2, 0, 3)), eps, 1.125 * delta)


@register("troublesome_hull",
          description="the talk's troublesome hull: tetrahedron with a 3-triangle coplanar front fan "
                      "and an eye point that sees two of the three fan faces",
          degeneracy="eye sees F1, F3 but not F2: a visible set joined through a non-convex fan",
          params={
              "size": Param(1e-3, 1e4, "log", 1.0, "circumradius of the front face"),
              "delta_eps": Param(0.0, 100.0, "float", 2.0,
                                 "fan centre's height above the front face, multiples of ε"),
              "precision": Param(None, None, "choice", "float32", PRECISION_PARAM_DOC,
                                 ("float32", "float64")),
          }, n_range=(6, 6), theme=THEME, random=False, uses_n=False)
def troublesome_hull(n: int, seed: int, *, size: float, delta_eps: float, precision: str) -> np.ndarray:
    """Always the same 6 points (rotate with the transforms); ``n`` and ``seed`` are unused."""
    return troublesome_hull_shape(size, delta_eps, precision).points
