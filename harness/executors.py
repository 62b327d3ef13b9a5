"""Executors: where a campaign's tasks run. Both offer the ``WorkerPool`` interface
(``idle``, ``busy``, ``submit``, ``poll``, ``close``, ``respawns``) that the engine drives.

- ``local`` (default): ``pool.WorkerPool``, long-lived forkserver workers on this machine.
- ``dask``: tasks go to a ``distributed`` cluster (``scheduler`` address, or a ``LocalCluster``
  with ``jobs`` single-threaded workers). Each Dask worker thread keeps an ``IsolatedRunner``
  child, so a segfault or hang still kills only that child; the campaign process alone writes
  findings, corpus and database, so a lost Dask worker loses no finding — Dask re-runs its
  units (they are seed-addressed and pure) and results arrive once.
"""
from __future__ import annotations

import sys
import threading

from qhlab.harness.pool import WorkerPool

EXECUTORS = ("local", "dask")
_local = threading.local()


def _run_on_dask_worker(payload: dict, timeout: float, sys_path: list[str],
                        judge_timeout: float | None = None) -> dict:
    runner = getattr(_local, "runner", None)
    if runner is None:
        from qhlab.harness.isolate import IsolatedRunner

        runner = _local.runner = IsolatedRunner(sys_path)
    return runner.run(payload, timeout, judge_timeout)


class DaskPool:
    """``WorkerPool``-compatible front to a Dask cluster.

    It offers ``depth`` tasks per worker thread: a Dask round trip (client → scheduler → worker
    → child and back) costs milliseconds, about as much as a small hull, so with one task per
    thread the workers would idle between tasks, and shrinking — one trial per signature at a
    time — would crawl. Queued tasks do not count against their timeout: the child on the worker
    times the hull itself (the build against ``timeout``, the judging against ``judge_timeout``,
    as ``WorkerPool`` does).
    """

    def __init__(self, jobs: int, timeout: float, sys_path: list[str],
                 scheduler: str | None = None, depth: int = 4,
                 judge_timeout: float | None = None) -> None:
        from distributed import Client, LocalCluster

        if int(jobs) < 1:
            raise ValueError(f"jobs must be >= 1, got {jobs}")
        # the children import ``user:`` hulls and plug-ins the way the campaign process does
        self.timeout, self.sys_path = timeout, list(dict.fromkeys([*sys_path, *sys.path]))
        self.judge_timeout = judge_timeout or timeout
        self.cluster = None
        if scheduler:
            self.client = Client(scheduler)
        else:
            self.cluster = LocalCluster(n_workers=int(jobs), threads_per_worker=1, processes=True,
                                        dashboard_address=None)
            self.client = Client(self.cluster)
        self.threads = max(1, sum(self.client.nthreads().values()))
        self.depth = max(1, int(depth))   # slots per worker thread (the engine reads it)
        self.slots = self.threads * self.depth
        self.futures: dict = {}
        self.respawns = 0

    @property
    def busy(self) -> int:
        return len(self.futures)

    @property
    def idle(self) -> int:
        return max(0, self.slots - len(self.futures))

    def submit(self, task_id: object, payload: dict, timeout: float | None = None,
               judge_timeout: float | None = None) -> None:
        fut = self.client.submit(_run_on_dask_worker, payload, timeout or self.timeout,
                                 self.sys_path, judge_timeout or self.judge_timeout,
                                 pure=False, retries=2)
        self.futures[fut] = task_id

    def poll(self, wait: float = 0.1) -> list[tuple[object, dict]]:
        from distributed import wait as dwait

        from qhlab.harness.worker import _error

        if not self.futures:
            return []
        try:
            done, _ = dwait(list(self.futures), timeout=wait, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return []
        out = []
        for fut in done:
            tid = self.futures.pop(fut)
            try:
                out.append((tid, fut.result()))
            except Exception as e:  # the unit failed on Dask itself (e.g. workers kept dying)
                out.append((tid, _error(f"dask: {type(e).__name__}: {e}")))
        return out

    def close(self) -> None:
        for fut in self.futures:
            fut.cancel()
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def make_pool(executor: str, jobs: int, timeout: float, sys_path: list[str],
              scheduler: str | None = None, judge_timeout: float | None = None):
    """The pool for ``--executor``: ``timeout`` bounds a task's build, ``judge_timeout``
    (None: ``timeout``) its judging after the build (``pool.py``); ValueError for an unknown
    name."""
    if executor == "local":
        if scheduler:
            raise ValueError("--scheduler needs --executor dask")
        return WorkerPool(jobs, timeout, sys_path, judge_timeout)
    if executor == "dask":
        return DaskPool(jobs, timeout, sys_path, scheduler, judge_timeout=judge_timeout)
    raise ValueError(f"--executor {executor!r}: expected one of {', '.join(EXECUTORS)}")
