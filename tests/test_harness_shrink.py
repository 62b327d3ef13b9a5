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
