"""Peak memory of our Quickhull (float32, talk) against Qhull (scipy) and manifold3d, same inputs.

Linux only: before each build the process's peak resident set is reset (``echo 5 >
/proc/self/clear_refs``), and the peak (``VmHWM``) after it, minus the resident set before, is
the memory that build needed -- C++ allocations included, which tracemalloc cannot see. Each
(input, hull) pair runs in a fresh interpreter (memory a previous build freed stays resident in
the allocator's arenas and would hide the next build's peak); the input is made from the same
seed and allocated before the reset, so it is not counted, and each library builds a small hull
first so its start-up allocations are not charged. Run: ``python bench/hull_memory.py [--quick]``. Prints MiB per hull and ours' ratio to
each peer (< 1 means ours needs less). Also prints the pool our build reserves (virtual: pages it
never touches are never committed).
"""
from __future__ import annotations

import argparse
import ctypes
import gc
import sys

import numpy as np

from hull_speed import ball, cube, sphere  # noqa: E402  (same inputs as the speed benchmark)


def _status_kib(key: str) -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"{key} not in /proc/self/status")


def peak_mib(fn) -> float:
    """Peak resident memory in MiB that fn() adds on top of what the process already holds."""
    gc.collect()
    # give freed heap memory back to the system first: a build that reuses resident free
    # memory (glibc keeps large freed blocks once its mmap threshold has grown) would look free
    ctypes.CDLL("libc.so.6").malloc_trim(0)
    with open("/proc/self/clear_refs", "w") as fh:
        fh.write("5")  # reset VmHWM to the current VmRSS
    base = _status_kib("VmRSS")
    out = fn()
    peak = _status_kib("VmHWM")
    del out
    gc.collect()
    return (peak - base) / 1024.0


def measure(name: str, n: int, impl: str) -> float:
    """Runs in a fresh interpreter: the peak MiB of one build of `impl` on input (name, n)."""
    from scipy.spatial import ConvexHull
    import manifold3d

    from qhlab.hull_impl import quickhull

    build = {
        "ours": quickhull,
        "qhull": ConvexHull,
        "manifold3d": lambda q: manifold3d.Manifold.hull_points(q).to_mesh64(),
    }[impl]
    build(cube(1000, np.random.default_rng(0)))
    p = {"ball": ball, "cube": cube, "sphere": sphere}[name](n, np.random.default_rng(12345))
    return peak_mib(lambda: build(p))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="1e5 inputs only")
    args = ap.parse_args()
    if not sys.platform.startswith("linux"):
        sys.exit("hull_memory.py reads /proc/self: Linux only")
    import multiprocessing as mp

    from qhlab.hull_impl import quickhull

    cases = [("ball", 100_000), ("cube", 100_000), ("sphere", 100_000)]
    if not args.quick:
        cases += [("ball", 1_000_000), ("cube", 1_000_000)]
    ctx = mp.get_context("spawn")
    print(f"{'input':>8} {'n':>8} | {'ours MiB':>8} {'qhull':>8} {'manif':>8} | "
          f"{'vs qhull':>8} {'vs manif':>8} | {'pool MiB':>8} (reserved)")
    with ctx.Pool(1, maxtasksperchild=1) as pool:
        for name, n in cases:
            ours, qh, mf = (pool.apply(measure, (name, n, impl)) for impl in ("ours", "qhull", "manifold3d"))
            p = {"ball": ball, "cube": cube, "sphere": sphere}[name](n, np.random.default_rng(12345))
            reserved = quickhull(p).stats["pool_bytes"] / 2**20
            print(f"{name:>8} {n:>8} | {ours:8.1f} {qh:8.1f} {mf:8.1f} | {ours / qh:7.2f}x {ours / mf:7.2f}x | "
                  f"{reserved:8.0f}")


if __name__ == "__main__":
    main()
