"""Shared building blocks of the families: seeded RNGs, rotations, polytopes, plane frames."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

PRECISION_PARAM_DOC = "which machine epsilon the ε knobs of this family are measured in"


def rng_for(seed: int) -> np.random.Generator:
    """The one RNG a family draws from: PCG64 seeded with ``seed`` (stable across numpy versions)."""
    return np.random.default_rng(np.random.SeedSequence(seed))


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random 3×3 rotation matrix (scipy's Rotation.random)."""
    return Rotation.random(random_state=rng).as_matrix()


def unit_vectors(rng: np.random.Generator, n: int) -> np.ndarray:
    """n directions uniform on the unit sphere (normalised Gaussians)."""
    v = rng.standard_normal((n, 3))
    nv = np.linalg.norm(v, axis=1, keepdims=True)
    nv[nv == 0] = 1.0
    return v / nv


def in_ball(rng: np.random.Generator, n: int, radius: float = 1.0) -> np.ndarray:
    """n points uniform in the ball of ``radius`` about the origin."""
    return unit_vectors(rng, n) * (radius * rng.random((n, 1)) ** (1.0 / 3.0))


def plane_frame(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An orthonormal frame (u, v, n) with n = normal/|normal|."""
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    return u, v, n


_PHI = (1.0 + 5.0 ** 0.5) / 2.0

POLYTOPES: dict[str, np.ndarray] = {
    "tetrahedron": np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=np.float64),
    "cube": np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64),
    "octahedron": np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                           dtype=np.float64),
    "icosahedron": np.array([[0, s1, s2 * _PHI] for s1 in (-1, 1) for s2 in (-1, 1)]
                            + [[s1, s2 * _PHI, 0] for s1 in (-1, 1) for s2 in (-1, 1)]
                            + [[s2 * _PHI, 0, s1] for s1 in (-1, 1) for s2 in (-1, 1)],
                            dtype=np.float64),
}


def polytope_edges(verts: np.ndarray) -> list[tuple[int, int]]:
    """Edges of a regular polytope given by its vertices: the pairs at minimal distance."""
    d = np.linalg.norm(verts[:, None, :] - verts[None, :, :], axis=2)
    m = d[d > 0].min()
    return [(i, j) for i in range(len(verts)) for j in range(i + 1, len(verts))
            if abs(d[i, j] - m) < 1e-9 * m]


def polytope_faces(verts: np.ndarray) -> list[np.ndarray]:
    """Faces (vertex index lists) of a convex polytope, via scipy's hull merged by plane."""
    from scipy.spatial import ConvexHull

    h = ConvexHull(verts)
    faces: dict[tuple, set] = {}
    for simplex, eq in zip(h.simplices, h.equations):
        key = tuple(np.round(eq, 9))
        faces.setdefault(key, set()).update(int(i) for i in simplex)
    return [np.array(sorted(s)) for s in faces.values()]
