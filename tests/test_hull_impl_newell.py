"""Face planes in double (hull_impl/include/qh/newell.h): the least-squares refit of a bent
polygon, which the per-iteration shape check and the final check measure faces by.

The refit took the smallest eigenvector of the scatter matrix sum r r^T, which squares the
condition of the corner matrix: on needles and long slivers (ulp-near clusters, a cylinder's
side) its plane tilted by many eps in float64, where eps is a few ulps of the coordinates, and
flat faces failed the build as "a face vertex lies N eps off its face plane". It is now the
smallest right singular vector of the corner matrix (one-sided Jacobi), as the planarity oracle
computes it with np.linalg.svd. Each repro below failed before (fuzz seed 7, talk/float64)."""
from pathlib import Path

import numpy as np
import pytest

from qhlab.hull_impl import quickhull
from qhlab.oracles import check

REPROS = Path(__file__).resolve().parent / "fixtures" / "hull_repros"


def oracle_errors(p: np.ndarray, h) -> list[str]:
    return [f"{f.oracle}: {f.message}" for f in check(p, epsilon=h.epsilon, hull=h)
            if f.severity == "error"]


@pytest.mark.parametrize("generator,n", [("ulp_near_coplanar", 10), ("duplicates", 35),
                                         ("ulp_near_collinear", 260), ("cylinder", 798)])
def test_float64_needle_faces_are_measured_flat(generator, n):
    p = np.load(REPROS / f"talk-float64-needle-plane-fit-{generator}.npy")
    assert p.shape == (n, 3)
    h = quickhull(p, epsilon="talk", precision="float64")
    assert h.status == "ok", h.message
    assert not oracle_errors(p, h)


def test_float64_wide_polygon_working_plane():
    """Working planes in float64 are summed in long double: a double Newell sum over a big
    polygon tilted its plane by eps at the rim, so a sliver on three of its own corners tested
    concave and the forced merge bent the face (lattice, 64 points: 9.6e4 eps)."""
    p = np.load(REPROS / "talk-float64-wide-polygon-plane-lattice.npy")
    assert p.shape == (64, 3)
    h = quickhull(p, epsilon="talk", precision="float64")
    assert h.status == "ok", h.message
    assert not oracle_errors(p, h)


@pytest.mark.parametrize("name,n", [("needle-plane-fit-lattice", 729),
                                    ("wide-polygon-plane-cone_disk", 1388)])
def test_float64_builds_that_failed_on_plane_rounding_end_ok(name, n):
    """A lattice (a concave merge the old fit measured 3.3e4 eps bent) and a cone_disk (a
    406-corner base whose double plane had its own corners 4 eps below it) failed. Both are ok
    and clean now; the cone_disk kept 200 coplanar edges around its base until centroids were
    summed as offsets from a corner (test below)."""
    p = np.load(REPROS / f"talk-float64-{name}.npy")
    assert p.shape == (n, 3)
    h = quickhull(p, epsilon="talk", precision="float64")
    assert h.status == "ok", h.message
    assert not oracle_errors(p, h)


def far_disc_cone(seed: int, m: int, offset: float) -> np.ndarray:
    """m points on a circle and m inside it, all in the plane x = 0, and an apex: a cone whose
    base has m corners, rounded to float32 and moved `offset` off the origin in float64 (each
    coordinate then has all 53 bits)."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, m))
    rim = 700.0 * np.c_[np.zeros(m), np.cos(t), np.sin(t)]
    inner = np.c_[np.zeros(m), rng.uniform(-420.0, 420.0, (m, 2))]
    p = np.r_[rim, inner, [[900.0, 0.0, 0.0]]].astype(np.float32).astype(np.float64)
    return p + np.array([offset + 0.1234567891, -0.7 * offset - 0.0987654321, 0.3 * offset + 0.1357913579])


@pytest.mark.parametrize("seed,m,offset", [(1, 300, 1.3e6), (2, 500, 3e6)])
def test_float64_far_disc_is_one_face(seed, m, offset):
    """A centroid summed plainly over k coordinates of size M is off by ~sqrt(k) ulps of M,
    which in float64 is the talk's eps (3-9 ulps): merge_is_flat's mean of the base and a new
    rim triangle sat 1.4-1.6 eps off their exactly coplanar corners and refused the merge, so the
    base came out in ~80 pieces (coplanar edges) and the build took 10x as long. Summed as
    offsets from one corner (newell.h mean_about), the base is one face: m rim triangles + 1."""
    p = far_disc_cone(seed, m, offset)
    h = quickhull(p, epsilon="talk", precision="float64")
    assert h.status == "ok", h.message
    assert len(h.faces) == m + 1
    assert max(len(f) for f in h.faces) == m
    assert not oracle_errors(p, h)
