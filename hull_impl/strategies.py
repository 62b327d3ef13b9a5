"""Names the hull accepts: epsilon strategies, precisions, planted bugs.

Each strategy maps to its plane-thickness formula (DESIGN.md §4). ε_m is FLT_EPSILON or
DBL_EPSILON by precision, M = max|coord|, S = max|x| + max|y| + max|z| over the input.
"""
from __future__ import annotations

STRATEGIES: dict[str, str] = {
    "talk": "3·S·ε_m — the talk's formula (also Jolt, Lloyd's QuickHull3D, three.js)",
    "qhull": "2·ε_m·(3·min(√3·M, S)·1.01 + M) — Qhull's DISTround ×2 (premerge centrum)",
    "extent": "3·ε_m·‖AABB diagonal‖ — translation invariant; too small far from the origin",
    "scaled": "1e-4·M (float32), 1e-7·M (float64) — akuukka quickhull / manifold3d",
    "absolute": "tolerance (default 1e-4, input units) — a fixed merge radius",
    "margin": "max(talk, tolerance) (tolerance default 1e-3, as Jolt) — the talk's physics advice",
    "exact": "0, exact orient3d predicates — merges only exactly coplanar faces",
}

PRECISIONS: tuple[str, ...] = ("float32", "float64")

#: Default ``tolerance`` (input units) per strategy that uses one.
DEFAULT_TOLERANCE: dict[str, float] = {"absolute": 1e-4, "margin": 1e-3}

#: Planted bugs for detection-power runs: name -> (id in hull_impl/include/qh/mutants.h, the talk's
#: line it violates and what it does). Off unless ``quickhull(..., mutant=NAME)``.
MUTANT_IDS: dict[str, int] = {
    "skip_merge": 1, "one_way_convexity": 2, "tiny_epsilon": 3, "no_centroid_shift": 4,
    "vertex_not_centroid": 5, "skip_repair": 6, "drop_orphans": 7, "first_visible_face": 8,
    "absolute_epsilon": 9, "visible_on_plane": 10, "horizon_overflow": 11, "merge_forever": 12,
    "skip_validate": 13,
}
MUTANTS: dict[str, str] = {
    "skip_merge": "'So in 3D we now merge faces across non-convex edges' -- never merges faces",
    "one_way_convexity": "'If both tests are true the edge is convex' -- tests only the other face's "
                         "centroid against this face's plane",
    "tiny_epsilon": "'we need an epsilon to define the fat planes' -- epsilon 1000x too small",
    "no_centroid_shift": "'We can improve precision by moving any vertex of the polygon into the "
                         "origin' -- Newell planes unshifted, in working precision",
    "vertex_not_centroid": "'The face center is simply the average of the face vertices' -- the "
                           "convexity test uses one vertex next to the edge instead",
    "skip_repair": "'When we merge faces we check for this error and fix it immediately!' -- no "
                   "topological repair of two-face vertices",
    "drop_orphans": "'We handle this by simply partitioning these orphaned vertices to the new "
                    "faces' -- orphans are dropped",
    "first_visible_face": "'assign each point to its closest face' -- orphans go to the first face "
                          "they are outside of, not the farthest",
    "absolute_epsilon": "'We like to define a relative tolerance which takes the size of the input "
                        "into account' -- epsilon is 1e-6 input units",
    "visible_on_plane": "'A point is in front of the plane if its distance is larger than epsilon' "
                        "-- visibility uses d >= 0",
    "horizon_overflow": "'Also account for temporary allocations (e.g. horizon faces)' -- on a "
                        "horizon longer than 24 edges writes far past the pool (SIGSEGV)",
    "merge_forever": "'repair defects one by one until we repaired all possible defects' -- after "
                     "a face merges 4 times in one iteration, loops forever (a hang)",
    "skip_validate": "a failed self-check must give status failed -- the final validate() verdict "
                     "is ignored",
}
