"""Run history: one SQLite row per run, so reports can show trends across nightly runs.

Database (default ``runs/history.sqlite``, i.e. beside the run folders; settable per call or with
env ``QHLAB_HISTORY``)::

    history(run_id TEXT PRIMARY KEY, stamp REAL, kind TEXT, cases INTEGER, seconds REAL,
            cases_per_s REAL, signatures INTEGER, new_signatures INTEGER, known_signatures INTEGER,
            impl TEXT, run_dir TEXT)
    history_signatures(run_id TEXT, signature TEXT, PRIMARY KEY(run_id, signature))

A signature is *new* in a run when no earlier run (by ``stamp``) in the history has it, *known*
otherwise. Recording the same ``run_id`` again replaces its row (re-rendering a report does not
count a run twice).
"""
from __future__ import annotations

import json
import os
import sqlite3
import time
from dataclasses import asdict, dataclass
from pathlib import Path

_SCHEMA = """
CREATE TABLE IF NOT EXISTS history(run_id TEXT PRIMARY KEY, stamp REAL, kind TEXT, cases INTEGER,
  seconds REAL, cases_per_s REAL, signatures INTEGER, new_signatures INTEGER,
  known_signatures INTEGER, impl TEXT, run_dir TEXT);
CREATE TABLE IF NOT EXISTS history_signatures(run_id TEXT, signature TEXT,
  PRIMARY KEY(run_id, signature));
"""


@dataclass
class RunRecord:
    run_id: str
    stamp: float
    kind: str
    cases: int
    seconds: float
    cases_per_s: float
    signatures: int
    new_signatures: int = 0
    known_signatures: int = 0
    impl: str = ""
    run_dir: str = ""


def default_history_path(run_dir: str | Path) -> Path:
    """``$QHLAB_HISTORY`` if set, else ``history.sqlite`` beside the run folder (runs/)."""
    env = os.environ.get("QHLAB_HISTORY")
    return Path(env) if env else Path(run_dir).resolve().parent / "history.sqlite"


def run_signatures(run_dir: str | Path) -> set[str]:
    """Signatures a run found: from results.sqlite error findings (warnings are stored with
    their would-be signature but are never one), else corpus/ folder names."""
    run_dir = Path(run_dir)
    sigs: set[str] = set()
    db = run_dir / "results.sqlite"
    if db.exists():
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        try:
            sigs = {r[0] for r in con.execute("SELECT DISTINCT signature FROM findings"
                                              " WHERE severity = 'error'") if r[0]}
        except sqlite3.DatabaseError:
            sigs = set()
        finally:
            con.close()
    if not sigs and (run_dir / "corpus").is_dir():
        sigs = {p.name for p in (run_dir / "corpus").iterdir() if p.is_dir()}
    return sigs


def record_from_run(run_dir: str | Path) -> tuple[RunRecord, set[str]]:
    """Build the history row of a run folder from its summary.json, results.sqlite and corpus/."""
    run_dir = Path(run_dir)
    summary_path = run_dir / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    kind, stamp = str(summary.get("kind", "")), None
    db = run_dir / "results.sqlite"
    if db.exists():
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        try:
            row = con.execute("SELECT kind, started FROM runs ORDER BY started LIMIT 1").fetchone()
            if row:
                kind = kind or (row[0] or "")
                stamp = row[1]
        except sqlite3.DatabaseError:
            pass
        finally:
            con.close()
    if stamp is None:
        stamp = summary_path.stat().st_mtime if summary_path.exists() else time.time()
    if not kind:
        kind = ("compare" if (run_dir / "compare.json").exists() else
                "leaderboard" if (run_dir / "leaderboard.json").exists() else
                "mutants" if (run_dir / "mutants.json").exists() else "fuzz")
    cases = int(summary.get("cases", 0) or 0)
    seconds = float(summary.get("seconds", 0.0) or 0.0)
    sigs = run_signatures(run_dir)
    rec = RunRecord(run_id=str(summary.get("run_id") or run_dir.resolve().name), stamp=float(stamp),
                    kind=kind, cases=cases, seconds=seconds,
                    cases_per_s=cases / seconds if seconds > 0 else 0.0,
                    signatures=len(sigs) or int(summary.get("signatures", 0) or 0),
                    impl=str(summary.get("impl", "")), run_dir=str(run_dir.resolve()))
    return rec, sigs


def append_run(history: str | Path, record: RunRecord, signatures: set[str]) -> RunRecord:
    """Insert (or replace) ``record`` with new/known counts computed against earlier runs."""
    history = Path(history)
    history.parent.mkdir(parents=True, exist_ok=True)
    con = sqlite3.connect(history)
    try:
        con.executescript(_SCHEMA)
        earlier = {r[0] for r in con.execute(
            "SELECT DISTINCT s.signature FROM history_signatures s JOIN history h USING(run_id)"
            " WHERE h.stamp < ? AND h.run_id != ?", (record.stamp, record.run_id))}
        record.new_signatures = len(signatures - earlier)
        record.known_signatures = len(signatures & earlier)
        con.execute("DELETE FROM history_signatures WHERE run_id = ?", (record.run_id,))
        con.execute("INSERT OR REPLACE INTO history VALUES (:run_id, :stamp, :kind, :cases, :seconds,"
                    " :cases_per_s, :signatures, :new_signatures, :known_signatures, :impl, :run_dir)",
                    asdict(record))
        con.executemany("INSERT INTO history_signatures VALUES (?, ?)",
                        [(record.run_id, s) for s in sorted(signatures)])
        con.commit()
    finally:
        con.close()
    return record


def record_run(run_dir: str | Path, history: str | Path | None = None) -> RunRecord:
    """Append the run folder to the history database (default: ``default_history_path``)."""
    rec, sigs = record_from_run(run_dir)
    return append_run(history or default_history_path(run_dir), rec, sigs)


def load_history(history: str | Path) -> list[RunRecord]:
    """All runs in the history, oldest first; [] when the database does not exist."""
    history = Path(history)
    if not history.exists():
        return []
    con = sqlite3.connect(f"file:{history}?mode=ro", uri=True)
    try:
        rows = con.execute("SELECT run_id, stamp, kind, cases, seconds, cases_per_s, signatures,"
                           " new_signatures, known_signatures, impl, run_dir FROM history"
                           " ORDER BY stamp, run_id").fetchall()
    except sqlite3.DatabaseError:
        rows = []
    finally:
        con.close()
    return [RunRecord(*r) for r in rows]
