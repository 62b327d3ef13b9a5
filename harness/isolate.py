"""One isolated child process driven synchronously over its stdin/stdout (no multiprocessing).

Used where ``multiprocessing`` children are not allowed — e.g. inside a Dask worker, which runs
as a daemonic process — to keep crash and hang isolation: ``IsolatedRunner.run(payload,
timeout, judge_timeout=None)`` returns the worker result dict (``worker.run_task``), or, as
``pool.py`` does: a ``crash`` / ``hang`` error result when the child dies or overruns
``timeout`` before its hull is built, a ``judge_crash`` / ``judge_timeout`` warning with the
build's summary when that happens while judging (``judge_timeout`` from the "built" message;
default ``timeout``). After either the next call starts a fresh child.

Framing: 8-byte little-endian length, then a pickle (protocol 5), both ways. Per task the child
writes a ``worker.Progress("built", summary)`` frame when the build returns, then the result
dict's frame. The child is ``python -m qhlab.harness.isolate``; it exits on EOF and dies with its
parent.
"""
from __future__ import annotations

import os
import pickle
import select
import struct
import subprocess
import sys
import time

_LEN = struct.Struct("<Q")
STARTUP = 120.0  # seconds a child may take to import numpy, the hull and the oracles


def _read_exact(fd: int, n: int, deadline: float | None) -> bytes | None:
    """Read ``n`` bytes; None on EOF; TimeoutError past ``deadline`` (monotonic)."""
    buf = bytearray()
    while len(buf) < n:
        if deadline is not None:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                raise TimeoutError
        chunk = os.read(fd, n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return bytes(buf)


def _write_frame(fd: int, obj: object) -> None:
    data = pickle.dumps(obj, protocol=5)
    view = memoryview(_LEN.pack(len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


class IsolatedRunner:
    """A lazily started child; ``run`` is synchronous and never raises for child failures."""

    def __init__(self, sys_path: list[str] | None = None) -> None:
        self.sys_path = list(sys_path or [])
        self.proc: subprocess.Popen | None = None
        self.restarts = 0

    def _start(self) -> None:
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([*self.sys_path, *filter(None, [env.get("PYTHONPATH")])])
        self.proc = subprocess.Popen([sys.executable, "-m", "qhlab.harness.isolate", str(os.getpid())],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
        # wait for the child's imports before any task's clock starts (a slow start is no hang)
        try:
            head = _read_exact(self.proc.stdout.fileno(), _LEN.size, time.monotonic() + STARTUP)
            ready = head and _read_exact(self.proc.stdout.fileno(), _LEN.unpack(head)[0], None)
        except TimeoutError:
            ready = None
        if not ready:
            raise RuntimeError(f"isolated worker did not start within {STARTUP} s")

    def _stop(self) -> None:
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            for f in (self.proc.stdin, self.proc.stdout):
                f.close()
            self.proc = None
            self.restarts += 1

    def run(self, payload: dict, timeout: float, judge_timeout: float | None = None) -> dict:
        from qhlab.harness.pool import (_harness_result, died_of, judge_crash_result,
                                        judge_timeout_result)
        from qhlab.harness.worker import Progress

        judge_timeout = judge_timeout or timeout
        if self.proc is None or self.proc.poll() is not None:
            self._stop() if self.proc is not None else None
            self._start()
        t0 = time.monotonic()
        deadline, built = t0 + timeout, None
        fd = self.proc.stdout.fileno()
        try:
            _write_frame(self.proc.stdin.fileno(), payload)
            while True:
                head = _read_exact(fd, _LEN.size, deadline)
                body = None if head is None else _read_exact(fd, _LEN.unpack(head)[0], None)
                msg = None if body is None else pickle.loads(body)
                if not isinstance(msg, Progress):
                    break
                if msg.event == "built":  # from now on the time and a death are the judging's
                    built, deadline = dict(msg.summary), time.monotonic() + judge_timeout
        except TimeoutError:
            self._stop()
            if built is not None:
                return judge_timeout_result(built, judge_timeout)
            return _harness_result("hang", f"no result within {timeout:.3g} s; worker killed",
                                   timeout, time.monotonic() - t0)
        except (BrokenPipeError, OSError):
            msg = None
        if msg is None:
            code = self.proc.wait()
            self._stop()
            if built is not None:
                return judge_crash_result(built, code)
            return _harness_result("crash", f"worker process died: {died_of(code)}", float(code),
                                   time.monotonic() - t0)
        return msg

    def close(self) -> None:
        if self.proc is not None:
            self.proc.stdin.close()
            try:
                self.proc.wait(2.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            self.proc.stdout.close()
            self.proc = None


def _child(parent_pid: int) -> None:
    from qhlab.harness.pool import PRELOAD
    from qhlab.harness.worker import Progress, _die_with_parent, _error, run_task

    _die_with_parent(parent_pid)
    fin, fout = sys.stdin.fileno(), sys.stdout.fileno()
    sys.stdout = sys.stderr  # anything a hull prints must not corrupt the frames
    for mod in PRELOAD:  # import now, so the first task's timeout measures only the task
        try:
            __import__(mod)
        except ImportError:
            pass
    _write_frame(fout, "ready")
    while True:
        head = _read_exact(fin, _LEN.size, None)
        if head is None:
            return
        payload = pickle.loads(_read_exact(fin, _LEN.unpack(head)[0], None))
        try:
            result = run_task(payload, on_built=lambda summary: _write_frame(
                fout, Progress("built", summary)))
        except Exception as e:
            result = _error(f"harness worker: {type(e).__name__}: {e}")
        _write_frame(fout, result)


if __name__ == "__main__":
    _child(int(sys.argv[1]))
