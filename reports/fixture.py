"""A small, deterministic run folder written exactly per the contracts, for report tests and demos.

``make_fixture_run(run_dir)`` writes ``summary.json``, ``results.sqlite`` (CONTRACTS.md schema),
one corpus entry per finding signature (``corpus/<sig>/<sha1>.npy`` + ``.json``), and, when asked,
``compare.json``, ``leaderboard.json`` and ``mutants.json`` (DESIGN §7 shapes). It computes no hull:
statuses and findings are drawn from a seeded generator, so the numbers are arbitrary but consistent
(counts in ``compare.json`` equal the counts in ``results.sqlite``).
"""
from __future__ import annotations

import hashlib
import json
import sqlite3
from pathlib import Path

import numpy as np

SCHEMA = """
CREATE TABLE runs(run_id TEXT PRIMARY KEY, kind TEXT, started REAL, seconds REAL, seed INTEGER, config TEXT);
CREATE TABLE cases(id INTEGER PRIMARY KEY, run_id TEXT, case_index INTEGER, generator TEXT, n INTEGER,
  params TEXT, transforms TEXT, impl TEXT, strategy TEXT, precision TEXT, status TEXT,
  dimension INTEGER, seconds REAL, n_vertices INTEGER, n_faces INTEGER, epsilon REAL,
  n_findings INTEGER, quality TEXT);
CREATE TABLE findings(id INTEGER PRIMARY KEY, run_id TEXT, case_id INTEGER, case_index INTEGER,
  generator TEXT, impl TEXT, strategy TEXT, precision TEXT, oracle TEXT, severity TEXT,
  message TEXT, measure REAL, signature TEXT, new INTEGER, corpus_path TEXT);
"""

GENERATORS = ("cube", "sphere", "coplanar", "grid")
ORACLES = ("convexity", "containment", "euler")


def signature_of(oracle: str, impl: str, strategy: str, precision: str, generator: str) -> str:
    """CONTRACTS.md signature: fields joined by '-', with ':' and '/' replaced by '_'."""
    s = f"{oracle}-{impl}-{strategy}-{precision}-{generator}"
    return s.replace(":", "_").replace("/", "_")


def _points(generator: str, n: int, rng: np.random.Generator) -> np.ndarray:
    if generator == "sphere":
        p = rng.normal(size=(n, 3))
        return p / np.linalg.norm(p, axis=1, keepdims=True)
    if generator == "coplanar":
        return np.c_[rng.uniform(-1, 1, size=(n, 2)), 1e-9 * rng.normal(size=n)]
    if generator == "grid":
        g = np.arange(3.0)
        return np.array(np.meshgrid(g, g, g)).reshape(3, -1).T[:n]
    return rng.uniform(-1, 1, size=(n, 3))


def make_fixture_run(run_dir: str | Path, *, seed: int = 0, kind: str = "compare",
                     strategies: tuple[str, ...] = ("talk", "qhull", "absolute", "exact"),
                     cases_per_cell: int = 24, impls: tuple[str, ...] | None = None,
                     with_mutants: bool = True, run_id: str | None = None,
                     started: float = 1.8e9) -> Path:
    """Write a fixture run folder; return its path. ``impls`` set → cells are impls (leaderboard)."""
    run_dir = Path(run_dir)
    (run_dir / "corpus").mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    run_id = run_id or run_dir.name
    cells = [("qhlab", s, "float32") for s in strategies] if not impls else \
        [(i, "talk" if i == "qhlab" else "-", "float32" if i == "qhlab" else "-") for i in impls]
    fail_p = {c: 0.05 + 0.5 * k / max(1, len(cells) - 1) for k, c in enumerate(cells)}
    db = sqlite3.connect(run_dir / "results.sqlite")
    db.executescript(SCHEMA)
    cells_out: dict[str, dict] = {}
    corpus_written: dict[str, str] = {}
    case_id = 0
    total_seconds = 0.0
    for impl, strat, prec in cells:
        label = impl if impls else strat
        cell = {"cases": 0, "failed_cases": 0, "failures": {}, "warnings": {}, "crashes": 0, "hangs": 0,
                "errors": 0, "seconds": 0.0, "points": 0,
                "quality": {}}
        for ci in range(cases_per_cell):
            gen = GENERATORS[ci % len(GENERATORS)]
            n = int(rng.integers(8, 40))
            secs = float(n * (2e-6 if strat != "exact" else 9e-6) * (1 + rng.uniform()))
            failing = rng.uniform() < fail_p[(impl, strat, prec)] * (2.0 if gen == "coplanar" else 0.6)
            oracle = ORACLES[int(rng.integers(len(ORACLES)))] if failing else None
            q = {"exact_faces": int(rng.integers(4, 12)), "exact_vertices": int(rng.integers(4, 12)),
                 "containment_eps": float(rng.uniform(0, 2)), "containment_abs": float(rng.uniform(0, 1e-6)),
                 "volume_rel_err": float(rng.uniform(0, 1e-5)), "slivers": int(rng.integers(0, 2)),
                 "lost": int(rng.integers(0, 2))}
            case_id += 1
            status = "ok" if gen != "coplanar" or failing else "degenerate"
            db.execute("INSERT INTO cases VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                       (case_id, run_id, ci, gen, n, json.dumps({"scale": 1.0}), json.dumps([]),
                        impl, strat, prec, status, 3 if status == "ok" else 2, secs, 8, 12,
                        1e-6, int(failing), json.dumps(q)))
            cell["cases"] += 1
            cell["seconds"] += secs
            cell["points"] += n
            total_seconds += secs
            for k, v in q.items():
                cell["quality"].setdefault(k, []).append(v)
            if not failing:
                continue
            cell["failed_cases"] += 1
            cell["failures"][oracle] = cell["failures"].get(oracle, 0) + 1
            sig = signature_of(oracle, impl, strat, prec, gen)
            msg = f"{oracle}: vertex 3 is {rng.uniform(1, 9):.2f} eps beyond face 1"
            if sig not in corpus_written:
                pts = _points(gen, 10, rng)
                sha = hashlib.sha1(pts.tobytes()).hexdigest()
                d = run_dir / "corpus" / sig
                d.mkdir(parents=True, exist_ok=True)
                np.save(d / f"{sha}.npy", pts)
                entry = {"signature": sig,
                         "findings": [{"oracle": oracle, "severity": "error", "message": msg,
                                       "measure": 3.0, "elements": {"points": [3], "faces": [[0, 1, 2]]}}],
                         "generator": gen, "params": {"scale": 1.0}, "seed": seed,
                         "transforms": [], "strategy": strat, "precision": prec, "impl": impl,
                         "versions": {"qhlab": "0.1.0"}, "minimized_from": n,
                         "faces": [[0, 1, 2], [0, 2, 4]],
                         "replay": f"qhlab replay corpus/{sig}/{sha}.json"}
                (d / f"{sha}.json").write_text(json.dumps(entry, indent=1))
                corpus_written[sig] = str(Path("corpus") / sig / f"{sha}.json")
            db.execute("INSERT INTO findings(run_id, case_id, case_index, generator, impl, strategy,"
                       " precision, oracle, severity, message, measure, signature, new, corpus_path)"
                       " VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                       (run_id, case_id, ci, gen, impl, strat, prec, oracle, "error", msg, 3.0, sig,
                        1, corpus_written[sig]))
        cells_out[label] = cell
    db.execute("INSERT INTO runs VALUES (?,?,?,?,?,?)",
               (run_id, kind, started, total_seconds, seed, json.dumps({"strategies": list(strategies)})))
    db.commit()
    db.close()

    def _cell_json(c: dict) -> dict:
        out = {k: v for k, v in c.items() if k not in ("quality", "seconds", "points")}
        out["quality"] = {k: {"mean": float(np.mean(v)), "max": float(np.max(v))}
                          for k, v in c["quality"].items()}
        out["seconds_per_case"] = c["seconds"] / c["cases"]
        out["seconds_per_point"] = c["seconds"] / c["points"]
        return out

    n_findings = sum(sum(c["failures"].values()) for c in cells_out.values())
    summary = {"cases": sum(c["cases"] for c in cells_out.values()), "findings": n_findings,
               "signatures": len(corpus_written), "seconds": total_seconds,
               "impl": ",".join(sorted({c[0] for c in cells})), "seed": seed, "kind": kind,
               "run_id": run_id}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=1))
    key = "impls" if impls else "strategies"
    (run_dir / ("leaderboard.json" if impls else "compare.json")).write_text(
        json.dumps({key: {k: _cell_json(c) for k, c in cells_out.items()}}, indent=1))
    if with_mutants:
        (run_dir / "mutants.json").write_text(json.dumps({
            "skip_horizon_check": {"detected": True, "seconds_to_detect": 0.8, "oracle": "integrity",
                                   "case": 3},
            "flip_orientation": {"detected": True, "seconds_to_detect": 0.1, "oracle": "orientation",
                                 "case": 0},
            "eps_times_10": {"detected": False, "seconds_to_detect": None, "oracle": None,
                             "case": None}}, indent=1))
    return run_dir
