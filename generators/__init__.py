"""qhlab.generators: degenerate point-cloud families, transforms and the seed-addressed case drawer.

``generate(name, n, seed, **params)`` makes the points of one family; ``draw_case(seed, index)``
picks a family, its parameters and transforms as a pure function of (seed, index);
``make_points`` rebuilds a recorded case byte for byte.
"""
from . import families  # noqa: F401  (registers every family)
from .cases import Case, draw_case, draw_cases, make_points
from .registry import (REGISTRY, Family, Param, describe_families, generate, get_family,
                       list_families, register)
from .transforms import TRANSFORMS, apply_transforms
from .units import talk_epsilon

__all__ = ["REGISTRY", "TRANSFORMS", "Case", "Family", "Param", "apply_transforms",
           "describe_families", "draw_case", "draw_cases", "generate", "get_family",
           "list_families", "make_points", "register", "talk_epsilon"]
