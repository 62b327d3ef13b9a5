"""Hypothesis profiles for the whole test suite — registered here and nowhere else.

- ``dev`` (default): a quick local run, 50 examples, database on (failures are remembered).
- ``ci``: fast and reproducible — 25 examples, derandomized, no example database, no deadline.
- ``nightly``: 2000 examples, database on, no deadline.

Hypothesis itself auto-loads a built-in profile named ``ci`` when the ``CI`` variable is set;
``load()`` re-registers ours under the same names and loads one explicitly, so the suite behaves
the same with or without ``CI``. ``tests/conftest.py`` calls ``load()`` with
``QHLAB_HYPOTHESIS_PROFILE`` (default ``dev``).
"""
from __future__ import annotations

import os

PROFILES = ("dev", "ci", "nightly")


def register() -> None:
    """Register ``dev``, ``ci`` and ``nightly`` (idempotent)."""
    from hypothesis import HealthCheck, settings
    from hypothesis.database import DirectoryBasedExampleDatabase

    slow = [HealthCheck.too_slow, HealthCheck.data_too_large]
    settings.register_profile("dev", max_examples=50, deadline=None, suppress_health_check=slow)
    settings.register_profile("ci", max_examples=25, derandomize=True, database=None,
                              deadline=None, print_blob=True, suppress_health_check=slow)
    settings.register_profile("nightly", max_examples=2000, deadline=None,
                              database=DirectoryBasedExampleDatabase(".hypothesis/examples"),
                              suppress_health_check=slow)


def load(name: str | None = None) -> str:
    """Register and load profile ``name`` (default: env ``QHLAB_HYPOTHESIS_PROFILE`` or ``dev``).

    ValueError naming the choices if the name is unknown; returns the loaded name.
    """
    from hypothesis import settings

    name = name or os.environ.get("QHLAB_HYPOTHESIS_PROFILE") or "dev"
    if name not in PROFILES:
        raise ValueError(f"QHLAB_HYPOTHESIS_PROFILE={name!r}: expected one of {', '.join(PROFILES)}")
    register()
    settings.load_profile(name)
    return name
