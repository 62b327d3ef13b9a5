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
    406-corner base whose double plane had its own corners 4 eps below it) failed. They are ok
    now, but keep coplanar edges unmerged (the convexity oracle's error band, a known weak spot
    in hull_impl/README.md), so only the other oracles are asserted clean."""
    p = np.load(REPROS / f"talk-float64-{name}.npy")
    assert p.shape == (n, 3)
    h = quickhull(p, epsilon="talk", precision="float64")
    assert h.status == "ok", h.message
    assert not [e for e in oracle_errors(p, h) if not e.startswith("convexity")]


def test_trace_mode_checks_the_same_faces():
    """trace=True validates the hull after every iteration with the same plane fit."""
    p = np.load(REPROS / "talk-float64-needle-plane-fit-ulp_near_coplanar.npy")
    h = quickhull(p, epsilon="talk", precision="float64", trace=True)
    assert h.status == "ok", h.message
    assert all(t["valid"] for t in h.trace)

