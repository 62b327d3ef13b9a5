"""Replay corpus entries: re-run each under its cell (or an override) in isolated workers.

The workers come from the chosen executor (``executors.make_pool``: ``local`` worker processes
or a ``dask`` cluster), so a crash or hang of one entry is that entry's outcome (a ``crash`` /
``hang`` finding), never the end of the replay.

An entry *still fails* when its run yields any error-severity finding (an oracle, or crash/hang/error): for our
own findings that is the bug not fixed yet (or a new one on the same input); for the seeded
public inputs, which broke other libraries, any finding is a failure of ours. *Fixed* means the
hull passed every oracle. An entry whose hull was built but whose judging overran
``judge_timeout`` or crashed (a ``judge_timeout`` / ``judge_crash`` warning, ``pool.py``) is
neither: it is *not judged* (``ReplayOutcome.unjudged``), and ``qhlab replay`` says so.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from qhlab.harness import corpus
from qhlab.harness.cells import Cell
from qhlab.harness.executors import make_pool
from qhlab.harness.shrink import recorded_kind, same_defect as _same_defect
from qhlab.harness.worker import DEFAULT_CHECKER


@dataclass
class ReplayOutcome:
    path: Path
    signature: str
    cell: Cell
    n_points: int
    status: str
    findings: list = field(default_factory=list)
    kind: str | None = None  # the defect's kind the entry recorded (None: any, as older entries)

    @property
    def errors(self) -> list[dict]:
        """Error-severity findings (warnings are quality notes, never a failure)."""
        return [f for f in self.findings if f.get("severity", "error") == "error"]

    @property
    def still_failing(self) -> bool:
        return bool(self.errors)

    @property
    def unjudged(self) -> bool:
        """Built, but the oracles never finished (judge timeout or crash): not shown fixed."""
        from qhlab.oracles.findings import unjudged_findings

        return bool(unjudged_findings(self.findings))

    @property
    def fixed(self) -> bool:
        """Judged, and no error: the hull passed every oracle."""
        return not self.still_failing and not self.unjudged

    @property
    def oracles(self) -> list[str]:
        return sorted({f["oracle"] for f in self.errors})

    @property
    def same_defect(self) -> bool:
        """Does it still fail as recorded: an error of the entry's oracle (the signature's first
        part) and, when the entry recorded one, of its kind? Public entries (signature
        ``public-...``) record no oracle: any error is theirs."""
        if self.signature.startswith("public-"):
            return self.still_failing
        return _same_defect(self.errors, self.signature.split("-", 1)[0], self.kind)


def entry_cell(meta: dict, impl: str | None = None, strategy: str | None = None,
               precision: str | None = None) -> Cell:
    """The cell an entry replays under: its own, with any given override applied."""
    chosen = impl or meta.get("impl") or "qhlab"
    if chosen == "qhlab":
        return Cell("qhlab", strategy or (meta.get("strategy") if meta.get("strategy") not in
                                          (None, "-") else "talk"),
                    precision or (meta.get("precision") if meta.get("precision") not in
                                  (None, "-") else "float64"),
                    meta.get("tolerance"), meta.get("options") if not impl else ())
    return Cell(chosen, "-", "-", None, meta.get("options") if not impl else ())


def replay(paths: list[str | Path], *, impl: str | None = None, strategy: str | None = None,
           precision: str | None = None, jobs: int = 1, timeout: float = 30.0,
           include_superseded: bool = False, checker: str | None = None,
           executor: str = "local", scheduler: str | None = None,
           on_outcome: Callable[[ReplayOutcome], None] | None = None,
           judge_timeout: float | None = None) -> list[ReplayOutcome]:
    """Replay every entry under ``paths`` (folders or sidecars) in ``jobs`` isolated workers of
    ``executor`` (``local`` or ``dask``; ``scheduler`` = a Dask scheduler address, else a
    LocalCluster of ``jobs`` workers); ``timeout`` bounds each build, ``judge_timeout`` (None:
    ``timeout``) its judging. Outcomes in path order. ValueError for bad settings or when there
    is nothing to replay."""
    from qhlab.harness.campaign import check_run_settings

    check_run_settings(jobs, timeout, executor, scheduler, judge_timeout)
    entries: list[Path] = []
    for p in paths:
        entries += corpus.list_entries(p, include_superseded=include_superseded)
    if not entries:
        raise ValueError(f"no corpus entries under {', '.join(map(str, paths))}")
    loaded = []
    for js in entries:
        points, meta = corpus.load_entry(js)
        loaded.append((js, points, meta, entry_cell(meta, impl, strategy, precision)))
    outcomes: dict[int, ReplayOutcome] = {}
    # folders the entries' ``user:`` hulls / checkers were imported from (when they exist here)
    extra = [p for _, _, meta, _ in loaded for p in meta.get("sys_path") or [] if Path(p).is_dir()]
    pool = make_pool(executor, max(1, min(jobs, len(loaded))), timeout,
                     list(dict.fromkeys(extra)), scheduler, judge_timeout)
    try:
        nxt = 0
        while len(outcomes) < len(loaded):
            while pool.idle and nxt < len(loaded):
                js, points, meta, cell = loaded[nxt]
                pool.submit(nxt, {"points": points, "cell": cell.to_dict(),
                                  "checker": checker or meta.get("checker") or DEFAULT_CHECKER})
                nxt += 1
            for i, result in pool.poll(0.2):
                js, points, meta, cell = loaded[i]
                sig = meta.get("signature", js.parent.name)
                kind = recorded_kind(meta, meta.get("oracle") or sig.split("-", 1)[0])
                o = ReplayOutcome(js, sig, cell, len(points), result["status"], result["findings"],
                                  kind or None)
                outcomes[i] = o
                if on_outcome:
                    on_outcome(o)
    finally:
        pool.close()
    return [outcomes[i] for i in range(len(loaded))]


def replay_points(points: np.ndarray, cell: Cell, *, timeout: float = 30.0,
                  checker: str = DEFAULT_CHECKER, executor: str = "local",
                  scheduler: str | None = None, sys_path: list[str] | None = None,
                  judge_timeout: float | None = None) -> dict:
    """One isolated run of ``points`` under ``cell`` (a worker of ``executor``); the worker's
    result dict."""
    pool = make_pool(executor, 1, timeout, list(sys_path or []), scheduler, judge_timeout)
    try:
        pool.submit(0, {"points": np.asarray(points, dtype=np.float64), "cell": cell.to_dict(),
                        "checker": checker})
        while True:
            for _, result in pool.poll(0.2):
                return result
    finally:
        pool.close()
