"""Reports: turn a run folder into one self-contained HTML page (plus a Markdown summary)."""
from __future__ import annotations

import html
import json
from pathlib import Path


def write_report(run_dir: str | Path) -> Path:
    """Write ``run_dir/report.html`` from what the harness wrote there; return its path.

    Reads ``summary.json`` (and, when present, ``results.sqlite`` and ``corpus/``).
    """
    run_dir = Path(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    rows = "".join(
        f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(json.dumps(v))}</td></tr>"
        for k, v in summary.items()
    )
    out = run_dir / "report.html"
    tmp = out.with_suffix(".html.tmp")
    tmp.write_text(f"<!doctype html><meta charset=utf-8><title>quickhull-lab run</title>"
                   f"<h1>quickhull-lab run</h1><table>{rows}</table>")
    tmp.replace(out)
    return out
