"""Oracle ``epsilon``: the plane thickness a hull reports is the one its strategy promises.

Every geometric oracle judges a hull at the ε the hull itself reports, so a hull that claims a
far too large ε (a fixed merge radius applied to a tiny input, say) passes them all with a crude
hull, and one that claims a far too small ε is judged at the float64 floor. This oracle closes
that loop for hulls that name their strategy (our ``Hull``: ``strategy``, ``precision``,
``epsilon``): it recomputes the thickness from DESIGN §4's formulas on the input, independently
of the hull's code, and flags a reported ε outside ``[expected/FACTOR, expected·FACTOR]``.

Formulas (ε_m = FLT_EPSILON or DBL_EPSILON by precision, M = max|coord|, S = max|x| + max|y| +
max|z|): ``talk`` 3·S·ε_m; ``qhull`` 2·ε_m·(3·min(√3·M, S)·1.01 + M); ``extent``
3·ε_m·‖AABB diagonal‖; ``scaled`` 1e-4·M (float32) or 1e-7·M (float64); ``exact`` 0;
``margin`` at least ``talk`` (its tolerance is not on the hull, so only the lower bound is
checked); ``absolute`` is the caller's tolerance (nothing to check). Unknown strategies are not
judged. Tolerance: FACTOR = 2 — rescaling by powers of two is exact and rounding the input to
float32 moves M and S by about 1e-7 relative, so a correct hull sits at ratio 1 ± 1e-6; a factor
two still tells any formula error (a missing ×3, a wrong ε_m is ×2^29, a scale-blind ε is off by
the input's scale) from rounding. measure = max(ratio, 1/ratio).
"""
from __future__ import annotations

import numpy as np

from .findings import Finding

FACTOR = 2.0
_EPS_M = {"float32": float(np.finfo(np.float32).eps), "float64": float(np.finfo(np.float64).eps)}


def expected_epsilon(points: np.ndarray, strategy: str, precision: str) -> float | None:
    """DESIGN §4 thickness for ``strategy`` on ``points`` (input units); None when the formula
    needs the caller's tolerance (``absolute``, ``margin``) or the names are unknown."""
    em = _EPS_M.get(precision)
    if em is None or len(points) == 0:
        return None
    a = np.abs(points)
    m = float(a.max())
    s = float(a.max(axis=0).sum())
    if strategy == "talk":
        return 3.0 * s * em
    if strategy == "qhull":
        return 2.0 * em * (3.0 * min(np.sqrt(3.0) * m, s) * 1.01 + m)
    if strategy == "extent":
        return 3.0 * em * float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    if strategy == "scaled":
        return (1e-4 if precision == "float32" else 1e-7) * m
    if strategy == "exact":
        return 0.0
    return None


def check_epsilon(points: np.ndarray, epsilon: float, strategy: str | None,
                  precision: str | None) -> list[Finding]:
    """One error finding when the reported ``epsilon`` breaks ``strategy``'s formula."""
    if not isinstance(strategy, str) or not isinstance(precision, str) or epsilon is None:
        return []
    eps = float(epsilon)
    if strategy == "margin":
        want = expected_epsilon(points, "talk", precision)
        if want is not None and eps * FACTOR < want:
            return [Finding("epsilon", "error", f"margin ε = {eps:.3g} is below the talk ε "
                            f"{want:.3g} it must be at least", want / eps if eps > 0 else 1e300,
                            kind="margin_below_talk")]
        return []
    want = expected_epsilon(points, strategy, precision)
    if want is None:
        return []
    if want == 0.0:
        if eps != 0.0:
            return [Finding("epsilon", "error", f"{strategy} must report ε = 0, reported {eps:.3g}",
                            1e300, kind="exact_nonzero")]
        return []
    ratio = eps / want
    if not (1.0 / FACTOR <= ratio <= FACTOR):
        r = max(ratio, 1.0 / ratio) if ratio > 0 else 1e300
        return [Finding("epsilon", "error", f"{strategy}/{precision} ε = {eps:.3g} but the formula "
                        f"gives {want:.3g} on this input ({ratio:.3g}×)", min(r, 1e300), kind="formula_mismatch")]
    return []
