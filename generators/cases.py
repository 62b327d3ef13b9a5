"""Seed-addressed cases: case ``index`` of campaign ``seed`` is the same on any machine.

``draw_case(seed, index)`` derives its RNG from ``numpy.random.SeedSequence([seed, index])``
alone, picks a family (uniformly among ``families``, default all), ``n`` log-uniformly in the
family's ``n_range``, each parameter from its range (a quarter of the time its default), a
``case_seed`` and a short list of transforms. ``make_points(...)`` rebuilds identical bytes from
the recorded fields — what corpus replay calls.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .registry import generate, get_family, list_families
from .transforms import Transform, apply_transforms, draw_param, random_transforms


@dataclass
class Case:
    """One generated input and the recipe that rebuilds it (JSON-able except ``points``)."""

    generator: str
    n: int
    params: dict[str, Any]
    transforms: list[Transform]
    case_seed: int
    points: np.ndarray = field(repr=False)

    def recipe(self) -> dict[str, Any]:
        """The JSON-able fields, as stored in a corpus ``.json``."""
        return {"generator": self.generator, "n": self.n, "params": dict(self.params),
                "transforms": [dict(t) for t in self.transforms], "case_seed": self.case_seed}


def make_points(generator: str, n: int, params: dict[str, Any], transforms: list[Transform],
                case_seed: int) -> np.ndarray:
    """generate(generator, n, case_seed, **params), then apply_transforms(..., case_seed)."""
    pts = generate(generator, n, case_seed, **params)
    return apply_transforms(pts, transforms, case_seed)


def _check_families(families: list[str] | None) -> list[str]:
    if families is None:
        return [f.name for f in list_families()]
    if isinstance(families, str) or not families:
        raise ValueError(f"families must be a non-empty list of family names, got {families!r}")
    for name in families:
        get_family(name)  # ValueError for an unknown name
    return list(families)


def draw_case(seed: int, index: int, families: list[str] | None = None,
              transforms: bool = True) -> Case:
    """Case ``index`` of campaign ``seed``: a pure function of its arguments."""
    return _draw(seed, index, families, transforms, None)


LARGE_N: tuple[int, int] = (2_000, 100_000)


def draw_large_case(seed: int, index: int, families: list[str] | None = None,
                    transforms: bool = True) -> Case:
    """Case ``index`` of campaign ``seed`` at scale: the family, parameters, case seed and
    transforms of ``draw_case(seed, index)``, with ``n`` log-uniform in ``LARGE_N`` instead of the
    family's modest ``n_range``. For nightly runs (``qhlab fuzz --case-source
    qhlab.generators.cases:draw_large_case``): what only large hulls do (10^4–10^5 hull
    vertices: the coplanar and containment passes at size, long merge chains on dense curved
    surfaces) is never drawn by ``draw_case``. A few hundred cases per minute become a few per
    second, most of it the exact reference hull."""
    return _draw(seed, index, families, transforms, LARGE_N)


def _draw(seed: int, index: int, families: list[str] | None, transforms: bool,
          n_range: tuple[int, int] | None) -> Case:
    for nm, v in (("seed", seed), ("index", index)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ValueError(f"{nm} must be a non-negative integer, got {v!r}")
    names = _check_families(families)
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(index)]))
    fam = get_family(names[int(rng.integers(0, len(names)))])
    lo, hi = n_range if n_range is not None else fam.n_range
    lo = max(lo, fam.n_range[0])
    n = int(min(hi, max(lo, round(np.exp(rng.uniform(np.log(lo), np.log(hi + 1)))))))
    params = {}
    for pn, p in fam.params.items():
        params[pn] = p.default if rng.random() < 0.25 else draw_param(p, rng)
    case_seed = int(rng.integers(0, 2**31 - 1))
    tr = random_transforms(rng) if transforms else []
    pts = make_points(fam.name, n, params, tr, case_seed)
    return Case(fam.name, n, params, tr, case_seed, pts)


def draw_cases(seed: int, start: int = 0, count: int = 1, families: list[str] | None = None,
               transforms: bool = True) -> list[Case]:
    """Cases start .. start+count-1 of campaign ``seed``."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 0:
        raise ValueError(f"count must be a non-negative integer, got {count!r}")
    return [draw_case(seed, start + i, families, transforms) for i in range(int(count))]
