"""Every family is deterministic and really has the degeneracy it claims."""
import numpy as np
import pytest

from qhlab.generators import generate, list_families
from qhlab.generators.families import clusters, cylinders, fans, kettner, polytopes, rbox
from qhlab.generators.families._common import POLYTOPES
from qhlab.generators.units import DBL_EPSILON, talk_epsilon

FAMILIES = [f.name for f in list_families()]
FAM = {f.name: f for f in list_families()}


def _n(name):
    if name == "cospherical":
        return 10  # fewer than the sphere's integer points, so the seeded subset shows
    lo, hi = FAM[name].n_range
    return min(hi, max(lo, 60))


@pytest.mark.parametrize("name", FAMILIES)
def test_deterministic_finite_and_seeded(name):
    n = _n(name)
    a = generate(name, n, 11)
    b = generate(name, n, 11)
    assert a.tobytes() == b.tobytes()
    assert a.ndim == 2 and a.shape[1] == 3 and a.shape[0] >= 1 and a.dtype == np.float64
    assert np.all(np.isfinite(a))
    c = generate(name, n, 12)
    if FAM[name].random:
        assert a.tobytes() != c.tobytes()
    else:
        assert a.tobytes() == c.tobytes()


@pytest.mark.parametrize("name", FAMILIES)
def test_smallest_and_largest_n(name):
    lo, hi = FAM[name].n_range
    for n in (lo, hi):
        p = generate(name, n, 0)
        assert p.shape[0] >= 1 and np.all(np.isfinite(p))
        if FAM[name].uses_n and name not in ("cospherical",):
            assert p.shape[0] <= 4 * hi + 16  # no family explodes the point count


@pytest.mark.parametrize("name", FAMILIES)
def test_every_params_extreme_is_finite(name):
    fam = FAM[name]
    for pn, p in fam.params.items():
        values = list(p.choices) if p.kind == "choice" else [True, False] if p.kind == "bool" else [p.lo, p.hi]
        for v in values:
            pts = generate(name, _n(name), 1, **{pn: v})
            assert np.all(np.isfinite(pts)), (pn, v)


# --- near-coplanar fans -------------------------------------------------------------------

@pytest.mark.parametrize("shape_fn, extra", [
    (fans.triangle_fan_shape, {}), (fans.polygon_ring_shape, {"rings": 3}),
    (fans.coplanar_cloud_shape, {}),
])
@pytest.mark.parametrize("m", [0.0, 0.25, 3.0])
@pytest.mark.parametrize("mode", ["uniform", "alternate", "same"])
def test_fan_within_requested_multiple_of_eps(shape_fn, extra, m, mode):
    s = shape_fn(60, 5, perturb_eps=m, mode=mode, radius=2.0, plane_offset=100.0, apex=1.0,
                 precision="float32", **extra)
    dist = s.points[s.planar] @ s.normal - s.d
    rounding = 16 * DBL_EPSILON * np.abs(s.points).max()
    assert np.all(np.abs(dist) <= m * s.epsilon + rounding)
    if m > 0 and mode != "uniform":
        assert np.allclose(np.abs(dist), m * s.epsilon, rtol=1e-3, atol=rounding)
    if m > 0 and mode == "uniform":
        assert np.abs(dist).max() > 0.5 * m * s.epsilon  # the knob actually perturbs
    # the apex is far off the plane: the fan is one face of a 3-D shape
    assert abs(s.points[~s.planar][0] @ s.normal - s.d) == pytest.approx(2.0, rel=1e-9)
    # epsilon is that of the unperturbed shape (perturbation moves it by far less than itself)
    assert s.epsilon == pytest.approx(talk_epsilon(s.points), rel=1e-5)


def test_polygon_ring_is_regular():
    s = fans.polygon_ring_shape(24, 2, rings=2, perturb_eps=0.0, mode="uniform", radius=1.0,
                                plane_offset=0.0, apex=0.0, precision="float32")
    assert s.points.shape == (24, 3)
    r = np.linalg.norm(s.points, axis=1)
    assert np.allclose(np.sort(r)[:12], 0.5) and np.allclose(np.sort(r)[12:], 1.0)
    ring = s.points[:12]
    sides = np.linalg.norm(ring - np.roll(ring, 1, axis=0), axis=1)
    assert np.allclose(sides, sides[0], rtol=1e-12)


@pytest.mark.parametrize("delta", [1.0, 2.0, 50.0])
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_troublesome_hull_eye_sees_two_of_three(delta, precision):
    t = fans.troublesome_hull_shape(3.0, delta, precision)
    pts = t.points
    eye = pts[5]
    back = pts[4]
    seen = []
    for tri in t.fans:
        a, b, c = pts[list(tri)]
        nrm = np.cross(b - a, c - a)
        nrm /= np.linalg.norm(nrm)
        if nrm @ (back - a) > 0:  # orient outward (away from the back apex)
            nrm = -nrm
        dist = nrm @ (eye - a)
        seen.append(dist)
        # the fan is coplanar within the requested δ·ε
        assert abs(nrm[2]) > 1 - 1e-6
    assert seen[0] > 0.9 * t.margin and seen[2] > 0.9 * t.margin  # F1, F3 visible
    assert seen[1] < -0.9 * t.margin  # F2 not
    assert t.margin == pytest.approx(1.125 * delta * t.epsilon)
    assert abs(pts[3, 2]) == pytest.approx(delta * t.epsilon)


# --- clusters ------------------------------------------------------------------------------

@pytest.mark.parametrize("m", [0.1, 1.0, 10.0])
@pytest.mark.parametrize("dist", ["ball", "sphere"])
def test_clusters_have_requested_radius(m, dist):
    pts, centres, owner, radius = clusters.clustered_shape(
        80, 3, polytope="octahedron", size=5.0, radius_eps=m, distribution=dist,
        include_centre=False, precision="float32")
    assert radius == pytest.approx(m * talk_epsilon(centres))
    d = np.linalg.norm(pts - centres[owner], axis=1)
    rounding = 8 * DBL_EPSILON * 5.0
    assert np.all(d <= radius + rounding)
    if dist == "sphere":
        assert np.allclose(d, radius, rtol=0, atol=rounding)
    else:
        assert d.max() > 0.5 * radius
    assert len(np.unique(owner)) == 6


def test_coincident_pairs_separation():
    pts, sep = clusters.coincident_pairs_shape(40, 1, size=2.0, separation_eps=0.5, base="sphere",
                                               precision="float32")
    m = len(pts) // 2
    d = np.linalg.norm(pts[:m] - pts[m:], axis=1)
    assert np.allclose(d, sep, rtol=0, atol=8 * DBL_EPSILON * 2.0)
    assert sep == pytest.approx(0.5 * talk_epsilon(pts[:m]))


# --- rbox ----------------------------------------------------------------------------------

def test_fuzzy_cube_within_width():
    pts, width = rbox.fuzzy_cube_shape(500, 2, size=1.0, width_eps=4.0, precision="float32")
    off = np.abs(np.abs(pts).max(axis=1) - 1.0)
    assert np.all(off <= width + 4 * DBL_EPSILON) and off.max() > 0.5 * width


def test_cube_surface_exact():
    p = generate("cube_surface", 200, 4, size=3.0)
    assert np.all(np.abs(p).max(axis=1) == 3.0)
    assert np.all(np.abs(p) <= 3.0)


def test_cospherical_is_exact():
    p = generate("cospherical", 2000, 0, radius=13)
    q = p.astype(np.int64)
    assert np.array_equal(q, p)
    assert np.all((q * q).sum(axis=1) == 169)
    assert len(np.unique(q, axis=0)) == len(q) > 6
    sub = generate("cospherical", 10, 1, radius=13)
    assert sub.shape == (10, 3) and np.all((sub * sub).sum(axis=1) == 169)


@pytest.mark.parametrize("t", [1e-5, 0.25, 1.0])
def test_lens_points_on_its_spheres(t):
    p = generate("lens", 300, 0, thickness=t, size=1.0)
    big_r, c = rbox.lens_geometry(t)
    up = np.linalg.norm(p - [0, 0, -c], axis=1)   # upper cap: sphere centred below
    lo = np.linalg.norm(p + [0, 0, -c], axis=1)
    on = np.minimum(np.abs(up - big_r), np.abs(lo - big_r))
    assert np.all(on <= 1e-9 * big_r)
    assert np.all(np.abs(p[:, 2]) <= t + 1e-12)
    assert np.all(np.hypot(p[:, 0], p[:, 1]) <= 1 + 1e-9)


def test_cone_disk_shapes():
    d = generate("cone_disk", 100, 0, surface="disk", height=0.0)
    assert np.all(d[:, 2] == 0) and np.all(np.hypot(d[:, 0], d[:, 1]) <= 1 + 1e-15)
    c = generate("cone_disk", 100, 0, surface="circle", height=2.0)
    assert np.allclose(np.hypot(c[:-1, 0], c[:-1, 1]), 1.0) and np.all(c[:-1, 2] == 0)
    assert np.array_equal(c[-1], [0, 0, 2.0])
    k = generate("cone_disk", 100, 0, surface="cone", height=2.0)
    r = np.hypot(k[:, 0], k[:, 1])
    assert np.allclose(k[:, 2], (1 - r) * 2.0, atol=1e-12)


def test_simplex_diamond_inside():
    s = generate("simplex_diamond", 200, 1, shape="simplex", corners=True)
    assert np.array_equal(s[:4], rbox.SIMPLEX)
    assert np.all(s >= -1e-15) and np.all(s.sum(axis=1) <= 1 + 1e-12)
    d = generate("simplex_diamond", 200, 1, shape="diamond", corners=False)
    assert np.all(np.abs(d).sum(axis=1) <= 1 + 1e-12)


@pytest.mark.parametrize("k", [3, 7, 64])
def test_prism_has_k_gon_cross_sections(k):
    p = generate("prism", 5 * k, 2, k=k, radius=2.0, height=3.0)
    layers = p.reshape(-1, k, 3)
    assert layers.shape[0] == 5
    for layer in layers:
        assert np.all(layer[:, 2] == layer[0, 2])  # exactly planar layer
        assert np.allclose(np.hypot(layer[:, 0], layer[:, 1]), 2.0)
        sides = np.linalg.norm(layer - np.roll(layer, 1, axis=0), axis=1)
        assert np.allclose(sides, 2 * 2.0 * np.sin(np.pi / k))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lattice_integral_before_rotation(seed):
    p = generate("lattice", 64, seed, spacing=3)
    rot = rbox.lattice_rotation(seed)
    back = p @ rot  # R^T applied on the right undoes p = g @ R.T
    assert np.allclose(back, np.rint(back), atol=1e-12 * np.abs(back).max())
    assert np.allclose(np.rint(back) % 3, 0)
    assert np.allclose(rot @ rot.T, np.eye(3), atol=1e-15)
    assert not np.allclose(p, np.rint(p))  # the rotation really moves it off the axes


# --- ulp grids -----------------------------------------------------------------------------

@pytest.mark.parametrize("base", list(kettner.KETTNER_BASES))
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_ulp_collinear_grid_steps_are_ulps(base, precision):
    pts, u, g = kettner.collinear_grid(104, base, precision)
    p0 = np.array(kettner.KETTNER_BASES[base][0])
    assert u == np.spacing(np.float32(p0[0]) if precision == "float32" else p0[0])
    grid = pts[: g * g]
    i = (grid[:, 0] - p0[0]) / u
    j = (grid[:, 1] - p0[1]) / u
    assert np.array_equal(i, np.rint(i)) and np.array_equal(j, np.rint(j))
    assert set(np.rint(i).astype(int)) == set(range(g))
    # every grid point lies within g·u·√2 of the line through q and r (near-collinear)
    q, r = (np.array(v) for v in kettner.KETTNER_BASES[base][1:])
    dirv = (r - q) / np.linalg.norm(r - q)
    rel = grid[:, :2] - q
    dist = np.abs(rel[:, 0] * dirv[1] - rel[:, 1] * dirv[0])
    assert dist.max() <= 2 * g * u + 1e-13


def test_ulp_coplanar_grid_near_plane():
    pts, abc, u, g = kettner.coplanar_grid(104, 3, "float64")
    grid = pts[: g * g]
    nrm = np.cross(abc[1] - abc[0], abc[2] - abc[0])
    nrm /= np.linalg.norm(nrm)
    dist = (grid - abc[0]) @ nrm
    assert np.abs(dist).max() <= 64 * DBL_EPSILON * 20
    dx = (grid[:, 0] - grid[0, 0]) / u
    assert np.array_equal(dx, np.rint(dx))
    apex_side = (pts[-1] - abc[0]) @ nrm
    assert abs(apex_side) > 1.0


# --- polytopes -----------------------------------------------------------------------------

def test_box_grid_on_surface_with_edge_points():
    p = generate("box_grid", 150, 0, size_x=1.0, size_y=2.0, size_z=0.5)
    s = np.abs(p) / [1.0, 2.0, 0.5]
    assert np.allclose(s.max(axis=1), 1.0)
    on_faces = (np.isclose(s, 1.0)).sum(axis=1)
    assert (on_faces >= 2).sum() > 8  # points on edges, not just corners
    assert len(np.unique(p, axis=0)) == len(p)


@pytest.mark.parametrize("poly", list(POLYTOPES))
def test_polytope_edges_points_on_faces(poly):
    pts, verts, faces = polytopes.polytope_features(100, 1, polytope=poly, edge_fraction=0.5,
                                                    corners=True, size=2.0)
    planes = []
    for f in faces:
        a, b, c = verts[f[:3]]
        nrm = np.cross(b - a, c - a)
        nrm /= np.linalg.norm(nrm)
        planes.append((nrm, nrm @ a))
    dist = np.array([[abs(n @ x - d) for n, d in planes] for x in pts])
    assert np.all(dist.min(axis=1) <= 1e-12)
    on_two = (dist <= 1e-12).sum(axis=1) >= 2
    assert on_two.sum() >= 40  # edge points sit on two faces


@pytest.mark.parametrize("level", [0, 1, 3])
def test_icosphere(level):
    p = generate("icosphere", 12, 0, level=level, radius=2.5)
    assert p.shape == (10 * 4**level + 2, 3)
    assert np.allclose(np.linalg.norm(p, axis=1), 2.5, rtol=4 * DBL_EPSILON)
    assert len(np.unique(np.round(p, 12), axis=0)) == len(p)


@pytest.mark.parametrize("k", [0, 3])
def test_duplicates_within_k_ulps(k):
    pts, m = polytopes.duplicates_shape(90, 0, copies=2, jitter_ulps=k, size=1.0)
    base = pts[:m]
    for c in (1, 2):
        copy = pts[c * m:(c + 1) * m]
        steps = np.abs(copy - base) / np.spacing(np.abs(base))
        assert np.all(steps <= k + 1e-9)
        if k == 0:
            assert np.array_equal(copy, base)
        else:
            assert steps.max() >= 1


def test_torus_tube_radius():
    p = generate("torus", 200, 0, major=3.0, ratio=0.2, tube_segments=10)
    rho = np.hypot(p[:, 0], p[:, 1])
    assert np.allclose(np.hypot(rho - 3.0, p[:, 2]), 0.6)


def test_sphere_radius():
    p = generate("sphere", 500, 0, radius=7.0)
    assert np.allclose(np.linalg.norm(p, axis=1), 7.0, rtol=4 * DBL_EPSILON, atol=0)


# --- cylinders -----------------------------------------------------------------------------

def test_cylinder_rings_and_ratio():
    p = generate("cylinder", 64, 0, segments=8, radius=1.0, height=4.0, caps=True, tilt=0.0,
                 offset=0.0, radius_ratio=0.0)
    assert p.shape == (8 * 8 + 2, 3)
    body = p[:-2]
    assert np.allclose(np.hypot(body[:, 0], body[:, 1]), 1.0)
    assert len(np.unique(body[:, 2])) == 8
    far = generate("cylinder", 64, 0, segments=8, offset=1e6, radius_ratio=1e-6, tilt=0.3)
    assert cylinders.cylinder_radius(1.0, 1e6, 1e-6) == pytest.approx(1.0)
    centre = far.mean(axis=0)
    assert np.linalg.norm(centre) == pytest.approx(1e6, rel=1e-9)
    # radius about the tilted axis: the ring points are 1.0 from their ring's centre
    ring = far[:8]
    assert np.allclose(np.linalg.norm(ring - ring.mean(axis=0), axis=1), 1.0, rtol=1e-8)


def test_capsule_points_on_swept_sphere():
    p = generate("capsule", 100, 0, segments=10, radius=0.5, height=2.0, tilt=0.0, offset=0.0)
    zc = np.clip(p[:, 2], -1.0, 1.0)
    d = np.linalg.norm(p - np.column_stack([np.zeros(len(p)), np.zeros(len(p)), zc]), axis=1)
    assert np.allclose(d, 0.5)
