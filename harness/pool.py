"""Supervised pool of long-lived worker processes (crash and hang isolation).

Why not ``concurrent.futures``: a segfaulting worker breaks a ProcessPoolExecutor for every
pending task, and a hung one cannot be cancelled. Here each worker has its own pipe; the pool
watches pipes and process sentinels together (``multiprocessing.connection.wait``).

A task has two phases with a deadline each. The worker reports the end of the first, the build,
with a progress message (``worker.Progress("built", summary)``, the build's status, dimension,
seconds and counts), so the pool knows whom to blame when the time or the process runs out:

- *building* (from ``submit``: the adapter and its build), bounded by ``timeout``:
  - the worker's process ends -> that task's result is a ``crash`` finding (message names the
    signal), severity error, status ``crash``;
  - it runs past ``timeout`` -> the worker is SIGKILLed, the result is a ``hang`` finding,
    severity error, status ``hang``;
- *judging* (from the "built" message: the checker and quality measures), bounded by
  ``judge_timeout`` (default: ``timeout``) counted from that message:
  - the process ends -> the result is the build's summary with one ``crash`` finding of kind
    ``judge_crash``;
  - it runs past ``judge_timeout`` -> the worker is SIGKILLed, the result is the build's summary
    with one ``hang`` finding of kind ``judge_timeout``.
  Both are severity ``warning``: the hull was built in time and nothing is known against it (a
  slow or crashing oracle, e.g. the exact reference on a 100k-point input, is not the hull's
  failure), so campaigns record them but never make a signature of them or shrink them. The
  result's ``status`` is the build's, and its message says so: "built in 3.82 s (status ok);
  judging did not finish within 60 s, worker killed: this hull was not judged".

Either way a fresh worker takes the slot. ``poll`` returns final results only; progress
messages just move a slot's deadline.

Workers are forked from a forkserver that preloads numpy and the hull so a replacement starts in
milliseconds (shrinking a crash case replaces a worker per crashing trial).
"""
from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from multiprocessing.connection import wait as mp_wait

from qhlab.harness.worker import BUILD_KEYS, Progress, worker_main

PRELOAD = ["numpy", "scipy.spatial", "qhlab.harness.worker", "qhlab.harness.adapters",
           "qhlab.hull_impl", "qhlab.oracles"]


@dataclass
class _Slot:
    proc: object
    conn: object
    task_id: object = None
    deadline: float = 0.0
    started: float = 0.0
    judge_timeout: float = 0.0     # this task's judging bound, from its "built" message on
    built: dict | None = None      # the build's summary once the worker said "built"


def _harness_result(oracle: str, message: str, measure: float | None, seconds: float) -> dict:
    from qhlab.oracles.findings import derive_kind

    return {"status": oracle, "dimension": -1, "seconds": seconds, "n_vertices": 0, "n_faces": 0,
            "epsilon": None, "quality": None,
            "findings": [{"oracle": oracle, "severity": "error", "message": message,
                          "measure": measure, "elements": [], "kind": derive_kind(oracle, message)}]}


def _unjudged_result(built: dict, oracle: str, kind: str, message: str,
                     measure: float | None) -> dict:
    """The result of a hull that was built but not judged: the build's own summary (so the case
    keeps the hull's status, dimension and build time) and one ``warning`` finding, since an
    oracle that overran or crashed says nothing against the hull."""
    return {**{k: built.get(k) for k in BUILD_KEYS}, "quality": None,
            "findings": [{"oracle": oracle, "severity": "warning", "message": message,
                          "measure": measure, "elements": [], "kind": kind}]}


def judge_timeout_result(built: dict, judge_timeout: float) -> dict:
    """A ``hang`` warning of kind ``judge_timeout``: judging ran past ``judge_timeout`` s."""
    from qhlab.oracles.findings import JUDGING

    return _unjudged_result(
        built, "hang", "judge_timeout",
        f"built in {float(built.get('seconds') or 0.0):.3g} s (status {built.get('status')}); "
        f"{JUDGING} did not finish within {judge_timeout:.3g} s, worker killed: "
        "this hull was not judged", float(judge_timeout))


def judge_crash_result(built: dict, code: int | None) -> dict:
    """A ``crash`` warning of kind ``judge_crash``: the worker died (``code``) while judging."""
    from qhlab.oracles.findings import JUDGING

    return _unjudged_result(
        built, "crash", "judge_crash",
        f"built in {float(built.get('seconds') or 0.0):.3g} s (status {built.get('status')}); "
        f"worker process died while {JUDGING}: {died_of(code)}: this hull was not judged",
        float(code) if code is not None else None)


def died_of(code: int | None) -> str:
    """A dead process's exit code in words: the signal's name, or "exit code N"."""
    try:
        return signal.Signals(-code).name if code is not None and code < 0 else f"exit code {code}"
    except ValueError:
        return f"signal {-code}"


@dataclass
class WorkerPool:
    """``jobs`` workers; ``submit`` to an idle one, ``poll`` for ``(task_id, result)`` pairs."""

    jobs: int = 2
    timeout: float = 10.0          # seconds a task may take until its hull is built
    sys_path: list = field(default_factory=list)
    judge_timeout: float | None = None  # seconds judging may take once built; None: ``timeout``
    _slots: list = field(default_factory=list, init=False)
    _ctx: object = field(default=None, init=False)
    respawns: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if int(self.jobs) < 1:
            raise ValueError(f"jobs must be >= 1, got {self.jobs}")
        if not self.timeout > 0:
            raise ValueError(f"timeout must be > 0 seconds, got {self.timeout}")
        if self.judge_timeout is None:
            self.judge_timeout = self.timeout
        if not self.judge_timeout > 0:
            raise ValueError(f"judge_timeout must be > 0 seconds, got {self.judge_timeout}")
        method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        self._ctx = mp.get_context(method)
        if method == "forkserver":
            self._ctx.set_forkserver_preload(PRELOAD)
        self._init = {"parent_pid": os.getpid(),
                      "sys_path": list(dict.fromkeys([*self.sys_path, *sys.path]))}
        self._slots = [self._start() for _ in range(int(self.jobs))]

    def _start(self) -> _Slot:
        parent, child = self._ctx.Pipe(duplex=True)
        proc = self._ctx.Process(target=worker_main, args=(child, self._init), daemon=True,
                                 name="qhlab-worker")
        proc.start()
        child.close()
        return _Slot(proc, parent)

    @property
    def idle(self) -> int:
        return sum(s.task_id is None for s in self._slots)

    @property
    def busy(self) -> int:
        return len(self._slots) - self.idle

    def submit(self, task_id: object, payload: dict, timeout: float | None = None,
               judge_timeout: float | None = None) -> None:
        """Hand ``payload`` to an idle worker (``timeout``/``judge_timeout`` override the pool's
        for this task); RuntimeError when none is idle."""
        for s in self._slots:
            if s.task_id is None:
                s.task_id = task_id
                s.started = time.monotonic()
                s.deadline = s.started + (timeout or self.timeout)
                s.judge_timeout = judge_timeout or self.judge_timeout
                s.built = None
                try:
                    s.conn.send((task_id, payload))
                except (BrokenPipeError, OSError):
                    pass  # the worker died idle; poll() reports it as a crash of this task
                return
        raise RuntimeError("no idle worker")

    def _receive(self, s: _Slot) -> tuple[dict | None, bool]:
        """Read what ``s``'s worker sent: (its final result or None, whether the pipe is at EOF).
        A "built" progress message moves the slot to its judging deadline and is not returned;
        it is read in the same call as a result sent right after it."""
        try:
            while s.conn.poll():
                _, msg = s.conn.recv()
                if isinstance(msg, Progress):
                    if msg.event == "built":
                        s.built = dict(msg.summary)
                        s.deadline = time.monotonic() + s.judge_timeout
                    continue
                return msg, False
        except (EOFError, OSError):
            return None, True
        return None, False

    def poll(self, wait: float = 0.1) -> list[tuple[object, dict]]:
        """Wait up to ``wait`` s for events; return finished ``(task_id, result)`` pairs (progress
        messages only update deadlines, so this may return ``[]`` before ``wait`` is up)."""
        busy = [s for s in self._slots if s.task_id is not None]
        if not busy:
            time.sleep(min(wait, 0.01))
            return []
        now = time.monotonic()
        limit = max(0.0, min(wait, min(s.deadline for s in busy) - now))
        handles = [s.conn for s in busy] + [s.proc.sentinel for s in busy]
        ready = set(mp_wait(handles, timeout=limit))
        out = []
        for i, s in enumerate(self._slots):
            if s.task_id is None:
                continue
            result, eof = None, False
            if s.conn in ready or s.proc.sentinel in ready or time.monotonic() >= s.deadline:
                # read on the sentinel alone too (what a worker sent before dying is still in the
                # pipe), and at the deadline (a "built" sent as the build's time ran out counts)
                result, eof = self._receive(s)
            now = time.monotonic()
            if result is None and (eof or s.proc.sentinel in ready):
                s.proc.join(1.0)
                code = s.proc.exitcode
                if s.built is not None:  # the hull was built; the oracles' process died
                    result = judge_crash_result(s.built, code)
                else:
                    result = _harness_result("crash", f"worker process died: {died_of(code)}",
                                             float(code) if code is not None else None,
                                             now - s.started)
                self._replace(i)
            elif result is None and now >= s.deadline:
                if s.built is not None:  # built in time; judging overran
                    result = judge_timeout_result(s.built, s.judge_timeout)
                else:
                    bound = s.deadline - s.started
                    result = _harness_result("hang", f"no result within {bound:.3g} s; "
                                             "worker killed", bound, now - s.started)
                self._replace(i, kill=True)
            if result is not None:
                out.append((s.task_id, result))
                s.task_id = None  # a replaced slot's fresh worker is idle already
        return out

    def _replace(self, i: int, kill: bool = False) -> None:
        s = self._slots[i]
        if kill and s.proc.is_alive():
            s.proc.kill()
        s.proc.join(2.0)
        s.conn.close()
        self.respawns += 1
        self._slots[i] = self._start()

    def close(self) -> None:
        """Stop every worker (polite ``None`` first, then SIGKILL for busy or stuck ones)."""
        for s in self._slots:
            try:
                if s.task_id is None:
                    s.conn.send(None)
            except OSError:
                pass
        for s in self._slots:
            s.proc.join(0.5 if s.task_id is None else 0.0)
            if s.proc.is_alive():
                s.proc.kill()
                s.proc.join(1.0)
            s.conn.close()
        self._slots = []

    def __enter__(self) -> "WorkerPool":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
