"""Oracles ``polygon`` and ``integrity``: is the output a closed, consistently oriented polygon mesh?

Invariants (exact, no tolerance; ``measure`` counts offending elements):
- polygon: every face has ≥ 3 indices, each in [0, N), all distinct within the face, and no two
  consecutive corners are coincident input points (a zero-length edge).
- integrity (any polygon soup): every directed edge (a, b) occurs in exactly one face and its
  reverse (b, a) in exactly one other face — so every edge lies in exactly two faces with opposite
  directions (a closed 2-manifold surface, consistently oriented). A flipped face repeats directed
  edges, a missing face leaves edges without a twin, a duplicated face repeats directed edges.
- integrity (our Hull's half-edge ``mesh``, CONTRACTS.md): twin(twin(e)) = e ≠ twin(e),
  next(prev(e)) = prev(next(e)) = e, the head of e is the tail of next(e) and of twin(e),
  next stays in the face, each face loop from ``face_edge[f]`` is closed and lists ``faces[f]``,
  every half-edge is in exactly one loop, and indices are in range.
"""
from __future__ import annotations

import numpy as np

from .findings import Finding, preview
from .inputs import Polygons


def check_polygons(polys: Polygons, n_points: int, points: np.ndarray | None = None
                   ) -> tuple[list[Finding], np.ndarray]:
    """Findings of ``polygon`` and the mask of faces usable by the geometric oracles.
    With ``points``, consecutive corners at identical coordinates (distinct indices of coincident
    input points) are an error too: a zero-length edge."""
    out: list[Finding] = []
    F = polys.n_faces
    if F == 0:
        out.append(Finding("polygon", "error", "status ok but no faces", 1.0, [], kind="no_faces"))
        return out, np.zeros(0, bool)
    sizes = polys.sizes
    fo = polys.face_of
    short = sizes < 3
    bad_idx = np.zeros(F, bool)
    oob = (polys.flat < 0) | (polys.flat >= n_points)
    np.logical_or.at(bad_idx, fo[oob], True)
    # repeated index within a face: sort (face, index) pairs and compare neighbours
    key = fo * (n_points + 1) + np.clip(polys.flat, -1, n_points)
    ks = np.sort(key)
    rep_keys = ks[1:][ks[1:] == ks[:-1]]
    repeated = np.zeros(F, bool)
    if len(rep_keys):
        repeated[np.unique(rep_keys // (n_points + 1))] = True
    coincident = np.zeros(F, bool)
    if points is not None:
        ok_slot = ~(short | bad_idx)[fo]
        a = polys.flat[ok_slot]
        b = polys.flat[polys.nxt][ok_slot]
        same = (points[a] == points[b]).all(axis=1) & (a != b)
        np.logical_or.at(coincident, fo[ok_slot][same], True)
    for mask, what, kind in ((short, "fewer than 3 corners", "short_face"),
                             (bad_idx, f"an index outside [0, {n_points})", "index_out_of_range"),
                             (repeated, "a repeated index", "repeated_index"),
                             (coincident, "two consecutive corners at the same point", "zero_length_edge")):
        ids = np.flatnonzero(mask)
        if len(ids):
            out.append(Finding("polygon", "error", f"{len(ids)} face(s) with {what}: {preview(ids)}",
                               len(ids), ids, kind=kind))
    return out, ~(short | bad_idx | repeated | coincident)


def check_soup(polys: Polygons, n_points: int) -> list[Finding]:
    """Edge-manifold and orientation-consistency of valid polygons."""
    if polys.n_faces == 0:
        return []
    fo = polys.face_of
    twin, single = polys.pairs(n_points)
    out: list[Finding] = []
    dup = ~single
    if dup.any():
        a, b = polys.flat[dup], polys.flat[polys.nxt][dup]
        n_dup = len(np.unique(a * n_points + b))
        faces = np.unique(fo[dup])
        out.append(Finding("integrity", "error",
                           f"{n_dup} directed edge(s) used by more than one face "
                           f"(flipped or duplicated face?), faces {preview(faces)}", n_dup, faces,
                           kind="duplicate_edge"))
    lone = twin < 0
    if lone.any():
        faces = np.unique(fo[lone])
        out.append(Finding("integrity", "error",
                           f"{int(lone.sum())} edge(s) without an opposite half-edge (hole or "
                           f"inconsistent orientation), faces {preview(faces)}",
                           int(lone.sum()), faces, kind="open_edge"))
    return out


def check_mesh(mesh: dict, faces: Polygons, n_points: int) -> list[Finding]:
    """Half-edge invariants of our Hull's ``mesh`` (see module docstring)."""
    names = ("edge_tail", "edge_twin", "edge_next", "edge_prev", "edge_face", "face_edge")
    missing = [k for k in names if k not in mesh]
    if missing:
        return [Finding("integrity", "error", f"mesh lacks arrays {missing}", len(missing), [],
                        kind="mesh")]
    tail, twin, nxt, prv, ef, fe = (np.asarray(mesh[k], dtype=np.int64).reshape(-1) for k in names)
    E, F = len(tail), len(fe)
    problems: list[tuple[str, np.ndarray]] = []
    if not (len(twin) == len(nxt) == len(prv) == len(ef) == E):
        return [Finding("integrity", "error", "mesh edge arrays differ in length", 1.0, [], kind="mesh")]
    rng = [("edge_twin", twin, E), ("edge_next", nxt, E), ("edge_prev", prv, E), ("edge_face", ef, F),
           ("edge_tail", tail, n_points), ("face_edge", fe, E)]
    for name, arr, hi in rng:
        bad = np.flatnonzero((arr < 0) | (arr >= hi))
        if len(bad):
            problems.append((f"{name} out of range", bad))
    if problems:
        return [Finding("integrity", "error", f"{m}: {preview(ids)}", len(ids), ids, kind="mesh")
                for m, ids in problems]
    e = np.arange(E)
    checks = [
        ("twin(twin(e)) != e", twin[twin] != e),
        ("twin(e) == e", twin == e),
        ("next(prev(e)) != e", nxt[prv] != e),
        ("prev(next(e)) != e", prv[nxt] != e),
        ("face(next(e)) != face(e)", ef[nxt] != ef),
        ("tail(next(e)) != tail(twin(e))", tail[nxt] != tail[twin]),
        ("twin on the same face", ef[twin] == ef),
    ]
    for msg, bad in checks:
        ids = np.flatnonzero(bad)
        if len(ids):
            problems.append((f"{len(ids)} half-edge(s) with {msg}", ids))
    # face loops: walk all faces in lock-step (bounded by E steps)
    seen = np.zeros(E, np.int64)
    if F and faces.n_faces != F:
        problems.append((f"mesh has {F} faces but {faces.n_faces} polygons were given", np.zeros(0, int)))
    if F:
        compare = faces.n_faces == F
        sizes = faces.sizes if compare else None
        cur = fe.copy()
        alive = np.ones(F, bool)
        length = np.zeros(F, np.int64)
        differs = np.zeros(F, bool)
        for step in range(E + 1):
            if not alive.any():
                break
            fa = np.flatnonzero(alive)
            idx = cur[fa]
            np.add.at(seen, idx, 1)
            if compare:
                inside = step < sizes[fa]
                slot = faces.offsets[fa[inside]] + step
                differs[fa[inside]] |= tail[idx[inside]] != faces.flat[slot]
            length[fa] += 1
            cur[fa] = nxt[idx]
            alive[fa] = cur[fa] != fe[fa]
        if alive.any():
            ids = np.flatnonzero(alive)
            problems.append((f"{len(ids)} face loop(s) not closed", ids))
        bad_face = np.flatnonzero(ef[fe] != np.arange(F))
        if len(bad_face):
            problems.append((f"{len(bad_face)} face(s) whose first edge belongs to another face", bad_face))
        if compare:
            ids = np.flatnonzero(differs | (length != sizes))
            if len(ids):
                problems.append((f"{len(ids)} face loop(s) differ from faces[f]", ids))
    once = np.flatnonzero(seen != 1)
    if len(once):
        problems.append((f"{len(once)} half-edge(s) not in exactly one face loop", once))
    return [Finding("integrity", "error", f"mesh: {m}: {preview(ids)}", max(len(ids), 1), ids,
                    kind="mesh") for m, ids in problems]
