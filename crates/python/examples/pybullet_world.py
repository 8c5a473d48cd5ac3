"""A PyBullet world for an image-only learner: a KUKA iiwa arm seen by two rendered cameras.

    pip install pybullet numpy
    python crates/python/examples/pybullet_world.py [--postures 200] [--targets 20]

`PyBulletWorld` speaks the learner's world protocol (`joint_limits`, `image_scale`, `home`,
`target()`, `move()`, `truth()`): the learner sends joint angles and gets back where the two
cameras see a red marker 10 cm out on the flange's axis, or a green target sphere, found in the
rendered pixels by colour. Nothing here learns. Run as a script, this file measures the world at
320x240 and 640x480: time per frame, the centroid's error against the exact projection, how
often the arm hides the marker, and the accuracy a visual servo reaches through these images.

Image coordinates are pixels with the origin at the image's top-left corner, x to the right and
y down, pixel (i, j) covering [i, i + 1) x [j, j + 1): the image centre is (width/2, height/2).
"""

from __future__ import annotations

import argparse
import time
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import metadata

import numpy as np
import pybullet as p
import pybullet_data

# The KUKA iiwa's joints 1-6 (PyBullet indices 0-5) within the URDF's limits (+-170 degrees for
# 1, 3 and 5, +-120 for 2, 4 and 6) narrowed to these: the base yaw within +-90 degrees and the
# shoulder leaning forward only keep the arm on the cameras' side of its base; the elbow bending
# one way only, with the upper-arm and forearm rolls within +-90 degrees, removes the mirrored
# twins of a posture (a roll + 180 degrees, the next bend negated) that reach the same point, so
# that nearby postures of a learner's map are nearby arms. Joint 7 (index 6) stays at 0: it
# spins the flange about the axis the marker lies on, so it cannot move the marker.
_NARROWING = np.array([
    [-np.pi / 2, np.pi / 2],  # 1: base yaw
    [0.0, np.inf],            # 2: shoulder, forward only
    [-np.pi / 2, np.pi / 2],  # 3: upper-arm roll
    [-np.inf, 0.0],           # 4: elbow, bending toward the work space only
    [-np.pi / 2, np.pi / 2],  # 5: forearm roll
    [-np.inf, np.inf],        # 6: wrist
])
_FLANGE_LINK = 6  # link 7's frame lies inside its housing; the flange face is 4.5 cm out on z

# Where a marker, or the arm, waits while it is not shown: below the floor, outside both
# cameras' views and beyond their far plane, so TinyRenderer draws none of it.
_HIDDEN = (0.0, 0.0, -100.0)
_NEAR, _FAR = 0.1, 5.0  # clipping planes, metres (the work space is 1.1-2.0 m from the cameras)

# TinyRenderer fills pixel (i, j) with what the scene shows at the pixel's lower-left corner
# (i, j + 1), not at its centre (i + 0.5, j + 0.5): the mean of the marker's pixel indices plus
# this is the centroid in image coordinates (measured: the mean of the indices is off the exact
# projection by (0.00, -1.00) px, with a spread of 0.1 px, at 320x240 and 640x480).
_SAMPLE_POINT = np.array([0.0, 1.0])


@dataclass(frozen=True)
class View:
    """What one camera made of the last rendered frame: for measuring, the learner never reads it."""

    point: tuple[float, float] | None  # the marker's centroid (x, y), px, or None when unseen
    pixels: int                        # pixels of the marker's colour
    expected: float                    # the area of the unoccluded marker's exact image, px


@dataclass(frozen=True)
class _Camera:
    view: tuple[float, ...]  # PyBullet's view matrix (column-major), as getCameraImage takes it
    world_to_eye: np.ndarray  # the same, 4x4 row-major: eye coordinates look down -z
    world_to_clip: np.ndarray  # projection @ view, 4x4 row-major


def _dominant(rgb: np.ndarray, channel: int) -> np.ndarray:
    """Pixels where `channel` dominates: above 40 and each other channel below 0.3 of it. None
    of the arm's colours passes (orange (1, 0.42, 0.04) has green at 0.42 of red, blue
    (0.5, 0.7, 1) is bluer than green, grey is grey), every pixel of a marker does, its dark side
    too: no pixel differs from the segmentation mask in 400 frames at either size."""
    main = rgb[..., channel]
    bound = 0.3 * main.astype(np.float32)  # float32: a quarter of the time of int16 arithmetic
    a, b = (rgb[..., k] for k in range(3) if k != channel)
    return (main > 40) & (a < bound) & (b < bound)


class PyBulletWorld:
    """The KUKA iiwa of `pybullet_data` posed kinematically (`resetJointState`, no physics) and
    two TinyRenderer cameras, each world on its own PyBullet client (DIRECT: no GUI, no GPU).

    Attributes: `joint_limits` (6, 2) radians; `image_scale` the cameras' focal length in px;
    `home` (6,) a posture whose marker sits at the work space's centre; `work_space` the (lo, hi)
    corners of the target box, metres; `width`, `height`; `last_views` the two cameras' `View` of
    the last frame; `client`, `robot`, `effector_body`, `target_body` PyBullet's ids. For
    measuring only: `project` (the exact images of a point), `forward` (the marker's position at
    a posture), `render` (the images and segmentation masks), `without_arm`.

    `seed` seeds the training targets only; the held-out targets depend on their index alone.
    The same seed and the same calls give the same targets and the same images.
    """

    def __init__(
        self,
        seed: int = 0,
        width: int = 320,
        height: int = 240,
        *,
        work_space: tuple = ((0.40, -0.30, 0.15), (0.75, 0.30, 0.45)),
        cameras: tuple = ((1.85, -0.45, 0.95), (1.85, 0.45, 0.95)),
        fov_deg: float = 62.0,
        marker_radius: float = 0.01,
        marker_offset: float = 0.10,
        min_visible: float = 0.3,
    ):
        """`work_space` is the (lo, hi) corners of the target box, m: in front of the arm, within
        its reach with the elbow bent, like a table top. `cameras` are the (left, right) eye
        positions, m, both aimed at the box's centre with `fov_deg` vertical field of view: 1.5 m
        from the box with a 0.9 m baseline (depth errors about 1.5 / 0.9 = 1.7 times the lateral
        ones), the box filling the middle third of each image, so that the arm's reach around it
        stays in view. `width` x `height` is the size of both images, px.

        The effector marker and the target are spheres of radius `marker_radius`, m (2 cm across:
        4-8 px at 320x240, 16-33 px at 640x480). The marker sits `marker_offset` m out along the
        flange's axis from link 7's frame, like the tip of a short tool: the flange face is at
        4.5 cm, and the flange and wrist hide a marker close to it whenever the flange points
        away from a camera (random postures with the marker in the box: 17% unseen at 6.5 cm,
        9.5% at 8 cm, 5% at 10 cm). A camera sees a marker when at least `min_visible` of its
        exact image's area shows in pixels of its colour: an unoccluded marker shows from 0.52
        (320x240: a few pixels of a faceted sphere) to 1.2 times that area, so 0.3 never drops
        one, and lets through a marker partly hidden by the arm at a bias of at most ~1 px."""
        self.width, self.height = int(width), int(height)
        self.work_space = (np.array(work_space[0], float), np.array(work_space[1], float))
        self.marker_radius = float(marker_radius)
        self.marker_offset = float(marker_offset)
        self.min_visible = float(min_visible)
        self._training = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0,)))

        self.client = p.connect(p.DIRECT)
        cid = self.client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        self.robot = p.loadURDF("kuka_iiwa/model.urdf", useFixedBase=True, physicsClientId=cid)
        # The base's centre of mass, (-0.1, 0, 0.07), not its frame's origin: what
        # resetBasePositionAndOrientation takes to put the arm back (see `without_arm`).
        self._base = p.getBasePositionAndOrientation(self.robot, physicsClientId=cid)
        self.effector_body = self._sphere((1.0, 0.0, 0.0))
        self.target_body = self._sphere((0.0, 1.0, 0.0))
        urdf = np.array([p.getJointInfo(self.robot, j, physicsClientId=cid)[8:10]
                         for j in range(len(_NARROWING))])
        self.joint_limits = np.column_stack([np.maximum(urdf[:, 0], _NARROWING[:, 0]),
                                             np.minimum(urdf[:, 1], _NARROWING[:, 1])])

        centre = (self.work_space[0] + self.work_space[1]) / 2
        self._projection = p.computeProjectionMatrixFOV(
            fov_deg, self.width / self.height, _NEAR, _FAR, physicsClientId=cid)
        proj = np.array(self._projection).reshape(4, 4).T
        self._cameras = []
        for eye in cameras:
            view = p.computeViewMatrix(eye, centre, (0, 0, 1), physicsClientId=cid)
            v = np.array(view).reshape(4, 4).T
            self._cameras.append(_Camera(view, v, proj @ v))
        # Focal length in px from the projection: P[1][1] = 1 / tan(fov/2), square pixels.
        self.image_scale = float(proj[1, 1] * self.height / 2)

        lo, hi = self.work_space
        corners = np.array([[a[0], b[1], c[2]] for a in (lo, hi) for b in (lo, hi) for c in (lo, hi)])
        if any(self.project(c) is None for c in corners):
            raise ValueError("a camera does not see the whole work space")

        self.home = self._solve_home(centre)
        self._effector = np.full(3, np.nan)
        self._target = np.full(3, np.nan)
        self._held_out: dict[int, tuple[np.ndarray | None, tuple[View, View]]] = {}
        self.last_views: tuple[View, View] | None = None
        if self.move(self.home) is None:
            raise ValueError("a camera does not see the marker at home")

    def close(self) -> None:
        p.disconnect(physicsClientId=self.client)

    def __enter__(self) -> PyBulletWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---- the protocol ----------------------------------------------------------------------

    def target(self, held_out: int | None = None) -> np.ndarray | None:
        """Show a target (the next training one, or held-out target `held_out`) and return its
        image (x_left, y_left, x_right, y_right), px, or None when a camera does not see it.

        Its own render of both cameras, with the effector marker hidden and the arm out of the
        scene: a target's image depends on the target alone. Left where the last move put the
        marker, somewhere in the box, the arm would hide about 14% of random targets, so which
        held-out targets a learner could be scored on would depend on its own history. A
        held-out target's image is rendered once and remembered: it cannot change."""
        lo, hi = self.work_space
        if held_out is None:
            key, rng = None, self._training
        else:
            key = int(held_out)
            if key < 0:
                raise ValueError(f"held_out must be >= 0, got {held_out}")
            rng = np.random.default_rng(np.random.SeedSequence(key, spawn_key=(1,)))
        self._target = rng.uniform(lo, hi)
        self._place(self.target_body, self._target)
        self._place(self.effector_body, _HIDDEN)
        if key in self._held_out:
            u, self.last_views = self._held_out[key]
        else:
            with self.without_arm():
                u = self._see(self._target, channel=1)
            if key is not None:
                self._held_out[key] = (u, self.last_views)
        return None if u is None else u.copy()

    def move(self, posture: np.ndarray) -> np.ndarray | None:
        """Put joints 1-6 at `posture` (6,), radians within `joint_limits`, render both cameras
        and return where they see the effector marker (4,), px, or None when either does not."""
        q = np.asarray(posture, dtype=float)
        if q.shape != (len(self.joint_limits),) or not np.all(np.isfinite(q)):
            raise ValueError(f"posture must be {len(self.joint_limits)} finite angles, got {posture!r}")
        if np.any(q < self.joint_limits[:, 0]) or np.any(q > self.joint_limits[:, 1]):
            raise ValueError(f"posture {q} is outside the joint limits")
        self._posture = q
        self._effector = self._pose(q)
        self._place(self.effector_body, self._effector)
        self._place(self.target_body, _HIDDEN)
        return self._see(self._effector, channel=0)

    def truth(self) -> tuple[np.ndarray, np.ndarray]:
        """(target, effector): the 3-D position, m, of the target last shown (NaN before the
        first) and of the effector marker after the last move (PyBullet's forward kinematics)."""
        return self._target.copy(), self._effector.copy()

    # ---- measuring and inspecting ----------------------------------------------------------

    def project(self, point: np.ndarray) -> np.ndarray | None:
        """The exact pinhole image (4,), px, of a 3-D point, from the cameras' view and
        projection matrices; None when it falls outside an image or behind a camera."""
        out = []
        for cam in self._cameras:
            clip = cam.world_to_clip @ np.append(np.asarray(point, float), 1.0)
            if clip[3] <= 0:
                return None
            x = (clip[0] / clip[3] + 1) / 2 * self.width
            y = (1 - clip[1] / clip[3]) / 2 * self.height
            if not (0 <= x <= self.width and 0 <= y <= self.height):
                return None
            out += [x, y]
        return np.array(out)

    def forward(self, posture: np.ndarray) -> np.ndarray:
        """The effector marker's 3-D position, m, at `posture`, without rendering: PyBullet's
        forward kinematics (the arm is put back where the last move left it)."""
        x = self._pose(np.asarray(posture, dtype=float))
        self._pose(self._posture)
        return x

    @contextmanager
    def without_arm(self):
        """A context in which the arm is out of the scene (its base far below the cameras' views)."""
        p.resetBasePositionAndOrientation(self.robot, _HIDDEN, self._base[1], physicsClientId=self.client)
        try:
            yield
        finally:
            p.resetBasePositionAndOrientation(self.robot, *self._base, physicsClientId=self.client)

    def render(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The scene as it stands: the arm where the last move left it (after target() too,
        whose own frames leave it out) and the marker or the target of the last call; per
        camera: (RGB (h, w, 3) uint8, segmentation (h, w) int32 body ids, -1 for background)."""
        return [self._render(cam, segmentation=True) for cam in self._cameras]

    # ---- internals --------------------------------------------------------------------------

    def _sphere(self, rgb: tuple[float, float, float]) -> int:
        """A visual-only sphere body (no mass, no collision shape), hidden."""
        shape = p.createVisualShape(p.GEOM_SPHERE, radius=self.marker_radius,
                                    rgbaColor=(*rgb, 1.0), physicsClientId=self.client)
        return p.createMultiBody(baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=shape,
                                 basePosition=_HIDDEN, physicsClientId=self.client)

    def _place(self, body: int, position) -> None:
        # A sphere body's centre of mass is its origin, so this puts the sphere's centre there.
        p.resetBasePositionAndOrientation(body, position, (0, 0, 0, 1), physicsClientId=self.client)

    def _pose(self, q: np.ndarray) -> np.ndarray:
        """Set joints 1-6 to `q` (joint 7 at 0) and return the marker's position."""
        for j, angle in enumerate(q):
            p.resetJointState(self.robot, j, angle, physicsClientId=self.client)
        state = p.getLinkState(self.robot, _FLANGE_LINK, computeForwardKinematics=True,
                               physicsClientId=self.client)
        axis = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)[:, 2]
        return np.array(state[4]) + self.marker_offset * axis

    def _solve_home(self, goal: np.ndarray) -> np.ndarray:
        """A posture whose marker is at `goal`: Gauss-Newton steps from the middle of the joint
        limits, pulled back toward it in the Jacobian's null space, so that home sits mid-range."""
        lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
        mid = (lo + hi) / 2
        q = mid.copy()
        for _ in range(50):
            x = self._pose(q)
            # PyBullet's link states are single precision: a step of 1e-4 rad, not smaller.
            jac = np.column_stack([(self._pose(q + 1e-4 * e) - x) / 1e-4 for e in np.eye(len(q))])
            inv = np.linalg.pinv(jac)
            q = np.clip(q + inv @ (goal - x) + 0.1 * (np.eye(len(q)) - inv @ jac) @ (mid - q), lo, hi)
        if np.linalg.norm(goal - self._pose(q)) > 1e-4:
            raise ValueError("no posture within the joint limits reaches the work space's centre")
        return q

    def _render(self, cam: _Camera, segmentation: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, rgba, _, seg = p.getCameraImage(
            self.width, self.height, cam.view, self._projection, shadow=0, flags=flags,
            renderer=p.ER_TINY_RENDERER, physicsClientId=self.client)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[..., :3]
        if not segmentation:
            return rgb, None
        return rgb, np.asarray(seg, dtype=np.int32).reshape(self.height, self.width)

    def _see(self, point: np.ndarray, channel: int) -> np.ndarray | None:
        """Render both cameras and find the sphere centred at `point` whose colour is `channel`
        (0 red, 1 green) by the centroid of its pixels; record `last_views`."""
        views = []
        for cam in self._cameras:
            rgb, _ = self._render(cam)
            mask = _dominant(rgb, channel)
            pixels = int(np.count_nonzero(mask))
            expected = self._disc_area(point, cam)
            centroid = None
            if pixels > 0 and pixels >= self.min_visible * expected:
                rows, cols = np.nonzero(mask)
                centroid = (cols.mean() + _SAMPLE_POINT[0], rows.mean() + _SAMPLE_POINT[1])
            views.append(View(centroid, pixels, expected))
        self.last_views = tuple(views)
        if any(v.point is None for v in views):
            return None
        return np.array([c for v in views for c in v.point])

    def _disc_area(self, centre: np.ndarray, cam: _Camera) -> float:
        """The area, px, of the exact image of a marker sphere centred at `centre`: an ellipse of
        semi-axes f sin(b) cos(b) / (cos^2 a - sin^2 b) and f sin(b) / sqrt(cos^2 a - sin^2 b)
        for a sphere seen under half-angle b at angle a off the optical axis."""
        eye = (cam.world_to_eye @ np.append(centre, 1.0))[:3]
        dist = np.linalg.norm(eye)
        cos_a = -eye[2] / dist
        sin_b = min(self.marker_radius / dist, 1.0)
        cos_b = np.sqrt(1 - sin_b**2)
        return float(np.pi * self.image_scale**2 * sin_b**2 * cos_b / (cos_a**2 - sin_b**2) ** 1.5)


# ---- measurements: python pybullet_world.py ---------------------------------------------------


def postures_in_box(world: PyBulletWorld, n: int, rng: np.random.Generator) -> np.ndarray:
    """`n` postures drawn uniformly within the joint limits whose marker lies in the work space."""
    lo, hi = world.work_space
    out = []
    while len(out) < n:
        q = rng.uniform(world.joint_limits[:, 0], world.joint_limits[:, 1])
        x = world.forward(q)
        if np.all((lo <= x) & (x <= hi)):
            out.append(q)
    return np.array(out)


def unoccluded_pixels(world: PyBulletWorld) -> list[int]:
    """Per camera, the pixels the effector marker shows with the arm out of the way."""
    with world.without_arm():
        return [int(np.count_nonzero(seg == world.effector_body)) for _, seg in world.render()]


def measure_views(world: PyBulletWorld, postures: np.ndarray) -> dict:
    """Time `move()` at each posture and `target()` after it; compare each view's centroid with
    the exact projection of the marker's centre; check the colour masks against the
    segmentation masks."""
    move_s, target_s, full_err, partial_err = [], [], [], []
    views_unseen = postures_unseen = targets_unseen = arm_hides = mask_errors = dropped_whole = 0
    for q in postures:
        started = time.perf_counter()
        u = world.move(q)
        move_s.append(time.perf_counter() - started)
        postures_unseen += u is None
        exact = world.project(world.truth()[1])
        views = world.last_views
        shown = world.render()
        whole = unoccluded_pixels(world)
        for k, ((rgb, seg), view) in enumerate(zip(shown, views)):
            marker = seg == world.effector_body
            mask_errors += int(np.count_nonzero(_dominant(rgb, 0) != marker))
            if view.point is None:
                views_unseen += 1
                dropped_whole += int(np.count_nonzero(marker)) == whole[k]
                continue
            error = float(np.hypot(*(np.array(view.point) - exact[2 * k:2 * k + 2])))
            (full_err if np.count_nonzero(marker) == whole[k] else partial_err).append(error)

        started = time.perf_counter()
        seen = world.target()
        target_s.append(time.perf_counter() - started)
        targets_unseen += seen is None
        # render() has the arm back in the scene: would it have hidden the target?
        hidden = False
        for (rgb, seg), view in zip(world.render(), world.last_views):
            green = _dominant(rgb, 1)
            mask_errors += int(np.count_nonzero(green != (seg == world.target_body)))
            hidden |= np.count_nonzero(green) < world.min_visible * view.expected
        arm_hides += hidden
    return dict(move_ms=1e3 * np.median(move_s), target_ms=1e3 * np.median(target_s),
                full=np.array(full_err), partial=np.array(partial_err),
                views_unseen=views_unseen / (2 * len(postures)),
                postures_unseen=postures_unseen / len(postures),
                targets_unseen=targets_unseen / len(postures), arm_hides=arm_hides / len(postures),
                dropped_whole=dropped_whole, mask_errors=mask_errors)


def rank3_pinv(jac: np.ndarray) -> np.ndarray:
    """The pseudo-inverse of an image Jacobian (4, n) truncated to rank 3: the two images of a
    point have 3 degrees of freedom, and the 4th singular value is centroid noise across the
    epipolar lines, whose inverse would throw the arm about."""
    u, s, vt = np.linalg.svd(jac, full_matrices=False)
    return vt[:3].T @ np.diag(1 / s[:3]) @ u[:, :3].T


def servo(world: PyBulletWorld, held_out: int, iterations: int,
          delta: float = 0.05, max_step: float = 0.5, start: np.ndarray | None = None) -> list[float]:
    """Visual servoing from `start` (default `home`) toward held-out target `held_out`, through the world's images
    only: each iteration estimates the image Jacobian by moving each joint by `delta` rad (the
    other way at its upper limit; a zero column where that move loses the marker), then takes the least-squares step toward the target's image
    (at most `max_step` rad on any joint). Returns the true 3-D error, m, after each iteration
    (NaN where the marker or the target is unseen)."""
    goal = world.target(held_out=held_out)
    if goal is None:
        return [np.nan] * iterations
    lo, hi = world.joint_limits[:, 0], world.joint_limits[:, 1]
    q = (world.home if start is None else np.asarray(start, float)).copy()
    u = world.move(q)
    errors = []
    for _ in range(iterations):
        if u is None:
            errors.append(np.nan)
            continue
        jac = np.zeros((4, len(q)))
        for k in range(len(q)):
            step = delta if q[k] + delta <= hi[k] else -delta
            moved = world.move(q + step * np.eye(len(q))[k])
            if moved is not None:
                jac[:, k] = (moved - u) / step
        dq = rank3_pinv(jac) @ (goal - u)
        largest = np.max(np.abs(dq))
        if largest > max_step:
            dq *= max_step / largest
        q = np.clip(q + dq, lo, hi)
        u = world.move(q)
        target, effector = world.truth()
        errors.append(float(np.linalg.norm(target - effector)) if u is not None else np.nan)
    return errors


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return "unknown CPU"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--postures", type=int, default=200, help="random postures, marker in the box")
    ap.add_argument("--targets", type=int, default=20, help="held-out targets for the visual servo")
    ap.add_argument("--iterations", type=int, default=5, help="visual-servo iterations per target")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(f"PyBullet {metadata.version('pybullet')}, TinyRenderer, on {cpu_name()}")
    for width, height in [(320, 240), (640, 480)]:
        with PyBulletWorld(args.seed, width, height) as world:
            postures = postures_in_box(world, args.postures, np.random.default_rng(args.seed))
            m = measure_views(world, postures)
            move, target = m["move_ms"], m["target_ms"]
            print(f"\n{width}x{height}: image_scale {world.image_scale:.1f} px, "
                  f"home {np.round(world.home, 3)}")
            print(f"  move() {move:.1f} ms (two frames), target() {target:.1f} ms (medians): "
                  f"{60e3 / move:.0f} moves a minute, {60e3 / (move + target):.0f} with a target "
                  f"shown before each")
            for name, label in [("full", "fully visible"), ("partial", "partly hidden")]:
                e = m[name]
                stats = (f"median {np.median(e):.2f}, 90th percentile {np.percentile(e, 90):.2f} px"
                         if len(e) else "-")
                print(f"  centroid error, {label} marker ({len(e)} views): {stats}")
            print(f"  marker unseen in {100 * m['views_unseen']:.1f}% of views and "
                  f"{100 * m['postures_unseen']:.1f}% of postures; unoccluded markers declared "
                  f"unseen: {m['dropped_whole']}")
            print(f"  target unseen in {100 * m['targets_unseen']:.1f}% of target() calls; the arm, "
                  f"had it stayed at the last move's posture, would have hidden "
                  f"{100 * m['arm_hides']:.1f}%")
            print(f"  pixels where the colour and segmentation masks differ: {m['mask_errors']}")

            curves = 1e3 * np.array([servo(world, i, args.iterations) for i in range(args.targets)])
            medians = ", ".join(f"{np.nanmedian(c):.1f}" for c in curves.T)
            print(f"  visual servo from home to {len(curves)} held-out targets: median 3-D error "
                  f"after each iteration {medians} mm; unseen at the end: "
                  f"{int(np.sum(np.isnan(curves[:, -1])))}")


if __name__ == "__main__":
    main()
