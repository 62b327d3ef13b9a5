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


HARNESS_ORACLES = ("crash", "hang", "error")
_UNSAFE = re.compile(r"[:/\\\s]")


@dataclass(frozen=True)
class Cell:
    """One hull configuration. Peers (anything but ``qhlab``) have strategy and precision ``-``."""

    impl: str = "qhlab"
    strategy: str = "talk"
    precision: str = "float32"
    tolerance: float | None = None
    # Extra adapter keyword arguments (``get_adapter(..., options=dict(cell.options))``), e.g.
    # ``{"mutant": "skip_merge"}``; stored as sorted (name, value) pairs so a cell stays hashable.
    # A dict is accepted and normalized. Values must be JSON scalars (they go into corpus files).
    options: tuple = ()

    def __post_init__(self) -> None:
        if not self.impl:
            raise ValueError("cell impl must be a non-empty name")
        opts = self.options
        if isinstance(opts, dict):
            opts = opts.items()
        try:
            opts = tuple(sorted((str(k), v) for k, v in (opts or ())))
        except (TypeError, ValueError):
            raise ValueError(f"cell options must be a dict of name -> value, got {self.options!r}") from None
        for k, v in opts:
            if not (v is None or isinstance(v, (str, int, float, bool))):
                raise ValueError(f"cell option {k!r}: expected a str/int/float/bool value, got {v!r}")
        object.__setattr__(self, "options", opts)
        if self.impl != "qhlab" and (self.strategy, self.precision) != ("-", "-"):
            object.__setattr__(self, "strategy", "-")
            object.__setattr__(self, "precision", "-")

    @property
    def label(self) -> str:
        """``impl``, or ``impl+name=value,...`` when the cell has options (e.g.
        ``qhlab+mutant=skip_merge``): what results.sqlite's ``impl`` column and signatures hold,
        so a mutated hull's rows and corpus folders never mix with the unmutated hull's."""
        if not self.options:
            return self.impl
        return self.impl + "+" + ",".join(f"{k}={v}" for k, v in self.options)

    @property
    def key(self) -> str:
        """Stable text key (``label|strategy|precision``) used in results.sqlite; a campaign's
        cells must have distinct keys."""
        return f"{self.label}|{self.strategy}|{self.precision}"

    def to_dict(self) -> dict:
        """JSON-able; ``options`` (a dict) only when the cell has some."""
        d = asdict(self)
        d.pop("options")
        if self.options:
            d["options"] = dict(self.options)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Cell":
        return cls(d.get("impl", "qhlab"), d.get("strategy", "talk") or "-",
                   d.get("precision", "float32") or "-", d.get("tolerance"),
                   d.get("options") or ())


def signature(oracle: str, cell: Cell, generator: str) -> str:
    """``oracle-impl-strategy-precision-generator`` with ``:``, ``/`` (and blanks) made ``_``;
    ``impl`` is the cell's ``label`` (the impl plus its options, if any)."""
    return _UNSAFE.sub("_", f"{oracle}-{cell.label}-{cell.strategy}-{cell.precision}-{generator}")
