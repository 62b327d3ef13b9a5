"""Bent polygons and non-convex triangulations of fat hulls: planarity judged against the flattest
plane found (Newell or least squares), containment against the face's supporting plane (capped at
k·ε) and then against the surface itself. Both ways each."""
from __future__ import annotations

import numpy as np

from qhlab.oracles import check

# Cube [0, 1]^3: corners, faces CCW from outside.
CUBE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                 [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
CUBE_FACES = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
EPS = 1e-6


def errors(findings):
    return {f.oracle: f for f in findings if f.severity == "error"}


def bent_cube(bend: float, above: float) -> np.ndarray:
    """The cube with its top corners alternately ±bend in z, plus a point `above` over the
    middle of the top face (index 8)."""
    p = np.vstack([CUBE, [0.5, 0.5, 1.0 + above]])
    p[[4, 6], 2] += bend
    p[[5, 7], 2] -= bend
    return p


def judge(p):
    return errors(check(p, CUBE_FACES, epsilon=EPS, reference=False,
                        oracles=["containment", "planarity"]))


def test_point_within_2eps_of_a_bent_faces_supporting_plane_is_contained():
    # 2.5ε above the fitted (middle) plane, 1.6ε above the plane through the high corners
    got = judge(bent_cube(0.9 * EPS, 2.5 * EPS))
    assert got == {}


def test_point_beyond_2eps_of_the_supporting_plane_still_fires():
    got = judge(bent_cube(0.9 * EPS, 3.5 * EPS))
    assert set(got) == {"containment"}
    assert got["containment"].elements == [8]
    assert 2.0 < got["containment"].measure < 3.0  # 3.5ε − 0.9ε


def test_badly_bent_face_reports_planarity_and_hides_no_far_point():
    # bent 5ε: planarity errs. The supporting shift is capped at 2ε and the surface stage measures
    # from the fan triangles (diagonal 4-6 at +5ε), so a point 9ε over the middle is 4ε out
    got = judge(bent_cube(5 * EPS, 9 * EPS))
    assert set(got) == {"containment", "planarity"}
    assert got["containment"].elements == [8]
    assert abs(got["containment"].measure - 4.0) < 1e-3


# A needle quad [4, 3, 2, 0] (two pairs of points ~1e-11 apart, 0.5 apart from each other) from a
# float64 `talk` hull of coincident_pairs. Newell's normal on it is tilted by ~1e-7, which put its
# own corners ~9900ε off; the least-squares plane has them within the hull's ε.
NEEDLE = np.array([[1583.7722149546676, 2432.1886005551423, -264.9383377103617],
                   [1584.1532486782535, 2430.9374833182796, -265.11208496229034],
                   [1583.4606687831433, 2431.989982190264, -265.113366546352],
                   [1583.4606687831674, 2431.989982190268, -265.1133665463573],
                   [1583.7722149547178, 2432.1886005551532, -264.9383377103984]])
NEEDLE_FACES = [[1, 0, 2], [0, 1, 4], [1, 2, 3], [4, 3, 2, 0], [4, 1, 3]]
NEEDLE_EPS = 2.8520220956760973e-12


def test_needle_quad_is_flat_within_eps():
    got = check(NEEDLE, NEEDLE_FACES, epsilon=NEEDLE_EPS)
    assert errors(got) == {}
    assert not [f for f in got if f.oracle == "planarity"]


def test_needle_quad_with_a_corner_pushed_off_fires_planarity():
    p = NEEDLE.copy()
    # push corner 3 along the normal of triangle (2, 0, 4) by 20ε: no plane holds the quad then
    n = np.cross(p[0] - p[2], p[4] - p[2])
    n /= np.linalg.norm(n)
    p[3] += 20 * NEEDLE_EPS * n
    got = errors(check(p, NEEDLE_FACES, epsilon=NEEDLE_EPS, reference=False, oracles=["planarity"]))
    assert "planarity" in got and got["planarity"].elements == [3]
    assert got["planarity"].measure > 5


# --- triangulated fat hull: a sliver's extended plane must not flag points inside the surface ---

# Qhull's (Qt) hull of a minimized cube_surface case: five points of one cube face (x ≈ 65739.844,
# bent by ~1e-12) split into slivers, plus an apex. A sliver's plane, extended, put one of the
# hull's own points 24.5ε "outside"; by the surface it is inside.
QT_POINTS = np.array([[65739.8442062287, 38796.6108870852, 190136.49029406646],
                      [65739.8442062291, 38798.11324555985, 190137.84390877924],
                      [65739.84420622955, 38798.25418119353, 190137.74625911744],
                      [65737.8442062283, 38796.80514407215, 190137.7771693116],
                      [65739.84420622856, 38798.45936066042, 190137.07296633552],
                      [65739.84420622837, 38798.09627123361, 190136.5486679882]])
QT_FACES = [[4, 3, 2], [5, 0, 3], [5, 3, 4], [1, 2, 3], [1, 3, 0], [1, 4, 2], [1, 0, 5], [1, 5, 4]]
QT_EPS = 4.809515322712597e-10  # 2·DISTround, as the harness judges Qhull


def test_triangulated_hull_is_not_judged_by_extended_sliver_planes():
    got = errors(check(QT_POINTS, QT_FACES, epsilon=QT_EPS, convexity="weak",
                       oracles=["containment", "lost_vertex"]))
    assert got == {}


def test_point_outside_a_triangulated_surface_still_fires():
    p = np.vstack([QT_POINTS, QT_POINTS[[1, 4, 5]].mean(axis=0) + [6 * QT_EPS, 0, 0]])
    got = errors(check(p, QT_FACES, epsilon=QT_EPS, reference=False, oracles=["containment"]))
    assert set(got) == {"containment"} and got["containment"].elements == [6]
    assert 5 < got["containment"].measure < 7


def test_refinement_budget_refines_the_worst_and_keeps_the_rest(monkeypatch):
    from qhlab.oracles import surface
    from qhlab.oracles.inputs import as_polygons
    out6 = QT_POINTS[[1, 4, 5]].mean(axis=0) + [6 * QT_EPS, 0, 0]
    query = np.vstack([QT_POINTS.mean(axis=0), out6])  # deep inside; 6ε outside
    plane = np.array([30.0, 10.0]) * QT_EPS              # what a sliver plane might claim
    polys = as_polygons(QT_FACES)
    full = surface.refine_outside(QT_POINTS, polys, query, plane, 2 * QT_EPS)
    assert full[0] == 0.0 and 5.5 * QT_EPS < full[1] < 6.5 * QT_EPS
    monkeypatch.setattr(surface, "BUDGET", 1)  # room for one query: the worst
    part = surface.refine_outside(QT_POINTS, polys, query, plane, 2 * QT_EPS)
    assert part[0] == 0.0 and part[1] == plane[1]


# --- float64 resolution: ε a few ulps of the coordinates ---

# One face of a float64 `talk` hull of a cube_surface case (size 4273, ε ≈ 9 ulps of its
# coordinates): seven corners within 2.2e-15 relative of y = 4273.22. Its Newell plane has them
# 2.29ε off, LAPACK's least-squares normal (accurate to ~DBL_EPSILON per component) 5.5ε; the
# exact least-squares plane has them within 1.64ε, which the refinement finds.
CAP = np.array([[-4273.2232707799685, 4273.223270779965, 4273.223270779918],
                [-3034.9120814953185, 4273.223270779988, 4189.304568624733],
                [4102.339566395803, 4273.223270779999, 3554.341993592564],
                [3331.2943598377256, 4273.2232707799985, -3432.2992464011472],
                [2498.0557013165994, 4273.223270779984, -4191.727275498681],
                [-1435.9223043049983, 4273.223270779979, -4195.144614232701],
                [-4267.890111420941, 4273.223270779997, -3951.7544026940745]])
CAP_EPS = 8.53961555625116e-12


def cap_planarity(p):
    return [f for f in check(p, [list(range(7))], epsilon=CAP_EPS, reference=False,
                             oracles=["planarity"]) if f.oracle == "planarity"]


def test_cap_flat_within_2eps_by_its_exact_least_squares_plane():
    from qhlab.oracles.geometry import face_planes, refit_bent_faces
    from qhlab.oracles.inputs import from_lists

    polys = from_lists([list(range(7))])
    fp = refit_bent_faces(CAP, polys, face_planes(CAP, polys), CAP_EPS)
    c = CAP.mean(axis=0)
    assert 1.6 * CAP_EPS < np.abs((CAP - c) @ fp.normal[0]).max() < 1.7 * CAP_EPS
    got = cap_planarity(CAP)
    assert [f.severity for f in got] == ["warning"]  # between ε and 2ε
    assert 1.6 < got[0].measure < 1.7


def test_cap_with_a_corner_raised_6eps_fires():
    p = CAP.copy()
    p[2, 1] += 6 * CAP_EPS  # 2.67 eps off the Chebyshev plane then
    got = cap_planarity(p)
    assert [f.severity for f in got] == ["error"] and got[0].elements == [0]


# A regular 12-gon with one corner raised 3ε: 2.25ε off its least-squares plane (which the other
# eleven hold near them), 1.40ε off its Chebyshev (minimax) plane, which tilts towards the raised
# corner. Any plane is a witness of flatness; the minimax one is the flatness itself.
def raised_12gon(up):
    t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    p = np.column_stack([np.cos(t), np.sin(t), np.zeros(12)])
    p[11, 2] = up * EPS
    return p


def planarity_of(p):
    return [f for f in check(p, [list(range(len(p)))], epsilon=EPS, reference=False,
                             oracles=["planarity"])]


def test_polygon_flat_by_its_chebyshev_plane_is_not_bent():
    from qhlab.oracles.planarity import minimax_bend

    p = raised_12gon(3.0)
    c = p.mean(axis=0)
    n = np.linalg.svd(p - c)[2][-1]
    assert np.abs((p - c) @ n).max() > 2.2 * EPS  # the least-squares plane says bent
    assert abs(minimax_bend(p, n) - 1.4 * EPS) < 0.01 * EPS
    got = planarity_of(p)
    assert [f.severity for f in got] == ["warning"] and abs(got[0].measure - 1.4) < 0.01


def test_polygon_bent_past_2eps_by_every_plane_fires():
    got = planarity_of(raised_12gon(6.0))  # 2.8 eps off the Chebyshev plane
    assert [f.severity for f in got] == ["error"] and 2.7 < got[0].measure < 2.9
