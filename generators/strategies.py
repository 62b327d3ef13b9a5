"""Hypothesis strategies: one per family, plus ``any_case()`` over all of them.

Each strategy draws, in this order, ``n`` (small integers first), the seed, then every parameter
as ``one_of(just(default), <range>)`` so that shrinking moves toward fewer points, seed 0 and
each parameter's default (its simplest value); ``log`` parameters are drawn as a decimal exponent
so a non-default value shrinks to a round power of ten. Examples are ``Case``
objects (``.points`` is the (N,3) float64 array; the rest replays it with ``make_points``).
"""
from __future__ import annotations

import math
from typing import Any

from hypothesis import strategies as st

from .cases import Case, make_points
from .registry import Family, Param, get_family, list_families
from .transforms import TRANSFORMS, Transform

#: ``n`` drawn by strategies is at most this (or the family's n_range hi if smaller): hull bugs
#: found by hypothesis should be small to read.
STRATEGY_MAX_N = 200


def param_strategy(p: Param) -> st.SearchStrategy[Any]:
    """Values of one Param, shrinking toward its default."""
    if p.kind == "bool":
        rng: st.SearchStrategy[Any] = st.booleans()
    elif p.kind == "choice":
        rng = st.sampled_from(p.choices)
    elif p.kind == "int":
        rng = st.integers(int(p.lo), int(p.hi))
    elif p.kind == "log":
        lo, hi = math.log10(p.lo), math.log10(p.hi)
        rng = st.floats(lo, hi, allow_nan=False).map(lambda e: float(min(max(10.0 ** e, p.lo), p.hi)))
    else:
        rng = st.floats(float(p.lo), float(p.hi), allow_nan=False, allow_infinity=False)
    return st.one_of(st.just(p.default), rng)


def transform_strategy() -> st.SearchStrategy[Transform]:
    """One recorded transform, every parameter and (where used) its seed explicit."""

    @st.composite
    def one(draw: st.DrawFn) -> Transform:
        name = draw(st.sampled_from(list(TRANSFORMS)))
        _, params, random = TRANSFORMS[name]
        spec: Transform = {"name": name}
        for pn, p in params.items():
            spec[pn] = draw(param_strategy(p))
        if random:
            spec["seed"] = draw(st.integers(0, 2**31 - 2))
        return spec

    return one()


def _family_strategy(fam: Family, transforms: bool, max_n: int) -> st.SearchStrategy[Case]:
    lo, hi = fam.n_range
    hi = max(lo, min(hi, max_n))

    @st.composite
    def case(draw: st.DrawFn) -> Case:
        n = draw(st.integers(lo, hi))
        seed = draw(st.integers(0, 2**31 - 2)) if fam.random else 0
        params = {pn: draw(param_strategy(p)) for pn, p in fam.params.items()}
        tr = draw(st.lists(transform_strategy(), max_size=3)) if transforms else []
        pts = make_points(fam.name, n, params, tr, seed)
        return Case(fam.name, n, params, tr, seed, pts)

    return case()


def strategy_for(name: str, *, transforms: bool = False,
                 max_n: int = STRATEGY_MAX_N) -> st.SearchStrategy[Case]:
    """Cases of family ``name`` (ValueError for an unknown name)."""
    return _family_strategy(get_family(name), transforms, max_n)


def points_for(name: str, *, transforms: bool = False,
               max_n: int = STRATEGY_MAX_N) -> st.SearchStrategy:
    """Just the (N,3) float64 arrays of ``strategy_for(name)``."""
    return strategy_for(name, transforms=transforms, max_n=max_n).map(lambda c: c.points)


def any_case(families: list[str] | None = None, *, transforms: bool = True,
             max_n: int = STRATEGY_MAX_N) -> st.SearchStrategy[Case]:
    """Cases over ``families`` (default all; shrinks toward the first, the controls)."""
    names = [f.name for f in list_families()] if families is None else list(families)
    for nm in names:
        get_family(nm)
    return st.sampled_from(names).flatmap(
        lambda nm: strategy_for(nm, transforms=transforms, max_n=max_n))
