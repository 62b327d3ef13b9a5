"""Small numpy checks of a Hull for the hull_impl tests (independent of qhlab.oracles)."""
from __future__ import annotations

from collections import Counter

import numpy as np


def check_ok_hull(points: np.ndarray, h, k: float = 2.0) -> None:
    """Asserts the "Done when" invariants of an ok hull.

    Closed 2-manifold (every directed edge once, its reverse once), V − E + F = 2, ≥ 3 faces per
    vertex, convex CCW polygons, unit outward planes matching the polygons, every input point at
    most k·ε outside every face plane, mesh arrays consistent with the faces.
    """
    p = np.asarray(points, dtype=np.float64)
    assert h.status == "ok", h.message
    assert h.dimension == 3
    # judge in units of max|coord| (an exact power of two) so 1e300 and 1e-300 do not over/underflow
    s = 2.0 ** np.frexp(np.abs(p).max())[1] if np.abs(p).max() > 0 else 1.0
    p = p / s
    eps = h.epsilon / s
    faces = h.faces
    F = len(faces)
    assert F >= 4 and h.planes.shape == (F, 4)
    directed = Counter()
    per_vertex = Counter()
    for f in faces:
        assert f.dtype == np.int32 and len(f) >= 3 and len(set(f.tolist())) == len(f)
        for a, b in zip(f, np.roll(f, -1)):
            directed[(int(a), int(b))] += 1
        per_vertex.update(int(v) for v in f)
    assert all(c == 1 for c in directed.values()), "a directed edge is used twice"
    assert all((b, a) in directed for a, b in directed), "an edge has no twin: not closed"
    V, E = len(per_vertex), len(directed) // 2
    assert V - E + F == 2, (V, E, F)
    assert min(per_vertex.values()) >= 3
    assert sorted(per_vertex) == h.vertex_ids.tolist()
    n, d = h.planes[:, :3], h.planes[:, 3] / s
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, rtol=1e-6)
    # outward: the vertex centroid is inside
    c = p[h.vertex_ids].mean(axis=0)
    assert np.all(n @ c - d < 0)
    # containment: every input point at most k·ε outside every plane (scale-aware for offsets)
    out = p @ n.T - d
    assert out.max() <= k * eps + 1e-12 * np.abs(d).max(), (out.max() / eps if eps else out.max())
    # polygons are CCW from outside and convex
    for f, nf in zip(faces, n):
        q = p[f] - p[f].mean(axis=0)
        e = np.roll(q, -1, axis=0) - q
        le = np.linalg.norm(e, axis=1)
        turns = np.cross(e, np.roll(e, -1, axis=0)) @ nf / (le + np.roll(le, -1))
        # the area vector as a fan from one vertex, the one that gives the longest: about the
        # mean (or a far vertex), points an ulp apart (exact slivers) round together and a real
        # triangle gets a zero vector
        fans = [np.cross(r[1:-1], r[2:]).sum(axis=0) for r in (np.roll(p[f], -i, axis=0) - p[f][i] for i in range(len(f)))]
        newell = max(fans, key=lambda v: float(v @ v))
        assert newell @ nf > 0, "face is not CCW from outside"
        assert turns.min() >= -k * eps, "polygon not convex (a reflex vertex beyond k eps)"
    if h.mesh is not None:
        m = h.mesh
        tail, twin, nxt, prv = m["edge_tail"], m["edge_twin"], m["edge_next"], m["edge_prev"]
        assert len(tail) == 2 * E
        assert np.all(twin[twin] == np.arange(len(twin)))
        assert np.all(prv[nxt] == np.arange(len(nxt)))
        assert np.all(tail[twin] == tail[nxt])  # twin runs head -> tail
        for fi, f in enumerate(faces):
            loop, e = [], m["face_edge"][fi]
            for _ in range(len(f)):
                loop.append(tail[e])
                e = nxt[e]
            assert e == m["face_edge"][fi] and loop == f.tolist()


# ---- the checker itself must reject broken hulls
def _box_hull():
    from qhlab.hull_impl import quickhull

    p = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float)
    return p, quickhull(p)


def test_checker_accepts_a_box():
    p, h = _box_hull()
    check_ok_hull(p, h)


def test_checker_rejects_a_missing_face():
    import pytest

    p, h = _box_hull()
    h.faces = h.faces[:-1]
    h.planes = h.planes[:-1]
    h.mesh = None
    with pytest.raises(AssertionError):
        check_ok_hull(p, h)


def test_checker_rejects_a_point_outside():
    import pytest

    p, h = _box_hull()
    q = np.vstack([p, [[0.5, 0.5, 1.01]]])
    with pytest.raises(AssertionError):
        check_ok_hull(q, h)


def test_checker_rejects_a_flipped_face():
    import pytest

    p, h = _box_hull()
    h.faces = [h.faces[0][::-1].copy()] + h.faces[1:]
    h.mesh = None
    with pytest.raises(AssertionError):
        check_ok_hull(p, h)
