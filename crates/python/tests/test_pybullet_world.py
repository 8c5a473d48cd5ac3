"""The PyBullet world of examples/pybullet_world.py: the protocol, the pixels against the exact
projection, determinism, occlusion, and a visual servo that reaches targets through its images."""

import sys
from pathlib import Path

import numpy as np
import pytest

p = pytest.importorskip("pybullet")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from pybullet_world import (  # noqa: E402
    PyBulletWorld,
    _dominant,
    postures_in_box,
    servo,
    unoccluded_pixels,
)


@pytest.fixture(scope="module")
def world():
    with PyBulletWorld(seed=0) as w:
        yield w


@pytest.fixture(scope="module")
def postures(world):
    return postures_in_box(world, 25, np.random.default_rng(7))


def test_protocol_attributes(world):
    lim = world.joint_limits
    assert lim.shape == (6, 2) and lim.dtype == np.float64
    assert np.all(lim[:, 0] < lim[:, 1])
    for j, (lo, hi) in enumerate(lim):
        info = p.getJointInfo(world.robot, j, physicsClientId=world.client)
        assert info[8] <= lo and hi <= info[9], f"joint {j + 1} outside the URDF's limits"
    assert world.image_scale == pytest.approx(120 / np.tan(np.radians(31)), rel=1e-6)
    assert world.home.shape == (6,) and np.all((lim[:, 0] <= world.home) & (world.home <= lim[:, 1]))
    u = world.move(world.home)
    assert u.shape == (4,) and np.all(np.isfinite(u))
    lo, hi = world.work_space
    np.testing.assert_allclose(world.truth()[1], (lo + hi) / 2, atol=1e-4)


def test_image_scale_is_the_focal_length(world):
    """A point off the optical axis by dx at depth d shows image_scale * dx / d px off the centre."""
    eye_to_world = np.linalg.inv(world._cameras[0].world_to_eye)
    eye, right, forward = eye_to_world[:3, 3], eye_to_world[:3, 0], -eye_to_world[:3, 2]
    d, dx = 1.5, 0.01
    u = world.project(eye + d * forward + dx * right)
    assert u[0] - world.width / 2 == pytest.approx(world.image_scale * dx / d, rel=1e-6)
    assert u[1] == pytest.approx(world.height / 2, abs=1e-6)


def test_centroid_matches_the_exact_projection(world, postures):
    errors = []
    for q in postures:
        world.move(q)
        effector = world.truth()[1]
        np.testing.assert_allclose(effector, world.forward(q), atol=1e-6)
        exact = world.project(effector)
        whole = unoccluded_pixels(world)
        for k, view in enumerate(world.last_views):
            if view.point is not None and view.pixels == whole[k]:
                errors.append(np.array(view.point) - exact[2 * k:2 * k + 2])
    errors = np.array(errors)
    assert len(errors) > 30
    # No half-pixel bias left on either axis; a few-pixel disc's centroid within 0.6 px.
    assert np.all(np.abs(errors.mean(axis=0)) < 0.1), errors.mean(axis=0)
    assert np.median(np.hypot(*errors.T)) < 0.25
    assert np.max(np.hypot(*errors.T)) < 0.6


def test_640x480(world):
    with PyBulletWorld(seed=0, width=640, height=480) as big:
        assert big.image_scale == pytest.approx(2 * world.image_scale, rel=1e-6)
        np.testing.assert_allclose(big.home, world.home)
        u = big.move(big.home)
        np.testing.assert_allclose(u, big.project(big.truth()[1]), atol=0.3)
        np.testing.assert_allclose(big.target(held_out=0), big.project(big.truth()[0]), atol=0.5)
        rgb, seg = big.render()[0]
        assert rgb.shape == (480, 640, 3) and seg.shape == (480, 640)


def test_colour_masks_match_segmentation_and_the_other_sphere_is_hidden(world, postures):
    for q in postures[:8]:
        world.move(q)
        for rgb, seg in world.render():
            np.testing.assert_array_equal(_dominant(rgb, 0), seg == world.effector_body)
            assert not np.any(seg == world.target_body)
        world.target()
        for rgb, seg in world.render():
            np.testing.assert_array_equal(_dominant(rgb, 1), seg == world.target_body)
            assert not np.any(seg == world.effector_body)


def test_targets_are_seeded_and_held_out_ones_depend_on_their_index_only():
    def run(seed, held_out_between):
        with PyBulletWorld(seed=seed) as w:
            shown = []
            for i in range(4):
                u = w.target()
                shown.append((u, w.truth()[0], [rgb for rgb, _ in w.render()]))
                if held_out_between:
                    w.target(held_out=i)
            held = [(w.target(held_out=i), w.truth()[0]) for i in range(3)]
        return shown, held

    a, a_held = run(0, held_out_between=False)
    b, b_held = run(0, held_out_between=True)  # held-out draws do not touch the training stream
    c, c_held = run(1, held_out_between=False)
    for (ua, xa, ia), (ub, xb, ib) in zip(a, b):
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(xa, xb)
        for left, right in zip(ia, ib):
            np.testing.assert_array_equal(left, right)
    assert not any(np.allclose(xa, xc) for (_, xa, _), (_, xc, _) in zip(a, c))
    for (ua, xa), (uc, xc) in zip(a_held, c_held):
        np.testing.assert_array_equal(xa, xc)
        np.testing.assert_array_equal(ua, uc)
    training = np.array([x for _, x, _ in a + c])
    with PyBulletWorld(seed=0) as w:
        lo, hi = w.work_space
    for _, x in a_held:
        assert np.all((lo <= x) & (x <= hi))
        assert not np.any(np.all(training == x, axis=1))


def test_two_worlds_on_their_own_clients(world, postures):
    with PyBulletWorld(seed=3) as a, PyBulletWorld(seed=3) as b:
        assert a.client != b.client
        for q, r in zip(postures[:4], postures[4:8]):
            ua, ub = a.move(q), b.move(r)
            expected = world.move(q)
            assert (ua is None and expected is None) or np.array_equal(ua, expected)
            np.testing.assert_array_equal(a.truth()[1], world.truth()[1])
            assert (ub is None) or not np.array_equal(ua, ub)
            np.testing.assert_array_equal(a.target(), b.target())  # the same seed, another arm


def test_a_marker_the_arm_hides_is_unseen(world):
    rng = np.random.default_rng(1)
    for q in postures_in_box(world, 200, rng):
        if world.move(q) is None:
            break
    else:
        pytest.fail("no posture of 200 hid the marker")
    # The marker is inside both images: the arm hides it in at least one.
    assert world.project(world.truth()[1]) is not None
    whole = unoccluded_pixels(world)
    hidden = [k for k, v in enumerate(world.last_views) if v.point is None]
    assert hidden
    for k in hidden:
        view = world.last_views[k]
        assert view.pixels < world.min_visible * view.expected <= whole[k]


def test_the_arm_never_hides_a_target(postures):
    """target() renders without the arm: a target's image depends on the target alone, even
    where the arm (back in the scene for render()) covers it, and the arm comes back where it
    was."""
    covered = 0
    with PyBulletWorld(seed=5) as a, PyBulletWorld(seed=5) as b:  # b's arm stays at home
        for q in postures[:10]:
            a.move(q)
            effector = a.truth()[1]
            for _ in range(3):
                u = a.target()
                np.testing.assert_array_equal(u, b.target())
                np.testing.assert_allclose(u, a.project(a.truth()[0]), atol=0.6)
                green = [np.count_nonzero(_dominant(rgb, 1)) for rgb, _ in a.render()]
                covered += any(g < a.min_visible * v.expected for g, v in zip(green, a.last_views))
            np.testing.assert_array_equal(a.forward(q), effector)
        np.testing.assert_array_equal(a.target(held_out=2), b.target(held_out=2))
    assert covered > 0, "the arm covered no target: the test shows nothing"


def test_move_refuses_bad_postures(world):
    lim = world.joint_limits
    with pytest.raises(ValueError):
        world.move(world.home[:5])
    with pytest.raises(ValueError):
        world.move(np.full(6, np.nan))
    with pytest.raises(ValueError):
        world.move(np.where(np.arange(6) == 1, lim[1, 0] - 0.01, world.home))
    with pytest.raises(ValueError):
        world.target(held_out=-1)


def test_a_visual_servo_reaches_held_out_targets_through_the_images(world):
    finals = [servo(world, i, iterations=4)[-1] for i in range(4)]
    assert np.median(finals) < 0.005  # m
