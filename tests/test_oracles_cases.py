"""Shapes, correct hulls from independent sources, and hulls broken on purpose.

Used by the other tests/test_oracles_*.py files; the tests here check the helpers themselves.
"""
from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from qhlab.oracles import exact_hull

EPS = None  # the oracles' default: the talk's formula at float64


# --- shapes -----------------------------------------------------------------------------------

def cube(n_inside: int = 50, seed: int = 0) -> np.ndarray:
    """8 corners of [-1, 1]^3 first, then random interior points."""
    c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    rng = np.random.default_rng(seed)
    return np.vstack([c, rng.uniform(-0.9, 0.9, size=(n_inside, 3))])


def ball(n: int = 300, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return v * rng.uniform(0, 1, size=(n, 1)) ** (1 / 3) * 3.0 + np.array([10.0, -5.0, 2.0])


def prism(sides: int = 7, n_inside: int = 40, seed: int = 2) -> np.ndarray:
    t = np.arange(sides) * 2 * np.pi / sides
    ring = np.column_stack([np.cos(t), np.sin(t)])
    top = np.column_stack([ring, np.full(sides, 1.0)])
    bot = np.column_stack([ring, np.full(sides, -1.0)])
    rng = np.random.default_rng(seed)
    inner = np.column_stack([rng.uniform(-0.5, 0.5, (n_inside, 2)), rng.uniform(-0.9, 0.9, n_inside)])
    return np.vstack([top, bot, inner])


SHAPES = {"cube": cube, "ball": ball, "prism": prism}


# --- correct hulls ----------------------------------------------------------------------------

def _merge_triangles(points, tris, normals, tol=1e-9) -> list[np.ndarray]:
    """Merge edge-adjacent triangles with (numerically) identical planes into polygons."""
    tris = [list(t) for t in tris]
    parent = list(range(len(tris)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    owner = {}
    for i, t in enumerate(tris):
        for j in range(3):
            owner[(t[j], t[(j + 1) % 3])] = i
    for (a, b), i in owner.items():
        g = owner.get((b, a))
        if g is not None and np.allclose(normals[i], normals[g], atol=tol, rtol=0):
            parent[find(i)] = find(g)
    groups = defaultdict(list)
    for i in range(len(tris)):
        groups[find(i)].append(i)
    polys = []
    for members in groups.values():
        edges = {}
        mset = set(members)
        for i in members:
            t = tris[i]
            for j in range(3):
                a, b = t[j], t[(j + 1) % 3]
                if owner.get((b, a)) not in mset:
                    edges[a] = b
        start = next(iter(edges))
        loop, v = [start], edges[start]
        while v != start:
            loop.append(v)
            v = edges[v]
        # drop corners on straight runs
        pts = points[loop]
        keep = []
        for j in range(len(loop)):
            u = pts[j] - pts[j - 1]
            w = pts[(j + 1) % len(loop)] - pts[j]
            if np.linalg.norm(np.cross(u, w)) > 1e-12 * np.linalg.norm(u) * np.linalg.norm(w):
                keep.append(loop[j])
        polys.append(np.array(keep))
    return polys


def qhull_triangles(points) -> list[np.ndarray]:
    """scipy/Qhull triangles, each turned CCW seen from outside."""
    h = ConvexHull(points)
    out = []
    for s, e in zip(h.simplices, h.equations):
        a, b, c = points[s]
        out.append(s if np.dot(np.cross(b - a, c - a), e[:3]) > 0 else s[::-1])
    return out


def qhull_polygons(points) -> list[np.ndarray]:
    """scipy/Qhull hull with its coplanar triangles merged into polygons."""
    tris = qhull_triangles(points)
    normals = []
    for t in tris:
        a, b, c = points[t]
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        normals.append(np.append(n, n @ a))
    return _merge_triangles(points, tris, np.array(normals))


def cgal_polygons(points) -> list[np.ndarray]:
    return [np.array(f) for f in exact_hull(points).faces]


def ours_polygons(points, precision="float64"):
    qh = pytest.importorskip("qhlab.hull_impl")
    if not hasattr(qh, "quickhull"):
        pytest.skip("qhlab.hull_impl.quickhull is not available yet")
    h = qh.quickhull(points, epsilon="talk", precision=precision)
    if h.status != "ok":
        pytest.skip(f"quickhull returned {h.status}: {h.message}")
    return h


SOURCES = {"qhull": qhull_polygons, "cgal": cgal_polygons}


# --- half-edge mesh of polygons (the Hull.mesh layout of CONTRACTS.md) -----------------------

def half_edge_mesh(faces) -> dict:
    tail, face, nxt, prv, first = [], [], [], [], []
    for f, poly in enumerate(faces):
        base = len(tail)
        m = len(poly)
        first.append(base)
        for j, v in enumerate(poly):
            tail.append(int(v))
            face.append(f)
            nxt.append(base + (j + 1) % m)
            prv.append(base + (j - 1) % m)
    where = {(tail[e], tail[nxt[e]]): e for e in range(len(tail))}
    twin = [where.get((tail[nxt[e]], tail[e]), -1) for e in range(len(tail))]
    a = lambda x: np.array(x, dtype=np.int32)  # noqa: E731
    return {"edge_tail": a(tail), "edge_twin": a(twin), "edge_next": a(nxt), "edge_prev": a(prv),
            "edge_face": a(face), "face_edge": a(first)}


class FakeHull:
    """Just enough of ``Hull`` for check(): status, dimension, faces, mesh."""

    def __init__(self, faces, status="ok", dimension=3, mesh=None):
        self.faces = [np.asarray(f) for f in faces]
        self.status, self.dimension = status, dimension
        self.mesh = half_edge_mesh(self.faces) if mesh is None else mesh


# --- hulls broken on purpose -------------------------------------------------------------------

def flipped_face(faces):
    out = [np.array(f) for f in faces]
    out[0] = out[0][::-1]
    return out


def missing_face(faces):
    return [np.array(f) for f in faces[1:]]


def duplicated_face(faces):
    return [np.array(f) for f in faces] + [np.array(faces[0])]


def dropped_extreme(points):
    """Correct hull of all points but the first corner (index 0): that corner is lost."""
    keep = np.arange(1, len(points))
    sub = qhull_polygons(points[keep])
    return 0, [keep[f] for f in sub]


def concave_tent(points, faces, apex):
    """Replace face 0 by a fan from an interior point ``apex`` to its edges."""
    f0 = faces[0]
    fan = [np.array([f0[j], f0[(j + 1) % len(f0)], apex]) for j in range(len(f0))]
    return fan + [np.array(f) for f in faces[1:]]


def pulled_vertex(faces, v, w):
    """Replace vertex ``v`` by interior point ``w`` everywhere (v now sticks out)."""
    return [np.where(np.asarray(f) == v, w, f) for f in faces]


def vertex_on_edge(faces, a, b, m):
    """Insert point m (the midpoint of edge a-b) into both faces along that edge."""
    out = []
    for f in faces:
        f = list(f)
        for j in range(len(f)):
            if {f[j], f[(j + 1) % len(f)]} == {a, b}:
                f.insert(j + 1, m)
                break
        out.append(np.array(f))
    return out


def merged_nonplanar(faces):
    """Merge face 0 with a neighbour across a shared edge into one (bent) polygon."""
    f0 = list(faces[0])
    for gi in range(1, len(faces)):
        g = list(faces[gi])
        for j in range(len(f0)):
            a, b = f0[j], f0[(j + 1) % len(f0)]
            for i in range(len(g)):
                if g[i] == b and g[(i + 1) % len(g)] == a:
                    # walk f0 from b round to a, then g from a round to b (excluding shared edge)
                    k = (j + 1) % len(f0)
                    loop = [f0[(k + t) % len(f0)] for t in range(len(f0))]        # b ... a
                    i2 = (i + 1) % len(g)
                    rest = [g[(i2 + t) % len(g)] for t in range(1, len(g) - 1)]  # after a ... before b
                    merged = np.array(loop + rest)
                    others = [np.array(faces[t]) for t in range(1, len(faces)) if t != gi]
                    return [merged] + others
    raise AssertionError("face 0 has no neighbour")


# --- tests of the helpers ---------------------------------------------------------------------

@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_sources_agree_on_vertices(shape):
    p = SHAPES[shape]()
    q = qhull_polygons(p)
    c = cgal_polygons(p)
    assert set(np.concatenate(q).tolist()) == set(np.concatenate(c).tolist())
    assert len(q) == len(c)


def test_half_edge_mesh_is_consistent():
    p = cube(0)
    m = half_edge_mesh(qhull_polygons(p))
    e = np.arange(len(m["edge_tail"]))
    assert (m["edge_twin"] >= 0).all() and (m["edge_twin"][m["edge_twin"]] == e).all()


def test_merged_nonplanar_keeps_a_closed_surface():
    p = cube(0)
    f = merged_nonplanar(qhull_polygons(p))
    assert len(f) == 5 and len(f[0]) == 6
