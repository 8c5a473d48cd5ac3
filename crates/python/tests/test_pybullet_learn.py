"""The learner in PyBullet, end to end through rendered pixels (a short run of
examples/pybullet_learn.py's loop): it learns from images alone to reach held-out targets,
measured by PyBullet's own forward kinematics."""

import sys
from pathlib import Path

import numpy as np
import pytest

import visuomotor_som as vs

pytest.importorskip("pybullet")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from pybullet_world import PyBulletWorld  # noqa: E402

TRIALS = 300
# The README's run's plan: its schedules (annealing, exploration), of which these are the first
# trials. A plan of 300 trials anneals too fast to learn as well.
PLANNED = 3000


def test_a_short_run_learns_to_reach_through_rendered_pixels():
    with PyBulletWorld(seed=1) as world:
        learner = vs.Learner.for_world(world, seed=1, trials=PLANNED)
        before = learner.test(world, targets=20, corrections=3)
        learner.train(world, TRIALS)
        after = learner.test(world, targets=20, corrections=3)
    assert learner.trials == TRIALS
    curve = learner.learning_curve
    assert curve.shape == (TRIALS, 2) and np.isfinite(curve[:, 1]).mean() > 0.9
    # The initial map's gross moves go anywhere; the first 300 trials put three corrections
    # within a centimetre (the whole 3000-trial run of the README reaches 2.4 mm), every target
    # reached.
    assert before["median_m"][3] > 0.05, before["median_m"]
    assert after["median_m"][3] < 0.01, after["median_m"]
    assert after["unseen"] == 0 and after["lost"] <= 2
