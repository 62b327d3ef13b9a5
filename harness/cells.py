"""Cells and signatures.

A *cell* is one way of building a hull: (impl, strategy, precision[, tolerance]). A campaign runs
every case under every cell, so ``fuzz`` (one cell), ``compare`` (strategies × precisions) and
``leaderboard`` (many impls) are the same engine with different cell lists.

A *signature* names one kind of failure (CONTRACTS.md): oracle, impl, strategy, precision and
generator family; it is safe as a folder name.
"""
from __future__ import annotations

import re
from dataclasses import asdict, dataclass

import numpy as np

HARNESS_ORACLES = ("crash", "hang", "error")
_UNSAFE = re.compile(r"[:/\\\s]")


@dataclass(frozen=True)
class Cell:
    """One hull configuration. Peers (anything but ``qhlab``) have strategy and precision ``-``."""

    impl: str = "qhlab"
    strategy: str = "talk"
    precision: str = "float32"
    tolerance: float | None = None

    def __post_init__(self) -> None:
        if not self.impl:
            raise ValueError("cell impl must be a non-empty name")
        if self.impl != "qhlab" and (self.strategy, self.precision) != ("-", "-"):
            object.__setattr__(self, "strategy", "-")
            object.__setattr__(self, "precision", "-")

    @property
    def key(self) -> str:
        """Stable text key (``impl|strategy|precision``) used in results.sqlite; a campaign's cells
        must have distinct keys."""
        return f"{self.impl}|{self.strategy}|{self.precision}"

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "Cell":
        return cls(d.get("impl", "qhlab"), d.get("strategy", "talk") or "-",
                   d.get("precision", "float32") or "-", d.get("tolerance"))


def signature(oracle: str, cell: Cell, generator: str) -> str:
    """``oracle-impl-strategy-precision-generator`` with ``:``, ``/`` (and blanks) made ``_``."""
    return _UNSAFE.sub("_", f"{oracle}-{cell.impl}-{cell.strategy}-{cell.precision}-{generator}")


def talk_epsilon(points: np.ndarray, precision: str = "float64") -> float:
    """The talk's plane thickness 3·S·ε_m, S = Σ_axis max|coord| (DESIGN §4).

    Used to judge peers, which have no thickness of their own (float64, CONTRACTS.md).
    """
    eps_m = np.finfo(np.float32 if precision == "float32" else np.float64).eps
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(p) == 0:
        return 0.0
    return float(3.0 * np.abs(p).max(axis=0).sum() * eps_m)
