"""qhlab.generators: degenerate point-cloud families, transforms and the seed-addressed case drawer.

``generate(name, n, seed, **params)`` makes the points of one family; ``draw_case(seed, index)``
picks a family, its parameters and transforms as a pure function of (seed, index).
"""
from .registry import REGISTRY, Family, Param, generate, get_family, list_families, register
from .units import talk_epsilon
from . import families  # noqa: F401  (registers every family)

__all__ = ["REGISTRY", "Family", "Param", "generate", "get_family", "list_families", "register",
           "talk_epsilon"]
