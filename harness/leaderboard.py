"""``leaderboard``: identical cases on several hull implementations, judged by the same oracles.

A leaderboard run is a campaign (``campaign.run_campaign``, kind ``leaderboard``) with one cell per
implementation. Every drawn case runs under every cell (the engine drains a drawn case's tasks
before it stops), so every implementation sees the same inputs and the failure rates compare.
Each library is judged in the mode matching what it promises (``adapters.Adapter.convexity``,
its own tolerance as ``HullResult.epsilon``; CONTRACTS.md "Adapter").

Names (``--impl``): anything ``adapters.get_adapter`` accepts (``qhull``, ``qhull:QJ``,
``manifold3d``, ``cgal``, ``user:MODULE:FUNCTION``), plus ``qhlab`` (the lab's hull under the
command's ``--strategy``/``--precision``) and ``qhlab:STRATEGY[:PRECISION]`` (that cell of it,
so several of our cells can stand beside the peers). The name as given is the row label.

``leaderboard.json`` = ``{"impls": {name: CELL}, "order", "cases", "identical_inputs", "seed",
"seconds", "generators", "speed_reference"}`` where CELL is ``compare``'s cell (``cases``,
``failed_cases``, ``failures``, ``warnings``, ``rates`` with 95 % Wilson intervals, ``crashes``,
``hangs``, ``errors``, ``degenerate``, ``failed_status``, ``quality``, ``seconds_per_case``,
``seconds_per_point``, ``mean_vertices``, ``mean_faces``) plus ``description``, ``convexity``,
``judged_at`` (the rule for the ε it is judged at) and ``speed_ratio`` (its build seconds per
point over the reference's, measured in the same run; the reference is ``qhull`` when present,
else the first name). ``identical_inputs`` is True when every cell ran exactly the same case
indices (checked from ``results.sqlite``).
"""
from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Callable

from qhlab.harness import atomic
from qhlab.harness.campaign import CampaignConfig, CampaignResult, run_campaign
from qhlab.harness.cells import Cell

DEFAULT_IMPLS = ("qhlab", "qhull", "manifold3d", "cgal")
DEFAULT_STRATEGY = "talk"
# Peers all build in float64; our float64 cell is the like-for-like entry.
DEFAULT_PRECISION = "float64"

JUDGED_AT = {
    "qhlab": "its strategy's plane thickness (Hull.epsilon), at least talk ε at float64",
    "qhull": "Qhull's own plane width: max(2·DISTround, outer − inner) over its facets (outer = "
             "the largest distance of an input point above a facet's hyperplane, inner = the lowest "
             "facet vertex below it), capped at qh_WIDEmaxoutside2·2·DISTround; faces = its facets",
    "manifold3d": "max(talk ε at float64, 1e-7·max|coord|) (its quickhull's own thickness)",
    "cgal": "talk ε at float64 (exact: no thickness of its own)",
    "user": "talk ε at float64 (no stated tolerance)",
}


def parse_impl(name: str, strategy: str = DEFAULT_STRATEGY, precision: str = DEFAULT_PRECISION,
               tolerance: float | None = None) -> Cell:
    """The cell a ``--impl`` name stands for (see the module docstring); ValueError if malformed."""
    name = (name or "").strip()
    if not name:
        raise ValueError("--impl: empty name")
    if name == "qhlab":
        return Cell("qhlab", strategy, precision, tolerance)
    if name.startswith("qhlab:"):
        parts = name.split(":")
        if len(parts) > 3 or not all(parts[1:]):
            raise ValueError(f"--impl {name!r}: expected qhlab:STRATEGY or qhlab:STRATEGY:PRECISION")
        return Cell("qhlab", parts[1], parts[2] if len(parts) == 3 else precision, tolerance)
    return Cell(name, "-", "-")


def leaderboard_cells(impls: list[str] | None = None, strategy: str = DEFAULT_STRATEGY,
                      precision: str = DEFAULT_PRECISION, tolerance: float | None = None
                      ) -> dict[str, Cell]:
    """``{name: Cell}`` in command-line order (default: qhlab, qhull, manifold3d, cgal).

    ValueError on a repeated implementation (two names for the same cell)."""
    names = list(impls) if impls else list(DEFAULT_IMPLS)
    cells: dict[str, Cell] = {}
    seen: dict[str, str] = {}
    for n in names:
        c = parse_impl(n, strategy, precision, tolerance)
        if c.key in seen:
            raise ValueError(f"--impl {n!r} repeats {seen[c.key]!r} (same hull {c.key})")
        seen[c.key] = n
        cells[n] = c
    return cells


def _family(impl: str) -> str:
    return "user" if impl.startswith("user:") else impl.split(":")[0]


def case_indices(out: str | Path, cells: dict[str, Cell]) -> dict[str, set[int]]:
    """Case indices recorded per name in ``out/results.sqlite``."""
    db = sqlite3.connect(Path(out) / "results.sqlite")
    try:
        return {n: {r[0] for r in db.execute(
            "SELECT case_index FROM cases WHERE impl=? AND strategy=? AND precision=?",
            (c.impl, c.strategy, c.precision))} for n, c in cells.items()}
    finally:
        db.close()


def build_leaderboard(out: str | Path, cells: dict[str, Cell]) -> dict:
    """``leaderboard.json`` contents from ``out/results.sqlite`` (every run into ``out``)."""
    from qhlab.harness.adapters import get_adapter
    from qhlab.harness.compare import build_compare, cell_labels

    ordered = list(cells.values())
    data = build_compare(out, ordered)
    labels = cell_labels(ordered)
    table: dict[str, dict] = {}
    for name, c in cells.items():
        row = dict(data["strategies"][labels[c.key]])
        try:
            a = get_adapter(c.impl, strategy=c.strategy, precision=c.precision, tolerance=c.tolerance)
            row["description"], row["convexity"] = a.description, a.convexity
        except (ValueError, ImportError):
            row["description"], row["convexity"] = "", None
        row["judged_at"] = JUDGED_AT.get(_family(c.impl), JUDGED_AT["user"])
        table[name] = row
    ref = next((n for n in cells if cells[n].impl == "qhull"), next(iter(cells)))
    ref_spp = table[ref]["seconds_per_point"]
    for row in table.values():
        spp = row["seconds_per_point"]
        row["speed_ratio"] = spp / ref_spp if spp and ref_spp else None
    idx = case_indices(out, cells)
    sets = list(idx.values())
    return {"impls": table, "order": list(cells), "cases": data["cases"],
            "identical_inputs": all(s == sets[0] for s in sets), "speed_reference": ref}


def run_leaderboard(cfg: CampaignConfig, names: dict[str, Cell] | None = None,
                    on_progress: Callable[[dict], None] | None = None
                    ) -> tuple[CampaignResult, dict]:
    """Run (or resume) a leaderboard campaign over ``cfg.cells``; write ``leaderboard.json`` then
    the report. ``names`` maps row labels to cells (default: each cell's impl, or
    ``qhlab:STRATEGY:PRECISION``)."""
    if names is None:
        names = {(c.impl if c.impl != "qhlab" else f"qhlab:{c.strategy}:{c.precision}"): c
                 for c in cfg.cells}
    if [c.key for c in names.values()] != [c.key for c in cfg.cells]:
        raise ValueError("leaderboard names must map onto the campaign's cells, in order")
    want_report = cfg.report
    cfg.kind, cfg.report = "leaderboard", False
    res = run_campaign(cfg, on_progress)
    data = build_leaderboard(cfg.out, names)
    data.update({"seed": cfg.seed, "seconds": res.summary["seconds"],
                 "generators": cfg.generators})
    atomic.write_json(Path(cfg.out) / "leaderboard.json", data)
    if want_report:
        from qhlab.reports import write_report

        res.report = write_report(cfg.out)
    return res, data
