"""Leaderboard: identical cases on several hull implementations, judged by the same oracles.

Runs the harness's campaign engine with one cell per implementation (kind ``leaderboard``), then
writes ``OUT/leaderboard.json`` = ``{"impls": cells_from_results(...)}`` and ``OUT/report.html``.

    python bench/peer_leaderboard.py --seconds 30 --impl qhull --impl manifold3d --impl cgal \
        [--impl qhlab] --out runs/leaderboard
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--impl", action="append", default=None)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="runs/leaderboard")
    a = ap.parse_args(argv)
    impls = a.impl or ["qhlab", "qhull", "manifold3d", "cgal"]
    try:
        from qhlab.harness.campaign import CampaignConfig, run_campaign
        from qhlab.harness.cells import Cell
    except ImportError as e:
        print(f"leaderboard needs the campaign engine (qhlab.harness.campaign): {e}", file=sys.stderr)
        return 2
    from qhlab.reports import write_report
    from qhlab.reports.tables import cells_from_results

    out = Path(a.out)
    cells = [Cell(i, "talk", "float64") if i == "qhlab" else Cell(i, "-", "-") for i in impls]
    run_campaign(CampaignConfig(out=out, seed=a.seed, seconds=a.seconds, jobs=a.jobs, cells=cells,
                                kind="leaderboard", shrink=True, shrink_seconds=5.0, report=False))
    table = cells_from_results(out / "results.sqlite", by="impl")
    (out / "leaderboard.json").write_text(json.dumps({"impls": table}, indent=1))
    print(write_report(out))
    for name, c in table.items():
        print(f"{name:12} cases {c['cases']:5d}  failed {c['failed_cases']:4d}  "
              f"({100 * c['failed_cases'] / max(1, c['cases']):.1f}%)  "
              f"{1e6 * c['seconds_per_case']:.0f} µs/case")
    return 0


if __name__ == "__main__":
    sys.exit(main())
