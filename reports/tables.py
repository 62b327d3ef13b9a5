"""Per-cell tables (the CELL shape of compare.json / leaderboard.json) computed from results.sqlite.

The harness can write ``compare.json`` as ``{"strategies": cells_from_results(db, by="strategy")}``
and ``leaderboard.json`` as ``{"impls": cells_from_results(db, by="impl")}``: the report then shows
exactly the counts the cases table holds. Counting rules (invariants):

- ``cases``: rows of ``cases`` in the cell; ``failed_cases``: those with ``n_findings > 0``;
- ``failures[oracle]``: distinct cases with at least one error finding of that oracle (so a rate
  per oracle is ``failures[oracle] / cases`` and never exceeds 1); ``warnings[oracle]`` likewise
  for ``warning`` findings, which are no failures;
- ``crashes``/``hangs``/``errors``: cases whose ``status`` is ``crash``/``hang``/``error`` (a
  hull built but not judged, a ``judge_timeout``/``judge_crash`` warning, keeps its build's
  status and build time, so it is in none of these and is timed like any other);
- ``seconds_per_case`` = Σ seconds / timed cases, ``seconds_per_point`` = Σ seconds / Σ n over
  timed cases, where crashes and hangs are not timed (a hang's time is the timeout);
- ``quality[key]`` = {"mean", "max"} over cases whose ``quality`` JSON has a finite number there.
"""
from __future__ import annotations

import json
import math
import sqlite3
from pathlib import Path

_KEYS = {"impl": ("impl",), "strategy": ("strategy",), "cell": ("impl", "strategy", "precision"),
         "strategy_precision": ("strategy", "precision")}


def _label(parts: tuple) -> str:
    return "/".join(str(p) for p in parts if p not in (None, "", "-")) or str(parts[0])


def cells_from_results(db: str | Path, *, by: str = "cell", run_id: str | None = None) -> dict:
    """``{label: CELL}`` from a results.sqlite, grouped ``by`` impl, strategy, strategy_precision or
    cell (impl/strategy/precision, ``-`` parts left out of the label), in first-seen order."""
    if by not in _KEYS:
        raise ValueError(f"by must be one of {sorted(_KEYS)}, got {by!r}")
    db = Path(db)
    if not db.exists():
        raise ValueError(f"{db} does not exist")
    cols = _KEYS[by]
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        where, args = ("WHERE run_id = ?", (run_id,)) if run_id else ("", ())
        cases = con.execute(f"SELECT id, {', '.join(cols)}, status, seconds, n, n_findings, quality"
                            f" FROM cases {where} ORDER BY id", args).fetchall()
        fwhere = "WHERE run_id = ?" if run_id else ""
        finds = con.execute(f"SELECT DISTINCT case_id, oracle, COALESCE(severity, 'error') = 'warning'"
                            f" FROM findings {fwhere}", args).fetchall()
    except sqlite3.DatabaseError as e:
        raise ValueError(f"{db}: not a results database ({e})") from None
    finally:
        con.close()
    by_case: dict[int, set[str]] = {}
    warn_case: dict[int, set[str]] = {}
    for cid, oracle, warning in finds:
        (warn_case if warning else by_case).setdefault(cid, set()).add(oracle)
    out: dict[str, dict] = {}
    acc: dict[str, dict] = {}
    k = len(cols)
    for row in cases:
        cid, parts, (status, secs, n, nf, quality) = row[0], row[1:1 + k], row[1 + k:]
        label = _label(parts)
        c = out.setdefault(label, {"cases": 0, "failed_cases": 0, "failures": {}, "warnings": {},
                                   "crashes": 0, "hangs": 0, "errors": 0, "quality": {}})
        a = acc.setdefault(label, {"seconds": 0.0, "points": 0, "timed": 0, "q": {}})
        c["cases"] += 1
        c["failed_cases"] += int((nf or 0) > 0)
        for oracle in by_case.get(cid, ()):
            c["failures"][oracle] = c["failures"].get(oracle, 0) + 1
        for oracle in warn_case.get(cid, ()):
            c["warnings"][oracle] = c["warnings"].get(oracle, 0) + 1
        if status in ("crash", "hang", "error"):
            c[{"crash": "crashes", "hang": "hangs", "error": "errors"}[status]] += 1
        if status not in ("crash", "hang"):
            a["seconds"] += float(secs or 0.0)
            a["points"] += int(n or 0)
            a["timed"] += 1
        try:
            q = json.loads(quality) if quality else None
        except (TypeError, json.JSONDecodeError):
            q = None
        if isinstance(q, dict):
            for key, v in q.items():
                if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                    a["q"].setdefault(key, []).append(float(v))
    for label, c in out.items():
        a = acc[label]
        c["seconds_per_case"] = a["seconds"] / a["timed"] if a["timed"] else None
        c["seconds_per_point"] = a["seconds"] / a["points"] if a["points"] else None
        c["quality"] = {key: {"mean": sum(v) / len(v), "max": max(v)} for key, v in a["q"].items()}
    return out
