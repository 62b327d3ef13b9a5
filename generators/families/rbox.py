"""Qhull rbox's hard families (see Qhull's rbox manual: 'c' cube, 's' cospherical, 'L' lens,
'Z' disk/cone, 'x'/'y' simplex, 'd' diamond, 'M' rotated lattice, 'W' surface within distance,
'P' regular polygons), re-made here in numpy with their degeneracies as knobs.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.spatial.transform import Rotation

from ..registry import Param, register
from ..units import talk_epsilon
from ._common import PRECISION_PARAM_DOC, rng_for

THEME = "rbox"


def _cube_surface_points(rng: np.random.Generator, n: int, size: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Uniform on the cube's surface: a seeded face (axis, sign) and a uniform point on it."""
    axis = rng.integers(0, 3, n)
    sign = rng.choice([-1.0, 1.0], n)
    pts = rng.uniform(-size, size, (n, 3))
    pts[np.arange(n), axis] = sign * size
    return pts, axis, sign


def fuzzy_cube_shape(n: int, seed: int, *, size: float, width_eps: float,
                     precision: str) -> tuple[np.ndarray, float]:
    """Returns (points, width): points on the surface of [-size, size]^3 pushed along their face
    normal by U[-width, width], width = width_eps · ε(cube corners)."""
    rng = rng_for(seed)
    corners = np.full((1, 3), size)
    width = width_eps * talk_epsilon(corners, precision)
    pts, axis, _ = _cube_surface_points(rng, n, size)
    pts[np.arange(n), axis] += rng.uniform(-width, width, n)
    return pts, width


@register("fuzzy_cube", description="points within w = k·ε of a cube's surface (rbox W)",
          degeneracy="thick faces: each cube face is a near-coplanar cloud of width k·ε",
          params={
              "size": Param(1e-3, 1e4, "log", 1.0, "half edge length"),
              "width_eps": Param(1e-3, 1e3, "log", 1.0, "half width of the fuzzy shell, multiples of ε"),
              "precision": Param(None, None, "choice", "float32", PRECISION_PARAM_DOC,
                                 ("float32", "float64")),
          }, n_range=(8, 2000), theme=THEME)
def fuzzy_cube(n: int, seed: int, **params) -> np.ndarray:
    return fuzzy_cube_shape(n, seed, **params)[0]


@register("cube_surface", description="uniform points exactly on a cube's surface, optional corners",
          degeneracy="six faces of exactly coplanar points (one coordinate is exactly ±size)",
          params={
              "size": Param(1e-3, 1e4, "log", 1.0, "half edge length"),
              "corners": Param(None, None, "bool", True, "add the 8 corners (else the hull is finer)"),
          }, n_range=(8, 2000), theme=THEME)
def cube_surface(n: int, seed: int, *, size: float, corners: bool) -> np.ndarray:
    """N = n: with ``corners`` the first 8 rows are the corners."""
    rng = rng_for(seed)
    k = n - 8 if corners else n
    pts, _, _ = _cube_surface_points(rng, max(k, 0), size)
    if corners:
        c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * size
        pts = np.vstack([c, pts])
    return pts


@lru_cache(maxsize=64)
def integer_sphere_points(radius: int) -> np.ndarray:
    """All integer (x, y, z) with x² + y² + z² = radius² (exactly cospherical), sorted."""
    r = np.arange(-radius, radius + 1)
    x, y = np.meshgrid(r, r, indexing="ij")
    rest = radius * radius - x * x - y * y
    ok = rest >= 0
    z = np.rint(np.sqrt(np.where(ok, rest, 0))).astype(np.int64)
    ok &= z * z == rest
    pos = np.column_stack([x[ok], y[ok], z[ok]])
    neg = pos[pos[:, 2] > 0] * np.array([1, 1, -1])
    pts = np.unique(np.vstack([pos, neg]), axis=0)
    return pts.astype(np.int64)


@register("cospherical", description="integer points exactly on a sphere x²+y²+z² = R² (rbox s, exact)",
          degeneracy="exactly cospherical, with many exactly coplanar 4-tuples by symmetry",
          params={"radius": Param(1, 60, "int", 5, "integer sphere radius R")},
          n_range=(4, 2000), theme=THEME)
def cospherical(n: int, seed: int, *, radius: int) -> np.ndarray:
    """N = min(n, #integer points on the sphere) (at least the 6 axis points exist), a seeded
    subset."""
    all_pts = integer_sphere_points(radius)
    rng = rng_for(seed)
    if n < len(all_pts):
        all_pts = all_pts[np.sort(rng.choice(len(all_pts), n, replace=False))]
    return all_pts.astype(np.float64)


def lens_geometry(thickness: float) -> tuple[float, float]:
    """Two spheres of radius R with centres at ±c on z whose intersection is a lens of rim radius
    1 and half thickness ``thickness``: R = (1 + t²)/(2t), c = R - t."""
    big_r = (1.0 + thickness * thickness) / (2.0 * thickness)
    return big_r, big_r - thickness


@register("lens", description="points on the surface of a lens, the intersection of two balls (rbox L)",
          degeneracy="a thin lens is nearly flat: near-coplanar caps meeting at a sharp rim",
          params={
              "thickness": Param(1e-6, 1.0, "log", 0.25, "half thickness relative to the rim radius 1"),
              "size": Param(1e-3, 1e4, "log", 1.0, "rim radius"),
          }, n_range=(8, 2000), theme=THEME)
def lens(n: int, seed: int, *, thickness: float, size: float) -> np.ndarray:
    """Each point on the upper or lower sphere cap, uniform in area (Archimedes: z uniform)."""
    rng = rng_for(seed)
    big_r, c = lens_geometry(thickness)
    cos_max = c / big_r
    cz = rng.uniform(cos_max, 1.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    sz = np.sqrt(np.maximum(0.0, 1.0 - cz * cz))
    sign = rng.choice([-1.0, 1.0], n)
    pts = np.column_stack([big_r * sz * np.cos(phi), big_r * sz * np.sin(phi),
                           sign * (big_r * cz - c)])
    return pts * size


@register("cone_disk", description="points on a disk, its rim circle, or a cone over it (rbox Z)",
          degeneracy="flat disk (dimension 2) or a cone: many points on one plane plus an apex",
          params={
              "surface": Param(None, None, "choice", "disk", "where the points lie",
                               ("disk", "circle", "cone")),
              "height": Param(0.0, 10.0, "float", 0.0, "apex height (0: no apex, flat input)"),
              "size": Param(1e-3, 1e4, "log", 1.0, "disk radius"),
          }, n_range=(4, 2000), theme=THEME)
def cone_disk(n: int, seed: int, *, surface: str, height: float, size: float) -> np.ndarray:
    """Base at z = 0 with radius ``size``; with height > 0 the last row is the apex
    (0, 0, height·size); ``cone`` places points on the lateral surface between base and apex."""
    rng = rng_for(seed)
    k = n - 1 if height > 0 else n
    phi = rng.uniform(0.0, 2.0 * np.pi, k)
    if surface == "circle":
        r = np.ones(k)
    else:
        r = np.sqrt(rng.random(k))
    z = np.zeros(k)
    if surface == "cone" and height > 0:
        z = (1.0 - r) * height
    pts = np.column_stack([r * np.cos(phi), r * np.sin(phi), z]) * size
    if height > 0:
        pts = np.vstack([pts, [[0.0, 0.0, height * size]]])
    return pts


SIMPLEX = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
DIAMOND = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)


@register("simplex_diamond", description="random points inside a simplex or diamond, with its corners (rbox x, y, d)",
          degeneracy="axis-aligned faces with exactly representable corners; interior points near faces",
          params={
              "shape": Param(None, None, "choice", "simplex", "which polytope", ("simplex", "diamond")),
              "corners": Param(None, None, "bool", True, "include the corners (rbox y)"),
              "size": Param(1e-3, 1e4, "log", 1.0, "scale"),
          }, n_range=(6, 2000), theme=THEME)
def simplex_diamond(n: int, seed: int, *, shape: str, corners: bool, size: float) -> np.ndarray:
    """Interior points are convex combinations with Dirichlet(1) weights of the corners (the
    diamond is split into its 8 simplices about the origin, one picked at random per point)."""
    rng = rng_for(seed)
    verts = SIMPLEX if shape == "simplex" else DIAMOND
    k = max(1, n - len(verts)) if corners else n
    if shape == "simplex":
        w = rng.dirichlet(np.ones(4), k)
        inner = w @ SIMPLEX
    else:
        w = rng.dirichlet(np.ones(4), k)
        signs = rng.choice([-1.0, 1.0], (k, 3))
        inner = w[:, 1:] * signs  # weight 0 goes to the origin
    pts = np.vstack([verts, inner]) if corners else inner
    return pts * size


def prism_rings(k: int, layers: int, radius: float, height: float, twist: float,
                phase: float) -> np.ndarray:
    """``layers`` regular k-gons about the z axis at evenly spread heights; layer i turned by
    i·twist."""
    z = np.linspace(-height / 2.0, height / 2.0, layers)
    a = phase + np.arange(layers)[:, None] * twist + 2.0 * np.pi * np.arange(k)[None, :] / k
    zz = np.broadcast_to(z[:, None], a.shape)
    return np.stack([radius * np.cos(a), radius * np.sin(a), zz], axis=-1).reshape(-1, 3)


@register("prism", description="regular k-gon prism (stacked k-gon layers, optional twist)",
          degeneracy="coplanar k-gon layers and coplanar side quads; twist makes near-planar quads",
          params={
              "k": Param(3, 64, "int", 6, "polygon sides"),
              "radius": Param(1e-3, 1e4, "log", 1.0, "circumradius"),
              "height": Param(1e-4, 1e4, "log", 1.0, "prism height"),
              "twist": Param(0.0, 0.1, "float", 0.0, "turn per layer (rad): tiny twist, warped quads"),
          }, n_range=(6, 1000), theme=THEME)
def prism(n: int, seed: int, *, k: int, radius: float, height: float, twist: float) -> np.ndarray:
    """N = k · max(2, n // k); the seed picks the angular phase."""
    phase = rng_for(seed).uniform(0.0, 2.0 * np.pi / k)
    return prism_rings(k, max(2, n // k), radius, height, twist, phase)


def lattice_rotation(seed: int) -> np.ndarray:
    """A rotation with rational entries, from a seeded integer quaternion (components in
    [-4, 4], not all zero): rbox M's idea of a lattice turned off the axes, so the exact hull is
    the lattice's but every rounded point misses its plane by a little."""
    rng = rng_for(seed)
    q = np.zeros(4)
    while not np.any(q[1:]):
        q = rng.integers(-4, 5, 4).astype(np.float64)
    return Rotation.from_quat(q / np.linalg.norm(q)).as_matrix()


def lattice_grid(n: int, spacing: int) -> np.ndarray:
    """The integer grid {0, s, .., (g-1)·s}³ with g = max(2, round(n^(1/3)))."""
    g = max(2, int(round(n ** (1.0 / 3.0))))
    r = np.arange(g, dtype=np.float64) * spacing
    return np.stack(np.meshgrid(r, r, r, indexing="ij"), axis=-1).reshape(-1, 3)


@register("lattice", description="rotated integer lattice g³ (rbox M)",
          degeneracy="many exactly collinear/coplanar points before rotation, all rounded after",
          params={
              "spacing": Param(1, 1000, "int", 1, "integer lattice spacing"),
              "centred": Param(None, None, "bool", False, "translate the grid's centre to the origin"),
          }, n_range=(8, 2000), theme=THEME)
def lattice(n: int, seed: int, *, spacing: int, centred: bool) -> np.ndarray:
    """N = g³, g = max(2, round(n^(1/3))). Points = grid @ R.T with R = lattice_rotation(seed)
    (minus the rotated grid centre when ``centred``)."""
    grid = lattice_grid(n, spacing)
    if centred:
        grid = grid - grid.mean(axis=0)
    return grid @ lattice_rotation(seed).T
