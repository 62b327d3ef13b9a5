"""``compare``: the same cases under every strategy × precision, summarised per cell.

A compare run is a campaign (``campaign.run_campaign``) with kind ``compare``, one cell per
(strategy, precision) of our hull and quality measures on. Every drawn case runs under every cell
(the engine drains a drawn case's tasks before stopping), so all cells have identical case
counts and failure rates are comparable.

Per cell (``compare.json`` = ``{"strategies": {label: CELL}, ...}``, label = strategy, or
``strategy/precision`` when several precisions are compared; see ``cell_labels``):
- ``cases``, ``failed_cases`` (any error finding), ``failures`` {oracle: cases where it fired
  with severity error}, ``warnings`` {oracle: cases with a warning of it},
  ``rates`` {oracle and "any": {"rate", "lo", "hi"}} with 95 % Wilson intervals (Wilson, JASA
  22(158), 1927; via ``scipy.stats.binomtest(...).proportion_ci(method="wilson")``);
- ``crashes``, ``hangs``, ``errors``, ``degenerate``, ``failed_status`` (hull said "failed");
- ``quality`` {key: {"mean", "max", "n"}} over cases with quality (non-finite values skipped);
  ``max`` is the worst case: for the signed ``volume_rel_err`` the largest magnitude, sign kept;
- ``seconds_per_case`` (mean build time, crashes and hangs excluded) and ``seconds_per_point``
  (total build time / total points over the same cases), ``mean_vertices``, ``mean_faces``;
- quality also gets ``faces_vs_exact``, ``vertices_vs_exact`` per ok case: the hull's faces and
  vertices over the exact hull's merged polygons and vertices (1 = as coarse as exact).
"""
from __future__ import annotations

import json
import math
import sqlite3
from collections import defaultdict
from pathlib import Path
from typing import Callable

from qhlab.harness import atomic
from qhlab.harness.campaign import CampaignConfig, CampaignResult, run_campaign
from qhlab.harness.cells import Cell

Z95 = 0.95


def wilson(k: int, n: int) -> dict | None:
    """{"rate", "lo", "hi"}: k/n with its 95 % Wilson score interval; None when n == 0."""
    if n == 0:
        return None
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=Z95, method="wilson")
    return {"rate": k / n, "lo": float(ci.low), "hi": float(ci.high)}


SIGNED = ("volume_rel_err",)  # quality keys whose worst is the largest magnitude, sign kept


def _worst(key: str, values: list[float]) -> float:
    """The worst value of a quality key: the largest, or for signed errors the largest in
    magnitude with its sign (a hull that lost 30 % of the volume is worse than one 1e-12 too big)."""
    return max(values, key=abs) if key in SIGNED else max(values)


def compare_cells(strategies: list[str], precisions: list[str], tolerance: float | None = None
                  ) -> list[Cell]:
    if not strategies or not precisions:
        raise ValueError("compare needs at least one --strategy and one --precision")
    return [Cell("qhlab", s, p, tolerance) for s in strategies for p in precisions]


def cell_labels(cells: list[Cell]) -> dict[str, str]:
    """Cell key -> label made of the parts that vary (the strategy alone in a plain compare)."""
    parts = [("impl", len({c.impl for c in cells}) > 1),
             ("strategy", len({c.strategy for c in cells}) > 1 or all(c.impl == "qhlab" for c in cells)),
             ("precision", len({c.precision for c in cells}) > 1)]
    keep = [name for name, varies in parts if varies] or ["impl"]
    return {c.key: "/".join(getattr(c, k) for k in keep) for c in cells}


def build_compare(out: str | Path, cells: list[Cell]) -> dict:
    """``compare.json`` contents from ``out/results.sqlite`` (all runs into ``out``)."""
    db = sqlite3.connect(Path(out) / "results.sqlite")
    labels = cell_labels(cells)
    result: dict = {"strategies": {}, "by_generator": defaultdict(dict)}
    for c in cells:
        rows = db.execute("SELECT case_index, generator, status, seconds, n, n_vertices, n_faces,"
                          " n_findings, quality FROM cases WHERE impl=? AND strategy=? AND"
                          " precision=?", (c.impl, c.strategy, c.precision)).fetchall()
        found = db.execute("SELECT oracle, COUNT(DISTINCT case_index) FROM findings WHERE impl=?"
                           " AND strategy=? AND precision=? AND severity='error' GROUP BY oracle",
                           (c.impl, c.strategy, c.precision)).fetchall()
        warned = db.execute("SELECT oracle, COUNT(DISTINCT case_index) FROM findings WHERE impl=?"
                            " AND strategy=? AND precision=? AND severity!='error' GROUP BY oracle",
                            (c.impl, c.strategy, c.precision)).fetchall()
        n = len(rows)
        failed = sum(r[7] > 0 for r in rows)
        failures = dict(found)
        timed = [r for r in rows if r[2] not in ("crash", "hang")]
        secs = sum(r[3] or 0.0 for r in timed)
        pts = sum(r[4] or 0 for r in timed)
        quality: dict = defaultdict(list)
        for r in rows:
            if r[8]:
                q = json.loads(r[8])
                # the hull's own size against the exact hull's merged polygons (1 = as coarse
                # as exact; below 1 = merged more, above = kept near-coplanar facets apart)
                if r[2] == "ok" and q.get("exact_faces"):
                    q["faces_vs_exact"] = (r[6] or 0) / q["exact_faces"]
                if r[2] == "ok" and q.get("exact_vertices"):
                    q["vertices_vs_exact"] = (r[5] or 0) / q["exact_vertices"]
                for k, v in q.items():
                    if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                        quality[k].append(float(v))
        label = labels[c.key]
        result["strategies"][label] = {
            "impl": c.impl, "strategy": c.strategy, "precision": c.precision, "cases": n, "failed_cases": failed,
            "failures": failures, "warnings": dict(warned),
            "rates": {"any": wilson(failed, n), **{o: wilson(k, n) for o, k in failures.items()}},
            "crashes": failures.get("crash", 0), "hangs": failures.get("hang", 0),
            "errors": failures.get("error", 0),
            "degenerate": sum(r[2] == "degenerate" for r in rows),
            "failed_status": sum(r[2] == "failed" for r in rows),
            "quality": {k: {"mean": sum(v) / len(v), "max": _worst(k, v), "n": len(v)}
                        for k, v in sorted(quality.items())},
            "seconds_per_case": secs / len(timed) if timed else None,
            "seconds_per_point": secs / pts if pts else None,
            "mean_vertices": sum(r[5] or 0 for r in timed) / len(timed) if timed else None,
            "mean_faces": sum(r[6] or 0 for r in timed) / len(timed) if timed else None,
        }
        per_gen: dict = defaultdict(lambda: [0, 0])
        for r in rows:
            per_gen[r[1]][0] += 1
            per_gen[r[1]][1] += r[7] > 0
        for g, (k, f) in per_gen.items():
            result["by_generator"][g][label] = {"cases": k, "failed_cases": f}
    db.close()
    counts = {v["cases"] for v in result["strategies"].values()}
    result["by_generator"] = dict(result["by_generator"])
    result["cases"] = counts.pop() if len(counts) == 1 else sorted(counts)
    result["precisions"] = list(dict.fromkeys(c.precision for c in cells))
    return result


def run_compare(cfg: CampaignConfig, on_progress: Callable[[dict], None] | None = None
                ) -> tuple[CampaignResult, dict]:
    """Run (or resume) a compare campaign; write ``compare.json`` then the report."""
    want_report = cfg.report
    cfg.kind, cfg.quality, cfg.report = "compare", True, False
    res = run_campaign(cfg, on_progress)
    data = build_compare(cfg.out, cfg.cells)
    data.update({"seed": cfg.seed, "seconds": res.summary["seconds"],
                 "generators": cfg.generators, "impl": "qhlab"})
    atomic.write_json(Path(cfg.out) / "compare.json", data)
    if want_report:
        try:
            from qhlab.reports import write_report
        except ImportError:
            pass
        else:
            res.report = write_report(cfg.out)
    return res, data
