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

#: Planted bugs for detection-power runs: name -> what it breaks (empty: none built in yet).
MUTANTS: dict[str, str] = {}
