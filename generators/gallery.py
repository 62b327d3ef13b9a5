"""Thumbnails of the families: small matplotlib 3-D scatter plots as PNG bytes, for reports.

Uses the Agg canvas directly (no pyplot, no global figure state, no display needed).
"""
from __future__ import annotations

import io

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .registry import generate, get_family, list_families


def thumbnail_points(points: np.ndarray, title: str = "", size_px: int = 160) -> bytes:
    """PNG bytes of a 3-D scatter of ``points`` ((N,3), finite), equal axis scales."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0 or not np.all(np.isfinite(p)):
        raise ValueError(f"points must be a finite non-empty (N, 3) array, got shape {p.shape}")
    if not 32 <= size_px <= 2048:
        raise ValueError(f"size_px must be in [32, 2048], got {size_px}")
    dpi = 80
    fig = Figure(figsize=(size_px / dpi, size_px / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    centre = (p.max(axis=0) + p.min(axis=0)) / 2.0
    q = p - centre  # plot about the centre so far-offset shapes stay visible
    half = max(float(np.abs(q).max()), 1e-300)
    ax.scatter(q[:, 0], q[:, 1], q[:, 2], s=2, c=q[:, 2], cmap="viridis", depthshade=False)
    for setter in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setter(-half, half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=7, pad=0)
    fig.subplots_adjust(0, 0, 1, 0.92 if title else 1)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def thumbnail(name: str, n: int | None = None, seed: int = 0, size_px: int = 160,
              **params) -> bytes:
    """PNG bytes of family ``name`` (default n: 300 clipped to the family's n_range)."""
    fam = get_family(name)
    if n is None:
        n = min(fam.n_range[1], max(fam.n_range[0], 300))
    return thumbnail_points(generate(name, n, seed, **params), name, size_px)


def gallery(families: list[str] | None = None, size_px: int = 160) -> dict[str, bytes]:
    """``{family: PNG bytes}`` for ``families`` (default all), defaults and seed 0."""
    names = [f.name for f in list_families()] if families is None else list(families)
    return {nm: thumbnail(nm, size_px=size_px) for nm in names}
