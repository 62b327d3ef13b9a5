"""The ``quickhull`` entry point and the ``Hull`` result (DESIGN.md §4, CONTRACTS.md ``Hull``)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qhlab.hull_impl import _core
from qhlab.hull_impl.strategies import DEFAULT_TOLERANCE, MUTANT_IDS, PRECISIONS, STRATEGIES

MAX_POINTS = 150_000_000


@dataclass
class Hull:
    """A convex hull built by :func:`quickhull`.

    Invariants when ``status == "ok"`` (checked by the C++ ``validate()`` before returning):
    ``faces`` form a closed 2-manifold of convex polygons (V − E + F = 2, ≥ 3 faces per vertex),
    each face CCW seen from outside, every plane outward, every edge convex up to ``epsilon``,
    every merged face's vertices within 4·``epsilon`` of their least-squares plane; the
    reported plane is shifted out to the face's highest vertex, so no vertex is above it.

    Fields: ``status`` "ok" | "degenerate" | "failed"; ``dimension`` 3 when ok, 0/1/2 when
    degenerate (coincident/collinear/coplanar within epsilon), -1 when failed; ``faces`` list of
    int32 arrays of indices into the input; ``vertex_ids`` sorted unique int32 input indices;
    ``planes`` (F, 4) float64 unit outward normal n and d with n·x = d (input units);
    ``epsilon`` the plane thickness used (input units); ``stats`` counters; ``mesh`` compacted
    half-edge arrays (CONTRACTS.md) or None; ``trace`` per-iteration records or None.

    Degenerate results have no faces, no planes and ``mesh = None``; ``vertex_ids`` holds the
    extreme points of the lower-dimensional hull: one point (dimension 0), the two ends of the
    segment (1), or the vertices of the convex polygon (2, whose CCW order around the normal of
    the fitted plane is in ``stats["outline"]``).
    """

    status: str
    dimension: int
    message: str
    faces: list[np.ndarray]
    vertex_ids: np.ndarray
    planes: np.ndarray
    epsilon: float
    strategy: str
    precision: str
    stats: dict = field(default_factory=dict)
    mesh: dict | None = None
    trace: list[dict] | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def as_points(points) -> np.ndarray:
    """Validates ``points`` and returns a C-contiguous (N, 3) float64 copy-or-view.

    Raises ValueError for: non-numeric data (strings, objects, complex, bool), ragged lists,
    wrong shape (anything but (N, 3); a single (3,) point is also rejected), no points, NaN or
    inf. Integer and float32 input is converted exactly (int64 beyond 2**53 rounds); strided or
    Fortran-order arrays are copied to C order.
    """
    try:
        arr = np.asarray(points)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        raise ValueError(f"points must be an (N, 3) array of reals: {exc}") from None
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"points must be real numbers, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError("points is empty (need at least one point)")
    if arr.shape[0] > MAX_POINTS:
        raise ValueError(f"too many points ({arr.shape[0]} > {MAX_POINTS})")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    finite = np.isfinite(arr)
    if not finite.all():
        row = int(np.argmin(finite.all(axis=1)))
        raise ValueError(f"points contain NaN or inf (first at row {row}: {arr[row].tolist()})")
    return arr


def quickhull(points, *, epsilon: str = "talk", precision: str = "float32",
              tolerance: float | None = None, trace: bool = False,
              merge_larger: bool = True, keep_plane: bool = False,
              mutant: str | None = None, safety_nets: bool = True) -> Hull:
    """Convex hull of ``points`` by the talk's Quickhull (fat planes, face merging).

    Parameters
    ----------
    points: array-like (N, 3) of reals, any dtype or memory order; see :func:`as_points` for
        what raises ValueError (NaN/inf, wrong shape, non-numeric, empty).
    epsilon: plane-thickness strategy, one of :data:`STRATEGIES` (formulas there).
    precision: "float32" (default; the rescaled input is rounded to float) or "float64".
    tolerance: input units; for "absolute" (default 1e-4) and "margin" (default 1e-3); must be
        finite and > 0; ignored by the other strategies.
    trace: record every iteration (eye, horizon, new faces, merges, repairs) and validate the
        whole hull after each one (``valid`` and ``message`` of the record: the first invalid
        iteration is where an invariant first broke). The build runs on as in plain mode, so
        status, faces and planes are the same as without trace.
    merge_larger: the talk's large-merge-cycle remedy: a first merge pass judges convexity
        against the larger face's plane (Lloyd's NONCONVEX_WRT_LARGER_FACE).
    keep_plane: the talk's other remedy: a merged face keeps whichever plane has the smaller
        maximum distance to the other face's vertices instead of a rebuilt Newell plane.
    mutant: name of a planted bug from :data:`MUTANTS` (detection-power runs only; two of them
        crash or hang on purpose, run those in a subprocess).
    safety_nets: the guards beyond the talk: a coplanar merge is refused when it would put
        a vertex more than 1.5ε off the merged plane or delete one more than ε above it; a
        coplanar merge whose topological repairs reach a dead end (a face collapsing to a 2-gon,
        a face adjacent to itself) is undone and refused (``stats["merges_refused"]``); a
        polygon corner more than 1.5ε inside its face after an iteration's merges (a sliver
        folded over the face, merged into it) is collapsed into a neighbouring vertex when the
        faces around it stay flat and convex and it stays within ε below them
        (``stats["folds_removed"]``, fat-plane strategies only); after
        the main loop a coplanar pass retries the edges so left and keeps a merge when the merged
        faces stay within 1.75ε of their planes, convex, and absorb every point they cover within
        1.75ε (thick faces), and reports a hull within ε of one plane as "degenerate",
        dimension 2; a final double-precision containment pass re-inserts any input point more
        than ε outside the output planes (ending as "failed" past 2ε; with ``exact``, any point
        strictly outside by exact orientation). Always off with a mutant, so no net hides the
        planted bug; ``safety_nets=False`` builds the matching baseline of a detection-power
        run, which then differs from the mutant by its bug alone.

    Defined answers: 1 point or all duplicates → "degenerate", dimension 0; 2 points or
    collinear within ε → dimension 1; 3 points or coplanar within ε → dimension 2. Coordinates
    of any magnitude (1e300, subnormal) are rescaled by an exact power of two first; epsilon and
    planes are reported in input units. A precision failure caught by the self-check gives
    "failed" with a message, never a broken hull marked ok.
    """
    if epsilon not in STRATEGIES:
        raise ValueError(f"unknown epsilon strategy {epsilon!r}; choose one of {sorted(STRATEGIES)}")
    if precision not in PRECISIONS:
        raise ValueError(f"unknown precision {precision!r}; choose one of {list(PRECISIONS)}")
    if tolerance is None:
        tol = DEFAULT_TOLERANCE.get(epsilon, 1e-4)
    else:
        try:
            tol = float(tolerance)
        except (TypeError, ValueError):
            raise ValueError(f"tolerance must be a positive real, got {tolerance!r}") from None
        if not (math.isfinite(tol) and tol > 0):
            raise ValueError(f"tolerance must be finite and > 0, got {tolerance!r}")
    if mutant is not None and mutant not in MUTANT_IDS:
        raise ValueError(f"unknown mutant {mutant!r}; choose one of {sorted(MUTANT_IDS)}")
    pts = as_points(points)
    raw = _core.build(pts, epsilon, precision, tol, bool(trace), bool(merge_larger), bool(keep_plane),
                      MUTANT_IDS.get(mutant, 0) if mutant else 0, bool(safety_nets), True)
    sizes = raw["face_sizes"]
    flat = raw["face_indices"]
    # views into one flat array (np.split costs microseconds per face: 0.5 s on a 1e5 sphere)
    offs = np.concatenate([[0], np.cumsum(sizes)]).tolist()
    faces = [flat[a:b] for a, b in zip(offs[:-1], offs[1:])]
    stats = dict(raw["stats"])
    stats["faces"] = len(sizes)
    stats["vertices"] = int(len(raw["vertex_ids"]))
    if raw["dimension"] == 2:
        stats["outline"] = raw["outline"].tolist()
    ok = raw["status"] == "ok"
    return Hull(
        status=raw["status"],
        dimension=int(raw["dimension"]),
        message=raw["message"],
        faces=faces,
        vertex_ids=raw["vertex_ids"],
        planes=raw["planes"],
        epsilon=float(raw["epsilon"]),
        strategy=epsilon,
        precision=precision,
        stats=stats,
        mesh=dict(raw["mesh"]) if ok else None,
        trace=raw["trace"],
    )
