"""Finding kinds: every oracle names which of its violations a finding is; older files without
the field get the same kind from the message."""
from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from qhlab.oracles import check
from qhlab.oracles.findings import KINDS, Finding, derive_kind, finding_kind

try:
    from .test_oracles_cases import (concave_tent, cube, flipped_face, merged_nonplanar,
                                     missing_face, pulled_vertex, qhull_polygons, qhull_triangles,
                                     vertex_on_edge)
except ImportError:
    from test_oracles_cases import (concave_tent, cube, flipped_face, merged_nonplanar,
                                    missing_face, pulled_vertex, qhull_polygons, qhull_triangles,
                                    vertex_on_edge)

ROOT = Path(__file__).resolve().parent.parent


def broken_findings() -> list[Finding]:
    p = np.vstack([cube(0), [[0.0, 0.0, 0.2]], [[1.0, 1.0, 0.0]]])
    faces = qhull_polygons(p[:8])
    a = int(np.flatnonzero((p == [1, 1, -1]).all(1))[0])
    b = int(np.flatnonzero((p == [1, 1, 1]).all(1))[0])
    wrong_eps = SimpleNamespace(status="ok", strategy="talk", precision="float32", mesh=None)
    found = []
    for fs, kw in ((flipped_face(faces), {}), (missing_face(faces), {}),
                   (concave_tent(p, faces, 8), {}), (merged_nonplanar(faces), {}),
                   (faces + [np.array([0, 1])], {}), (vertex_on_edge(faces, a, b, 9), {}),
                   (pulled_vertex(qhull_triangles(p[:9]), 7, 8), {}),
                   ([], {"status": "degenerate", "dimension": 2}),
                   (faces, {"hull": wrong_eps, "epsilon": 1.0})):
        found += check(p, fs, **{"epsilon": None, **kw})
    return found


def test_every_finding_has_a_kind_its_message_implies():
    found = broken_findings()
    assert {f.oracle for f in found} >= {"integrity", "polygon", "euler", "vertex_degree",
                                         "convexity", "containment", "degenerate_status", "epsilon"}
    for f in found:
        assert f.kind in KINDS[f.oracle], (f.oracle, f.kind)
        # an older file stores no kind: the message gives the same one back
        assert derive_kind(f.oracle, f.message) == f.kind, f.message
        old = {k: v for k, v in f.to_dict().items() if k != "kind"}
        assert finding_kind(old) == f.kind


def test_convexity_kinds_are_told_apart():
    kinds = {derive_kind("convexity", m) for m in (
        "2 concave edge(s), worst centre 3ε above the neighbour plane; faces 1, 2",
        "1 coplanar (unmerged) edge(s): centre within ε/2 of the neighbour plane; faces 0, 1",
        "1 polygon(s) with a reflex polygon corner more than 2ε inside the line through its "
        "neighbours (worst 3ε): faces 2")}
    assert kinds == {"concave_edge", "coplanar_edge", "reflex_corner"}


def test_harness_kinds():
    assert derive_kind("crash", "worker process died: SIGSEGV") == "SIGSEGV"
    assert derive_kind("crash", "worker process died: exit code 3") == "exit_code_3"
    assert derive_kind("hang", "no result within 10 s; worker killed") == "timeout"
    # built, then the oracles overran or crashed (harness/pool.py): warnings, kinds of their own
    assert derive_kind("hang", "built in 3.82 s (status ok); judging did not finish within 60 s, "
                               "worker killed: this hull was not judged") == "judge_timeout"
    assert derive_kind("crash", "built in 3.82 s (status ok); worker process died while judging: "
                                "SIGSEGV: this hull was not judged") == "judge_crash"
    assert derive_kind("error", "qhlab raised ValueError: points must be finite") == "ValueError"
    assert derive_kind("error", "something odd") == "error"
    # a finding that states its kind keeps it
    assert Finding("convexity", "error", "anything", 1.0, kind="reflex_corner").kind == "reflex_corner"


def test_self_check_kinds_name_the_class_of_failure():
    """A "failed" build's self_check finding (harness.mutants.check_self_check) is of the class
    our hull's message names, so a shrink keeps that failure and not just any; messages of the
    hull's own wording (validate.h, horizon.h, quickhull.h)."""
    msgs = {
        "iteration 86: a face vertex lies 8.9 eps off its face plane": "failed_bent_face",
        "final check: containment: point 30 lies 2.04 eps outside face 14": "failed_containment",
        "final check: face 1 plane does not face outward": "failed_inward_face",
        "iteration 996: horizon is not a closed loop: edge 7 ends at vertex 168": "failed_horizon",
        "iteration 648: horizon is not simple: vertex 86 appears twice": "failed_horizon",
        "iteration 1222: repair left a face with fewer than 3 edges": "failed_repair",
        "iteration 510: repair: a slit spans its whole face": "failed_repair",
        "iteration limit reached (repairs keep re-adding points)": "failed_iteration_limit",
        "final check: face 40 still has conflict point 1736": "failed_status",
        "?": "failed_status",
    }
    for m, kind in msgs.items():
        assert derive_kind("self_check", f"hull status failed: {m}") == kind, m
        assert kind in KINDS["self_check"]
    import numpy as np
    from types import SimpleNamespace

    from qhlab.harness.mutants import check_self_check

    hull = SimpleNamespace(status="failed", message="final check: face 1 plane does not face outward",
                           faces=[], mesh=None, dimension=-1)
    (f,) = check_self_check(np.zeros((4, 3)), [], epsilon=None, hull=hull, status="failed")
    assert (f["oracle"], f["kind"]) == ("self_check", "failed_inward_face")


def test_shipped_corpus_findings_without_kind_get_one():
    for js in sorted((ROOT / "corpus").rglob("*.json")):
        meta = json.loads(js.read_text())
        for f in meta.get("findings", []):
            if f.get("oracle") in KINDS and len(KINDS[f["oracle"]]) > 1:
                assert finding_kind(f) in KINDS[f["oracle"]], (js, f["message"])
