"""Every family through a hull: scipy's Qhull always (as a sanity peer), and our own hull with the
oracles once those parts are importable."""
import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from qhlab.generators import generate, list_families
from qhlab.generators.cases import draw_cases

FAMILIES = [f.name for f in list_families()]
FLAT_BY_DEFAULT = {"cone_disk"}  # height 0: a flat disk, which Qhull rejects (QH6154)


@pytest.mark.parametrize("name", FAMILIES)
def test_family_defaults_build_a_qhull_hull(name):
    lo, hi = list_families()[FAMILIES.index(name)].n_range
    p = generate(name, min(hi, max(lo, 100)), 0)
    if name in FLAT_BY_DEFAULT:
        with pytest.raises(QhullError):
            ConvexHull(p)
        return
    h = ConvexHull(p)
    assert len(h.vertices) >= 4
    assert np.all(np.isin(h.vertices, np.arange(len(p))))


def test_drawn_cases_through_our_hull_and_oracles():
    try:
        from qhlab.hull_impl import quickhull
        from qhlab.oracles import check
    except ImportError as exc:  # the hull and oracle parts are built separately
        pytest.skip(f"hull or oracles not importable yet: {exc}")
    for case in draw_cases(5, 0, 60):
        h = quickhull(case.points)
        assert h.status in ("ok", "degenerate", "failed")
        if h.status == "ok":
            findings = check(case.points, h.faces, epsilon=h.epsilon, hull=h)
            assert isinstance(findings, list)
