"""Reports: turn a run folder into one self-contained HTML page (plus a Markdown summary).

Entry point (CONTRACTS.md): ``write_report(run_dir) -> Path``; run history in ``history``.
"""
from __future__ import annotations

from .render import build_context, write_report

__all__ = ["write_report", "build_context"]
