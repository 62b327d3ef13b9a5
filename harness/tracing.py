"""Where a build of our hull first broke: the entry's points rebuilt with ``trace=True``.

``trace_build(points, strategy, precision, tolerance, timeout) -> dict`` runs the build in a
child process (``python -m qhlab.harness.tracing IN.npy OPTIONS.json``: a segfault or hang of
the hull is reported, not suffered) and returns:
- ``status``, ``message``: the build's (the same as without trace), or ``crash`` / ``hang``,
  or ``error`` with the hull's ValueError for bad input;
- ``iterations``: records kept; ``invalid``: how many iterations left the hull invalid;
- ``first_invalid``: the first such record (``iteration``, ``eye``, ``horizon``, ``new_faces``,
  ``merges``, ``repairs``, ``message``) or None;
- ``last``: the last record, or None.
``qhlab show ENTRY --trace`` prints it.
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def summarize(trace: list[dict] | None, status: str, message: str) -> dict:
    """The summary above from a hull's ``trace`` records."""
    trace = trace or []
    bad = [t for t in trace if not t["valid"]]
    return {"status": status, "message": message, "iterations": len(trace), "invalid": len(bad),
            "first_invalid": bad[0] if bad else None, "last": trace[-1] if trace else None}


def trace_build(points: np.ndarray, strategy: str = "talk", precision: str = "float32",
                tolerance: float | None = None, timeout: float = 60.0) -> dict:
    """Rebuild ``points`` with our hull and ``trace=True`` in a child process (module doc)."""
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "points.npy"
        np.save(src, np.asarray(points, dtype=np.float64))
        opts = json.dumps({"epsilon": strategy, "precision": precision, "tolerance": tolerance})
        try:
            p = subprocess.run([sys.executable, "-m", "qhlab.harness.tracing", str(src), opts],
                               capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return summarize(None, "hang", f"no result within {timeout:g} s")
    if p.returncode != 0:
        tail = (p.stderr.strip().splitlines() or [""])[-1]
        return summarize(None, "crash", f"child exited with code {p.returncode} {tail}".strip())
    return json.loads(p.stdout)


def _main(argv: list[str]) -> None:
    from qhlab.hull_impl import quickhull

    points = np.load(argv[0], allow_pickle=False)
    opts = json.loads(argv[1])
    try:
        h = quickhull(points, epsilon=opts["epsilon"], precision=opts["precision"],
                      tolerance=opts["tolerance"], trace=True)
    except ValueError as e:  # bad input: the hull's clear error, not a crash
        print(json.dumps(summarize(None, "error", f"ValueError: {e}")))
        return
    print(json.dumps(summarize(h.trace, h.status, h.message)))


if __name__ == "__main__":
    _main(sys.argv[1:])
