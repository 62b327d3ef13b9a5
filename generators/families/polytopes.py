"""Points along polytope edges and inside faces, duplicates with ulp jitter, tori and icospheres:
structure where many points are exactly (or within rounding) collinear or coplanar with hull
features and must not become vertices.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..registry import Param, register
from ._common import POLYTOPES, in_ball, polytope_edges, polytope_faces, rng_for

THEME = "polytopes"


@register("box_grid", description="g×g grid on each face of a box, edges and corners included",
          degeneracy="exactly collinear points along every edge, exactly coplanar grids on faces",
          params={
              "size_x": Param(1e-3, 1e4, "log", 1.0, "half extent in x"),
              "size_y": Param(1e-3, 1e4, "log", 1.0, "half extent in y"),
              "size_z": Param(1e-3, 1e4, "log", 1.0, "half extent in z"),
          }, n_range=(8, 2000), theme=THEME, random=False)
def box_grid(n: int, seed: int, *, size_x: float, size_y: float, size_z: float) -> np.ndarray:
    """g = max(2, round(√(n/6))) samples per edge; N = g³ - (g-2)³ (the surface of a g³ grid);
    deterministic."""
    g = max(2, int(round(np.sqrt(n / 6.0))))
    t = np.linspace(-1.0, 1.0, g)
    x, y, z = np.meshgrid(t, t, t, indexing="ij")
    idx = np.arange(g)
    ii, jj, kk = np.meshgrid(idx, idx, idx, indexing="ij")
    on = (ii == 0) | (ii == g - 1) | (jj == 0) | (jj == g - 1) | (kk == 0) | (kk == g - 1)
    pts = np.column_stack([x[on], y[on], z[on]])
    return pts * np.array([size_x, size_y, size_z])


@lru_cache(maxsize=None)
def _unit_features(polytope: str) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """(edges, faces, triangles) of a unit polytope; each face fan-triangulated in angular order
    about its centroid (triangles as vertex index triples)."""
    verts = POLYTOPES[polytope]
    edges = np.array(polytope_edges(verts))
    faces = polytope_faces(verts)
    tris = []
    for f in faces:
        c = verts[f].mean(axis=0)
        nrm = np.cross(verts[f[1]] - verts[f[0]], verts[f[2]] - verts[f[0]])
        a = verts[f[0]] - c
        b = np.cross(nrm, a)
        ang = np.arctan2((verts[f] - c) @ b, (verts[f] - c) @ a)
        ring = f[np.argsort(ang)]
        tris += [(ring[0], ring[i], ring[i + 1]) for i in range(1, len(ring) - 1)]
    return edges, faces, np.array(tris)


def polytope_features(n: int, seed: int, *, polytope: str, edge_fraction: float,
                      corners: bool, size: float) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Returns (points, vertices, faces): corners (optional) then points at uniform positions
    along seeded edges (``edge_fraction`` of them) and inside seeded faces (the rest: a seeded
    triangle of the faces' fan triangulations, uniform barycentric weights; so exactly on a face
    plane up to rounding)."""
    rng = rng_for(seed)
    verts = POLYTOPES[polytope] * size
    edges, faces, tris = _unit_features(polytope)
    k = max(1, n - (len(verts) if corners else 0))
    ne = int(round(k * edge_fraction))
    nf = k - ne
    e = edges[rng.integers(0, len(edges), ne)]
    t = rng.random((ne, 1))
    on_edges = verts[e[:, 0]] * (1 - t) + verts[e[:, 1]] * t
    tri = tris[rng.integers(0, len(tris), nf)]
    w = rng.dirichlet(np.ones(3), nf)
    on_faces = np.einsum("ij,ijk->ik", w, verts[tri])
    parts = ([verts] if corners else []) + [on_edges, on_faces]
    return np.vstack(parts), verts, faces


@register("polytope_edges", description="points along the edges and inside the faces of a polytope",
          degeneracy="non-extreme points exactly on hull edges/faces (up to rounding)",
          params={
              "polytope": Param(None, None, "choice", "octahedron", "which polytope",
                                tuple(POLYTOPES)),
              "edge_fraction": Param(0.0, 1.0, "float", 0.5, "share of points on edges (rest on faces)"),
              "corners": Param(None, None, "bool", True, "include the polytope's vertices"),
              "size": Param(1e-3, 1e4, "log", 1.0, "scale"),
          }, n_range=(8, 1000), theme=THEME)
def polytope_edges_family(n: int, seed: int, **params) -> np.ndarray:
    return polytope_features(n, seed, **params)[0]


@lru_cache(maxsize=None)
def _icosphere_cached(level: int) -> np.ndarray:
    pts = _icosphere_build(level)
    pts.setflags(write=False)
    return pts


def icosphere_points(level: int) -> np.ndarray:
    """A fresh copy of the (cached) level-``level`` icosphere vertices, see _icosphere_build."""
    return _icosphere_cached(level).copy()


def _icosphere_build(level: int) -> np.ndarray:
    """Vertices of an icosahedron subdivided ``level`` times (each triangle into 4), normalised
    to the unit sphere: N = 10·4^level + 2."""
    from scipy.spatial import ConvexHull

    verts = POLYTOPES["icosahedron"] / np.linalg.norm(POLYTOPES["icosahedron"][0])
    tris = ConvexHull(verts).simplices
    pts = [tuple(v) for v in verts]
    for _ in range(level):
        new_tris = []
        cache: dict[tuple[int, int], int] = {}

        def mid(a: int, b: int) -> int:
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = (np.array(pts[a]) + np.array(pts[b])) / 2.0
                m /= np.linalg.norm(m)
                cache[key] = len(pts)
                pts.append(tuple(m))
            return cache[key]

        for a, b, c in tris:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_tris += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        tris = np.array(new_tris)
    return np.array(pts, dtype=np.float64)


@register("icosphere", description="subdivided icosahedron on a sphere (N = 10·4^level + 2)",
          degeneracy="all points on the hull; at high level neighbours' planes nearly coincide",
          params={
              "level": Param(0, 4, "int", 1, "subdivision level"),
              "radius": Param(1e-3, 1e4, "log", 1.0, "sphere radius"),
          }, n_range=(12, 12), theme=THEME, random=False, uses_n=False)
def icosphere(n: int, seed: int, *, level: int, radius: float) -> np.ndarray:
    """``n`` and ``seed`` are unused; the subdivision level fixes N."""
    return icosphere_points(level) * radius


def duplicates_shape(n: int, seed: int, *, copies: int, jitter_ulps: int,
                     size: float) -> tuple[np.ndarray, int]:
    """Returns (points, m): m = max(1, n // (copies + 1)) base points in a ball of ``size``; then
    ``copies`` blocks of m rows, copy c of base i at row (c+1)·m + i, each coordinate moved by an
    integer in [-jitter_ulps, jitter_ulps] float64 ulps (exact repeats when jitter_ulps = 0)."""
    rng = rng_for(seed)
    m = max(1, n // (copies + 1))
    base = in_ball(rng, m, size)
    blocks = [base]
    for _ in range(copies):
        steps = rng.integers(-jitter_ulps, jitter_ulps + 1, base.shape)
        blocks.append(base + steps * np.spacing(np.abs(base)))
    return np.vstack(blocks), m


@register("duplicates", description="random points repeated, each copy jittered by up to k ulps",
          degeneracy="exact or ulp-close duplicates: zero-length edges, zero-area faces",
          params={
              "copies": Param(1, 8, "int", 1, "extra copies of each base point"),
              "jitter_ulps": Param(0, 64, "int", 0, "max jitter per coordinate, float64 ulps"),
              "size": Param(1e-3, 1e4, "log", 1.0, "ball radius"),
          }, n_range=(4, 1000), theme=THEME)
def duplicates(n: int, seed: int, **params) -> np.ndarray:
    return duplicates_shape(n, seed, **params)[0]


@register("torus", description="u×v grid on a torus (major radius R, tube radius r)",
          degeneracy="many points inside the hull; the outer equator is a fine coplanar-ish ring",
          params={
              "major": Param(1e-3, 1e4, "log", 1.0, "major radius R"),
              "ratio": Param(1e-4, 0.99, "log", 0.3, "tube radius / major radius"),
              "tube_segments": Param(3, 64, "int", 8, "points around the tube"),
          }, n_range=(12, 2000), theme=THEME)
def torus(n: int, seed: int, *, major: float, ratio: float, tube_segments: int) -> np.ndarray:
    """N = tube_segments · max(3, n // tube_segments); the seed picks both angular phases."""
    rng = rng_for(seed)
    ring = max(3, n // tube_segments)
    u = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(ring) / ring
    v = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(tube_segments) / tube_segments
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r = major * ratio
    w = major + r * np.cos(vv)
    return np.column_stack([(w * np.cos(uu)).ravel(), (w * np.sin(uu)).ravel(),
                            (r * np.sin(vv)).ravel()])
