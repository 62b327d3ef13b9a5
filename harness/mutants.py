"""Detection power: how fast the lab catches each planted bug of a hull (``qhlab mutants``).

A *mutant* is the hull built with ``options={"mutant": NAME}`` (``qhlab.hull_impl.MUTANTS``
lists the names, each with a doc line; a ``user:MODULE:FUNCTION`` hull may list its own in
``MODULE.MUTANTS``). For every mutant one campaign runs two cells on the **same** cases: the
mutated hull and the unmutated one (same impl, strategy, precision). Case ``i`` of seed ``K`` is
the same in every mutant's campaign, so all mutants are judged on one case sequence.

Detection rule: the campaign stops drawing at the first case on which the mutated cell fails an
oracle that the unmutated cell passes on the same case (error findings only: severity
``warning`` is a quality note a correct hull may have, ``qhlab.oracles.findings``). So a mutant
that hangs where the unmutated hull leaves one point 3ε outside is detected (by ``hang``), but
one that fails the same oracle as the unmutated hull on that case is not. ``seconds_to_detect`` counts from the campaign's start (its ``runs`` row; workers'
start-up included) to the moment both results of the detecting case were in.
Every error finding of the unmutated hull is recorded (``summary.json["unmutated"]``), and
``qhlab mutants`` exits non-zero when there is any.
Crash and hang mutants are caught like any other hull's crash/hang: through the isolated
workers (``pool.py``), as ``crash``/``hang`` findings. Only a build's crash or hang is an error;
a mutant whose hull is built but whose judging overruns or crashes (a ``judge_timeout`` /
``judge_crash`` warning) is not detected by it.

A hull's status ``"failed"`` (its own self-check tripped; no hull returned) gives no oracle
finding in ``qhlab.oracles.check``. Here, by default (``self_check=True``), the campaigns judge
with ``check_self_check``, which adds one ``self_check`` finding for it: a planted bug that makes
the hull give up where the unmutated hull answers is a visible break (no collision shape), and
the table says which mutants only the hull's own check caught. The same rule applies to the
unmutated hull: its ``failed`` on a generated case is an unmutated finding.

Run folder ``OUT``:
- ``OUT/runs/<mutant>/`` one full campaign folder per mutant (``results.sqlite``, ``corpus/``, ...);
- ``OUT/corpus/<signature>/`` the detecting case of every detected mutant (its original and, when
  shrinking kept it failing on the mutant and passing on the unmutated hull, its minimized form);
- ``OUT/mutants.json`` = ``{mutant: {"detected", "seconds_to_detect", "oracle", "case", "doc",
  "oracles", "cases_run", "case_index", "generator", "case_points", "run"}}`` (DESIGN §7; ``case``
  is the path of the minimized corpus entry, else the original; null when not detected);
- ``OUT/summary.json``, ``OUT/report.html`` (``qhlab.reports.write_report``).
Rerunning into the same ``OUT`` with the same settings keeps the mutants already recorded in
``mutants.json`` and reruns the others from scratch.
"""
from __future__ import annotations

import importlib
import json
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from qhlab.harness import atomic, corpus
from qhlab.harness.campaign import (DEFAULT_CASE_SOURCE, CampaignConfig, check_run_settings,
                                    run_campaign)
from qhlab.harness.cells import Cell, signature
from qhlab.harness.worker import DEFAULT_CHECKER, SELF_CHECK_CHECKER, judging_checker  # noqa: F401 (SELF_CHECK_CHECKER: minimize and tests import it from here)

#: Harness oracles first: a crash or hang is the most telling name for what a mutant did;
#: ``self_check`` last (any oracle finding on the same case says more).
_ORACLE_PRIORITY = ("crash", "hang", "error")


def check_self_check(points, faces=None, *, status=None, hull=None, **kw) -> list:
    """``qhlab.oracles.check`` plus one ``self_check`` finding when the hull's status is
    ``"failed"`` (``check`` judges nothing then). Same arguments and return as ``check``.
    Its kind is the class of failure the hull's message names (``failed_bent_face``,
    ``failed_containment``, ... ``failed_status`` for any other; ``oracles.findings.KINDS``),
    so a shrink keeps the same failure, not just any."""
    from qhlab.oracles import check
    from qhlab.oracles.findings import derive_kind

    found = list(check(points, faces, status=status, hull=hull, **kw))
    if (status or getattr(hull, "status", None)) == "failed":
        message = f"hull status failed: {getattr(hull, 'message', '') or '?'}"
        found.append({"oracle": "self_check", "severity": "error", "measure": None,
                      "elements": [], "kind": derive_kind("self_check", message),
                      "message": message})
    return found


def available_mutants(impl: str = "qhlab") -> dict[str, str]:
    """``{name: doc}`` of the mutants ``impl`` offers; ValueError when it offers none.

    ``qhlab``: ``qhlab.hull_impl.MUTANTS``; ``user:MODULE:FUNCTION``: ``MODULE.MUTANTS``.
    """
    if impl == "qhlab":
        try:
            from qhlab.hull_impl import MUTANTS
        except ImportError as e:
            raise ValueError(f"the hull has no MUTANTS registry ({e})") from e
        found = dict(MUTANTS)
    elif impl.startswith("user:"):
        module = impl.split(":", 2)[1] if impl.count(":") >= 2 else ""
        try:
            found = dict(getattr(importlib.import_module(module), "MUTANTS"))
        except (ImportError, AttributeError, ValueError, TypeError) as e:
            raise ValueError(f"--impl {impl!r}: no MUTANTS dict in module {module!r} ({e})") from e
    else:
        raise ValueError(f"--impl {impl!r} has no mutants (only qhlab and user:MODULE:FUNCTION hulls do)")
    if not found:
        raise ValueError(f"--impl {impl!r}: its MUTANTS registry is empty")
    return {str(k): str(v) for k, v in found.items()}


@dataclass
class MutantsConfig:
    """Settings of one ``qhlab mutants`` run (``out`` is created; reused to resume)."""

    out: Path
    seconds_per_mutant: float = 60.0   # case-drawing budget of each mutant's campaign
    jobs: int = 2
    seed: int = 1
    mutants: list[str] | None = None   # default: all the hull offers, in registry order
    impl: str = "qhlab"
    strategy: str = "talk"
    precision: str = "float32"
    tolerance: float | None = None
    generators: list[str] | None = None
    timeout: float = 10.0              # per task until its hull is built; longer is a hang
    judge_timeout: float | None = None  # per task for judging once built; None: ``timeout``
    shrink: bool = True
    shrink_seconds: float = 10.0       # per detecting case
    case_source: str = DEFAULT_CASE_SOURCE
    checker: str = DEFAULT_CHECKER
    self_check: bool = True            # with the default checker: status "failed" is a finding
    report: bool = True
    sys_path: list[str] = field(default_factory=list)
    executor: str = "local"            # local | dask (harness/executors.py), as for fuzz
    scheduler: str | None = None       # dask scheduler address; None: a LocalCluster

    @property
    def judge(self) -> str:
        """The checker the campaigns use."""
        return judging_checker(self.checker, self.self_check)

    def baseline_options(self) -> dict:
        """Options of the unmutated build a mutant is told apart from. Our hull switches its final
        containment pass off under a mutant (a safety net would hide the planted bug), so its
        baseline is built without the pass too: the two builds differ by the planted bug alone."""
        return {"safety_nets": False} if self.impl == "qhlab" else {}

    def cells(self, mutant: str) -> tuple[Cell, Cell]:
        """(mutated, baseline) cells for ``mutant``: detection needs a case the mutated build
        fails and the baseline passes."""
        opts = self.baseline_options()
        base = Cell(self.impl, self.strategy, self.precision, self.tolerance, dict(opts))
        return Cell(self.impl, self.strategy, self.precision, self.tolerance,
                    {**opts, "mutant": mutant}), base

    def shipped_cell(self) -> Cell:
        """The unmutated hull as users run it; it runs the same cases and must stay clean."""
        return Cell(self.impl, self.strategy, self.precision, self.tolerance)

    def identity(self) -> dict:
        """What must match for a rerun into the same ``out`` to reuse its recorded mutants."""
        return {"seed": self.seed, "seconds_per_mutant": self.seconds_per_mutant,
                "impl": self.impl, "strategy": self.strategy, "precision": self.precision,
                "tolerance": self.tolerance, "generators": self.generators,
                "case_source": self.case_source, "checker": self.judge}

    def validate(self) -> dict[str, str]:
        """ValueError for a bad setting; returns ``{mutant: doc}`` of the mutants to run."""
        if not self.seconds_per_mutant > 0:
            raise ValueError(f"--seconds-per-mutant must be > 0, got {self.seconds_per_mutant}")
        check_run_settings(self.jobs, self.timeout, self.executor, self.scheduler,
                           self.judge_timeout)
        known = available_mutants(self.impl)
        names = list(self.mutants) if self.mutants else list(known)
        unknown = [m for m in names if m not in known]
        if unknown:
            raise ValueError(f"unknown mutant(s) {', '.join(map(repr, unknown))}: expected some of "
                             f"{', '.join(known)}")
        if len(set(names)) != len(names):
            raise ValueError(f"a mutant is named twice: {names}")
        return {m: known[m] for m in names}


@dataclass
class MutantOutcome:
    """One mutant's record; ``record()`` is its ``mutants.json`` value."""

    mutant: str
    doc: str
    detected: bool
    seconds_to_detect: float | None
    oracle: str | None                 # the detecting finding's oracle (crash/hang/error first)
    case: str | None                   # corpus entry .json of the detecting case
    oracles: list[str]                 # every oracle that fired on the detecting case
    cases_run: int                     # case indices run in this mutant's campaign
    case_index: int | None
    generator: str | None
    case_points: int | None            # points in the ``case`` entry
    message: str | None                # first message of the detecting finding
    run: str                           # the campaign folder
    unmutated_findings: int            # findings of the unmutated hull in this campaign
    unmutated_signatures: list[str]
    seconds: float                     # the campaign's wall time (the shrinking after it excluded)

    def record(self) -> dict:
        return asdict(self)


@dataclass
class MutantsResult:
    out: Path
    outcomes: dict[str, MutantOutcome]
    summary: dict
    report: Path | None = None

    @property
    def unmutated_findings(self) -> int:
        return sum(o.unmutated_findings for o in self.outcomes.values())

    @property
    def undetected(self) -> list[str]:
        return [m for m, o in self.outcomes.items() if not o.detected]


def errors(findings: list[dict]) -> list[dict]:
    """The findings that are failures (severity ``error``; harness findings always are)."""
    return [f for f in findings if f.get("severity", "error") == "error"]


def separating(mutated: list[dict], base: list[dict]) -> list[dict]:
    """The mutated hull's error findings whose oracle the unmutated hull's errors do not name."""
    seen = {f["oracle"] for f in errors(base)}
    return [f for f in errors(mutated) if f["oracle"] not in seen]


def _primary(findings: list[dict]) -> dict:
    for name in _ORACLE_PRIORITY:
        for f in findings:
            if f["oracle"] == name:
                return f
    return next((f for f in findings if f["oracle"] != "self_check"), findings[0])


class _Detector:
    """The campaign's ``stop_when``: stop at the first case the mutant fails and the base passes."""

    def __init__(self, mutated: Cell, base: Cell) -> None:
        self.mkey, self.bkey = mutated.key, base.key
        self.hit: dict | None = None

    def __call__(self, index: int, results: dict) -> bool:
        m, b = results.get(self.mkey), results.get(self.bkey)
        if m is None or b is None:
            return False
        new = separating(m["findings"], b["findings"])
        if not new:
            return False
        self.hit = {"case_index": index, "at": time.time(), "findings": new}
        return True


def _shrink_separating(points: np.ndarray, mutated: Cell, base: Cell, oracle: str,
                       cfg: MutantsConfig, kind: str | None = None) -> tuple[np.ndarray, int]:
    """Shrink ``points`` while the mutated hull still fails ``oracle`` with the same finding
    ``kind`` (the same defect, ``shrink.same_defect``) **and** the unmutated hull does not fail
    ``oracle`` (each trial runs both, in isolated workers, so crash/hang cases shrink too);
    bounded by ``cfg.shrink_seconds``. Returns (smallest such points, trials)."""
    from qhlab.harness.executors import make_pool
    from qhlab.harness.shrink import ShrinkJob, same_defect

    job = ShrinkJob(points, time.monotonic() + cfg.shrink_seconds)
    pool = make_pool(cfg.executor, min(2, int(cfg.jobs)), cfg.timeout, list(cfg.sys_path),
                     cfg.scheduler, cfg.judge_timeout)
    try:
        while not job.done:
            todo = [("m", mutated), ("b", base)]
            got: dict[str, dict] = {}
            while len(got) < 2:
                while todo and pool.idle:
                    key, cell = todo.pop(0)
                    pool.submit(key, {"points": job.candidate, "cell": cell.to_dict(),
                                      "checker": cfg.judge})
                for key, result in pool.poll(0.2):
                    got[key] = result
            new = separating(got["m"]["findings"], got["b"]["findings"])
            job.feed(same_defect(new, oracle, kind))
    finally:
        pool.close()
    return job.best, job.trials


def _keep_case(cfg: MutantsConfig, run_dir: Path, mutated: Cell, base: Cell, hit: dict,
               oracle: str) -> tuple[Path | None, int | None, str | None]:
    """Store the detecting case in ``OUT/corpus`` (the original, and its minimized form when
    shrinking removed anything); return (entry to cite, its point count, generator).

    The points come from the campaign's ``findings/`` file (always written for a task with
    findings); the minimized case is, by construction, still failing on the mutant with the same
    oracle and finding kind, and passing on the unmutated hull.
    """
    from qhlab.harness.campaign import _cell_tag

    stem = f"{hit['case_index']:07d}-{_cell_tag(mutated)}"
    fjs = run_dir / "findings" / f"{stem}.json"
    if not fjs.exists():
        return None, None, None
    rec = json.loads(fjs.read_text())
    points = np.load(fjs.with_suffix(".npy"), allow_pickle=False)
    case = rec["case"]
    gen = case["generator"]
    meta = {"signature": signature(oracle, mutated, gen), "generator": gen,
            "params": case["params"], "seed": case["case_seed"], "transforms": case["transforms"],
            "strategy": mutated.strategy, "precision": mutated.precision, "impl": mutated.impl,
            "tolerance": mutated.tolerance, "options": dict(mutated.options),
            "campaign_seed": cfg.seed, "case_index": hit["case_index"],
            "n": case.get("n_requested", case["n"]), "oracle": oracle, "role": "original",
            "findings": [f for f in hit["findings"] if f["oracle"] == oracle]}
    from qhlab.harness.shrink import defect_kind

    meta["kind"] = defect_kind(meta["findings"], oracle)
    if rec["result"].get("faces") is not None:  # the failing hull, for the report's drawing
        meta["faces"] = rec["result"]["faces"]
    if cfg.judge != DEFAULT_CHECKER:
        meta["checker"] = cfg.judge
    dest = Path(cfg.out) / "corpus"
    cited = corpus.write_entry(dest, points, meta)
    n_cited = len(points)
    if cfg.shrink and len(points) > 1:
        best, trials = _shrink_separating(points, mutated, base, oracle, cfg, meta["kind"])
        if len(best) < len(points) or not np.array_equal(best, points):
            small = {k: v for k, v in meta.items() if k != "faces"}  # faces index the original
            cited = corpus.write_entry(dest, best, {
                **small, "role": "minimized", "minimized_from": corpus.points_sha1(points),
                "shrink": {"trials": trials, "original_points": int(len(points)),
                           "points": int(len(best))}})
            n_cited = len(best)
    return cited, n_cited, gen


def _started(run_dir: Path, run_id: str) -> float:
    import sqlite3

    with sqlite3.connect(run_dir / "results.sqlite") as con:
        return float(con.execute("SELECT started FROM runs WHERE run_id=?", (run_id,)).fetchone()[0])


def _unmutated(run_dir: Path, base: Cell) -> tuple[int, list[str]]:
    import sqlite3

    db = run_dir / "results.sqlite"
    if not db.exists():
        return 0, []
    with sqlite3.connect(db) as con:
        rows = con.execute("SELECT signature FROM findings WHERE impl=? AND strategy=? AND "
                           "precision=? AND severity='error'",
                           (base.label, base.strategy, base.precision)).fetchall()
    return len(rows), sorted({r[0] for r in rows})


def run_one(cfg: MutantsConfig, mutant: str, doc: str) -> tuple[MutantOutcome, dict]:
    """One mutant's campaign (into ``OUT/runs/<mutant>``, started afresh); its outcome and the
    campaign's summary."""
    mutated, base = cfg.cells(mutant)
    shipped = cfg.shipped_cell()
    cells = [mutated, base] + ([shipped] if shipped.key != base.key else [])
    run_dir = Path(cfg.out) / "runs" / mutant
    if run_dir.exists():  # an interrupted earlier attempt: a detection needs the whole sequence
        shutil.rmtree(run_dir)
    det = _Detector(mutated, base)
    # No shrinking inside the campaign: it would take the workers first and delay detection;
    # the detecting case is shrunk afterwards (``_keep_case``), the time to detect excludes it.
    res = run_campaign(CampaignConfig(
        out=run_dir, seed=cfg.seed, seconds=cfg.seconds_per_mutant, jobs=cfg.jobs,
        cells=cells, generators=cfg.generators, timeout=cfg.timeout,
        judge_timeout=cfg.judge_timeout, shrink=False, case_source=cfg.case_source,
        checker=cfg.judge, self_check=False, kind="mutants", report=False, sys_path=list(cfg.sys_path),
        executor=cfg.executor, scheduler=cfg.scheduler, stop_when=det))
    n_base, base_sigs = _unmutated(run_dir, shipped)
    hit = det.hit
    if hit:  # from the campaign's own start (the runs row), so set-up in this process is not in it
        hit["seconds"] = max(0.0, hit["at"] - _started(run_dir, res.run_id))
    case = n_pts = None
    oracle = message = gen = None
    oracles: list[str] = []
    if hit:
        first = _primary(hit["findings"])
        oracle, message = first["oracle"], first["message"]
        oracles = sorted({f["oracle"] for f in hit["findings"]})
        case, n_pts, gen = _keep_case(cfg, run_dir, mutated, base, hit, oracle)
    outcome = MutantOutcome(
        mutant=mutant, doc=doc, detected=hit is not None,
        seconds_to_detect=round(hit["seconds"], 3) if hit else None, oracle=oracle,
        case=str(case) if case else None, oracles=oracles, cases_run=int(res.cases),
        case_index=hit["case_index"] if hit else None, generator=gen, case_points=n_pts,
        message=message, run=str(run_dir), unmutated_findings=n_base,
        unmutated_signatures=base_sigs, seconds=round(res.seconds, 3))
    return outcome, res.summary


def _load_previous(cfg: MutantsConfig) -> dict[str, dict]:
    out = Path(cfg.out)
    ident = out / "mutants-config.json"
    if ident.exists():
        old = json.loads(ident.read_text())
        if old != cfg.identity():
            diff = {k: (old.get(k), v) for k, v in cfg.identity().items() if old.get(k) != v}
            raise ValueError(f"{out} holds a mutants run with other settings ({diff}); "
                             "use another --out")
    else:
        atomic.write_json(ident, cfg.identity())
    mj = out / "mutants.json"
    if not mj.exists():
        return {}
    try:
        return json.loads(mj.read_text())
    except ValueError as e:
        raise ValueError(f"{mj}: malformed ({e})") from e


def _summary(cfg: MutantsConfig, outcomes: dict[str, MutantOutcome], interrupted: bool) -> dict:
    sigs = {p.name for p in (Path(cfg.out) / "corpus").iterdir() if p.is_dir()} \
        if (Path(cfg.out) / "corpus").is_dir() else set()
    by_oracle: dict[str, int] = {}
    for o in outcomes.values():
        if o.oracle:
            by_oracle[o.oracle] = by_oracle.get(o.oracle, 0) + 1
    base_sigs = sorted({s for o in outcomes.values() for s in o.unmutated_signatures})
    base_n = sum(o.unmutated_findings for o in outcomes.values())
    seconds = sum(o.seconds for o in outcomes.values())
    cases = sum(o.cases_run for o in outcomes.values())
    return {"cases": cases, "findings": sum(o.detected for o in outcomes.values()) + base_n,
            "signatures": len(sigs), "seconds": seconds, "impl": cfg.impl, "seed": cfg.seed,
            "kind": "mutants", "strategies": [cfg.strategy], "precisions": [cfg.precision],
            "generators": cfg.generators, "seconds_per_mutant": cfg.seconds_per_mutant,
            "mutants": len(outcomes), "detected": sum(o.detected for o in outcomes.values()),
            "undetected": sorted(m for m, o in outcomes.items() if not o.detected),
            "unmutated": {"findings": base_n, "signatures": base_sigs,
                          "by_oracle": _count_oracles(base_sigs, outcomes),
                          "clean": base_n == 0},
            "by_oracle": by_oracle,
            "by_mutant": {m: {"detected": o.detected, "seconds_to_detect": o.seconds_to_detect,
                              "cases_run": o.cases_run, "run": o.run}
                          for m, o in outcomes.items()},
            "cases_per_second": cases / seconds if seconds else 0.0,
            "interrupted": interrupted}


def _count_oracles(sigs: list[str], outcomes: dict[str, MutantOutcome]) -> dict[str, int]:
    """Unmutated findings per oracle over every mutant's campaign (from their results.sqlite)."""
    import sqlite3

    out: dict[str, int] = {}
    for o in outcomes.values():
        db = Path(o.run) / "results.sqlite"
        if not o.unmutated_findings or not db.exists():
            continue
        with sqlite3.connect(db) as con:
            q = ",".join("?" * len(o.unmutated_signatures))
            for oracle, n in con.execute(f"SELECT oracle, COUNT(*) FROM findings WHERE severity="
                                         f"'error' AND signature IN ({q}) GROUP BY oracle",
                                         o.unmutated_signatures):
                out[oracle] = out.get(oracle, 0) + n
    return out


def _outcome_from(rec: dict) -> MutantOutcome:
    names = MutantOutcome.__dataclass_fields__
    return MutantOutcome(**{k: rec.get(k) for k in names})


def run_mutants(cfg: MutantsConfig, on_outcome: Callable[[MutantOutcome], None] | None = None
                ) -> MutantsResult:
    """Run every mutant's campaign in turn; write ``mutants.json``, ``summary.json`` and the
    report after each one (so an interrupted run keeps what it measured)."""
    todo = cfg.validate()
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    previous = _load_previous(cfg)
    outcomes: dict[str, MutantOutcome] = {}
    interrupted = False
    try:
        for m, doc in todo.items():
            if m in previous and isinstance(previous[m], dict) and "cases_run" in previous[m]:
                outcomes[m] = _outcome_from(previous[m])
            else:
                outcome, summary = run_one(cfg, m, doc)
                if summary.get("interrupted"):
                    interrupted = True
                    break
                outcomes[m] = outcome
            if on_outcome:
                on_outcome(outcomes[m])
            atomic.write_json(out / "mutants.json", {k: o.record() for k, o in outcomes.items()})
    except KeyboardInterrupt:  # between two campaigns: keep what is measured
        interrupted = True
    atomic.write_json(out / "mutants.json", {k: o.record() for k, o in outcomes.items()})
    summary = _summary(cfg, outcomes, interrupted)
    atomic.write_json(out / "summary.json", summary)
    report = None
    if cfg.report:
        try:
            from qhlab.reports import write_report
        except ImportError:
            write_report = None
        if write_report is not None:
            report = write_report(out)
    return MutantsResult(out, outcomes, summary, report)
