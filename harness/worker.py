"""The worker side of crash isolation: build one hull, judge it, send back a plain dict.

A worker is a long-lived process (see ``pool.py``) that loops on ``conn.recv()``: each message is
``(task_id, payload)``; the reply is ``(task_id, result)``, preceded by one progress message
``(task_id, Progress("built", summary))`` as soon as the adapter's build has returned and before
the checker starts (not when the adapter fails or raises: then nothing is judged). The pool
tells the two apart by type (a result is a plain dict, never a ``Progress``) and uses the progress
to charge a later overrun or crash to the judging, not to the hull. ``summary`` holds the result
keys the build alone decides (``BUILD_KEYS``). ``run_task`` is also usable in-process (e.g. by
tests), but only a worker makes a segfault or an endless loop survivable.

Severity (``qhlab.oracles.findings``): ``error`` findings are failures; ``warning`` findings are
quality notes that a correct hull may have — recorded, never a signature. A result dict with an
error finding also holds ``faces`` (the failing hull's polygons). A result dict always holds ``status`` (the hull's status, or ``error``), ``dimension``,
``seconds`` (build time only), ``n_vertices``, ``n_faces``, ``epsilon`` (thickness the oracles
used), ``findings`` (list of {oracle, severity, message, measure, elements, kind}) and ``quality``
(dict or None). An exception raised by the adapter becomes one ``error`` finding; one raised by
the checker too (with ``checker`` in its message), so the campaign never stops on it.
"""
from __future__ import annotations

import ctypes
import importlib
import math
import os
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from typing import Callable

import numpy as np

from qhlab.generators.units import talk_epsilon
from qhlab.harness.cells import Cell

DEFAULT_CHECKER = "qhlab.oracles:check"
#: ``check`` plus a ``self_check`` finding for a build whose status is "failed"
#: (``qhlab.harness.mutants.check_self_check``); campaigns judge with it by default
#: (``CampaignConfig.self_check``).
SELF_CHECK_CHECKER = "qhlab.harness.mutants:check_self_check"


def judging_checker(checker: str, self_check: bool) -> str:
    """The checker a campaign judges with: the self-check checker in place of the default one
    when ``self_check``, else ``checker`` as given."""
    return SELF_CHECK_CHECKER if self_check and checker == DEFAULT_CHECKER else checker
#: The result keys known once the build has returned (what a ``Progress("built")`` carries).
BUILD_KEYS = ("status", "dimension", "seconds", "n_vertices", "n_faces", "epsilon")
_adapters: dict = {}
_functions: dict = {}


@dataclass(frozen=True)
class Progress:
    """A message a worker sends about a task before its result; never a result itself.

    A class of its own rather than a dict with a marker key: a result is a plain dict, so the
    receiver tells them apart by type and no result key can ever be mistaken for a marker."""

    event: str       # "built": the adapter returned, the checker is about to start
    summary: dict    # the result's ``BUILD_KEYS``


def load_function(spec: str) -> Callable:
    """Import ``"package.module:function"`` (cached); ValueError naming the spec if it is bad."""
    if spec in _functions:
        return _functions[spec]
    module, sep, name = spec.partition(":")
    if not sep or not module or not name:
        raise ValueError(f"{spec!r}: expected MODULE:FUNCTION")
    try:
        fn = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"cannot load {spec!r}: {e}") from e
    _functions[spec] = fn
    return fn


def _accepts(fn: Callable, name: str) -> bool:
    """Does ``fn`` take keyword ``name`` (by name or through ``**kwargs``)? Plug-in checkers
    written against the older call keep working without the newer keywords."""
    import inspect

    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.name == name or p.kind is p.VAR_KEYWORD for p in params)


def _adapter(cell: Cell):
    from qhlab.harness.adapters import get_adapter

    if cell not in _adapters:
        if cell.impl == "qhlab":
            _adapters[cell] = get_adapter("qhlab", strategy=cell.strategy, precision=cell.precision,
                                          tolerance=cell.tolerance,
                                          options=dict(cell.options) or None)
        else:
            _adapters[cell] = get_adapter(cell.impl, options=dict(cell.options) or None)
    return _adapters[cell]


def _finding_dict(f: object) -> dict:
    get = (lambda k, d=None: f.get(k, d)) if isinstance(f, dict) else (lambda k, d=None: getattr(f, k, d))
    measure = get("measure")
    try:
        measure = float(measure) if measure is not None else None
    except (TypeError, ValueError):
        measure = None
    if measure is not None and not math.isfinite(measure):
        measure = None
    elements = get("elements")
    try:
        elements = np.asarray(elements).ravel()[:64].tolist() if elements is not None else []
    except Exception:  # elements are advisory; never let them break a result
        elements = []
    from qhlab.oracles.findings import finding_kind

    return {"oracle": str(get("oracle", "unknown")), "severity": str(get("severity", "error")),
            "message": str(get("message", "")), "measure": measure, "elements": elements,
            "kind": finding_kind(f)}


def _error(message: str, seconds: float = 0.0) -> dict:
    from qhlab.oracles.findings import derive_kind

    return {"status": "error", "dimension": -1, "seconds": seconds, "n_vertices": 0, "n_faces": 0,
            "epsilon": None, "quality": None,
            "findings": [{"oracle": "error", "severity": "error", "message": message,
                          "measure": None, "elements": [], "kind": derive_kind("error", message)}]}


def run_task(payload: dict, on_built: Callable[[dict], None] | None = None) -> dict:
    """Build the hull of ``payload["points"]`` under ``payload["cell"]`` and judge it.

    ``on_built(summary)`` (the result's ``BUILD_KEYS``) is called once the build has returned and
    before the checker starts, so a supervisor can time (and blame) the judging separately."""
    points = np.ascontiguousarray(payload["points"], dtype=np.float64)
    cell = Cell.from_dict(payload["cell"])
    try:
        adapter = _adapter(cell)
    except Exception as e:
        return _error(f"adapter {cell.impl!r}: {type(e).__name__}: {e}")
    t0 = time.perf_counter()
    try:
        r = adapter.build(points)
    except Exception as e:
        tb = traceback.format_exception_only(type(e), e)[-1].strip()
        return _error(f"{cell.impl} raised {tb}", time.perf_counter() - t0)
    seconds = time.perf_counter() - t0
    eps = r.epsilon if r.epsilon is not None and math.isfinite(r.epsilon) else talk_epsilon(points, "float64")
    faces = [np.asarray(f, dtype=np.int64) for f in r.faces]
    verts = np.unique(np.concatenate(faces)) if faces else np.zeros(0, np.int64)
    result = {"status": r.status, "dimension": int(r.dimension), "seconds": seconds,
              "n_vertices": int(len(verts)), "n_faces": len(faces), "epsilon": float(eps),
              "quality": None, "findings": []}
    if on_built is not None:
        on_built({k: result[k] for k in BUILD_KEYS})
    try:
        check = load_function(payload.get("checker") or DEFAULT_CHECKER)
        extra = {}
        if not getattr(adapter, "detects_degenerate", True) and _accepts(check, "detects_degenerate"):
            # the library never says "degenerate": degenerate_status holds it to its output only
            extra["detects_degenerate"] = False
        found = check(points, faces, epsilon=eps, hull=r.hull,
                      convexity=getattr(adapter, "convexity",
                                        "weak" if adapter.triangulated else "strict"),
                      status=r.status, dimension=r.dimension, **extra)
        result["findings"] = [_finding_dict(f) for f in found]
    except Exception as e:
        tb = traceback.format_exception_only(type(e), e)[-1].strip()
        result["findings"] = _error(f"checker raised {tb}")["findings"]
    if any(f["severity"] == "error" for f in result["findings"]):
        # the failing hull itself, for corpus sidecars and reports (indices into ``points``)
        result["faces"] = [f.tolist() for f in faces]
    if payload.get("quality"):
        result["quality"] = _quality(points, faces, eps, r)
    return result


def _quality(points: np.ndarray, faces: list, eps: float, r) -> dict | None:
    """Hull quality vs the exact hull, from ``qhlab.oracles.quality`` when it is installed."""
    try:
        from qhlab.oracles.quality import quality
    except ImportError:
        return None
    try:
        q = quality(points, faces, epsilon=eps)
        return dict(q) if not isinstance(q, dict) else q
    except Exception as e:
        return {"error": f"{type(e).__name__}: {e}"}


def _die_with_parent(parent_pid: int) -> None:
    """Make an orphaned worker exit: ``kill -9`` of the campaign must not leave busy workers."""
    try:  # Linux: SIGKILL when the forking process (the forkserver) dies
        ctypes.CDLL(None, use_errno=True).prctl(1, 9)  # PR_SET_PDEATHSIG, SIGKILL
    except Exception:
        pass

    def watch() -> None:
        while True:
            time.sleep(0.5)
            try:
                os.kill(parent_pid, 0)
            except OSError:
                os._exit(3)

    threading.Thread(target=watch, daemon=True).start()


def worker_main(conn, init: dict) -> None:
    """Loop: receive ``(task_id, payload)``, send ``(task_id, Progress("built", summary))`` when
    the build returns, then reply ``(task_id, result)``; ``None`` or EOF ends."""
    for p in reversed(init.get("sys_path", [])):
        if p not in sys.path:
            sys.path.insert(0, p)
    _die_with_parent(init["parent_pid"])
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        task_id, payload = msg

        def built(summary: dict, task_id=task_id) -> None:
            conn.send((task_id, Progress("built", summary)))

        try:
            result = run_task(payload, on_built=built)
        except Exception as e:  # a harness bug must still come back as a finding
            result = _error(f"harness worker: {type(e).__name__}: {e}")
        conn.send((task_id, result))
