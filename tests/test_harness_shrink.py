import time

import numpy as np

from qhlab.harness.shrink import ShrinkJob, ddmin, minimize, round_mantissa, simplify_bits


def drive(gen, pred):
    try:
        cand = next(gen)
        while True:
            cand = gen.send(pred(cand))
    except StopIteration as s:
        return s.value


def test_ddmin_isolates_the_two_needed_points():
    pts = np.random.default_rng(0).random((200, 3))
    need = {tuple(pts[17]), tuple(pts[142])}
    best = drive(ddmin(pts), lambda q: need <= {tuple(r) for r in q})
    assert {tuple(r) for r in best} == need


def test_ddmin_result_always_reproduces_and_is_one_minimal():
    pts = np.random.default_rng(1).random((64, 3))
    pred = lambda q: (q[:, 0] > 0.5).sum() >= 3
    best = drive(ddmin(pts), pred)
    assert pred(best) and len(best) == 3
    assert all(not pred(np.delete(best, i, axis=0)) for i in range(len(best)))


def test_round_mantissa_keeps_exponent_and_zero():
    x = np.array([[0.0, 3.0, -0.7], [1e-30, 1e30, 5.5]])
    r = round_mantissa(x, 1)
    assert r[0, 0] == 0.0 and r[0, 1] in (2.0, 4.0, 3.0)
    assert np.all(np.sign(r) == np.sign(x))
    nz = x != 0
    assert np.all((np.abs(r[nz] / x[nz]) >= 0.5) & (np.abs(r[nz] / x[nz]) <= 1.5))
    assert np.array_equal(round_mantissa(x, 60), x)


def test_simplify_bits_picks_fewest_bits_that_reproduce():
    pts = np.random.default_rng(2).random((5, 3)) + 1.0  # in [1, 2)
    pred = lambda q: bool((q > 1.4).any())  # survives rounding once there are >= 2-ish bits
    best = drive(simplify_bits(pts), pred)
    assert pred(best)
    m, _ = np.frexp(best)
    assert np.all((m * 2**8) % 1 == 0)  # at most 8 mantissa bits survive


def test_minimize_planted_failure_much_smaller():
    pts = np.random.default_rng(3).uniform(-1, 1, (500, 3))
    best, trials = minimize(pts, lambda q: len(q) >= 4 and (q[:, 0] > 0.95).any(), seconds=20)
    assert len(best) == 4 and (best[:, 0] > 0.95).any()
    assert trials < 400


def test_shrink_job_stops_at_deadline_keeping_best():
    pts = np.random.default_rng(4).random((100, 3))
    job = ShrinkJob(pts, time.monotonic() + 0.05)
    n = 0
    while not job.done:
        time.sleep(0.01)
        job.feed(True)
        n += 1
    assert n < 20 and len(job.best) < len(pts)


# --- the same defect, not just the same signature ------------------------------------------------

from qhlab.harness.cells import Cell  # noqa: E402
from qhlab.harness.shrink import (defect_kind, minimize_isolated, same_defect,  # noqa: E402
                                  shrink_rounds, shrink_steps)
from tests.fixtures.standins import check_kinds, two_kinds_case  # noqa: E402

KINDS_CHECK = "tests.fixtures.standins:check_kinds"
NO_FACES = Cell("user:tests.fixtures.bad_hulls:no_faces")


def kinds_of(points):
    from qhlab.harness.worker import _finding_dict

    return [f["kind"] for f in map(_finding_dict, check_kinds(points, [], epsilon=1.0))]


def test_same_defect_needs_oracle_severity_and_kind():
    f = [{"oracle": "convexity", "severity": "error", "kind": "reflex_corner", "message": ""},
         {"oracle": "planarity", "severity": "warning", "kind": "bent_polygon", "message": ""}]
    assert same_defect(f, "convexity", "reflex_corner") and same_defect(f, "convexity")
    assert not same_defect(f, "convexity", "coplanar_edge")
    assert not same_defect(f, "planarity", "bent_polygon")  # a warning is no failure
    # a finding without a kind (older file, plug-in checker) is judged by its message
    old = [{"oracle": "convexity", "severity": "error",
            "message": "3 concave edge(s), worst centre 4ε above the neighbour plane; faces 1, 2"}]
    assert defect_kind(old, "convexity") == "concave_edge" and same_defect(old, "convexity", "concave_edge")
    assert defect_kind(old, "containment") is None


def test_shrinking_keeps_the_kind_the_signature_alone_would_switch():
    pts = two_kinds_case(1, 0).points
    assert kinds_of(pts) == ["coplanar_edge", "reflex_corner"]
    check = lambda q: [{"oracle": "convexity", "severity": "error", "kind": k} for k in kinds_of(q)]
    loose, _ = minimize(pts, lambda q: same_defect(check(q), "convexity"), seconds=30)
    tight, _ = minimize(pts, lambda q: same_defect(check(q), "convexity", "coplanar_edge"), seconds=30)
    assert kinds_of(loose) == ["reflex_corner"]           # the old predicate changed the defect
    assert "coplanar_edge" in kinds_of(tight) and len(tight) == 2


def test_isolated_shrinking_keeps_the_kind_and_any_jobs_gives_the_same_case():
    pts = two_kinds_case(1, 0).points
    run = lambda **kw: minimize_isolated(pts, NO_FACES, "convexity", checker=KINDS_CHECK,
                                         seconds=60, timeout=10, **kw)
    loose, _ = run(kind=None)
    tight, trials1 = run(kind="coplanar_edge")
    tight2, trials2 = run(kind="coplanar_edge", jobs=2)
    assert kinds_of(loose) == ["reflex_corner"]
    assert kinds_of(tight) == ["coplanar_edge"] and len(tight) == 2
    assert np.array_equal(tight, tight2)          # speculative trials never change the result
    assert trials2 >= trials1


def test_rounds_driven_one_at_a_time_are_the_old_sequence():
    # the one-candidate-at-a-time driver asks exactly the questions the rounds pose, in order
    pts = np.random.default_rng(5).random((37, 3))
    pred = lambda q: len(q) >= 3 and (q[:, 2] > 0.8).sum() >= 2
    asked = []
    gen = shrink_steps(pts)
    try:
        cand = next(gen)
        while True:
            asked.append(cand)
            cand = gen.send(pred(cand))
    except StopIteration as s:
        best = s.value
    rounds, order = shrink_rounds(pts), []
    try:
        batch = next(rounds)
        while True:
            hit = next((i for i, c in enumerate(batch) if (order.append(c) or pred(c))), None)
            batch = rounds.send(hit)
    except StopIteration as s:
        assert np.array_equal(s.value, best)
    assert len(order) == len(asked) and all(np.array_equal(a, b) for a, b in zip(asked, order))
    assert pred(best) and len(best) == 3


def test_campaign_minimized_entry_keeps_the_original_kind(tmp_path):
    import json

    from qhlab.harness.campaign import CampaignConfig, run_campaign

    r = run_campaign(CampaignConfig(out=tmp_path / "r", seed=1, seconds=0, cases=1, jobs=1,
                                    cells=[NO_FACES], case_source="tests.fixtures.standins:two_kinds_case",
                                    checker=KINDS_CHECK, shrink_seconds=60, report=False))
    (sig,) = r.new_signatures
    metas = [json.loads(p.read_text()) for p in (tmp_path / "r" / "corpus" / sig).glob("*.json")]
    by_role = {m["role"]: m for m in metas}
    assert by_role["original"]["kind"] == "coplanar_edge"
    small = by_role["minimized"]
    assert small["n_points"] == 2 and small["findings"][0]["kind"] == "coplanar_edge"


def test_resumed_shrink_of_an_entry_without_kind_derives_it(tmp_path):
    # an entry written before findings had a kind: its defect comes from the message
    import json

    from qhlab.harness import corpus
    from qhlab.harness.campaign import CampaignConfig, run_campaign

    pts = two_kinds_case(1, 0).points
    sig = "convexity-user_tests.fixtures.bad_hulls_no_faces-_-_-cube"
    msgs = [f.message for f in check_kinds(pts, [], epsilon=1.0)]
    corpus.write_entry(tmp_path / "r" / "corpus", pts, {
        "signature": sig, "oracle": "convexity", "role": "original", "impl": NO_FACES.impl,
        "strategy": "-", "precision": "-", "checker": KINDS_CHECK,
        "findings": [{"oracle": "convexity", "severity": "error", "message": m, "measure": 1.0}
                     for m in msgs]})
    run_campaign(CampaignConfig(out=tmp_path / "r", seed=1, seconds=0, cases=0, jobs=1,
                                cells=[NO_FACES], case_source="tests.fixtures.standins:two_kinds_case",
                                checker=KINDS_CHECK, shrink_seconds=60, report=False))
    metas = [json.loads(p.read_text()) for p in (tmp_path / "r" / "corpus" / sig).glob("*.json")]
    (small,) = [m for m in metas if m["role"] == "minimized"]
    assert small["n_points"] == 2
    assert defect_kind(small["findings"], "convexity") == "coplanar_edge"
