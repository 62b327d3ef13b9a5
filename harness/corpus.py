"""The corpus: one folder per failure signature, each entry ``<sha1>.npy`` + ``<sha1>.json``.

Layout (DESIGN §7): ``CORPUS/<signature>/<sha1>.npy`` holds the points (float64, (N,3));
``<sha1>.json`` holds ``signature``, ``findings`` [{oracle, severity, message, measure}],
``generator``, ``params``, ``seed``, ``transforms``, ``strategy``, ``precision``, ``impl``,
``versions``, ``minimized_from`` (sha1 of the original it was shrunk from, or null) and ``replay``
(a shell command, run from the repository root, that reproduces it). sha1 is of the float64
bytes and shape, so an identical case is stored once.

Invariants: the ``.npy`` is written before its ``.json`` (both atomically), so a ``.json`` always
has its points; an original stays beside its minimized case.
"""
from __future__ import annotations

import hashlib
import json
import os
import platform
import shlex
from pathlib import Path

import numpy as np

from qhlab.harness import atomic

ENTRY_KEYS = ("signature", "findings", "generator", "params", "seed", "transforms", "strategy",
              "precision", "impl", "versions", "minimized_from", "replay")


def points_sha1(points: np.ndarray) -> str:
    p = np.ascontiguousarray(points, dtype=np.float64)
    return hashlib.sha1(repr(p.shape).encode() + p.tobytes()).hexdigest()


def versions() -> dict:
    """Versions that matter for reproducing a case."""
    out = {"python": platform.python_version(), "numpy": np.__version__}
    try:
        from importlib.metadata import version

        out["qhlab"] = version("qhlab")
    except Exception:
        out["qhlab"] = "unknown"
    return out


def repo_root() -> Path | None:
    """The checkout this package runs from (an editable install), or None (a wheel)."""
    root = Path(__file__).resolve().parent.parent
    return root if (root / "pyproject.toml").is_file() and (root / "harness").is_dir() else None


def _display_path(path: Path) -> str:
    """Relative to the repository root when inside it (the shipped ``corpus/``, or a run folder
    under ``runs/``, which a fresh checkout of the same tree has at the same place), else
    absolute. Relative to the *root*, not to the current folder: the command starts with
    ``.venv/bin/qhlab``, so it is run from the root whatever folder the campaign ran in."""
    path = Path(path).resolve()
    base = repo_root() or Path.cwd().resolve()
    try:
        return str(path.relative_to(base))
    except ValueError:
        return str(path)


def replay_command(json_path: Path) -> str:
    """One shell line, run from a checkout's root (where ``.venv/`` is), reproducing the entry.

    Everything else it needs is in the entry: points in the ``.npy``, the cell, the checker and
    ``sys_path`` (folders a ``user:`` hull or plug-in was imported from, which replay adds)."""
    return f".venv/bin/qhlab replay {shlex.quote(_display_path(json_path))}"


def write_entry(corpus_dir: str | Path, points: np.ndarray, meta: dict) -> Path:
    """Store ``points`` with sidecar ``meta`` under ``corpus_dir/<meta['signature']>/``.

    Missing DESIGN keys are filled (``versions``, ``replay``, ``minimized_from`` = None);
    returns the ``.json`` path.
    """
    if "signature" not in meta or not meta["signature"]:
        raise ValueError("corpus entry needs a signature")
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    sha = points_sha1(points)
    folder = Path(corpus_dir) / meta["signature"]
    js = folder / f"{sha}.json"
    meta = {"findings": [], "generator": "unknown", "params": {}, "seed": None, "transforms": [],
            "strategy": "-", "precision": "-", "impl": "qhlab", "minimized_from": None,
            **meta, "sha1": sha, "n_points": int(len(points))}
    meta.setdefault("versions", versions())
    meta["replay"] = replay_command(js)
    meta["findings"] = [{k: f.get(k) for k in ("oracle", "severity", "message", "measure", "kind")
                         if k != "kind" or f.get("kind")} for f in meta["findings"]]
    atomic.write_npy(folder / f"{sha}.npy", points)
    atomic.write_json(js, meta)
    return js


def load_entry(json_path: str | Path) -> tuple[np.ndarray, dict]:
    """Points and sidecar of one entry; ValueError naming the file if it is unreadable."""
    js = Path(json_path)
    try:
        meta = json.loads(js.read_text())
    except (OSError, ValueError) as e:
        raise ValueError(f"{js}: not a readable corpus sidecar ({e})") from e
    npy = js.with_suffix(".npy")
    if npy.exists():
        points = np.load(npy, allow_pickle=False)
    elif "points" in meta:
        points = np.asarray(meta["points"], dtype=np.float64)
    else:
        raise ValueError(f"{js}: no {npy.name} beside it and no 'points' inside")
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"{js}: points have shape {points.shape}, expected (N, 3)")
    return points, meta


def list_entries(path: str | Path, *, include_superseded: bool = False) -> list[Path]:
    """Sidecars under ``path`` (a folder, searched recursively, or one ``.json``), sorted.

    An original whose minimized case sits beside it is left out unless ``include_superseded``.
    """
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise ValueError(f"{path}: no such corpus folder or entry")
    found = sorted(p for p in path.rglob("*.json") if _is_entry(p))
    if include_superseded:
        return found
    superseded = set()
    for p in found:
        try:
            src = json.loads(p.read_text()).get("minimized_from")
        except ValueError:
            continue
        if src:
            superseded.add(p.with_name(f"{src}.json"))
    return [p for p in found if p not in superseded]


def _is_entry(p: Path) -> bool:
    if p.name.startswith("."):
        return False
    if p.with_suffix(".npy").exists():
        return True
    try:
        return "points" in json.loads(p.read_text())
    except (OSError, ValueError):
        return False


def signatures(corpus_dir: str | Path) -> set[str]:
    """Signature folders that hold at least one entry."""
    d = Path(corpus_dir)
    if not d.is_dir():
        return set()
    return {p.name for p in d.iterdir() if p.is_dir() and any(p.glob("*.json"))}


def import_public(src: str | Path, corpus_dir: str | Path, *, strategy: str = "talk") -> list[Path]:
    """Convert public failure inputs (JSON with ``points`` and provenance) into corpus entries.

    Every field but ``points`` is kept verbatim; each becomes signature ``public-<file stem>``
    replayed against our hull at its recorded ``precision`` (float64 when none is recorded).
    These inputs broke other implementations; ``findings`` is empty because ours must pass them.
    """
    out = []
    for f in sorted(Path(src).glob("*.json")):
        raw = json.loads(f.read_text())
        points = np.asarray(raw.pop("points"), dtype=np.float64)
        meta = dict(raw)
        meta.update({"signature": f"public-{f.stem}", "generator": "public", "params": {},
                     "seed": None, "transforms": [], "impl": "qhlab", "strategy": strategy,
                     "precision": raw.get("precision", "float64"), "findings": [],
                     "minimized_from": None, "public_file": f.name})
        out.append(write_entry(corpus_dir, points, meta))
    return out


def keep(entries: list[str | Path], dest: str | Path) -> list[Path]:
    """Copy corpus entries (with the originals they were minimized from) into ``dest``.

    Points and sidecars are rewritten through ``write_entry`` so each ``replay`` command names
    the new place (e.g. the repository's ``corpus/``, replayable on a fresh checkout).
    """
    out = []
    for e in entries:
        for js in list_entries(e):
            points, meta = load_entry(js)
            src = meta.get("minimized_from")
            if src and (js.parent / f"{src}.json").exists():
                p0, m0 = load_entry(js.parent / f"{src}.json")
                write_entry(dest, p0, {k: v for k, v in m0.items() if k != "replay"})
            out.append(write_entry(dest, points, {k: v for k, v in meta.items() if k != "replay"}))
    return out
