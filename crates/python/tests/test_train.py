"""train: the map and its learning curve, the GIL, progress, Ctrl-C."""

import math
import os
import signal
import threading
import time

import numpy as np
import pytest

import visuomotor_som as vs
from conftest import SHORT


def test_short_run(short_map, paper):
    m = short_map
    assert m.trials == SHORT
    assert m.lattice_shape == paper.lattice_shape
    assert m.setup == paper
    n, j = paper.neuron_count, paper.joint_count
    for name, shape in [("w", (n, 4)), ("theta", (n, j)), ("a", (n, j, 4))]:
        arr = getattr(m, name)
        assert arr.shape == shape and arr.dtype == np.float64, name
        assert np.all(np.isfinite(arr)), name
    curve = m.learning_curve
    assert curve.shape == (SHORT, 2) and curve.dtype == np.float64
    seen = curve[~np.isnan(curve[:, 0])]
    # It learns: the last 100 trials are far better than the first 100.
    assert np.nanmean(curve[-100:, 0]) < 0.2 * np.nanmean(curve[:100, 0])
    assert np.all(seen >= 0)
    v = m.verdict
    assert set(v) == {"converged", "final_error", "level", "cause", "measured_as"}
    # Judged on the test protocol: the median held-out error after one correction.
    t = m.test_error
    assert t["trial"][-1] == SHORT and t["trial"][0] == 0
    assert t["median_m"].shape == (len(t["trial"]), 4)
    assert v["final_error"] == pytest.approx(t["median_m"][-1, 1] / paper.linear_dimension, rel=1e-12)
    assert "held-out" in v["measured_as"]
    # Corrections help a trained map; the initial map is far off.
    assert t["median_m"][-1, 3] < t["median_m"][-1, 1] < t["median_m"][0, 1]
    assert v["level"] == vs.LEVEL
    assert (v["cause"] is None) == v["converged"]
    assert m.origin["seed"] == 0 and m.origin["trials"] == SHORT
    assert m.origin["trainer"].startswith("visuomotor_som ")


def test_same_seed_same_map(paper, short_map):
    again = vs.train(paper, seed=0, trials=SHORT)
    assert again.to_json() == short_map.to_json()
    other = vs.train(paper, seed=1, trials=SHORT)
    assert other.to_json() != short_map.to_json()


def test_properties_are_copies(short_map):
    w = short_map.w
    w[:] = 0.0
    assert np.any(short_map.w != 0.0)


def test_bad_trials(paper):
    with pytest.raises(ValueError, match="trials must be 1"):
        vs.train(paper, trials=0)
    with pytest.raises(ValueError, match="trials must be 1 ..="):
        vs.train(paper, trials=-5)
    with pytest.raises(ValueError, match="seed must be"):
        vs.train(paper, seed=-1)
    with pytest.raises(TypeError, match="seed must be an int"):
        vs.train(paper, seed=1.5)
    with pytest.raises(TypeError):
        vs.train("not a setup")


def test_progress_is_called(paper):
    calls = []
    vs.train(paper, seed=2, trials=2500, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1000, 2500), (2000, 2500), (2500, 2500)]


def test_progress_must_be_callable(paper):
    with pytest.raises(TypeError, match="progress must be a callable"):
        vs.train(paper, trials=10, progress=3)


class Stop(Exception):
    pass


def test_an_exception_in_progress_stops_training(paper):
    calls = []

    def progress(done, total):
        calls.append(done)
        if done >= 2000:
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        vs.train(paper, trials=1_000_000, progress=progress)
    assert calls == [1000, 2000]


def test_the_gil_is_released_while_training(paper):
    """A Python thread ticking every millisecond keeps ticking while train runs."""
    ticks = 0
    stop = threading.Event()

    def tick():
        nonlocal ticks
        while not stop.is_set():
            time.sleep(0.001)
            ticks += 1

    t = threading.Thread(target=tick)
    t.start()
    try:
        time.sleep(0.05)
        # Machines differ tenfold in speed: lengthen the run until it is long enough to tell.
        trials = 20_000
        while True:
            before, started = ticks, time.perf_counter()
            vs.train(paper, seed=0, trials=trials)
            during, seconds = ticks - before, time.perf_counter() - started
            if seconds > 0.2 or trials >= 2_560_000:
                break
            trials *= 2
    finally:
        stop.set()
        t.join()
    # Held for the whole run, the thread could tick only at the two ends (a few ticks at most).
    assert seconds > 0.2, "the run is too short to tell"
    assert during >= max(20, 0.1 * seconds / 0.001), (during, seconds)


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="no SIGINT")
def test_ctrl_c_raises_keyboard_interrupt(paper):
    """SIGINT (Ctrl-C) during training: train stops within its next 1000 trials."""
    # A process started in the background by a shell without job control ignores SIGINT, and
    # Python then installs no handler of its own: give Ctrl-C its usual meaning for this test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            vs.train(paper, trials=2_000_000)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - started < 20


def test_help_mentions_shapes():
    assert "(trials, 2)" in vs.Map.learning_curve.__doc__
    assert math.isclose(vs.LEVEL, 0.01)
