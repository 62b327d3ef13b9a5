"""degenerate_status and ``detects_degenerate``: a library that never says "degenerate" is held
to the output it returns, not to a status it never gives."""
from __future__ import annotations

import numpy as np
import pytest

from qhlab.oracles import check
from qhlab.oracles.degenerate import check_degenerate_status
from qhlab.oracles.reference import exact_hull

try:
    from .test_oracles_cases import cube
except ImportError:
    from test_oracles_cases import cube

FLAT = np.column_stack([np.random.default_rng(3).uniform(-1, 1, (40, 2)), np.zeros(40)])


def flat_mesh(points: np.ndarray) -> list[np.ndarray]:
    """What manifold3d returns for coplanar points: a closed zero-volume mesh (its faces)."""
    pytest.importorskip("manifold3d")
    from qhlab.harness.adapters import get_adapter

    r = get_adapter("manifold3d").build(points)
    assert r.status == "ok" and r.faces
    return list(r.faces)


def degenerate_findings(found):
    return [f for f in found if f.oracle == "degenerate_status"]


def test_ok_on_flat_input_is_an_error_only_for_a_library_that_classifies():
    mesh = flat_mesh(FLAT)
    claims = check(FLAT, mesh, epsilon=None, convexity="weak")
    silent = check(FLAT, mesh, epsilon=None, convexity="weak", detects_degenerate=False)
    (f,) = degenerate_findings(claims)
    assert f.severity == "error" and f.kind == "ok_on_flat"
    assert silent == []  # the zero-volume mesh is a correct answer for coplanar input
    # the flat mesh itself is still judged: with a far corner left out, that corner is outside
    # (beside the mesh in its own plane, where face planes see nothing: surface distance)
    far = int(np.argmax(FLAT[:, 0]))
    others = np.delete(np.arange(len(FLAT)), far)
    cut = [others[t] for t in flat_mesh(FLAT[others])]
    assert {"lost_vertex", "containment"} <= {x.oracle for x in check(
        FLAT, cut, epsilon=None, convexity="weak", detects_degenerate=False)}


def test_an_empty_result_of_a_non_classifying_library_is_judged_as_flat():
    # its "degenerate" is no claim of a dimension: judged as dimension 2 whatever the estimate
    assert degenerate_findings(check(FLAT, [], epsilon=None, status="degenerate", dimension=1))
    assert check(FLAT, [], epsilon=None, status="degenerate", dimension=1,
                 detects_degenerate=False) == []
    # an empty result for a solid is wrong either way (and a dimension-3 estimate is no error
    # of the checker's own, as it is for a library claiming "degenerate, dimension 3")
    solid = cube(10)
    (f,) = check(solid, [], epsilon=None, status="degenerate", dimension=3, detects_degenerate=False)
    assert f.oracle == "degenerate_status" and f.kind == "degenerate_on_solid" and f.measure > 1e10
    with pytest.raises(ValueError, match="dimension 0, 1 or 2"):
        check(solid, [], epsilon=None, status="degenerate", dimension=3)


def test_the_oracle_function_takes_the_flag_too():
    ex = exact_hull(FLAT)
    eps = 1e-12
    assert check_degenerate_status(FLAT, "ok", 3, eps, 2.0, ex)
    assert check_degenerate_status(FLAT, "ok", 3, eps, 2.0, ex, detects_degenerate=False) == []


def test_quality_on_flat_input_measures_beside_the_flat_output():
    from qhlab.oracles import quality

    far = int(np.argmax(FLAT[:, 0]))
    others = np.delete(np.arange(len(FLAT)), far)
    cut = [others[t] for t in flat_mesh(FLAT[others])]
    whole, part = quality(FLAT, flat_mesh(FLAT), None), quality(FLAT, cut, None)
    assert whole["containment_eps"] <= 2.0 and whole["lost"] == 0
    (f,) = check(FLAT, cut, epsilon=None, oracles=["containment"])
    assert part["lost"] == 1 and part["containment_eps"] == pytest.approx(f.measure)


def test_a_line_claim_is_judged_by_the_diameter_line_as_well():
    """A 1255-point cone_disk 1.0 across, 1.9e6 off the origin, whose float32 eps is 1.04
    (campaign seed 8, case 18915): every point lies within 1.89 eps of the line through its two
    farthest points, but 5.56 eps from the principal line of the exact hull's vertices, which
    refuted the hull's "collinear" verdict."""
    from qhlab.generators.cases import draw_case
    from qhlab.oracles.degenerate import diametral_pair, thickness

    p = draw_case(8, 18915).points
    x = exact_hull(p)
    eps = 1.042816162109375
    v = p[np.asarray(x.vertex_ids)]
    c = v.mean(axis=0)
    u = np.linalg.svd(v - c)[2][0]
    principal = np.linalg.norm((v - c) - np.outer((v - c) @ u, u), axis=1).max()
    assert principal > 5 * eps  # the old measure refuted the claim
    assert thickness(p, x, 1) < 2 * eps
    assert not check_degenerate_status(p, "degenerate", 1, eps, 2.0, x)
    i, j = diametral_pair(v)
    d = np.linalg.norm(v[:, None] - v[None], axis=2)
    assert np.linalg.norm(v[i] - v[j]) >= 0.99 * d.max()
    # a solid box 10 eps wide is still no line, nor a point
    box = np.random.default_rng(3).uniform(0, 10 * eps, (40, 3)) + p[0]
    xb = exact_hull(box)
    for dim in (0, 1):
        found = check_degenerate_status(box, "degenerate", dim, eps, 2.0, xb)
        assert [f.kind for f in found] == ["degenerate_on_solid"]


@pytest.mark.parametrize("seed,index,dim,eps", [(1, 6826, 2, 0.010160754434764385),
                                                (8, 6340, 1, 0.03150063008069992)])
def test_flat_claims_are_judged_by_a_refined_witness(seed, index, dim, eps):
    """A 123-point triangle fan and a 90-point coplanar cloud (campaign seeds 1 and 8,
    talk/float32) that our hull calls coplanar and collinear: they lie within 1.32 eps of a plane
    and 0.94 eps of a line, but the oracle's candidate directions (the axis of least spread, the
    facet normals best aligned with it) and lines measured 4.7 eps and 2.09 eps. The witness is
    now refined by a local search, so the claim stands; and an octahedron 10 eps in radius added
    about the centroid still refutes it."""
    from qhlab.generators.cases import draw_case
    from qhlab.oracles.degenerate import thickness

    p = draw_case(seed, index).points
    x = exact_hull(p)
    assert thickness(p, x, dim) < 1.5 * eps
    assert not check_degenerate_status(p, "degenerate", dim, eps, 2.0, x)
    c = p.mean(axis=0)
    q = np.vstack([p, c + 10 * eps * np.vstack([np.eye(3), -np.eye(3)])])
    found = check_degenerate_status(q, "degenerate", dim, eps, 2.0, exact_hull(q))
    assert [f.kind for f in found] == ["degenerate_on_solid"]
    assert found[0].measure > 4
