"""The campaign engine: cases × cells through isolated workers, findings to disk, shrinking.

``run_campaign(cfg) -> CampaignResult`` is the whole engine; ``fuzz`` (one cell), ``compare``
(strategy × precision cells) and any other multi-cell command are configurations of it.

Per task (case_index, cell) the order of effects is fixed, so ``kill -9`` at any point loses no
finding and a rerun with the same ``out`` resumes:
1. the worker result arrives (or the pool turns a dead/stuck worker into a crash/hang result:
   an error while the hull was being built, a ``judge_crash``/``judge_timeout`` warning with the
   build's status once it was built, which is stored and counted as ``unjudged`` but never
   becomes a signature or a shrink job);
2. if it has findings: ``out/findings/<case>-<cell>.npy`` then ``.json`` are written atomically;
3. each finding whose signature is new gets its original corpus entry (atomic) and a shrink job;
4. the case row and finding rows are committed to ``results.sqlite`` — from then on the task is
   done and a rerun skips it.
Shrink trials run in the same workers (a crash case shrinks too) with priority over new cases,
but while cases are still drawn they leave one worker to them (when there are two or more). Each
shrink job is bounded by ``shrink_seconds`` from its first trial, and all shrinking ends at most
``shrink_seconds`` after drawing stops (jobs cut short keep their best so far; jobs never started
are listed in ``summary.json`` ``unfinished_shrinks`` and resume on a rerun). When a job ends, the
minimized entry is written beside the original (``minimized_from``).

Cases are seed-addressed: case ``i`` of seed ``K`` comes from ``case_source(K, i, generators)``,
a pure function, so any machine can run any slice of a campaign.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import time
import uuid
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from qhlab.harness import atomic, corpus
from qhlab.harness.cells import HARNESS_ORACLES, Cell, signature
from qhlab.harness.executors import make_pool
from qhlab.harness.shrink import ShrinkJob, defect_kind, recorded_kind, same_defect
from qhlab.harness.store import Store
from qhlab.harness.worker import DEFAULT_CHECKER, judging_checker, load_function

DEFAULT_CASE_SOURCE = "qhlab.generators.cases:draw_case"


def check_cell(cell: Cell) -> None:
    """ValueError if ``cell`` names an unknown hull, strategy or precision (checked in the
    parent, before any worker starts, so a typo is one clear message, not N error findings)."""
    from qhlab.harness.adapters import get_adapter

    if cell.impl == "qhlab":
        try:
            from qhlab.hull_impl import PRECISIONS, STRATEGIES
        except ImportError as e:
            raise ValueError(f"--impl qhlab: the hull is not importable ({e})") from e
        if cell.strategy not in STRATEGIES:
            raise ValueError(f"--strategy {cell.strategy!r}: expected one of {', '.join(STRATEGIES)}")
        if cell.precision not in PRECISIONS:
            raise ValueError(f"--precision {cell.precision!r}: expected one of {', '.join(PRECISIONS)}")
        mutant = dict(cell.options).get("mutant")
        if mutant is not None:
            try:
                from qhlab.hull_impl import MUTANTS
            except ImportError as e:
                raise ValueError(f"mutant {mutant!r}: the hull has no MUTANTS ({e})") from e
            if mutant not in MUTANTS:
                raise ValueError(f"unknown mutant {mutant!r}: expected one of "
                                 f"{', '.join(MUTANTS) or '(none built in)'}")
    try:
        get_adapter(cell.impl, strategy=cell.strategy, precision=cell.precision,
                    tolerance=cell.tolerance, options=dict(cell.options) or None)
    except ImportError as e:
        raise ValueError(f"--impl {cell.impl!r}: {e}") from e


def check_run_settings(jobs: int, timeout: float, executor: str, scheduler: str | None,
                       judge_timeout: float | None = None) -> None:
    """ValueError naming the option when a setting every campaign kind shares is bad."""
    if int(jobs) < 1:
        raise ValueError(f"--jobs must be >= 1, got {jobs}")
    if not timeout > 0:
        raise ValueError(f"--timeout must be > 0, got {timeout}")
    if judge_timeout is not None and not judge_timeout > 0:
        raise ValueError(f"--judge-timeout must be > 0, got {judge_timeout}")
    from qhlab.harness.executors import EXECUTORS

    if executor not in EXECUTORS:
        raise ValueError(f"--executor {executor!r}: expected one of {', '.join(EXECUTORS)}")
    if scheduler and executor != "dask":
        raise ValueError("--scheduler needs --executor dask")


@dataclass
class CampaignConfig:
    """Everything a campaign needs; ``out`` is its run folder (created; reused to resume)."""

    out: Path
    seed: int = 1
    seconds: float = 60.0              # budget for drawing new cases (shrinking may run past it)
    cases: int | None = None           # stop after this many case indices (None: time only)
    jobs: int = 2
    cells: list[Cell] = field(default_factory=lambda: [Cell()])
    generators: list[str] | None = None
    timeout: float = 10.0              # per task until its hull is built; longer is a hang
    # per task from the build's end, for the oracles; longer is a judge_timeout warning (the
    # hull is not blamed). None: the same as ``timeout``.
    judge_timeout: float | None = None
    shrink: bool = True
    shrink_seconds: float = 20.0       # per new signature
    case_source: str = DEFAULT_CASE_SOURCE
    checker: str = DEFAULT_CHECKER
    # With the default checker, a build whose status is "failed" (the hull's own self-check
    # tripped: no hull) is a ``self_check`` finding, so it is stored, shrunk and replayed like
    # any other break (a library that raises instead is an ``error`` finding). The checker is
    # swapped for SELF_CHECK_CHECKER when the config is made; False keeps plain ``check``,
    # under which such a build is only counted (``failed_status``).
    self_check: bool = True
    kind: str = "fuzz"
    quality: bool = False              # ask the worker for quality measures (compare)
    known: list[Path] = field(default_factory=list)  # corpora whose signatures are not new
    report: bool = True
    sys_path: list[str] = field(default_factory=list)
    executor: str = "local"            # local | dask (see executors.py)
    scheduler: str | None = None       # dask scheduler address; None: a LocalCluster
    # Called (in the parent) when every cell of case index ``i`` has its result, as
    # ``stop_when(i, {cell.key: worker result})``; True stops drawing new cases (tasks already
    # queued or running finish, shrinking goes on). ``qhlab mutants`` stops at the first case on
    # which the mutated cell fails. Not part of the identity: a resume may use another one.
    stop_when: Callable[[int, dict], bool] | None = None

    def __post_init__(self) -> None:
        self.checker = judging_checker(self.checker, self.self_check)

    def validate(self) -> None:
        if not self.cells:
            raise ValueError("a campaign needs at least one cell (impl, strategy, precision)")
        keys = [c.key for c in self.cells]
        if len(set(keys)) != len(keys):
            raise ValueError(f"duplicate cells: {keys}")
        if self.cases is None and not self.seconds > 0:
            raise ValueError(f"--seconds must be > 0 (got {self.seconds}) unless --cases is given")
        if self.cases is not None and self.cases < 0:
            raise ValueError(f"--cases must be >= 0, got {self.cases}")
        check_run_settings(self.jobs, self.timeout, self.executor, self.scheduler,
                           self.judge_timeout)
        for p in reversed(self.sys_path):  # the parent imports user code the way workers do
            if str(p) not in sys.path:
                sys.path.insert(0, str(p))
        for c in self.cells:
            check_cell(c)
        for spec in (self.case_source, self.checker):
            load_function(spec)  # fail early, in the parent, with a clear message

    def identity(self) -> dict:
        """What must match for a rerun into the same folder to be a resume."""
        return {"kind": self.kind, "seed": self.seed, "cells": [c.key for c in self.cells],
                "generators": self.generators, "case_source": self.case_source,
                "checker": self.checker}


@dataclass
class CampaignResult:
    out: Path
    run_id: str
    cases: int                 # distinct case indices recorded (all runs into ``out``)
    tasks: int                 # (case, cell) rows recorded
    findings: int
    signatures: dict           # signature -> {"count", "oracle", "new", "corpus"}
    new_signatures: list
    seconds: float
    summary: dict
    report: Path | None = None


def _case_dict(case: object, index: int) -> dict:
    g = lambda k, d=None: getattr(case, k, d) if not isinstance(case, dict) else case.get(k, d)
    points = np.asarray(g("points"), dtype=np.float64)
    # ``n`` is the row count (what timings per point need); ``n_requested`` is the generator's
    # size argument (what ``make_points`` needs), which structured families may not hit exactly.
    return {"case_index": index, "generator": str(g("generator", "unknown")),
            "n": int(len(points)), "n_requested": int(g("n", len(points)) or len(points)),
            "params": g("params", {}) or {},
            "transforms": list(g("transforms", []) or []), "case_seed": g("case_seed"),
            "points": points}


def reproduces(result: dict, oracle: str, kind: str | None = None) -> bool:
    """Does a worker result show the same defect: an error-severity finding of ``oracle`` of
    that ``kind`` (any kind when None)? (``shrink.same_defect``.)"""
    return same_defect(result["findings"], oracle, kind)


def _of_oracle(result: dict, oracle: str) -> dict:
    """The part of a result a corpus entry keeps: that oracle's error findings and the faces."""
    return {"findings": [f for f in result["findings"]
                         if f["oracle"] == oracle and f["severity"] == "error"],
            "faces": result.get("faces")}


def _cell_tag(cell: Cell) -> str:
    return hashlib.sha1(cell.key.encode()).hexdigest()[:8]


class _Campaign:
    def __init__(self, cfg: CampaignConfig, on_progress: Callable[[dict], None] | None) -> None:
        self.cfg = cfg
        self.on_progress = on_progress
        self.out = Path(cfg.out)
        self.corpus_dir = self.out / "corpus"
        self.find_dir = self.out / "findings"
        self.run_id = time.strftime("%Y%m%dT%H%M%S") + "-" + uuid.uuid4().hex[:6]
        self.source = load_function(cfg.case_source)
        self.known = corpus.signatures(self.corpus_dir)
        for k in cfg.known:
            self.known |= corpus.signatures(k)
        self.shrinks: dict[str, dict] = {}     # signature -> {job, meta, outstanding}
        self.stats = {"cases": 0, "tasks": 0, "findings": 0, "new": [], "shrunk": 0}
        self.interrupted = False
        self.stopped_at: int | None = None     # case index at which ``stop_when`` said stop
        self.unstarted: list[str] = []

    # -- set-up -----------------------------------------------------------------------------
    def _check_identity(self) -> None:
        ident_path = self.out / "campaign.json"
        ident = self.cfg.identity()
        if ident_path.exists():
            old = json.loads(ident_path.read_text())
            if old != ident:
                diff = {k: (old.get(k), v) for k, v in ident.items() if old.get(k) != v}
                raise ValueError(f"{self.out} holds a different campaign ({diff}); "
                                 "use another --out to start a new one")
        else:
            atomic.write_json(ident_path, ident)

    def _resume_shrinks(self) -> None:
        """Signatures whose original is stored but whose shrinking was cut short."""
        if not self.cfg.shrink or not self.corpus_dir.is_dir():
            return
        for folder in sorted(p for p in self.corpus_dir.iterdir() if p.is_dir()):
            metas = []
            for js in folder.glob("*.json"):
                try:
                    metas.append((js, json.loads(js.read_text())))
                except ValueError:
                    continue
            if len(metas) == 1 and metas[0][1].get("minimized_from") is None \
                    and metas[0][1].get("role") == "original":
                points, meta = corpus.load_entry(metas[0][0])
                self._start_shrink(folder.name, points, meta)

    # -- helpers ----------------------------------------------------------------------------
    def _payload(self, points: np.ndarray, cell: Cell) -> dict:
        return {"points": points, "cell": cell.to_dict(), "checker": self.cfg.checker,
                "quality": self.cfg.quality}

    def _entry_meta(self, sig: str, case: dict, cell: Cell, failing: dict) -> dict:
        meta = {"signature": sig, "findings": failing["findings"], "faces": failing.get("faces"),
                "generator": case["generator"],
                "params": case["params"], "seed": case["case_seed"],
                "transforms": case["transforms"], "strategy": cell.strategy,
                "precision": cell.precision, "impl": cell.impl, "tolerance": cell.tolerance,
                **({"options": dict(cell.options)} if cell.options else {}),
                "campaign_seed": self.cfg.seed, "case_index": case["case_index"],
                "n": case["n_requested"], "oracle": sig.split("-", 1)[0], "role": "original"}
        meta["kind"] = defect_kind(failing["findings"], meta["oracle"])
        if self.cfg.checker != DEFAULT_CHECKER:
            meta["checker"] = self.cfg.checker
        if self.cfg.sys_path and (cell.impl.startswith("user:") or "checker" in meta):
            # where the user's module was imported from: replay adds these folders
            meta["sys_path"] = [str(Path(p).resolve()) for p in self.cfg.sys_path]
        return meta

    def _start_shrink(self, sig: str, points: np.ndarray, meta: dict) -> None:
        if not self.cfg.shrink or sig in self.shrinks or len(points) == 0:
            return
        job = ShrinkJob(points, float("inf"))  # bounded from its first trial (see run)
        if job.done:
            return
        # the defect the shrink keeps: the entry's recorded kind (older entries: derived from
        # its findings' messages)
        kind = recorded_kind(meta, meta["oracle"])
        self.shrinks[sig] = {"job": job, "meta": meta, "outstanding": False,
                             "cell": Cell.from_dict(meta), "kind": kind}

    def _finish_shrink(self, sig: str) -> None:
        s = self.shrinks.pop(sig)
        job, meta = s["job"], s["meta"]
        if len(job.best) < len(job.original) or not np.array_equal(job.best, job.original):
            best = s.get("best") or {}
            m = {**meta, "role": "minimized", "minimized_from": corpus.points_sha1(job.original),
                 "findings": best.get("findings", meta["findings"]), "faces": best.get("faces"),
                 "shrink": {"trials": job.trials, "original_points": int(len(job.original)),
                            "points": int(len(job.best))}}
            corpus.write_entry(self.corpus_dir, job.best, m)
            self.stats["shrunk"] += 1

    def _progress(self, **extra) -> None:
        if self.on_progress:
            self.on_progress({**self.stats, "shrinking": len(self.shrinks), **extra})

    # -- handling results -------------------------------------------------------------------
    def _handle_case(self, case: dict, cell: Cell, result: dict) -> None:
        findings = result["findings"]
        cd = {k: v for k, v in case.items() if k != "points"}
        if findings:
            stem = f"{case['case_index']:07d}-{_cell_tag(cell)}"
            atomic.write_npy(self.find_dir / f"{stem}.npy", case["points"])
            atomic.write_json(self.find_dir / f"{stem}.json",
                              {"case": cd, "cell": cell.to_dict(), "result": result,
                               "run_id": self.run_id})
        rows = []
        for f in findings:
            sig = signature(f["oracle"], cell, case["generator"])
            failure = f["severity"] == "error"  # warnings are recorded, never a signature
            new = failure and sig not in self.known
            path = None
            if new:
                self.known.add(sig)
                self.stats["new"].append(sig)
            if new and len(case["points"]):  # (a case-source error has no points to keep)
                meta = self._entry_meta(sig, case, cell, _of_oracle(result, f["oracle"]))
                path = str(corpus.write_entry(self.corpus_dir, case["points"], meta))
                self._start_shrink(sig, case["points"], meta)
            rows.append({**f, "signature": sig, "new": new, "corpus_path": path})
        # the impl column holds the label, so cells that differ only by options stay apart
        self.store.add_case(self.run_id, case["case_index"], cd,
                            {**cell.to_dict(), "impl": cell.label}, result, rows)
        self.stats["tasks"] += 1
        self.stats["findings"] += sum(r["severity"] == "error" for r in rows)

    def _source_error(self, index: int, cells: list[Cell], e: Exception) -> None:
        """The case source raised: one ``error`` finding per cell, generator ``case_source``."""
        from qhlab.harness.worker import _error

        case = {"case_index": index, "generator": "case_source", "n": 0, "n_requested": 0,
                "params": {},
                "transforms": [], "case_seed": None, "points": np.zeros((0, 3))}
        for cell in cells:
            result = _error(f"{self.cfg.case_source}({self.cfg.seed}, {index}) raised "
                            f"{type(e).__name__}: {e}")
            self._handle_case(case, cell, result)
        self.stats["cases"] += 1

    def _handle_trial(self, sig: str, result: dict) -> None:
        s = self.shrinks[sig]
        s["outstanding"] = False
        reproduced = reproduces(result, s["meta"]["oracle"], s["kind"])
        if reproduced:
            s["best"] = _of_oracle(result, s["meta"]["oracle"])
        s["job"].feed(reproduced)
        if s["job"].done:
            self._finish_shrink(sig)

    # -- the loop ---------------------------------------------------------------------------
    def run(self) -> CampaignResult:
        cfg = self.cfg
        self.out.mkdir(parents=True, exist_ok=True)
        self._check_identity()
        self.store = Store(self.out / "results.sqlite")
        started = time.time()
        t0 = time.monotonic()
        self.store.start_run(self.run_id, cfg.kind, started, cfg.seed,
                             {**cfg.identity(), "seconds": cfg.seconds, "cases": cfg.cases,
                              "jobs": cfg.jobs, "timeout": cfg.timeout,
                              "judge_timeout": cfg.judge_timeout or cfg.timeout})
        done = self.store.done_tasks()
        self._resume_shrinks()
        deadline = t0 + cfg.seconds if cfg.seconds and cfg.seconds > 0 else float("inf")
        queue: list[tuple[dict, Cell]] = []
        cases_open: dict[int, int] = {}   # case_index -> tasks in flight or queued
        next_index = 0
        in_flight: dict[tuple, tuple] = {}
        case_results: dict[int, dict] = {}  # case_index -> {cell key: result} (for stop_when)
        trials_out = 0
        drawing_ended: float | None = None
        pool = make_pool(cfg.executor, cfg.jobs, cfg.timeout, list(cfg.sys_path), cfg.scheduler,
                         cfg.judge_timeout)
        try:
            while True:
                drawing = (time.monotonic() < deadline and self.stopped_at is None and
                           (cfg.cases is None or next_index < cfg.cases))
                # fill idle workers: shrink trials first (while cases are still being drawn,
                # they leave one worker to the cases), then case tasks
                now = time.monotonic()
                if not drawing and drawing_ended is None:
                    drawing_ended = now
                slots = pool.idle + pool.busy
                per_worker = getattr(pool, "depth", 1)  # slots one worker thread stands for
                cap = slots - per_worker if drawing and slots > per_worker else slots
                for sig, s in self.shrinks.items():
                    if pool.idle == 0 or trials_out >= cap:
                        break
                    if not s["outstanding"]:
                        if s["job"].deadline == float("inf"):  # its time bound starts now
                            s["job"].deadline = now + cfg.shrink_seconds
                        pool.submit(("trial", sig), self._payload(s["job"].candidate, s["cell"]))
                        s["outstanding"] = True
                        trials_out += 1
                while pool.idle and (queue or drawing):
                    if not queue:
                        i = next_index
                        next_index += 1
                        todo = [c for c in cfg.cells if (i, c.key) not in done]
                        if todo:
                            try:
                                case = _case_dict(self.source(cfg.seed, i, cfg.generators), i)
                            except Exception as e:  # a generator bug must not stop the campaign
                                self._source_error(i, todo, e)
                                continue
                            queue.extend((case, c) for c in todo)
                            cases_open[i] = len(todo)
                        drawing = (time.monotonic() < deadline and self.stopped_at is None and
                                   (cfg.cases is None or next_index < cfg.cases))
                        continue
                    case, cell = queue.pop(0)
                    tid = ("case", case["case_index"], cell.key)
                    in_flight[tid] = (case, cell)
                    pool.submit(tid, self._payload(case["points"], cell))
                if not in_flight and not queue and not drawing:
                    if not self.shrinks:
                        break
                    if time.monotonic() >= drawing_ended + cfg.shrink_seconds:
                        for sig in list(self.shrinks):  # out of time: keep the best so far
                            if self.shrinks[sig]["job"].trials == 0:
                                self.unstarted.append(sig)
                            self._finish_shrink(sig)
                        break
                for tid, result in pool.poll(0.2):
                    if tid[0] == "case":
                        case, cell = in_flight.pop(tid)
                        self._handle_case(case, cell, result)
                        ci = case["case_index"]
                        case_results.setdefault(ci, {})[cell.key] = result
                        cases_open[ci] -= 1
                        if cases_open[ci] == 0:
                            del cases_open[ci]
                            self.stats["cases"] += 1
                            got = case_results.pop(ci)
                            if cfg.stop_when is not None and self.stopped_at is None \
                                    and cfg.stop_when(ci, got):
                                self.stopped_at = ci
                    else:
                        trials_out -= 1
                        if tid[1] in self.shrinks:
                            self._handle_trial(tid[1], result)
                self._progress(elapsed=time.monotonic() - t0, seconds=cfg.seconds,
                               next_index=next_index, respawns=pool.respawns)
        except KeyboardInterrupt:  # Ctrl-C / SIGTERM: keep what is done, summarise, resumable
            self.interrupted = True
        finally:
            pool.close()
            seconds = time.monotonic() - t0
            self.store.finish_run(self.run_id, seconds)
        summary = build_summary(self.out, self.store, cfg, self.stats["new"])
        summary["interrupted"] = self.interrupted
        summary["stopped_at_case"] = self.stopped_at
        summary["unfinished_shrinks"] = sorted({*self.shrinks, *self.unstarted})
        atomic.write_json(self.out / "summary.json", summary)
        self.store.close()
        report = _write_report(self.out) if cfg.report else None
        return CampaignResult(self.out, self.run_id, summary["cases"], summary["tasks"],
                              summary["findings"], summary["by_signature"],
                              list(self.stats["new"]), seconds, summary, report)


def build_summary(out: Path, store: Store, cfg: CampaignConfig, new: list[str]) -> dict:
    """``summary.json`` (DESIGN §7 keys first); counts cover every run into ``out``."""
    q = store.query
    cases = q("SELECT COUNT(DISTINCT case_index) FROM cases")[0][0]
    tasks = q("SELECT COUNT(*) FROM cases")[0][0]
    findings = q("SELECT COUNT(*) FROM findings WHERE severity='error'")[0][0]
    warnings = q("SELECT COUNT(*) FROM findings WHERE severity!='error'")[0][0]
    seconds = q("SELECT COALESCE(SUM(seconds), 0) FROM runs")[0][0]
    by_sig = {}
    for sig, oracle, n in q("SELECT signature, oracle, COUNT(*) FROM findings"
                            " WHERE severity='error' GROUP BY signature"):
        entries = sorted(str(p) for p in (out / "corpus" / sig).glob("*.json"))
        by_sig[sig] = {"count": n, "oracle": oracle, "new": sig in new, "corpus": entries}
    by_oracle = dict(q("SELECT oracle, COUNT(*) FROM findings WHERE severity='error' GROUP BY oracle"))
    warn_oracle = dict(q("SELECT oracle, COUNT(*) FROM findings WHERE severity!='error'"
                         " GROUP BY oracle"))
    failed = q("SELECT COUNT(DISTINCT case_index) FROM cases WHERE n_findings > 0")[0][0]
    # tasks whose hull was built but whose judging overran or crashed (pool.py): a harness
    # warning, the only way a crash/hang finding is not an error
    unjudged = q("SELECT COUNT(DISTINCT case_id) FROM findings WHERE oracle IN ('crash', 'hang')"
                 " AND severity != 'error'")[0][0]
    by_gen = {g: {"tasks": n, "findings": 0, "seconds": s}
              for g, n, s in q("SELECT generator, COUNT(*), SUM(seconds) FROM cases GROUP BY generator")}
    for g, n in q("SELECT generator, COUNT(*) FROM findings WHERE severity='error' GROUP BY generator"):
        by_gen.setdefault(g, {"tasks": 0, "seconds": 0.0})["findings"] = n
    impls = list(dict.fromkeys(c.impl for c in cfg.cells))
    return {"cases": cases, "findings": findings, "signatures": len(by_sig), "seconds": seconds,
            "impl": impls[0] if len(impls) == 1 else impls, "seed": cfg.seed, "kind": cfg.kind,
            "tasks": tasks, "failed_cases": failed, "warnings": warnings,
            "warnings_by_oracle": warn_oracle, "cells": [c.to_dict() for c in cfg.cells],
            "strategies": list(dict.fromkeys(c.strategy for c in cfg.cells)),
            "precisions": list(dict.fromkeys(c.precision for c in cfg.cells)),
            "generators": cfg.generators, "new_signatures": list(new),
            "crashes": by_oracle.get("crash", 0), "hangs": by_oracle.get("hang", 0),
            "errors": by_oracle.get("error", 0), "unjudged": unjudged,
            "by_oracle": by_oracle, "by_generator": by_gen,
            "by_signature": by_sig, "cases_per_second": cases / seconds if seconds else 0.0,
            "runs": q("SELECT COUNT(*) FROM runs")[0][0]}


def _write_report(out: Path) -> Path | None:
    try:
        from qhlab.reports import write_report
    except ImportError:
        return None
    return write_report(out)


def run_campaign(cfg: CampaignConfig, on_progress: Callable[[dict], None] | None = None
                 ) -> CampaignResult:
    """Run (or resume) the campaign described by ``cfg``; see the module docstring."""
    cfg.validate()
    return _Campaign(cfg, on_progress).run()
