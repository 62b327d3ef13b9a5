"""Composable transforms, each recorded as a JSON-able dict ``{"name": ..., **params}``.

``apply_transforms(points, transforms, seed)`` applies them in order. Transforms that need
randomness take it from their own ``"seed"`` entry when present (the case drawer always records
one), else from ``SeedSequence([seed, position])``; so a recorded list replays to the same bytes.
Every transform returns a new C-contiguous finite float64 (N,3) array (ValueError if a scale or
offset would overflow to inf).
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np
from scipy.spatial.transform import Rotation

from .registry import Param
from .units import talk_epsilon

Transform = dict[str, Any]


def _rng(spec: Transform, seed: int, position: int) -> np.random.Generator:
    s = spec.get("seed")
    ss = np.random.SeedSequence(int(s)) if s is not None else np.random.SeedSequence([seed, position])
    return np.random.default_rng(ss)


def rotate(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Uniformly random rotation about the origin (scipy Rotation.random)."""
    return points @ Rotation.random(random_state=rng).as_matrix().T


def offset(points: np.ndarray, rng: np.random.Generator, *, distance: float) -> np.ndarray:
    """Translate by ``distance`` in a seeded direction (far from the origin the float grid is
    coarse, so ε grows while the shape does not)."""
    d = rng.standard_normal(3)
    return points + distance * d / np.linalg.norm(d)


def scale(points: np.ndarray, rng: np.random.Generator, *, factor: float) -> np.ndarray:
    """Multiply every coordinate by ``factor`` (1e-20 … 1e20: underflow toward subnormals or
    near-overflow of products in the predicates)."""
    return points * factor


def float32(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Round every coordinate to the nearest float32 (a mesh exported as floats)."""
    if np.any(np.abs(points) > np.finfo(np.float32).max):
        raise ValueError("float32 rounding: coordinates exceed the float32 range")
    return points.astype(np.float32).astype(np.float64)


def jitter_ulps(points: np.ndarray, rng: np.random.Generator, *, k: int,
                precision: str = "float64") -> np.ndarray:
    """Move each coordinate by an integer in [-k, k] ulps of its own value at ``precision``
    (exact ulp steps except across a power of two, where the step is the smaller binade's)."""
    dt = np.float32 if precision == "float32" else np.float64
    steps = rng.integers(-k, k + 1, points.shape)
    sp = np.spacing(np.abs(points).astype(dt)).astype(np.float64)
    return points + steps * sp


def jitter_eps(points: np.ndarray, rng: np.random.Generator, *, multiple: float,
               precision: str = "float32") -> np.ndarray:
    """Move each coordinate by U[-m·ε, m·ε] with ε = talk_epsilon(points, precision) of the input
    to this transform."""
    eps = talk_epsilon(points, precision)
    return points + rng.uniform(-multiple * eps, multiple * eps, points.shape)


def duplicate(points: np.ndarray, rng: np.random.Generator, *, fraction: float) -> np.ndarray:
    """Append exact copies of a seeded ``fraction`` of the rows (at least one)."""
    k = max(1, int(round(fraction * len(points))))
    idx = rng.integers(0, len(points), k)
    return np.vstack([points, points[idx]])


def shuffle(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Permute the rows (insertion order matters to Quickhull's choices)."""
    return points[rng.permutation(len(points))]


# name -> (function, parameters, uses randomness)
TRANSFORMS: dict[str, tuple[Callable[..., np.ndarray], dict[str, Param], bool]] = {
    "rotate": (rotate, {}, True),
    "offset": (offset, {"distance": Param(1e3, 1e7, "log", 1e3, "distance from the origin")}, True),
    "scale": (scale, {"factor": Param(1e-20, 1e20, "log", 1.0, "scale factor")}, False),
    "float32": (float32, {}, False),
    "jitter_ulps": (jitter_ulps, {
        "k": Param(1, 64, "int", 1, "max ulps per coordinate"),
        "precision": Param(None, None, "choice", "float64", "ulps of which precision",
                           ("float64", "float32"))}, True),
    "jitter_eps": (jitter_eps, {
        "multiple": Param(1e-3, 10.0, "log", 0.5, "max jitter per coordinate, multiples of ε"),
        "precision": Param(None, None, "choice", "float32", "ε of which precision",
                           ("float32", "float64"))}, True),
    "duplicate": (duplicate, {"fraction": Param(0.01, 1.0, "float", 0.1, "share of rows copied")}, True),
    "shuffle": (shuffle, {}, True),
}


def validate_transform(spec: Any) -> Transform:
    """Check one recorded transform; ValueError names the bad transform or parameter."""
    if not isinstance(spec, dict) or "name" not in spec:
        raise ValueError(f"a transform must be a dict with a 'name', got {spec!r}")
    name = spec["name"]
    if name not in TRANSFORMS:
        raise ValueError(f"unknown transform {name!r}; known: {', '.join(TRANSFORMS)}")
    _, params, _ = TRANSFORMS[name]
    out: Transform = {"name": name}
    for k, v in spec.items():
        if k == "name":
            continue
        if k == "seed":
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"transform {name!r}: seed must be a non-negative integer, got {v!r}")
            out["seed"] = int(v)
            continue
        if k not in params:
            raise ValueError(f"transform {name!r} has no parameter {k!r}")
        out[k] = params[k].validate(f"{name}.{k}", v)
    for k, p in params.items():
        out.setdefault(k, p.default)
    return out


def apply_transforms(points: np.ndarray, transforms: list[Transform], seed: int = 0) -> np.ndarray:
    """Apply ``transforms`` in order; deterministic in (points, transforms, seed)."""
    p = np.ascontiguousarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    for position, spec in enumerate(transforms or []):
        spec = validate_transform(spec)
        fn, _, _ = TRANSFORMS[spec["name"]]
        kwargs = {k: v for k, v in spec.items() if k not in ("name", "seed")}
        with np.errstate(over="ignore"):
            p = np.ascontiguousarray(fn(p, _rng(spec, seed, position), **kwargs), dtype=np.float64)
        if not np.all(np.isfinite(p)):
            raise ValueError(f"transform {spec['name']!r} made coordinates non-finite")
    return p


def draw_param(p: Param, rng: np.random.Generator) -> Any:
    """One value from a Param's range (log-uniform for ``log``); plain Python types."""
    if p.kind == "bool":
        return bool(rng.integers(0, 2))
    if p.kind == "choice":
        return p.choices[int(rng.integers(0, len(p.choices)))]
    if p.kind == "int":
        return int(rng.integers(int(p.lo), int(p.hi) + 1))
    if p.kind == "log":
        v = float(10.0 ** rng.uniform(np.log10(p.lo), np.log10(p.hi)))
        return float(min(max(v, p.lo), p.hi))
    return float(rng.uniform(p.lo, p.hi))


def random_transforms(rng: np.random.Generator, max_len: int = 3) -> list[Transform]:
    """A short random list (0..max_len) of distinct transforms with every parameter and seed
    recorded; order is kept as drawn (transforms do not commute, that is the point)."""
    names = list(TRANSFORMS)
    k = int(rng.integers(0, max_len + 1))
    picks = rng.choice(len(names), size=k, replace=False)
    out = []
    for i in picks:
        name = names[int(i)]
        _, params, random = TRANSFORMS[name]
        spec: Transform = {"name": name, **{pn: draw_param(p, rng) for pn, p in params.items()}}
        if random:
            spec["seed"] = int(rng.integers(0, 2**31 - 1))
        out.append(spec)
    return out
