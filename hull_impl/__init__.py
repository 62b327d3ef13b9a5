"""Our own 3D Quickhull (C++17, ``qhlab.hull_impl._core``), the subject of the lab.

``quickhull(points)`` returns a :class:`~qhlab.hull_impl.hull.Hull`; see its docstring for the
contract of every field, the epsilon strategies and what each kind of bad input gives.
"""
from qhlab.hull_impl.hull import Hull, quickhull
from qhlab.hull_impl.strategies import MUTANTS, PRECISIONS, STRATEGIES

__all__ = ["Hull", "quickhull", "STRATEGIES", "PRECISIONS", "MUTANTS"]
