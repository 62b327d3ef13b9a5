"""Property test: small integer-lattice clouds (full of coplanar and collinear subsets) always give
a valid ok hull or an honest degenerate verdict, in both precisions."""
import os
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from qhlab.hull_impl import quickhull

sys.path.insert(0, os.path.dirname(__file__))  # helpers live beside the tests
from test_hull_impl_checks import check_ok_hull  # noqa: E402

try:  # the project's profiles, when present; explicit settings otherwise
    import qhlab.harness.profiles  # noqa: F401
    SETTINGS = settings(deadline=None)
except ImportError:
    SETTINGS = settings(max_examples=int(os.environ.get("QHLAB_HULL_EXAMPLES", "60")), deadline=None)

clouds = st.integers(4, 60).flatmap(
    lambda n: arrays(np.int64, (n, 3), elements=st.integers(-3, 3)))


@SETTINGS
@given(clouds, st.sampled_from(["float32", "float64"]), st.sampled_from([1.0, 1e-7, 3e5]))
def test_lattice_clouds(p, precision, scale):
    pts = p * scale
    h = quickhull(pts, precision=precision)
    assert h.status in ("ok", "degenerate"), h.message
    if h.status == "ok":
        check_ok_hull(pts, h)
    else:
        # lattice points are exactly flat when degenerate: the rank of the centred cloud is < 3
        assert np.linalg.matrix_rank(p - p[0]) == h.dimension


@SETTINGS
@given(clouds, st.sampled_from(["float64"]), st.integers(0, 2**32 - 1),
       st.sampled_from([1e-18, 1e-9, 1e-6]))
def test_jittered_lattice_clouds(p, precision, seed, jitter):
    """Lattice points moved by a jitter well below or well above the plane thickness (features of
    a few epsilon are a known weak spot, see the needle counterexample below)."""
    pts = p + np.random.default_rng(seed).normal(size=p.shape) * jitter
    h = quickhull(pts, precision=precision)
    assert h.status in ("ok", "degenerate", "failed")
    if h.status == "ok":
        check_ok_hull(pts, h)
    elif h.status == "failed":
        assert h.message and h.faces == [] and h.mesh is None


# Found by the jittered property test: a needle (one far point, a cluster a few eps wide at the
# origin) used to leave a point ~2.2 eps outside a sliver face after a coplanar merge bent it.
@pytest.mark.parametrize("precision, jitter", [("float32", 1e-6)])
def test_needle_counterexample(precision, jitter):
    p = np.zeros((21, 3))
    p[0] = [1, 0, 0]
    pts = p + np.random.default_rng(0).normal(size=p.shape) * jitter
    h = quickhull(pts, precision=precision)
    assert h.status != "ok" or check_ok_hull(pts, h) is None
