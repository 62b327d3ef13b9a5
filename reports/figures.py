"""Matplotlib figures for the report, each returned as a ``data:image/png;base64,...`` URI.

Agg backend only (no display, no network); every figure is closed after encoding so a long
campaign rendering many reports does not leak memory.
"""
from __future__ import annotations

import base64
import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 90


def _encode(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def heatmap(rows: list[str], cols: list[str], rate: np.ndarray, counts: np.ndarray,
            title: str) -> str:
    """Failure-rate heatmap: ``rate[i, j]`` for row ``rows[i]`` (family) × ``cols[j]`` (cell).

    Each cell is annotated with ``failed/cases``; NaN (no cases) is drawn grey.
    """
    rate = np.asarray(rate, float)
    fig, ax = plt.subplots(figsize=(1.6 + 1.1 * len(cols), 0.9 + 0.45 * len(rows)))
    cmap = matplotlib.colormaps["Reds"].with_extremes(bad="#dddddd")
    im = ax.imshow(np.ma.masked_invalid(rate), cmap=cmap, vmin=0, vmax=max(0.05, np.nanmax(rate, initial=0)),
                   aspect="auto")
    ax.set_xticks(range(len(cols)), cols, rotation=30, ha="right")
    ax.set_yticks(range(len(rows)), rows)
    for i in range(len(rows)):
        for j in range(len(cols)):
            n = counts[i, j]
            if n:
                k = int(round(rate[i, j] * n))
                dark = rate[i, j] > 0.6 * max(0.05, np.nanmax(rate))
                ax.text(j, i, f"{k}/{int(n)}", ha="center", va="center", fontsize=8,
                        color="white" if dark else "black")
    fig.colorbar(im, ax=ax, label="failure rate", shrink=0.8)
    ax.set_title(title, fontsize=10)
    return _encode(fig)


def rate_bars(labels: list[str], rates: list[float], lows: list[float], highs: list[float],
              title: str) -> str:
    """Failure rate per cell with Wilson 95 % intervals as error bars."""
    fig, ax = plt.subplots(figsize=(1.5 + 0.9 * len(labels), 2.8))
    r = np.asarray(rates)
    err = np.vstack([r - np.asarray(lows), np.asarray(highs) - r])
    ax.bar(range(len(labels)), r, yerr=err, capsize=4, color="#c0392b")
    ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right")
    ax.set_ylabel("cases with a finding")
    ax.set_ylim(0, min(1.0, max(0.05, float(np.max(highs, initial=0)) * 1.1)))
    ax.set_title(title, fontsize=10)
    return _encode(fig)


def family_bars(families: list[str], failed: list[int], cases: list[int], title: str) -> str:
    """Horizontal failure-rate bars per family with Wilson 95 % intervals, worst first (used when
    a run has a single cell, where a one-column heatmap would say less)."""
    from .stats import wilson_interval

    order = sorted(range(len(families)), key=lambda i: (-(failed[i] / cases[i] if cases[i] else 0),
                                                        families[i]))
    r = np.array([failed[i] / cases[i] if cases[i] else 0.0 for i in order])
    ci = np.array([wilson_interval(failed[i], cases[i]) for i in order]).reshape(-1, 2)
    fig, ax = plt.subplots(figsize=(7.5, 0.8 + 0.26 * len(order)))
    y = np.arange(len(order))
    ax.barh(y, r, xerr=np.vstack([r - ci[:, 0], ci[:, 1] - r]), capsize=2, color="#c0392b",
            error_kw={"elinewidth": 0.8, "ecolor": "#555555"})
    ax.set_yticks(y, [f"{families[i]}  ({failed[i]}/{cases[i]})" for i in order], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0, min(1.0, max(0.05, float(ci[:, 1].max(initial=0)) * 1.05)))
    ax.set_xlabel("cases with a finding (Wilson 95 %)")
    ax.set_title(title, fontsize=10)
    return _encode(fig)


def _auto_scale(values: np.ndarray) -> tuple[str, dict]:
    """Linear axis unless the non-zero magnitudes span more than 100×: then log (all positive) or
    magnitudes on log ("abslog": signs mixed; the tables keep the signs), so one cell's huge value
    does not flatten every other bar to zero."""
    v = values[np.isfinite(values)]
    nz = np.abs(v[v != 0])
    if len(nz) < 2 or nz.max() / nz.min() <= 100:
        return "linear", {}
    if (v > 0).all():
        return "log", {}
    return "abslog", {}


def metric_bars(labels: list[str], series: dict[str, list[float]], title: str, ylabel: str,
                log: bool | None = None) -> str:
    """Grouped bars: one group per cell, one bar per series (e.g. mean and worst).

    ``log``: True/False forces the scale; None chooses it from the data (``_auto_scale``)."""
    fig, ax = plt.subplots(figsize=(1.5 + 0.9 * len(labels), 2.8))
    k = max(1, len(series))
    w = 0.8 / k
    vals = {name: np.asarray([np.nan if x is None else x for x in v], float)
            for name, v in series.items()}
    scale, kw = ("log", {}) if log else ("linear", {}) if log is False else \
        _auto_scale(np.concatenate(list(vals.values())) if vals else np.zeros(0))
    for s, (name, v) in enumerate(vals.items()):
        if scale == "abslog":
            v = np.abs(v)
        ax.bar(np.arange(len(labels)) + (s - (k - 1) / 2) * w, v, w, label=name)
    ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right")
    ax.set_ylabel(ylabel)
    if scale == "log":
        ax.set_yscale("log")
        ax.set_ylabel(f"{ylabel} (log)")
    elif scale == "abslog":
        ax.set_yscale("log")
        ax.set_ylabel(f"|{ylabel}| (log)")
    if len(series) > 1:
        ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    return _encode(fig)


def points_3d(points: np.ndarray, faces: list[list[int]] | None, hot_points: list[int],
              hot_faces: list[list[int]], title: str, outline: list[list[int]] | None = None) -> str:
    """Minimized points in 3-D: all points grey, offending points red, the failing hull's faces
    translucent blue, offending faces red; ``outline`` (a reference hull) as thin grey edges."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    p = np.asarray(points, float).reshape(-1, 3)
    # Drawn relative to the box centre, in units of its largest side: inputs at 1e300 or 1e20
    # from the origin with a 1e-3 extent would give matplotlib infinite or coincident axis limits.
    frame = ""
    if len(p):
        lo, hi = p.min(axis=0), p.max(axis=0)
        centre = lo / 2 + hi / 2  # halves first: no overflow near the double range
        half = float(np.max(hi / 2 - lo / 2))  # half the largest side, always finite
        if not half > 0:
            half = 1.0
        with np.errstate(over="ignore", invalid="ignore"):
            q = p / half - centre / half if half >= 1 else (p - centre) / half
        if np.isfinite(q).all() and (np.abs(centre).max() > 1e3 * half or half > 1e6 or half < 1e-6):
            p = q
            frame = f"\n(x − c) / {half:.3g}, c = ({centre[0]:.4g}, {centre[1]:.4g}, {centre[2]:.4g})"
    fig = plt.figure(figsize=(3.6, 3.4))
    ax = fig.add_subplot(projection="3d")
    n = len(p)

    def polys(fs):
        return [p[[i for i in f if 0 <= i < n]] for f in fs if len([i for i in f if 0 <= i < n]) >= 3]

    # autolim=False: the limits are set from the points below, and matplotlib (3.11) autoscales
    # polygons of mixed sizes over its padded face array, whose padding is uninitialised memory:
    # NaN or inf there raised "Axis limits cannot be NaN or Inf" and took the report down with it
    if outline:
        ax.add_collection3d(Poly3DCollection(polys(outline), facecolor=(0.5, 0.5, 0.5, 0.06),
                                             edgecolor=(0.4, 0.4, 0.4, 0.5), linewidths=0.4),
                            autolim=False)
    if faces:
        ax.add_collection3d(Poly3DCollection(polys(faces), facecolor=(0.2, 0.4, 0.8, 0.15),
                                             edgecolor=(0.2, 0.3, 0.6, 0.6), linewidths=0.6),
                            autolim=False)
    if hot_faces:
        ax.add_collection3d(Poly3DCollection(polys(hot_faces), facecolor=(0.9, 0.1, 0.1, 0.35),
                                             edgecolor="red", linewidths=1.2), autolim=False)
    hot = np.array([i for i in hot_points if 0 <= i < n], dtype=int)
    mask = np.ones(n, bool)
    mask[hot] = False
    if n:
        ax.scatter(*p[mask].T, s=10, c="#555555", depthshade=False)
    if len(hot):
        ax.scatter(*p[hot].T, s=40, c="red", depthshade=False)
        for i in hot:
            ax.text(*p[i], f" {i}", color="red", fontsize=8)
    if n:
        lo, hi = p.min(axis=0), p.max(axis=0)
        span = hi - lo
        # A flat axis (a single point, coplanar input) still needs a non-empty, representable range.
        pad = np.where(span > 0, span * 0.05, np.maximum(np.abs(lo), 1.0) * 1e-3)
        ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
        ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
        ax.set_zlim(lo[2] - pad[2], hi[2] + pad[2])
    ax.tick_params(labelsize=6)
    ax.set_title(title + frame, fontsize=8)
    return _encode(fig)


def history_trend(labels: list[str], cases_per_s: list[float], signatures: list[int],
                  new: list[int], known: list[int]) -> str:
    """Trends across runs: cases/s (line) and signatures found, split new vs known (bars)."""
    x = np.arange(len(labels))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 2.8))
    a1.plot(x, cases_per_s, marker="o", color="#2c7fb8")
    a1.set_ylabel("cases / s")
    a1.set_title("throughput", fontsize=10)
    a2.bar(x, known, color="#999999", label="known")
    a2.bar(x, new, bottom=known, color="#c0392b", label="new")
    a2.plot(x, signatures, "k.", label="signatures")
    a2.set_title("signatures found per run", fontsize=10)
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.set_xticks(x, labels, rotation=30, ha="right", fontsize=7)
    return _encode(fig)
