"""A world of one's own: `Learner` learns through any object with the world's methods, from
images only, and is driven by `train` or by a loop the caller owns (`ask`, `tell`)."""

import math

import numpy as np
import pytest

import visuomotor_som as vs
from toy_world import ToyWorld

TRIALS = 3000


@pytest.fixture(scope="module")
def trained():
    world = ToyWorld(seed=1)
    learner = vs.Learner.for_world(world, seed=1, trials=TRIALS)
    learner.train(world, TRIALS)
    return world, learner


def test_it_learns_to_reach_through_pixels_alone(trained):
    world, learner = trained
    assert learner.trials == TRIALS and learner.image_scale == 300.0
    curve = learner.learning_curve
    assert curve.shape == (TRIALS, 2) and curve.dtype == np.float64
    t = learner.test(world, targets=200)
    assert t["unseen"] == 0
    # The gross move misses by centimetres; three corrections reach below 0.1 mm on held-out
    # targets, and below a hundredth of a pixel in the images.
    assert t["median_m"][0] > 0.005
    assert t["median_m"][3] < 1e-4, t["median_m"]
    assert t["image_median"][3] < 0.01, t["image_median"]
    assert t["within_1mm"][3] >= 0.99


def test_train_and_ask_tell_give_the_same_map():
    a_world, b_world = ToyWorld(seed=4), ToyWorld(seed=4)
    a = vs.Learner.for_world(a_world, seed=4, trials=400)
    b = vs.Learner.for_world(b_world, seed=4, trials=400)
    a.train(a_world, 400)
    moves = 0
    for _ in range(400):
        posture = b.ask(b_world.target())
        while posture is not None:
            posture = b.tell(b_world.move(posture))
            moves += 1
    assert moves == a_world.moves == b_world.moves and b.trials == 400
    assert a.to_json() == b.to_json()


def test_the_learner_is_scale_free():
    """A camera in pixels of focal length 256 (a power of two: the division is exact), its
    principal point at 0, learns the very map a camera of focal length 1 does."""
    maps = []
    for focal in (1.0, 256.0):
        world = ToyWorld(seed=2, focal=focal, centre=(0.0, 0.0))
        learner = vs.Learner.for_world(world, seed=2, trials=300)
        learner.train(world, 300)
        j = learner.to_json()
        maps.append(j.replace('"image_scale":256.0,', ""))
    # The only difference is the scale the map keeps (the origin's TOML names it too).
    a, b = (m.split('"origin"')[0] for m in maps)
    assert a == b


def test_save_and_load_resume_to_the_bit(tmp_path):
    world = ToyWorld(seed=3)
    learner = vs.Learner.for_world(world, seed=3, trials=1000)
    learner.train(world, 300)
    path = tmp_path / "map.json"
    learner.save(path)
    back = vs.Learner.load(path)
    assert back.to_json() == learner.to_json()
    assert back.trials == 300 and back.joint_count == 4
    w1, w2 = ToyWorld(seed=5), ToyWorld(seed=5)
    learner.train(w1, 200)
    back.train(w2, 200)
    assert back.to_json() == learner.to_json()


def test_the_adaptive_recipe_keeps_its_detector_with_the_map(tmp_path):
    world = ToyWorld(seed=7)
    learner = vs.Learner.for_world(world, seed=7, recipe="adaptive", trials=1000)
    learner.train(world, 600)
    assert '"adapt":{' in learner.to_json() and '"adaptation":{' in learner.to_json()
    path = tmp_path / "map.json"
    learner.save(path)
    back = vs.Learner.load(path)
    w1, w2 = ToyWorld(seed=8), ToyWorld(seed=8)
    learner.train(w1, 200)
    back.train(w2, 200)
    assert back.to_json() == learner.to_json()


class Faulty(ToyWorld):
    """Fails on its `at`-th move: raises, or answers `answer`."""

    def __init__(self, at, answer=None, raises=None):
        super().__init__(seed=6)
        self.at, self.answer, self.raises = at, answer, raises

    def move(self, posture):
        image = super().move(posture)
        if self.moves == self.at:
            if self.raises is not None:
                raise self.raises
            return self.answer
        return image


@pytest.mark.parametrize(
    "answer, raises, says",
    [
        (None, OSError("the robot's arm is unplugged"), "unplugged"),
        (np.array([1.0, math.nan, 2.0, 3.0]), None, "expected 4 finite numbers"),
        (np.array([1.0, 2.0, 3.0]), None, "4 numbers"),
        ("a string", None, "np.asarray"),
    ],
)
def test_a_failing_world_is_named_and_the_map_is_kept(answer, raises, says):
    world = Faulty(at=41, answer=answer, raises=raises)
    learner = vs.Learner.for_world(world, seed=6, trials=1000)
    learner.train(world, 20)
    before = learner.to_json()
    with pytest.raises(vs.WorldFailed) as e:
        learner.train(world, 5)
    message = str(e.value)
    # Move 41 is the gross move of trial 20 (two moves a trial).
    assert message.startswith("trial 20, the gross move (move):"), message
    assert says in message, message
    if raises is not None:
        assert e.value.__cause__ is raises
    assert learner.trials == 20 and learner.to_json() == before
    assert learner.learning_curve.shape == (20, 2)


def test_a_world_without_its_attributes_is_refused_by_name():
    class NoScale(ToyWorld):
        def __getattribute__(self, name):
            if name == "image_scale":
                raise AttributeError(name)
            return super().__getattribute__(name)

    with pytest.raises(TypeError, match="world.image_scale"):
        vs.Learner.for_world(NoScale())
    world = ToyWorld()
    world.joint_limits = np.array([[1.0, -1.0]] * 4)
    with pytest.raises(ValueError, match=r"joint_limits\[0\]"):
        vs.Learner.for_world(world)
    world = ToyWorld()
    del world.home
    world.home = np.zeros(3)
    with pytest.raises(ValueError, match="home"):
        vs.Learner.for_world(world)


def test_ask_and_tell_refuse_what_is_not_an_image_and_keep_the_trial():
    world = ToyWorld(seed=7)
    learner = vs.Learner.for_world(world, seed=7, trials=100)
    with pytest.raises(RuntimeError, match="ask"):
        learner.tell(np.zeros(4))
    posture = learner.ask(world.target())
    assert posture.shape == (4,)
    with pytest.raises(ValueError, match="trial 0, tell"):
        learner.tell([0.0, math.inf, 0.0, 0.0])
    # The trial is still under way: tell again.
    posture = learner.tell(world.move(posture))
    assert posture is not None
    assert learner.tell(world.move(posture)) is None
    assert learner.trials == 1
    # An unseen target ends the trial at once (counted, nothing learnt).
    assert learner.ask(None) is None and learner.trials == 2


def test_reach_through_the_world(trained):
    world, learner = trained
    u = world.target(held_out=3)
    r = learner.reach(world, u, corrections=3)
    assert r["postures"].shape[1] == 4 and r["seen"].shape[1] == 4
    assert r["final"].shape == (4,) and 0 <= r["kept"] <= 3
    assert r["error_m"][r["kept"]] < 1e-3
    assert r["image_error"][r["kept"]] <= r["image_error"][0]
