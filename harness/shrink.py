"""Shrinking a failing case: fewer points, then simpler coordinates, while it still fails.

The shrinkers are plain generators: each ``yield``s a candidate point array and is ``send()`` a
bool, "does the candidate still show the same signature?". So the same code shrinks
in-process (``minimize`` with a predicate) and through isolated workers (``ShrinkJob``, driven by
the campaign's scheduler, so a case that crashes or hangs its worker can be shrunk too).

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
BITS = (0, 1, 2, 3, 4, 6, 8, 12, 16, 20, 24, 32, 40)


def round_mantissa(points: np.ndarray, bits: int) -> np.ndarray:
    """Round each coordinate's binary mantissa to ``bits`` bits (exponent kept; 0 stays 0)."""
    m, e = np.frexp(np.asarray(points, dtype=np.float64))
    return np.ldexp(np.round(m * 2.0**bits) / 2.0**bits, e)


def ddmin(points: np.ndarray) -> Shrinker:
    """Delete rows of ``points`` while the candidate reproduces; returns the smallest found."""
    current = np.arange(len(points))
    g = 2
    while len(current) >= 2:
        chunks = np.array_split(current, g)
        reduced = False
        if g > 2:  # with two chunks, subsets and complements are the same candidates
            for c in chunks:
                if (yield points[c]):
                    current, g, reduced = c, 2, True
                    break
        if not reduced:
            for k in range(len(chunks)):
                comp = np.concatenate([c for j, c in enumerate(chunks) if j != k])
                if len(comp) and (yield points[comp]):
                    current, g, reduced = comp, max(g - 1, 2), True
                    break
        if not reduced:
            if g >= len(current):
                break
            g = min(2 * g, len(current))
    if len(current) == 1 and (yield points[current[:0]]):
        current = current[:0]
    return points[current]


def simplify_bits(points: np.ndarray) -> Shrinker:
    """Fewest mantissa bits that still reproduce (candidates identical to the input are skipped)."""
    for b in BITS:
        cand = round_mantissa(points, b)
        if np.array_equal(cand, points):
            break
        if (yield cand):
            return cand
    return points


def shrink_steps(points: np.ndarray) -> Shrinker:
    """ddmin, then simplify_bits, then ddmin again if rounding made points merge or line up."""
    p = yield from ddmin(points)
    q = yield from simplify_bits(p)
    if q is not p and len(q) > 1:
        q = yield from ddmin(q)
    return q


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


def minimize_isolated(points: np.ndarray, cell: object, oracle: str, *, seconds: float = 60.0,
                      timeout: float = 10.0, checker: str | None = None) -> tuple[np.ndarray, int]:
    """Shrink while ``oracle`` still fires under ``cell``, each trial in an isolated worker
    (so crash and hang cases shrink too); return (smallest reproducing points, trials)."""
    from qhlab.harness.pool import WorkerPool
    from qhlab.harness.worker import DEFAULT_CHECKER

    job = ShrinkJob(points, time.monotonic() + seconds)
    with WorkerPool(1, timeout) as pool:
        while not job.done:
            pool.submit(job.trials, {"points": job.candidate, "cell": cell.to_dict(),
                                     "checker": checker or DEFAULT_CHECKER})
            results = []
            while not results:
                results = pool.poll(0.5)
            job.feed(any(f["oracle"] == oracle and f["severity"] == "error"
                         for f in results[0][1]["findings"]))
    return job.best, job.trials
