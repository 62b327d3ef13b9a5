"""Wilson intervals: known values and invariants."""
from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from qhlab.reports.stats import wilson_interval


def test_known_values():
    # Worked by hand from Wilson's formula, z = 1.96: 1/24 → [0.00739, 0.2024]; 0/10 → [0, z²/(n+z²)].
    lo, hi = wilson_interval(1, 24)
    assert lo == pytest.approx(0.00739, abs=5e-5) and hi == pytest.approx(0.2024, abs=5e-4)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=5e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 10_000).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))))
def test_interval_contains_the_rate(kn):
    k, n = kn
    lo, hi = wilson_interval(k, n)
    assert 0.0 <= lo <= hi <= 1.0
    if n:
        assert lo - 1e-12 <= k / n <= hi + 1e-12


def test_bad_counts():
    with pytest.raises(ValueError):
        wilson_interval(5, 3)
    with pytest.raises(ValueError):
        wilson_interval(-1, 3)
