"""Units the generators measure their knobs in: machine epsilons, ulps and the talk's ε.

The lab's default plane thickness is the talk's formula (also Jolt's, Lloyd's QuickHull3D's and
three.js's): ``ε = 3 · (max|x| + max|y| + max|z|) · ε_m`` with ε_m = FLT_EPSILON or DBL_EPSILON.
Family knobs named ``*_eps`` are multiples of that ε computed on the family's *unperturbed* shape,
so "0.5 ε" means half the fat-plane thickness a float32 Quickhull would use on that shape.
"""
from __future__ import annotations

import numpy as np

FLT_EPSILON: float = float(np.finfo(np.float32).eps)  # 2**-23
DBL_EPSILON: float = float(np.finfo(np.float64).eps)  # 2**-52
PRECISIONS: tuple[str, ...] = ("float32", "float64")


def machine_epsilon(precision: str = "float32") -> float:
    """FLT_EPSILON for ``"float32"``, DBL_EPSILON for ``"float64"``; ValueError otherwise."""
    if precision == "float32":
        return FLT_EPSILON
    if precision == "float64":
        return DBL_EPSILON
    raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")


def talk_epsilon(points: np.ndarray, precision: str = "float32") -> float:
    """The talk's plane thickness ``3 · (max|x|+max|y|+max|z|) · ε_m`` for an (N,3) array.

    Returns 0.0 for an empty array (nothing to be thick about)."""
    eps_m = machine_epsilon(precision)
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    if p.shape[0] == 0:
        return 0.0
    if not np.all(np.isfinite(p)):
        raise ValueError("points contain NaN or inf")
    s = float(np.abs(p).max(axis=0).sum())
    return 3.0 * s * eps_m


def ulp(x: np.ndarray | float, precision: str = "float64") -> np.ndarray | float:
    """Distance from |x| to the next representable number of that precision (np.spacing)."""
    machine_epsilon(precision)  # validates the name
    dt = np.float32 if precision == "float32" else np.float64
    r = np.abs(np.spacing(np.abs(np.asarray(x, dtype=dt)))).astype(np.float64)
    return float(r) if np.ndim(r) == 0 else r
