"""Planted bugs: each changes behaviour on some input; the crash and the hang stay contained in a
subprocess. The unmutated hull is the reference."""
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from qhlab.hull_impl import MUTANTS, quickhull
from qhlab.hull_impl.strategies import MUTANT_IDS
sys.path.insert(0, os.path.dirname(__file__))  # helpers live beside the tests
from test_hull_impl_checks import check_ok_hull  # noqa: E402
from test_hull_impl_degenerate import FAMILIES  # noqa: E402

CRASHING = {"horizon_overflow", "merge_forever"}


def inputs():
    rng = np.random.default_rng(0)
    cube = rng.random((3000, 3))
    s = rng.normal(size=(1500, 3))
    out = {k: FAMILIES[k](0) for k in FAMILIES if k != "lens"}
    out["cube"] = cube
    out["sphere"] = s / np.linalg.norm(s, axis=1)[:, None]
    return out


INPUTS = inputs()


def signature(h):
    st = h.stats
    return (h.status, len(h.faces), tuple(h.vertex_ids.tolist()), st["iterations"], st["merges"],
            st["repairs"], st["plane_tests"], round(st["max_vertex_offset_eps"], 9))


BASE = {k: signature(quickhull(p)) for k, p in INPUTS.items()}


def test_every_mutant_is_documented_and_named():
    assert len(MUTANTS) >= 12 and set(MUTANTS) == set(MUTANT_IDS)
    assert len(set(MUTANT_IDS.values())) == len(MUTANT_IDS)
    assert all("'" in doc for name, doc in MUTANTS.items() if name != "skip_validate")
    with pytest.raises(ValueError, match="unknown mutant"):
        quickhull(INPUTS["cube"], mutant="nope")


@pytest.mark.parametrize("name", sorted(set(MUTANTS) - CRASHING - {"skip_validate"}))
def test_mutant_changes_behaviour_on_some_input(name):
    changed = [k for k, p in INPUTS.items() if signature(quickhull(p, mutant=name)) != BASE[k]]
    assert changed, f"{name} behaves exactly like the real hull on every input"


def test_some_mutants_break_an_invariant_the_checker_sees():
    broken = set()
    for name in ["skip_merge", "drop_orphans", "tiny_epsilon"]:
        for k, p in INPUTS.items():
            h = quickhull(p, mutant=name)
            if h.status != "ok":
                broken.add(name)
                continue
            try:
                check_ok_hull(p, h)
            except AssertionError:
                broken.add(name)
    assert broken == {"skip_merge", "drop_orphans", "tiny_epsilon"}


def test_skip_validate_reports_a_failed_hull_as_ok():
    p = FAMILIES["offset_grid"](0)
    honest = quickhull(p, epsilon="extent")
    assert honest.status == "failed" and ("final check" in honest.message or "iteration" in honest.message)
    assert quickhull(p, epsilon="extent", mutant="skip_validate").status == "ok"


def run_isolated(name, timeout):
    """A 60-gon cap with a point 1.5 eps above its centre: that eye sees one 60-edge face, and
    its 60 new faces merge back into one (a long horizon and a long merge chain)."""
    code = textwrap.dedent(f"""
        import numpy as np
        from qhlab.hull_impl import quickhull
        t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
        base = np.vstack([np.c_[np.cos(t), np.sin(t), np.zeros(60)], [[0, 0, -1.0]]])
        eps = quickhull(base, precision="float64").epsilon
        p = np.vstack([base, [[0, 0, 1.5 * eps]]])
        h = quickhull(p, precision="float64", mutant={name!r})
        print(h.status, h.stats["max_horizon"], h.stats["merges"])
    """)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)


def test_reference_prism_is_fine_in_a_subprocess():
    r = run_isolated(None, timeout=60)
    assert r.returncode == 0, r.stderr[-300:]
    status, horizon, merges = r.stdout.split()
    assert status == "ok" and int(horizon) > 24 and int(merges) > 4


def test_horizon_overflow_really_crashes():
    r = run_isolated("horizon_overflow", timeout=60)
    assert r.returncode < 0 or r.returncode >= 128, (r.returncode, r.stdout, r.stderr[-300:])


def test_merge_forever_really_hangs():
    with pytest.raises(subprocess.TimeoutExpired):
        run_isolated("merge_forever", timeout=5)
