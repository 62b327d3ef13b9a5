"""``results.sqlite`` of a run folder (schema: CONTRACTS.md) — written by the campaign process only.

Every row is committed as soon as its task is handled, so after ``kill -9`` the table of cases
says exactly which (case_index, cell) pairs are done and a rerun skips them. WAL journal: readers
(reports) never block the campaign.
"""
from __future__ import annotations

import json
import os
import sqlite3
import uuid
from pathlib import Path

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs(run_id TEXT PRIMARY KEY, kind TEXT, started REAL, seconds REAL,
  seed INTEGER, config TEXT);
CREATE TABLE IF NOT EXISTS cases(id INTEGER PRIMARY KEY, run_id TEXT, case_index INTEGER,
  generator TEXT, n INTEGER, params TEXT, transforms TEXT, impl TEXT, strategy TEXT,
  precision TEXT, status TEXT, dimension INTEGER, seconds REAL, n_vertices INTEGER,
  n_faces INTEGER, epsilon REAL, n_findings INTEGER, quality TEXT);
CREATE TABLE IF NOT EXISTS findings(id INTEGER PRIMARY KEY, run_id TEXT, case_id INTEGER,
  case_index INTEGER, generator TEXT, impl TEXT, strategy TEXT, precision TEXT, oracle TEXT,
  severity TEXT, message TEXT, measure REAL, signature TEXT, new INTEGER, corpus_path TEXT);
CREATE INDEX IF NOT EXISTS cases_by_index ON cases(case_index);
CREATE INDEX IF NOT EXISTS findings_by_signature ON findings(signature);
"""


def _dumps(o: object) -> str:
    return json.dumps(o, sort_keys=True, default=lambda x: x.item() if hasattr(x, "item") else str(x))


class Store:
    """Thin wrapper over one ``results.sqlite``."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.exists():
            self._create()
        self.db = sqlite3.connect(self.path, timeout=30)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.executescript(SCHEMA)  # a no-op on a complete file; upgrades an older one
        self.db.commit()

    def _create(self) -> None:
        """Build the schema in a temporary file and rename it into place, so a reader polling
        ``results.sqlite`` (a report, a test, a progress monitor) never opens a database whose
        tables are half created. ``os.link`` does not replace a file another process created in
        the meantime (that one is complete too)."""
        tmp = self.path.with_name(f".{self.path.name}.{uuid.uuid4().hex[:8]}.tmp")
        try:
            db = sqlite3.connect(tmp)
            db.executescript(SCHEMA)
            db.execute("PRAGMA journal_mode=WAL")
            db.commit()
            db.close()
            try:
                os.link(tmp, self.path)
            except FileExistsError:
                pass
        finally:
            for f in (tmp, tmp.with_name(tmp.name + "-wal"), tmp.with_name(tmp.name + "-shm")):
                f.unlink(missing_ok=True)

    def start_run(self, run_id: str, kind: str, started: float, seed: int, config: dict) -> None:
        self.db.execute("INSERT INTO runs VALUES (?,?,?,?,?,?)",
                        (run_id, kind, started, 0.0, seed, _dumps(config)))
        self.db.commit()

    def finish_run(self, run_id: str, seconds: float) -> None:
        self.db.execute("UPDATE runs SET seconds=? WHERE run_id=?", (seconds, run_id))
        self.db.commit()

    def done_tasks(self) -> set[tuple[int, str]]:
        """(case_index, cell key) pairs already recorded."""
        rows = self.db.execute("SELECT case_index, impl, strategy, precision FROM cases")
        return {(i, f"{a}|{s}|{p}") for i, a, s, p in rows}

    def add_case(self, run_id: str, case_index: int, case: dict, cell: dict, result: dict,
                 findings: list[dict]) -> int:
        """Insert one task's case row and its finding rows in one transaction; return case id.

        ``with self.db`` rolls the transaction back on any exception, KeyboardInterrupt included
        (SIGTERM arrives as one): a case row is never committed without its findings, which a
        resume would then skip for good."""
        with self.db:
            return self._add_case(run_id, case_index, case, cell, result, findings)

    def _add_case(self, run_id: str, case_index: int, case: dict, cell: dict, result: dict,
                  findings: list[dict]) -> int:
        cur = self.db.execute(
            "INSERT INTO cases(run_id, case_index, generator, n, params, transforms, impl, strategy,"
            " precision, status, dimension, seconds, n_vertices, n_faces, epsilon, n_findings,"
            " quality) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (run_id, case_index, case["generator"], case["n"], _dumps(case["params"]),
             _dumps(case["transforms"]), cell["impl"], cell["strategy"], cell["precision"],
             result["status"], result["dimension"], result["seconds"], result["n_vertices"],
             result["n_faces"], result["epsilon"],
             sum(f["severity"] == "error" for f in findings),  # a case fails when > 0
             None if result.get("quality") is None else _dumps(result["quality"])))
        case_id = cur.lastrowid
        self.db.executemany(
            "INSERT INTO findings(run_id, case_id, case_index, generator, impl, strategy, precision,"
            " oracle, severity, message, measure, signature, new, corpus_path)"
            " VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            [(run_id, case_id, case_index, case["generator"], cell["impl"], cell["strategy"],
              cell["precision"], f["oracle"], f["severity"], f["message"], f["measure"],
              f["signature"], int(f["new"]), f.get("corpus_path")) for f in findings])
        return case_id

    def query(self, sql: str, args: tuple = ()) -> list[tuple]:
        return list(self.db.execute(sql, args))

    def close(self) -> None:
        self.db.close()
