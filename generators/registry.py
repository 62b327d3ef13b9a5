"""The family registry: every point-cloud family by name, with its knobs and what it breaks.

Invariants
- ``generate(name, n, seed, **params)`` is a pure function: the same arguments give the same bytes
  on any machine (numpy's PCG64 through ``default_rng(seed)``; no global state).
- The result is a C-contiguous, finite ``(N, 3) float64`` array; N ≥ 1. Most families return
  exactly ``n`` points; structured ones (prisms, icospheres, grids) derive N from ``n`` and their
  parameters as their docstrings say.
- Bad input raises ``ValueError`` naming the unknown family, the bad parameter, or the bad ``n`` /
  ``seed``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

PARAM_KINDS: tuple[str, ...] = ("float", "int", "bool", "choice", "log")
MAX_N: int = 5_000_000  # a hard cap so a typo cannot ask for a terabyte


@dataclass(frozen=True)
class Param:
    """One knob of a family.

    kind ``float``/``int``: uniform in [lo, hi]; ``log``: positive float, drawn log-uniformly in
    [lo, hi]; ``bool``: lo/hi unused; ``choice``: one of ``choices`` (lo/hi unused). ``default`` is
    also the *simplest* value, the one hypothesis shrinks toward.
    """

    lo: float | int | None
    hi: float | int | None
    kind: str
    default: Any
    doc: str
    choices: tuple = ()

    def __post_init__(self) -> None:
        if self.kind not in PARAM_KINDS:
            raise ValueError(f"Param kind must be one of {PARAM_KINDS}, got {self.kind!r}")
        if self.kind == "choice" and self.default not in self.choices:
            raise ValueError(f"Param default {self.default!r} is not among choices {self.choices}")
        if self.kind == "log" and not (self.lo is not None and self.lo > 0):
            raise ValueError("a log Param needs lo > 0")

    def validate(self, name: str, value: Any) -> Any:
        """Return ``value`` normalised to a plain Python type, or raise ValueError naming ``name``."""
        k = self.kind
        if k == "bool":
            if isinstance(value, (bool, np.bool_)):
                return bool(value)
            raise ValueError(f"parameter {name!r} must be a bool, got {value!r}")
        if k == "choice":
            if value in self.choices:
                return value
            raise ValueError(f"parameter {name!r} must be one of {list(self.choices)}, got {value!r}")
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"parameter {name!r} must be a number, got {value!r}")
        if k == "int":
            if float(value) != math.floor(float(value)) or not math.isfinite(float(value)):
                raise ValueError(f"parameter {name!r} must be an integer, got {value!r}")
            v: Any = int(value)
        else:
            v = float(value)
            if not math.isfinite(v):
                raise ValueError(f"parameter {name!r} must be finite, got {value!r}")
        if (self.lo is not None and v < self.lo) or (self.hi is not None and v > self.hi):
            raise ValueError(f"parameter {name!r} = {value!r} is outside [{self.lo}, {self.hi}]")
        return v

    def to_dict(self) -> dict:
        d = {"lo": self.lo, "hi": self.hi, "kind": self.kind, "default": self.default, "doc": self.doc}
        if self.choices:
            d["choices"] = list(self.choices)
        return d


@dataclass(frozen=True)
class Family:
    """A registered family: ``fn(n, seed, **params) -> (N,3) float64``.

    ``n_range`` is the (lo, hi) range of ``n`` the case drawer uses (modest, so a campaign runs
    hundreds of cases a second); ``generate`` accepts any ``n`` in [n_range[0], MAX_N].
    ``degeneracy`` says in a few words which structure the family makes on purpose.
    """

    name: str
    fn: Callable[..., np.ndarray]
    description: str
    params: dict[str, Param]
    degeneracy: str
    n_range: tuple[int, int]
    theme: str = ""
    random: bool = True  # False when the output does not depend on the seed
    uses_n: bool = True  # False when N is fixed by the parameters alone

    def defaults(self) -> dict[str, Any]:
        return {k: p.default for k, p in self.params.items()}

    def to_dict(self) -> dict:
        return {
            "name": self.name, "description": self.description, "degeneracy": self.degeneracy,
            "n_range": list(self.n_range), "theme": self.theme, "random": self.random,
            "uses_n": self.uses_n, "params": {k: p.to_dict() for k, p in self.params.items()},
        }


REGISTRY: dict[str, Family] = {}


def register(
    name: str,
    *,
    description: str,
    degeneracy: str,
    params: dict[str, Param] | None = None,
    n_range: tuple[int, int] = (4, 500),
    theme: str = "",
    random: bool = True,
    uses_n: bool = True,
) -> Callable[[Callable[..., np.ndarray]], Callable[..., np.ndarray]]:
    """Decorator adding ``fn`` to REGISTRY under ``name``; returns ``fn`` unchanged."""

    def deco(fn: Callable[..., np.ndarray]) -> Callable[..., np.ndarray]:
        if name in REGISTRY:
            raise ValueError(f"family {name!r} is registered twice")
        lo, hi = n_range
        if not (1 <= lo <= hi):
            raise ValueError(f"family {name!r}: bad n_range {n_range}")
        REGISTRY[name] = Family(name, fn, description, dict(params or {}), degeneracy,
                                (int(lo), int(hi)), theme, random, uses_n)
        return fn

    return deco


def _ensure_loaded() -> None:
    from . import families  # noqa: F401  (importing registers every family)


def get_family(name: str) -> Family:
    _ensure_loaded()
    if name not in REGISTRY:
        raise ValueError(f"unknown generator family {name!r}; known: {', '.join(sorted(REGISTRY))}")
    return REGISTRY[name]


def list_families() -> list[Family]:
    """All families in registration order (controls first, so they are the 'simplest')."""
    _ensure_loaded()
    return list(REGISTRY.values())


def validate_params(name: str, params: dict[str, Any]) -> dict[str, Any]:
    """Defaults filled in, every value checked; ValueError names the unknown or bad parameter."""
    fam = get_family(name)
    unknown = sorted(set(params) - set(fam.params))
    if unknown:
        raise ValueError(f"family {name!r} has no parameter {unknown[0]!r}; "
                         f"its parameters: {', '.join(fam.params) or '(none)'}")
    out = fam.defaults()
    for k, v in params.items():
        out[k] = fam.params[k].validate(k, v)
    return out


def validate_n_seed(name: str, n: Any, seed: Any) -> tuple[int, int]:
    fam = get_family(name)
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)):
        raise ValueError(f"n must be an integer, got {n!r}")
    if not (fam.n_range[0] <= int(n) <= MAX_N):
        raise ValueError(f"n = {n} is outside [{fam.n_range[0]}, {MAX_N}] for family {name!r}")
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or int(seed) < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return int(n), int(seed)


def generate(name: str, n: int, seed: int, **params: Any) -> np.ndarray:
    """Run family ``name``: validated, deterministic, C-contiguous finite (N,3) float64."""
    n, seed = validate_n_seed(name, n, seed)
    full = validate_params(name, params)
    pts = get_family(name).fn(n, seed, **full)
    pts = np.ascontiguousarray(pts, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 1:
        raise RuntimeError(f"family {name!r} returned shape {pts.shape}, not (N>=1, 3)")
    if not np.all(np.isfinite(pts)):
        raise RuntimeError(f"family {name!r} returned non-finite coordinates")
    return pts


def describe_families() -> list[dict]:
    """JSON-able description of every family (what ``qhlab list generators`` prints)."""
    return [f.to_dict() for f in list_families()]
