"""Degenerate families from the talk and beyond: every ok hull satisfies the invariants.

Each family is small and seeded. For every ok result: closed 2-manifold of convex CCW polygons,
V − E + F = 2, ≥ 3 faces per vertex, outward planes, every input point ≤ 2ε outside every face
plane (checked by ``check_ok_hull``). Degenerate results must be honest (really flat).
"""
import os
import sys
import numpy as np
import pytest

from qhlab.hull_impl import quickhull
sys.path.insert(0, os.path.dirname(__file__))  # helpers live beside the tests
from test_hull_impl_checks import check_ok_hull  # noqa: E402


def rot(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q


def grid(k, seed, offset=0.0, rotate=True):
    g = np.stack(np.meshgrid(*[np.arange(k)] * 3, indexing="ij"), -1).reshape(-1, 3).astype(float)
    return (g @ rot(seed).T if rotate else g) + offset


def cylinder(seed, k=24, layers=4):
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    p = np.array([[np.cos(a), np.sin(a), z] for a in t for z in np.linspace(0, 1, layers)])
    return p @ rot(seed).T


def dup_jitter(seed, n=200):
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(20, 3))
    p = base[rng.integers(0, 20, n)]
    return p + p * rng.integers(-3, 4, size=p.shape) * np.finfo(float).eps


def clusters(seed, n=300, size=1e-9):
    rng = np.random.default_rng(seed)
    c = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0], [1, 1, 1.0]])
    return c[rng.integers(0, 5, n)] + rng.normal(size=(n, 3)) * size


def sphere(seed, n=300, r=1.0):
    p = np.random.default_rng(seed).normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1)[:, None] * r


def slab(seed, n=400, th=1e-6):
    p = np.random.default_rng(seed).random((n, 3))
    p[:, 2] *= th
    return p @ rot(seed).T


def lens(seed, n=400, h=1e-3):
    s = sphere(seed, n)
    s[:, 2] *= h
    return s


def fan(seed, k=12, lift=None, precision="float64"):
    """The talk's troublesome hull: a tetrahedron whose front face is a fan of almost coplanar
    triangles. Points inside the front face are lifted by up to 1.2 epsilon, so some become eye
    points whose new faces are coplanar within epsilon and must be merged back into one face."""
    rng = np.random.default_rng(seed)
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    base = np.vstack([tri, [[0.3, 0.3, -1.0]]])
    if lift is None:
        lift = 1.2 * quickhull(base, precision=precision).epsilon
    inner = rng.dirichlet([1, 1, 1], size=k) @ tri
    inner[:, 2] += rng.random(k) * lift
    return np.vstack([base, inner])


def box_with_face_and_edge_points(seed):
    rng = np.random.default_rng(seed)
    box = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], float)
    f = rng.random((200, 3))
    ax = rng.integers(0, 3, 200)
    f[np.arange(200), ax] = rng.integers(0, 2, 200)          # on faces
    e = rng.random((100, 3))
    e[:, :2] = rng.integers(0, 2, (100, 2))                   # on edges along z
    return np.vstack([box, f, e]) @ rot(seed).T


FAMILIES = {
    "rotated_grid": lambda s: grid(5, s),
    "offset_grid": lambda s: grid(4, s, offset=1e4),
    "axis_grid": lambda s: grid(5, s, rotate=False),
    "cylinder": cylinder,
    "dup_ulp_jitter": dup_jitter,
    "clusters_below_eps": clusters,
    "cospherical_1e-20": lambda s: sphere(s, r=1e-20),
    "cospherical_1e20": lambda s: sphere(s, r=1e20),
    "slab": slab,
    "lens": lens,
    "troublesome_fan": fan,
    "points_on_faces_and_edges": box_with_face_and_edge_points,
}
# float32 cases known to end in "failed" (an honest self-check verdict) rather than ok
FLOAT32_MAY_FAIL = {"slab", "lens"}


# (lens, float32) used to merge rim faces into bent polygons and leave points 2-3 eps outside;
# coplanar merges now keep merged faces within the fat plane (merge.h merge_is_flat) and are
# undone when they leave a reflex corner (the rim's last merge used to)
CASES = [(fam, prec) for fam in sorted(FAMILIES) for prec in ["float32", "float64"]]


@pytest.mark.parametrize("family, precision", CASES)
def test_family_gives_valid_hulls(family, precision):
    statuses = []
    for seed in range(3):
        p = FAMILIES[family](seed)
        h = quickhull(p, precision=precision)
        statuses.append(h.status)
        if h.status == "ok":
            check_ok_hull(p, h)
        elif h.status == "degenerate":
            # honest: really within a few epsilon of a plane
            c = p - p.mean(axis=0)
            thickness = np.linalg.svd(c, compute_uv=False)[-1] / np.sqrt(len(p))
            assert thickness <= 10 * h.epsilon, (family, thickness, h.epsilon)
        else:
            assert precision == "float32" and family in FLOAT32_MAY_FAIL, h.message
            assert h.faces == [] and h.mesh is None and h.message
    if family not in FLOAT32_MAY_FAIL or precision == "float64":
        assert statuses.count("ok") == 3, statuses


def test_box_faces_absorb_points_on_faces_and_edges():
    p = box_with_face_and_edge_points(0)
    h = quickhull(p)
    check_ok_hull(p, h)
    assert len(h.faces) == 6 and h.vertex_ids.tolist() == list(range(8))


def test_clusters_smaller_than_eps_collapse_to_one_vertex_each():
    for precision, size in [("float32", 1e-8), ("float64", 1e-17)]:
        p = clusters(1, size=size)
        h = quickhull(p, precision=precision)
        check_ok_hull(p, h)
        assert len(h.vertex_ids) == 5


def test_cylinder_caps_are_single_polygons():
    p = cylinder(0, k=24, layers=4)
    h = quickhull(p, precision="float64")
    check_ok_hull(p, h)
    assert sorted(len(f) for f in h.faces)[-2:] == [24, 24]
    assert len(h.faces) == 24 + 2


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_troublesome_fan_merges_into_the_tetrahedron(precision):
    merges = 0
    for seed in range(5):
        p = fan(seed, k=30, precision=precision)
        h = quickhull(p, precision=precision)
        check_ok_hull(p, h)
        assert len(h.faces) == 4 and h.vertex_ids.tolist() == [0, 1, 2, 3]
        assert h.stats["iterations"] > 0 and h.stats["merges"] == h.stats["iterations"]
        merges += h.stats["merges"]
    assert merges > 0


def test_cospherical_scale_invariance():
    small = quickhull(sphere(0, r=1e-20), precision="float64")
    big = quickhull(sphere(0, r=1e20), precision="float64")
    assert small.status == big.status == "ok"
    assert small.vertex_ids.tolist() == big.vertex_ids.tolist()
    assert len(small.faces) == len(big.faces)


# Two pairs of near-duplicates (fuzz seed 8, talk/float64, coincident_pairs cases 1641 and 6393):
# the pairs are 6 eps and 75 eps apart, the pairs themselves 0.006 and 2 units apart. The initial
# triangle (a, b, c) then has c a few eps from b, and its normal taken as (b - a) x (c - a) was
# rounding noise, b measured 5e11 eps off the plane through it and was taken again as the fourth
# corner: a "tetrahedron" with a repeated vertex, unmatched twins, and "failed" at the final check.
TWO_PAIRS = [
    np.array([[-0.003045980927927299, -0.0036845934674072114, -0.003667048433529809],
              [-0.0019386158427757343, -0.0003067696527050106, 0.0056964141388709056],
              [-0.0030459809279272483, -0.0036845934674072226, -0.003667048433529813],
              [-0.0019386158427757104, -0.00030676965270497094, 0.00569641413887093]]),
    np.array([[7105.10252878482, 3624.473898851923, 3244.0762097207207],
              [7105.113907998599, 3626.3152524769466, 3244.490378667306],
              [7105.102528784834, 3624.4738988501194, 3244.0762097210704],
              [7105.113908000102, 3626.315252476215, 3244.4903786680675],
              [7105.113907998599, 3626.3152524769466, 3244.490378667306]]),
]


@pytest.mark.parametrize("k", range(len(TWO_PAIRS)))
def test_two_pairs_of_near_duplicates_make_a_sliver_tetrahedron(k):
    p = TWO_PAIRS[k]
    h = quickhull(p, epsilon="talk", precision="float64")
    assert h.status == "ok", h.message
    assert len(h.faces) == 4 and sorted(h.vertex_ids) == [0, 1, 2, 3]
    check_ok_hull(p, h)
    # in float32 the pairs are within eps: one segment
    h32 = quickhull(p, epsilon="talk", precision="float32")
    assert (h32.status, h32.dimension) == ("degenerate", 1)
