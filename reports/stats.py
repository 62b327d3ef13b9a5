"""Confidence intervals for failure rates."""
from __future__ import annotations

import math


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval for k successes in n trials (95 % for z = 1.96).

    Invariants: 0 ≤ low ≤ k/n ≤ high ≤ 1; (0, 1) when n == 0. Wilson (1927), JASA 22:209–212:
    centre (k + z²/2)/(n + z²), half-width z·√(k(n−k)/n + z²/4)/(n + z²). Unlike the normal
    approximation it stays inside [0, 1] and is not zero-width at k = 0, which is what a rare-failure
    fuzzing rate needs.
    """
    if n < 0 or k < 0 or k > n:
        raise ValueError(f"wilson_interval needs 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return 0.0, 1.0
    z2 = z * z
    centre = (k + z2 / 2) / (n + z2)
    half = z * math.sqrt(k * (n - k) / n + z2 / 4) / (n + z2)
    return max(0.0, centre - half), min(1.0, centre + half)
