"""Property tests: under random similarity transforms, correct hulls stay quiet and a dropped
extreme point is always found."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from qhlab.oracles import check, exact_hull

try:
    from .test_oracles_cases import qhull_triangles
except ImportError:
    from test_oracles_cases import qhull_triangles


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.diag(r))


cloud = st.builds(
    lambda seed, n, scale, shift: (seed, n, scale, shift),
    st.integers(0, 2**32 - 1), st.integers(8, 150), st.sampled_from([1e-3, 1.0, 1e3]),
    st.sampled_from([0.0, 1.0, 1e3]))


def make(seed, n, scale, shift):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3)) @ random_rotation(rng).T
    return p * scale + shift * rng.normal(size=3)


@settings(max_examples=40, deadline=None)
@given(cloud)
def test_correct_hulls_are_quiet(c):
    p = make(*c)
    errors = [f for f in check(p, qhull_triangles(p), epsilon=None, convexity="weak") if f.severity == "error"]
    assert errors == []
    assert check(p, exact_hull(p).faces, epsilon=None) == []


@settings(max_examples=40, deadline=None)
@given(cloud, st.integers(0, 10**6))
def test_a_dropped_extreme_point_is_lost(c, pick):
    p = make(*c)
    ev = exact_hull(p).vertex_ids
    v = int(ev[pick % len(ev)])
    rest = np.delete(np.arange(len(p)), v)
    faces = [rest[f] for f in exact_hull(p[rest]).faces]
    found = {f.oracle: f for f in check(p, faces, epsilon=None)}
    assert found["lost_vertex"].elements == [v]
    assert v in found["containment"].elements


@settings(max_examples=40, deadline=None)
@given(cloud, st.integers(0, 10**6))
def test_a_flipped_face_is_caught(c, pick):
    p = make(*c)
    faces = [np.array(f) for f in exact_hull(p).faces]
    i = pick % len(faces)
    faces[i] = faces[i][::-1]
    found = {f.oracle for f in check(p, faces, epsilon=None)}
    assert {"integrity", "orientation"} <= found


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 12), st.lists(st.lists(st.integers(-2, 14), min_size=0, max_size=6), max_size=10),
       st.integers(0, 2**32 - 1), st.sampled_from(["strict", "weak"]),
       st.sampled_from([None, 0.0, 1e-9, 0.1]), st.sampled_from([0, 1, 2, 3]))
def test_garbage_faces_never_crash(n, faces, seed, mode, eps, flat_dims):
    """Any list of index lists on any small point set: findings or a ValueError, nothing else."""
    rng = np.random.default_rng(seed)
    p = rng.integers(-2, 3, size=(n, 3)).astype(float)
    p[:, :3 - flat_dims] = p[:, :3 - flat_dims]          # keep integer grid
    if flat_dims:
        p[:, 3 - flat_dims:] = 0.0                       # coplanar / collinear / coincident input
    try:
        found = check(p, faces, epsilon=eps, convexity=mode)
    except ValueError:
        return
    assert isinstance(found, list)
    for f in found:
        assert f.severity in ("error", "warning") and np.isfinite(f.measure)
