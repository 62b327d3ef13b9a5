"""Render a run folder into ``report.html`` (self-contained) and ``summary.md`` (for CI logs).

Reads only what the harness wrote (CONTRACTS.md): ``summary.json``, ``results.sqlite``,
``corpus/<signature>/*.json|.npy``, ``compare.json``, ``leaderboard.json``, ``mutants.json``; each
is optional and its section is left out when the file is absent. Figures are matplotlib (Agg) PNGs
embedded as base64 ``data:`` URIs, so the page needs no network and no other file. Every number in
the compare/leaderboard tables is the JSON's own count (rates are count/cases, intervals Wilson 95 %).
Both files are written atomically (temporary file, then rename).
"""
from __future__ import annotations

import json
import os
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path

import jinja2
import numpy as np

from . import figures
from .history import default_history_path, load_history, record_run
from .stats import wilson_interval

MAX_DRAWN_SIGNATURES = 40  # each drawing is ~30 kB of PNG; beyond this, signatures are listed only


# --- formatting ---------------------------------------------------------------------------------

def fmt_rate(k: int, n: int) -> str:
    """``k/n`` as a percentage with one decimal ("12.5%"); "–" when n == 0."""
    return f"{100.0 * k / n:.1f}%" if n else "–"


def fmt_ci(k: int, n: int) -> str:
    lo, hi = wilson_interval(k, n)
    return f"[{100 * lo:.1f}, {100 * hi:.1f}]%"


def fmt_seconds(s: float | None) -> str:
    """Seconds with an SI unit chosen so the mantissa is ≥ 1 (3 significant digits)."""
    if s is None or not np.isfinite(s):
        return "–"
    for unit, f in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if abs(s) >= f or unit == "ns":
            return f"{s / f:.3g} {unit}"
    return f"{s:.3g} s"


def fmt_num(x) -> str:
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        return f"{x:.3g}" if np.isfinite(x) else "–"
    return str(x)


# --- loading ------------------------------------------------------------------------------------

def _read_json(path: Path):
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: not valid JSON ({e})") from None


def _query(db: Path, sql: str) -> list[tuple]:
    if not db.exists():
        return []
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        return con.execute(sql).fetchall()
    except sqlite3.DatabaseError:
        return []
    finally:
        con.close()


def _cell_labels(rows: list[tuple[str, str, str]]) -> dict[tuple[str, str, str], str]:
    """Short label for each (impl, strategy, precision): only the parts that vary across the run."""
    vary = [len({r[i] for r in rows}) > 1 for i in range(3)]
    if not any(vary):
        vary = [False, True, False]
    # A peer's strategy/precision is "-": leave it out of the label rather than print "qhull/-/-".
    return {r: "/".join(str(r[i]) for i in range(3) if vary[i] and r[i] not in ("-", ""))
            or str(r[0]) for r in rows}


@dataclass
class Cell:
    """One column of a comparison (a strategy, or an impl): counts straight from the JSON."""
    label: str
    cases: int
    failed: int
    failures: dict[str, int]
    crashes: int = 0
    hangs: int = 0
    errors: int = 0
    quality: dict = field(default_factory=dict)
    seconds_per_case: float | None = None
    seconds_per_point: float | None = None

    @property
    def rate(self) -> str:
        return fmt_rate(self.failed, self.cases)

    @property
    def ci(self) -> str:
        return fmt_ci(self.failed, self.cases)


def _num(x, default=0):
    return x if isinstance(x, (int, float)) and not isinstance(x, bool) else default


def _cells(table: dict) -> list[Cell]:
    """Cells of compare.json ``strategies`` or leaderboard.json ``impls``.

    ``failed_cases`` (cases with at least one finding) is used when present; otherwise the largest
    per-oracle count, a lower bound, since one case can fail several oracles.
    """
    out = []
    for label, c in table.items():
        if not isinstance(c, dict):
            raise ValueError(f"cell {label!r}: expected an object, got {type(c).__name__}")
        cases = int(_num(c.get("cases")))
        failures = {str(k): int(_num(v)) for k, v in (c.get("failures") or {}).items()}
        failed = c.get("failed_cases")
        failed = int(failed) if isinstance(failed, (int, float)) else max(failures.values(), default=0)
        speed = c.get("speed") if isinstance(c.get("speed"), dict) else c
        out.append(Cell(str(label), cases, min(failed, cases) if cases else failed, failures,
                        int(_num(c.get("crashes"))), int(_num(c.get("hangs"))),
                        int(_num(c.get("errors"))), dict(c.get("quality") or {}),
                        speed.get("seconds_per_case"), speed.get("seconds_per_point")))
    return out


def _quality_value(q, which: str):
    """A quality entry is a number or {"mean":…, "max":…}; return the ``which`` part or None."""
    if isinstance(q, dict):
        v = q.get(which)
        if v is None and which == "max":
            v = q.get("worst")
        return v if isinstance(v, (int, float)) else None
    return q if isinstance(q, (int, float)) and which == "mean" else None


def _element_sets(findings: list[dict]) -> tuple[list[int], list[list[int]]]:
    """Offending points and faces named by corpus findings' optional ``elements``."""
    pts: list[int] = []
    fcs: list[list[int]] = []
    for f in findings:
        el = f.get("elements")
        if isinstance(el, dict):
            pts += [int(i) for i in el.get("points", []) + el.get("vertices", []) if _is_int(i)]
            fcs += [[int(i) for i in fc] for fc in el.get("faces", []) if isinstance(fc, list)]
        elif isinstance(el, list):
            for e in el:
                if _is_int(e):
                    pts.append(int(e))
                elif isinstance(e, list) and all(_is_int(i) for i in e):
                    fcs.append([int(i) for i in e])
    return sorted(set(pts)), fcs


def _join(x) -> str:
    """summary.json's ``impl`` is a string, or a list when a run had several."""
    return ", ".join(map(str, x)) if isinstance(x, (list, tuple)) else str(x or "")


def _is_int(x) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool)


def _signatures(run_dir: Path, draw: bool) -> list[dict]:
    """One entry per finding signature: counts from results.sqlite plus its corpus entries."""
    db = run_dir / "results.sqlite"
    rows = _query(db, "SELECT signature, oracle, impl, strategy, precision, generator, COUNT(*),"
                      " MIN(message), MAX(new), MIN(corpus_path) FROM findings"
                      " WHERE COALESCE(severity, 'error') != 'warning'"   # warnings are no failures
                      " GROUP BY signature ORDER BY COUNT(*) DESC, signature")
    sigs: dict[str, dict] = {}
    for sig, oracle, impl, strat, prec, gen, count, msg, new, cpath in rows:
        if sig:
            sigs[sig] = {"signature": sig, "oracle": oracle, "impl": impl, "strategy": strat,
                         "precision": prec, "generator": gen, "count": count, "message": msg,
                         "new": bool(new), "entries": []}
    corpus = run_dir / "corpus"
    if corpus.is_dir():
        for d in sorted(p for p in corpus.iterdir() if p.is_dir()):
            s = sigs.setdefault(d.name, {"signature": d.name, "oracle": "", "impl": "",
                                         "strategy": "", "precision": "", "generator": "",
                                         "count": 0, "message": "", "new": False, "entries": []})
            for j in sorted(d.glob("*.json")):
                meta = _read_json(j) or {}
                npy = j.with_suffix(".npy")
                pts = np.load(npy) if npy.exists() else None
                finds = [f for f in meta.get("findings", []) if isinstance(f, dict)]
                s["entries"].append({"file": str(j.relative_to(run_dir)), "meta": meta,
                                     "points": pts, "findings": finds,
                                     "role": str(meta.get("role", "")),
                                     "n_points": None if pts is None else int(len(pts)),
                                     "replay": meta.get("replay", f"qhlab replay {j}")})
                if not s["oracle"] and finds:
                    s["oracle"] = finds[0].get("oracle", "")
                    s["message"] = finds[0].get("message", "")
                for k in ("impl", "strategy", "precision", "generator"):
                    s[k] = s[k] or meta.get(k, "")
            if not s["count"]:  # no results.sqlite rows (e.g. a mutants run): count its cases
                s["count"] = sum(e["meta"].get("role") != "minimized" for e in s["entries"]) \
                    or len(s["entries"])
    out = list(sigs.values())
    for i, s in enumerate(out):
        s["figure"] = None
        s["figure_error"] = None  # the template reads both (StrictUndefined)
        # The harness keeps a case's original beside its minimized form: show the minimized first.
        s["entries"].sort(key=lambda e: (e["meta"].get("role") != "minimized", e["file"]))
        e = next((e for e in s["entries"] if e["points"] is not None), None)
        s["n_points"] = None if e is None else int(len(e["points"]))
        s["from_points"] = None
        if e is not None:
            shrink = e["meta"].get("shrink") if isinstance(e["meta"].get("shrink"), dict) else {}
            src = shrink.get("original_points", e["meta"].get("minimized_from"))
            s["from_points"] = int(src) if _is_int(src) and src != s["n_points"] else None
        if draw and e is not None and i < MAX_DRAWN_SIGNATURES:
            hot_p, hot_f = _element_sets(e["findings"])
            faces = e["meta"].get("faces")
            faces = faces if isinstance(faces, list) else None
            try:
                s["figure"] = figures.points_3d(e["points"], faces, hot_p, hot_f,
                                                f"{len(e['points'])} points", _outline(e["points"]))
            except Exception as err:  # an illustration: its failure must not cost the report
                s["figure_error"] = f"figure not drawn: {type(err).__name__}: {err}"
        elif draw and e is not None:
            s["figure_error"] = (f"figure not drawn: only the first {MAX_DRAWN_SIGNATURES} "
                                 "signatures are")
    return out


def _outline(points: np.ndarray) -> list[list[int]] | None:
    """Qhull's hull of the drawn points, as a grey reference outline; None when it has none."""
    p = np.asarray(points, float).reshape(-1, 3)
    if len(p) < 4 or not np.isfinite(p).all():
        return None
    try:
        from scipy.spatial import ConvexHull, QhullError

        return ConvexHull(p).simplices.tolist()
    except (QhullError, ValueError):
        return None


def _heatmap(run_dir: Path) -> dict | None:
    """Families × cells failure rate from results.sqlite (a case fails when it has a finding)."""
    rows = _query(run_dir / "results.sqlite",
                  "SELECT generator, impl, strategy, precision, COUNT(*),"
                  " SUM(CASE WHEN n_findings > 0 THEN 1 ELSE 0 END) FROM cases"
                  " GROUP BY generator, impl, strategy, precision ORDER BY MIN(id)")
    if not rows:
        return None
    # Columns in the order the cells were asked for (summary.json ``cells``, the command line's
    # order), else the order the run first recorded them (which is completion order).
    keys = list(dict.fromkeys((r[1] or "", r[2] or "", r[3] or "") for r in rows))
    try:
        asked = [(c.get("impl", ""), c.get("strategy", ""), c.get("precision", "")) for c in
                 json.loads((run_dir / "summary.json").read_text()).get("cells") or []]
    except (OSError, ValueError, AttributeError):
        asked = []
    keys.sort(key=lambda k: asked.index(k) if k in asked else len(asked))
    labels = _cell_labels(keys)
    cols = list(dict.fromkeys(labels[k] for k in keys))
    fams = sorted({r[0] or "?" for r in rows})
    counts = np.zeros((len(fams), len(cols)))
    failed = np.zeros_like(counts)
    for gen, impl, strat, prec, n, k in rows:
        i, j = fams.index(gen or "?"), cols.index(labels[(impl or "", strat or "", prec or "")])
        counts[i, j] += n
        failed[i, j] += k or 0
    with np.errstate(invalid="ignore", divide="ignore"):
        rate = np.where(counts > 0, failed / np.maximum(counts, 1), np.nan)
    totals = [{"label": c, "cases": int(counts[:, j].sum()), "failed": int(failed[:, j].sum()),
               "rate": fmt_rate(int(failed[:, j].sum()), int(counts[:, j].sum())),
               "ci": fmt_ci(int(failed[:, j].sum()), int(counts[:, j].sum()))}
              for j, c in enumerate(cols)]
    if len(cols) == 1:
        fig = figures.family_bars(fams, [int(k) for k in failed[:, 0]], [int(n) for n in counts[:, 0]],
                                  f"failure rate per family: {cols[0]}")
    else:
        fig = figures.heatmap(fams, cols, rate, counts, "failure rate: family × cell")
    return {"figure": fig, "families": fams, "cols": cols, "totals": totals}


def _comparison(cells: list[Cell], what: str) -> dict:
    labels = [c.label for c in cells]
    oracles = sorted({o for c in cells for o in c.failures})
    lows, highs = zip(*(wilson_interval(c.failed, c.cases) for c in cells)) if cells else ((), ())
    figs = [figures.rate_bars(labels, [c.failed / c.cases if c.cases else 0.0 for c in cells],
                              list(lows), list(highs), f"failure rate per {what} (Wilson 95 %)")]
    qkeys = sorted({k for c in cells for k in c.quality})
    qrows = [{"key": k, "values": [(fmt_num(_quality_value(c.quality.get(k), "mean")),
                                    fmt_num(_quality_value(c.quality.get(k), "max"))) for c in cells]}
             for k in qkeys]
    for k, ylabel in (("containment_eps", "containment (ε)"),
                      ("volume_rel_err", "relative volume error")):
        if k in qkeys:
            series = {"mean": [_quality_value(c.quality.get(k), "mean") for c in cells],
                      "worst": [_quality_value(c.quality.get(k), "max") for c in cells]}
            figs.append(figures.metric_bars(labels, series, f"quality: {k}", ylabel))
    if any(c.seconds_per_case is not None for c in cells):
        figs.append(figures.metric_bars(
            labels, {"per case": [c.seconds_per_case for c in cells]},
            "speed: seconds per case", "seconds"))
    if any(c.seconds_per_point is not None for c in cells):
        figs.append(figures.metric_bars(
            labels, {"per point": [c.seconds_per_point for c in cells]},
            "speed: seconds per point", "seconds"))
    return {"cells": cells, "oracles": oracles, "figures": figs, "quality": qrows,
            "fmt_rate": fmt_rate, "fmt_seconds": fmt_seconds, "verdict": _verdict(cells, what)}


def _verdict(cells: list[Cell], what: str) -> list[str]:
    """At-a-glance lines: which cell fails least, which most, costs least quality, runs fastest."""
    run = [c for c in cells if c.cases]
    if not run:
        return []
    out = []
    best = min(run, key=lambda c: (c.failed / c.cases, c.label))
    worst = max(run, key=lambda c: (c.failed / c.cases, c.label))
    out.append(f"fewest failures: {best.label} ({best.failed}/{best.cases} = {best.rate}, "
               f"95 % CI {best.ci})")
    if worst is not best and worst.failed:
        top = max(worst.failures.items(), key=lambda kv: kv[1], default=None)
        out.append(f"most failures: {worst.label} ({worst.failed}/{worst.cases} = {worst.rate}"
                   + (f", mostly {top[0]}" if top else "") + ")")
    lows = [(c, _quality_value(c.quality.get("containment_eps"), "max")) for c in run]
    lows = [(c, v) for c, v in lows if v is not None]
    if lows:
        c, v = min(lows, key=lambda cv: cv[1])
        out.append(f"tightest hull: {c.label} (worst containment {fmt_num(v)} ε)")
    speeds = [c for c in run if c.seconds_per_case is not None]
    if speeds:
        f = min(speeds, key=lambda c: c.seconds_per_case)
        s = max(speeds, key=lambda c: c.seconds_per_case)
        ratio = s.seconds_per_case / f.seconds_per_case if f.seconds_per_case else float("inf")
        out.append(f"fastest: {f.label} ({fmt_seconds(f.seconds_per_case)} per case; "
                   f"slowest {s.label} is {ratio:.2g}× slower)")
    return out


def _case_label(case, run_dir: Path | None) -> str:
    """A corpus path relative to the run folder when inside it (short, and valid after a copy)."""
    if isinstance(case, str) and run_dir is not None:
        try:
            return str(Path(case).resolve().relative_to(Path(run_dir).resolve()))
        except ValueError:
            return case
    return fmt_num(case)


def _mutants(data: dict, run_dir: Path | None = None) -> list[dict]:
    out = []
    for name, m in sorted(data.items()):
        m = m if isinstance(m, dict) else {}
        out.append({"mutant": name, "detected": bool(m.get("detected")),
                    "seconds": fmt_seconds(m.get("seconds_to_detect")) if m.get("detected") else "–",
                    "oracle": m.get("oracle") or "–", "case": _case_label(m.get("case"), run_dir)})
    return out


def _history(history: Path | None) -> dict | None:
    if history is None:
        return None
    runs = load_history(history)
    if not runs:
        return None
    import time as _time

    def when(r) -> str:  # short x labels (a run id cut to 15 chars lost its start)
        try:
            return f"{_time.strftime('%m-%d %H:%M', _time.gmtime(float(r.stamp)))} {r.kind}"
        except (TypeError, ValueError, OverflowError):
            return str(r.run_id)[:16]

    fig = figures.history_trend([when(r) for r in runs], [r.cases_per_s for r in runs],
                                [r.signatures for r in runs], [r.new_signatures for r in runs],
                                [r.known_signatures for r in runs])
    return {"runs": runs[-20:][::-1], "figure": fig, "path": str(history), "n": len(runs)}


# --- entry point --------------------------------------------------------------------------------

def _env() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(Path(__file__).parent / "templates"),
                             autoescape=jinja2.select_autoescape(["html.j2", "html"], default_for_string=True, default=False),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters["num"] = fmt_num
    env.filters["secs"] = fmt_seconds
    return env


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def build_context(run_dir: str | Path, *, history: str | Path | None = None,
                  draw: bool = True) -> dict:
    """Everything the templates show, from the run folder (and the history database, if any)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ValueError(f"run folder {run_dir} does not exist")
    summary = _read_json(run_dir / "summary.json") or {}
    if not isinstance(summary, dict):
        raise ValueError(f"{run_dir / 'summary.json'}: expected an object")
    run = _query(run_dir / "results.sqlite", "SELECT run_id, kind, seconds, seed FROM runs LIMIT 1")
    compare = _read_json(run_dir / "compare.json")
    leader = _read_json(run_dir / "leaderboard.json")
    mutants = _read_json(run_dir / "mutants.json")
    if not (summary or run or compare or leader or mutants):
        raise ValueError(f"{run_dir} holds no run files (summary.json, results.sqlite, compare.json, "
                         "leaderboard.json, mutants.json)")
    cases = int(_num(summary.get("cases")))
    seconds = float(_num(summary.get("seconds"), 0.0))
    ctx = {
        "run_id": str(summary.get("run_id") or (run[0][0] if run else run_dir.resolve().name)),
        "kind": str(summary.get("kind") or (run[0][1] if run else "")),
        "summary": summary,
        "headline": {"cases": cases, "findings": int(_num(summary.get("findings"))),
                     "signatures": int(_num(summary.get("signatures"))), "seconds": seconds,
                     # built but not judged (judge timeout/crash warnings): no verdict, no failure
                     "unjudged": int(_num(summary.get("unjudged"))),
                     "cases_per_s": cases / seconds if seconds > 0 else None,
                     "impl": _join(summary.get("impl", "")), "seed": summary.get("seed", "")},
        "heatmap": _heatmap(run_dir),
        "signatures": _signatures(run_dir, draw),
        "compare": None, "leaderboard": None, "mutants": None,
        "history": _history(Path(history) if history else None),
    }
    # Cells in the order the run used them (the heatmap's columns), not the JSON's key order.
    # A leaderboard labels qhlab by impl alone while the heatmap says qhlab/talk/float64: match
    # on the first part too.
    order: dict[str, int] = {}
    for i, col in enumerate(ctx["heatmap"]["cols"] if ctx["heatmap"] else []):
        order.setdefault(col, i)
        order.setdefault(col.split("/")[0], i)

    def ordered(cells: list[Cell]) -> list[Cell]:
        return sorted(cells, key=lambda c: order.get(c.label, len(order)))

    if compare is not None:
        if not isinstance(compare, dict) or not isinstance(compare.get("strategies"), dict):
            raise ValueError(f"{run_dir / 'compare.json'}: expected {{\"strategies\": {{name: ...}}}}")
        ctx["compare"] = _comparison(ordered(_cells(compare["strategies"])), "strategy")
    if leader is not None:
        table = leader.get("impls") if isinstance(leader, dict) else None
        if not isinstance(table, dict):
            raise ValueError(f"{run_dir / 'leaderboard.json'}: expected {{\"impls\": {{name: ...}}}}")
        ctx["leaderboard"] = _comparison(ordered(_cells(table)), "implementation")
    if mutants is not None:
        if not isinstance(mutants, dict):
            raise ValueError(f"{run_dir / 'mutants.json'}: expected {{mutant: {{...}}}}")
        ctx["mutants"] = _mutants(mutants, run_dir)
    return ctx


def write_report(run_dir: str | Path, *, history: str | Path | bool | None = None) -> Path:
    """Write ``run_dir/report.html`` and ``run_dir/summary.md``; return the HTML path.

    ``history``: the run-history database this run is appended to (and whose trends the report
    shows); None → ``default_history_path(run_dir)`` (``runs/history.sqlite`` for ``runs/<stamp>``
    or ``$QHLAB_HISTORY``); False → no history.
    """
    run_dir = Path(run_dir)
    hist: Path | None = None
    if history is not False:
        hist = default_history_path(run_dir) if history in (None, True) else Path(history)
        if (run_dir / "summary.json").exists() or (run_dir / "results.sqlite").exists():
            record_run(run_dir, hist)
    ctx = build_context(run_dir, history=hist)
    env = _env()
    out = run_dir / "report.html"
    _write_atomic(out, env.get_template("report.html.j2").render(**ctx))
    _write_atomic(run_dir / "summary.md", env.get_template("summary.md.j2").render(**ctx))
    return out
