"""Shrinking a failing case: fewer points, then simpler coordinates, while it still fails.

A candidate is kept only when it shows **the same defect** (``same_defect``): an error-severity
finding of the same oracle and the same finding kind (``qhlab.oracles.findings.KINDS``; e.g. a
``convexity`` case with a coplanar unmerged edge does not shrink into one with a reflex polygon
corner, which is another bug). A candidate whose judging overran or crashed (a ``judge_timeout``
/ ``judge_crash`` warning, ``pool.py``) shows nothing, so it never reproduces, not even a
``hang`` or ``crash`` defect: those are the build's.

The shrinkers are written as *rounds* (``ddmin_rounds``, ``simplify_rounds``, ``shrink_rounds``):
each ``yield``s a batch of candidate point arrays, in the order they are to be tried, and is
``send()`` the index of the first one that reproduces (or None). ``ddmin``, ``simplify_bits`` and
``shrink_steps`` drive the same rounds one candidate at a time (``one_at_a_time``: ``yield`` a
candidate, be ``send()`` a bool), so the same code shrinks in-process (``minimize`` with a
predicate), through a campaign's workers (``ShrinkJob``, driven by the campaign's scheduler, so a
case that crashes or hangs its worker can be shrunk too) and through any executor's pool with
several candidates of a round in flight at once (``shrink_in_pool``). Because a round's answer is
the *first* reproducing candidate in its order, evaluating a round's candidates in parallel gives
exactly the sequential result; only the trial count grows (speculative trials).

Invariants: every array a shrinker returns reproduced (or is the original); candidates only
delete rows or round coordinates, never invent points; the caller bounds the time (``deadline``).

- ``ddmin``: Zeller & Hildebrandt, "Simplifying and Isolating Failure-Inducing Input", IEEE TSE
  28(2), 2002 — split into g chunks, try each chunk, then each complement, else refine g.
- ``simplify_bits``: round every mantissa to b bits, b ascending from 0 (powers of two); the first
  b that still fails wins.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Generator

import numpy as np

Shrinker = Generator[np.ndarray, bool, np.ndarray]
Rounds = Generator[list, "int | None", np.ndarray]
BITS = (0, 1, 2, 3, 4, 6, 8, 12, 16, 20, 24, 32, 40)


def defect_kind(findings: list, oracle: str) -> str | None:
    """The kind of the first error-severity ``oracle`` finding (the defect a shrink keeps), or
    None when there is none. Findings may lack ``kind`` (older files): it is then derived from
    the message (``qhlab.oracles.findings.finding_kind``)."""
    from qhlab.oracles.findings import finding_kind

    for f in findings:
        if f.get("oracle") == oracle and f.get("severity", "error") == "error":
            return finding_kind(f)
    return None


def recorded_kind(meta: dict, oracle: str) -> str | None:
    """The defect kind a corpus entry's sidecar ``meta`` recorded (``kind``), or for older entries
    without one the kind of its first ``oracle`` finding (``defect_kind``)."""
    return meta["kind"] if "kind" in meta else defect_kind(meta.get("findings", []), oracle)


def same_defect(findings: list, oracle: str, kind: str | None = None) -> bool:
    """Do ``findings`` (worker result dicts) show the defect (``oracle``, error, ``kind``)?
    ``kind=None`` accepts any kind of that oracle (the looser "same signature" test)."""
    from qhlab.oracles.findings import finding_kind

    return any(f.get("oracle") == oracle and f.get("severity", "error") == "error"
               and (kind is None or finding_kind(f) == kind) for f in findings)


def round_mantissa(points: np.ndarray, bits: int) -> np.ndarray:
    """Round each coordinate's binary mantissa to ``bits`` bits (exponent kept; 0 stays 0)."""
    m, e = np.frexp(np.asarray(points, dtype=np.float64))
    return np.ldexp(np.round(m * 2.0**bits) / 2.0**bits, e)


def ddmin_rounds(points: np.ndarray) -> Rounds:
    """ddmin as rounds: per round the g chunks (when g > 2; with two chunks subsets and
    complements are the same candidates), then the g complements; returns the smallest found."""
    current = np.arange(len(points))
    g = 2
    while len(current) >= 2:
        chunks = np.array_split(current, g)
        cands = [("chunk", c) for c in chunks] if g > 2 else []
        for k in range(len(chunks)):
            comp = np.concatenate([c for j, c in enumerate(chunks) if j != k])
            if len(comp):
                cands.append(("complement", comp))
        hit = yield [points[c] for _, c in cands]
        if hit is not None:
            what, current = cands[hit]
            g = 2 if what == "chunk" else max(g - 1, 2)
            continue
        if g >= len(current):
            break
        g = min(2 * g, len(current))
    if len(current) == 1 and (yield [points[current[:0]]]) is not None:
        current = current[:0]
    return points[current]


def simplify_rounds(points: np.ndarray) -> Rounds:
    """One round: the coordinates rounded to each of ``BITS`` (until rounding changes nothing);
    the fewest bits that still reproduce win (the input itself when none does)."""
    cands = []
    for b in BITS:
        cand = round_mantissa(points, b)
        if np.array_equal(cand, points):
            break
        cands.append(cand)
    if not cands:
        return points
    hit = yield cands
    return cands[hit] if hit is not None else points


def shrink_rounds(points: np.ndarray) -> Rounds:
    """ddmin, then simplify_bits, then ddmin again if rounding made points merge or line up."""
    p = yield from ddmin_rounds(points)
    q = yield from simplify_rounds(p)
    if q is not p and len(q) > 1:
        q = yield from ddmin_rounds(q)
    return q


def one_at_a_time(rounds: Rounds) -> Shrinker:
    """Drive ``rounds`` one candidate at a time: ``yield`` a candidate, be ``send()`` whether it
    reproduced; a round ends at its first reproducing candidate."""
    try:
        batch = next(rounds)
        while True:
            hit = None
            for i, cand in enumerate(batch):
                if (yield cand):
                    hit = i
                    break
            batch = rounds.send(hit)
    except StopIteration as stop:
        return stop.value


def ddmin(points: np.ndarray) -> Shrinker:
    """Delete rows of ``points`` while the candidate reproduces; returns the smallest found."""
    return (yield from one_at_a_time(ddmin_rounds(points)))


def simplify_bits(points: np.ndarray) -> Shrinker:
    """Fewest mantissa bits that still reproduce (candidates identical to the input are skipped)."""
    return (yield from one_at_a_time(simplify_rounds(points)))


def shrink_steps(points: np.ndarray) -> Shrinker:
    """``shrink_rounds`` one candidate at a time."""
    return (yield from one_at_a_time(shrink_rounds(points)))


@dataclass
class ShrinkJob:
    """Drives ``shrink_steps`` one trial at a time: ``candidate`` to run, then ``feed(result)``.

    ``best`` is always the smallest candidate that reproduced (initially the original).
    """

    original: np.ndarray
    deadline: float
    best: np.ndarray = field(init=False)
    candidate: np.ndarray | None = field(init=False, default=None)
    trials: int = field(init=False, default=0)
    done: bool = field(init=False, default=False)

    def __post_init__(self) -> None:
        self.original = np.asarray(self.original, dtype=np.float64)
        self.best = self.original
        self._gen = shrink_steps(self.original)
        self._advance(None)

    def _advance(self, value: bool | None) -> None:
        try:
            self.candidate = next(self._gen) if value is None else self._gen.send(value)
        except StopIteration as stop:
            self.best = stop.value if stop.value is not None else self.best
            self.candidate, self.done = None, True

    def feed(self, reproduced: bool) -> None:
        """Report the outcome of ``candidate``; advance to the next one (or finish)."""
        if self.done:
            raise RuntimeError("shrink job already finished")
        self.trials += 1
        if reproduced:
            self.best = self.candidate
        if time.monotonic() >= self.deadline:
            self._gen.close()
            self.candidate, self.done = None, True
            return
        self._advance(bool(reproduced))


def minimize(points: np.ndarray, reproduces: Callable[[np.ndarray], bool],
             seconds: float = 30.0) -> tuple[np.ndarray, int]:
    """Shrink in-process with a predicate; return (smallest reproducing points, trials)."""
    job = ShrinkJob(points, time.monotonic() + seconds)
    while not job.done:
        job.feed(bool(reproduces(job.candidate)))
    return job.best, job.trials


def shrink_in_pool(points: np.ndarray, pool, payload: Callable[[np.ndarray], dict],
                   reproduces: Callable[[dict], bool], deadline: float) -> tuple[np.ndarray, int]:
    """Run ``shrink_rounds`` through a worker pool (``WorkerPool`` or ``DaskPool``: ``idle``,
    ``submit``, ``poll``), as many candidates of a round in flight as the pool has idle slots.

    A round is decided by its first reproducing candidate in order: once every earlier one has
    come back negative and that one positive (or all negative), the round's answer is known and
    its other results are ignored (tasks still running finish unread). So the result equals the
    sequential one for any pool size; with one slot no candidate is run speculatively. Stops at
    ``deadline`` (monotonic) keeping the best so far. Returns (smallest reproducing points,
    candidates run)."""
    rounds = shrink_rounds(np.asarray(points, dtype=np.float64))
    best = np.asarray(points, dtype=np.float64)
    trials = tag = 0
    try:
        batch = next(rounds)
        while True:
            tag += 1
            answers: dict[int, bool] = {}
            nxt, hit = 0, None
            while True:
                first = 0
                while answers.get(first) is False:
                    first += 1
                if answers.get(first):
                    hit = first
                    break
                if first >= len(batch):
                    break
                if time.monotonic() >= deadline:
                    return best, trials
                while nxt < len(batch) and pool.idle:
                    pool.submit((tag, nxt), payload(batch[nxt]))
                    nxt += 1
                    trials += 1
                for (t, i), result in pool.poll(0.2):
                    if t == tag:  # a result of an earlier, already decided round: unread
                        answers[i] = bool(reproduces(result))
            if hit is not None:
                best = batch[hit]
            if time.monotonic() >= deadline:
                return best, trials
            batch = rounds.send(hit)
    except StopIteration as stop:
        if stop.value is not None:
            best = stop.value
    return best, trials


def minimize_isolated(points: np.ndarray, cell: object, oracle: str, *, kind: str | None = None,
                      seconds: float = 60.0, timeout: float = 10.0, checker: str | None = None,
                      jobs: int = 1, executor: str = "local", scheduler: str | None = None,
                      sys_path: list[str] | None = None,
                      judge_timeout: float | None = None) -> tuple[np.ndarray, int]:
    """Shrink while the defect (``oracle``, error, ``kind``; any kind when None) still shows
    under ``cell``, each trial in an isolated worker of ``executor`` (``local`` worker processes
    or ``dask``, see executors.py; so crash and hang cases shrink too), up to ``jobs`` candidates
    of a ddmin round at once (``shrink_in_pool``: same result as one at a time). ``timeout``
    bounds a trial's build, ``judge_timeout`` (None: ``timeout``) its judging; a trial whose
    judging overruns or crashes is a warning, so it does not reproduce. Returns (smallest
    reproducing points, candidates run)."""
    from qhlab.harness.executors import make_pool
    from qhlab.harness.worker import DEFAULT_CHECKER

    cell_dict = cell.to_dict()
    deadline = time.monotonic() + seconds
    pool = make_pool(executor, jobs, timeout, list(sys_path or []), scheduler, judge_timeout)
    try:
        return shrink_in_pool(points, pool,
                              lambda cand: {"points": cand, "cell": cell_dict,
                                            "checker": checker or DEFAULT_CHECKER},
                              lambda result: same_defect(result["findings"], oracle, kind),
                              deadline)
    finally:
        pool.close()
