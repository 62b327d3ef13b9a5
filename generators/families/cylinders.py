"""Cylinders and capsules: the collision shapes physics teams build most, and Quickhull's classic
trap — k segments × rings of exactly coplanar rings, long thin side quads, caps whose centre point
makes a coplanar fan, and a radius that is tiny next to the distance from the origin.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..registry import Param, register
from ._common import rng_for

THEME = "cylinders"


def _frame(rng: np.random.Generator, tilt: float, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation tilting the z axis by ``tilt`` about a seeded horizontal axis; centre ``offset``
    away from the origin in a seeded direction."""
    az = rng.uniform(0.0, 2.0 * np.pi)
    axis = np.array([np.cos(az), np.sin(az), 0.0])
    rot = Rotation.from_rotvec(axis * tilt).as_matrix()
    d = rng.standard_normal(3)
    d /= np.linalg.norm(d)
    return rot, d * offset


def cylinder_radius(radius: float, offset: float, radius_ratio: float) -> float:
    """The radius actually used: ``radius_ratio · offset`` when both are > 0, else ``radius``."""
    return radius_ratio * offset if (radius_ratio > 0 and offset > 0) else radius


def cylinder_local(n: int, segments: int, radius: float, height: float, caps: bool,
                   phase: float) -> np.ndarray:
    """Untransformed cylinder about the z axis: ``rings = max(2, n // segments)`` rings of
    ``segments`` points each at heights spread evenly over [-height/2, height/2], plus the two cap
    centres when ``caps``."""
    rings = max(2, n // segments)
    ang = phase + 2.0 * np.pi * np.arange(segments) / segments
    z = np.linspace(-height / 2.0, height / 2.0, rings)
    ring = np.stack([radius * np.cos(ang), radius * np.sin(ang)], axis=1)
    pts = np.concatenate([np.column_stack([ring, np.full(segments, zi)]) for zi in z])
    if caps:
        pts = np.vstack([pts, [[0.0, 0.0, -height / 2.0], [0.0, 0.0, height / 2.0]]])
    return pts


CYL_PARAMS = {
    "segments": Param(3, 128, "int", 16, "points per ring (k-gon cross section)"),
    "radius": Param(1e-4, 1e3, "log", 1.0, "radius (unless radius_ratio and offset are > 0)"),
    "height": Param(1e-4, 1e3, "log", 2.0, "length along the axis"),
    "caps": Param(None, None, "bool", False, "add both cap centres (makes coplanar cap fans)"),
    "tilt": Param(0.0, float(np.pi / 2), "float", 0.0, "angle (rad) between the axis and z"),
    "offset": Param(0.0, 1e7, "float", 0.0, "distance of the centre from the origin"),
    "radius_ratio": Param(0.0, 1.0, "float", 0.0,
                          "if > 0 (and offset > 0): radius = radius_ratio · offset"),
}


@register("cylinder", description="k segments × rings cylinder with optional caps, tilt and offset",
          degeneracy="exactly coplanar rings and side quads; cap fans; small radius far from origin",
          params=CYL_PARAMS, n_range=(6, 1000), theme=THEME)
def cylinder(n: int, seed: int, *, segments: int, radius: float, height: float, caps: bool,
             tilt: float, offset: float, radius_ratio: float) -> np.ndarray:
    """N = segments · max(2, n // segments) (+2 with caps). The seed picks the angular phase,
    the tilt's azimuth and the offset direction."""
    rng = rng_for(seed)
    phase = rng.uniform(0.0, 2.0 * np.pi / segments)
    r = cylinder_radius(radius, offset, radius_ratio)
    local = cylinder_local(n, segments, r, height, caps, phase)
    rot, centre = _frame(rng, tilt, offset)
    return local @ rot.T + centre


@register("capsule", description="cylinder with hemispherical caps (a swept sphere), rings of k segments",
          degeneracy="coplanar latitude rings; cap rings shrink to near-coincident points at the poles",
          params={
              "segments": Param(3, 96, "int", 12, "points per ring"),
              "radius": Param(1e-4, 1e3, "log", 0.5, "sphere/cylinder radius"),
              "height": Param(0.0, 1e3, "float", 1.0, "length of the straight part (0 = sphere)"),
              "tilt": Param(0.0, float(np.pi / 2), "float", 0.0, "angle (rad) between axis and z"),
              "offset": Param(0.0, 1e7, "float", 0.0, "distance of the centre from the origin"),
          }, n_range=(8, 1000), theme=THEME)
def capsule(n: int, seed: int, *, segments: int, radius: float, height: float, tilt: float,
            offset: float) -> np.ndarray:
    """Latitude rings: ``lat = max(1, n // (2·segments))`` per hemisphere (equator ring included in
    each, so the straight part's two end rings), plus both poles."""
    rng = rng_for(seed)
    lat = max(1, n // (2 * segments))
    phase = rng.uniform(0.0, 2.0 * np.pi / segments)
    ang = phase + 2.0 * np.pi * np.arange(segments) / segments
    parts = []
    for sign in (-1.0, 1.0):
        for i in range(lat):
            theta = (np.pi / 2.0) * i / lat  # 0 = equator
            rr, zz = radius * np.cos(theta), radius * np.sin(theta)
            parts.append(np.column_stack([rr * np.cos(ang), rr * np.sin(ang),
                                          np.full(segments, sign * (height / 2.0 + zz))]))
        parts.append(np.array([[0.0, 0.0, sign * (height / 2.0 + radius)]]))
    rot, centre = _frame(rng, tilt, offset)
    return np.concatenate(parts) @ rot.T + centre
