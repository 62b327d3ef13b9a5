"""Supervised pool of long-lived worker processes (crash and hang isolation).

Why not ``concurrent.futures``: a segfaulting worker breaks a ProcessPoolExecutor for every
pending task, and a hung one cannot be cancelled. Here each worker has its own pipe; the pool
watches pipes and process sentinels together (``multiprocessing.connection.wait``) and:

- a worker whose process ends while it holds a task -> that task's result is a ``crash`` finding
  (message names the signal) and a fresh worker takes the slot;
- a task running longer than its timeout -> the worker is SIGKILLed, the result is a ``hang``
  finding, and a fresh worker takes the slot.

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

from qhlab.harness.worker import worker_main

PRELOAD = ["numpy", "scipy.spatial", "qhlab.harness.worker", "qhlab.harness.adapters",
           "qhlab.hull_impl", "qhlab.oracles"]


@dataclass
class _Slot:
    proc: object
    conn: object
    task_id: object = None
    deadline: float = 0.0
    started: float = 0.0


def _harness_result(oracle: str, message: str, measure: float | None, seconds: float) -> dict:
    from qhlab.oracles.findings import derive_kind

    return {"status": oracle, "dimension": -1, "seconds": seconds, "n_vertices": 0, "n_faces": 0,
            "epsilon": None, "quality": None,
            "findings": [{"oracle": oracle, "severity": "error", "message": message,
                          "measure": measure, "elements": [], "kind": derive_kind(oracle, message)}]}


@dataclass
class WorkerPool:
    """``jobs`` workers; ``submit`` to an idle one, ``poll`` for ``(task_id, result)`` pairs."""

    jobs: int = 2
    timeout: float = 10.0
    sys_path: list = field(default_factory=list)
    _slots: list = field(default_factory=list, init=False)
    _ctx: object = field(default=None, init=False)
    respawns: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if int(self.jobs) < 1:
            raise ValueError(f"jobs must be >= 1, got {self.jobs}")
        if not self.timeout > 0:
            raise ValueError(f"timeout must be > 0 seconds, got {self.timeout}")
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

    def submit(self, task_id: object, payload: dict, timeout: float | None = None) -> None:
        """Hand ``payload`` to an idle worker; RuntimeError when none is idle."""
        for s in self._slots:
            if s.task_id is None:
                s.task_id = task_id
                s.started = time.monotonic()
                s.deadline = s.started + (timeout or self.timeout)
                try:
                    s.conn.send((task_id, payload))
                except (BrokenPipeError, OSError):
                    pass  # the worker died idle; poll() reports it as a crash of this task
                return
        raise RuntimeError("no idle worker")

    def poll(self, wait: float = 0.1) -> list[tuple[object, dict]]:
        """Wait up to ``wait`` s for events; return finished ``(task_id, result)`` pairs."""
        busy = [s for s in self._slots if s.task_id is not None]
        if not busy:
            time.sleep(min(wait, 0.01))
            return []
        now = time.monotonic()
        limit = max(0.0, min(wait, min(s.deadline for s in busy) - now))
        handles = [s.conn for s in busy] + [s.proc.sentinel for s in busy]
        ready = set(mp_wait(handles, timeout=limit))
        out = []
        now = time.monotonic()
        for i, s in enumerate(self._slots):
            if s.task_id is None:
                continue
            result = None
            if s.conn in ready:
                try:
                    tid, result = s.conn.recv()
                except (EOFError, OSError):
                    result = None
            if result is None and (s.conn in ready or s.proc.sentinel in ready):
                s.proc.join(1.0)
                code = s.proc.exitcode
                try:
                    what = signal.Signals(-code).name if code is not None and code < 0 else f"exit code {code}"
                except ValueError:
                    what = f"signal {-code}"
                result = _harness_result("crash", f"worker process died: {what}",
                                         float(code) if code is not None else None, now - s.started)
                self._replace(i)
            elif result is None and now >= s.deadline:
                result = _harness_result("hang", f"no result within {s.deadline - s.started:.3g} s; "
                                         "worker killed", s.deadline - s.started, now - s.started)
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
