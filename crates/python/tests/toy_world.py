"""A world of one's own for the tests: a 4-joint arm (a yaw joint and three pitch joints, one of
them redundant for position) seen by two pinhole cameras that answer in pixels. Pure NumPy; it
speaks the world protocol of visuomotor_som.Learner: joint_limits, image_scale, home,
target(held_out=None), move(posture), truth()."""

import numpy as np

BOX = (np.array([0.35, -0.25, 0.0]), np.array([0.65, 0.25, 0.2]))


def look_at(position, target, up=(0.0, 0.0, 1.0)):
    """The rotation whose rows are the camera's right, down and forward axes."""
    f = np.asarray(target, float) - position
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    return np.stack([r, d, f])


class ToyWorld:
    """`focal` pixels of focal length, the principal point at `centre` (pixels)."""

    def __init__(self, seed=0, focal=300.0, centre=(160.0, 120.0), links=(0.35, 0.3, 0.25)):
        self.joint_limits = np.array([[-1.0, 1.0], [-0.2, 1.5], [-2.2, 0.0], [-2.2, 0.0]])
        self.image_scale = float(focal)
        self.home = np.array([0.0, 0.7, -1.2, -0.9])
        self.links = np.asarray(links, float)
        self.centre = np.asarray(centre, float)
        self.rng = np.random.default_rng(seed)
        centre_of_box = 0.5 * (BOX[0] + BOX[1])
        self.cameras = []
        for y in (-0.45, 0.45):
            p = np.array([1.6, y, 0.75])
            self.cameras.append((p, look_at(p, centre_of_box)))
        self.shown = None
        self.effector = None
        self.moves = 0

    def fk(self, q):
        yaw, pitches = q[0], np.cumsum(q[1:])
        reach = np.sum(self.links * np.cos(pitches))
        height = 0.3 + np.sum(self.links * np.sin(pitches))
        return np.array([reach * np.cos(yaw), reach * np.sin(yaw), height])

    def project(self, x):
        out = []
        for p, rot in self.cameras:
            c = rot @ (x - p)
            if c[2] <= 0.05:
                return None
            out.extend(self.image_scale * c[:2] / c[2] + self.centre)
        return np.array(out)

    def target(self, held_out=None):
        rng = self.rng if held_out is None else np.random.default_rng([7, held_out])
        self.shown = rng.uniform(BOX[0], BOX[1])
        return self.project(self.shown)

    def move(self, posture):
        posture = np.asarray(posture)
        assert posture.shape == (4,)
        lo, hi = self.joint_limits.T
        assert np.all(lo <= posture) and np.all(posture <= hi), posture
        self.moves += 1
        self.effector = self.fk(posture)
        return self.project(self.effector)

    def truth(self):
        return self.shown, self.effector
