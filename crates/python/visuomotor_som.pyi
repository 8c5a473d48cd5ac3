"""Type stubs of visuomotor_som (the Rust extension module of crates/python).

Martinetz, Ritter & Schulten's self-organising visuomotor controller: a Kohonen map learns to
move a simulated redundant arm to where two cameras see a target. Arrays in and out are NumPy;
every float array is float64.
"""

import os
from typing import Callable, Optional, Protocol, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str
LEVEL: float
"""The final error (a fraction of D) at or below which a run counts as converged: 0.01."""

_Path = Union[str, "os.PathLike[str]"]
_F64 = npt.NDArray[np.float64]

class Verdict(TypedDict):
    converged: bool
    final_error: float
    level: float
    cause: Optional[str]
    measured_as: Optional[str]

class TestError(TypedDict):
    """The test protocol's checkpoints: 500 held-out targets, learning off."""

    trial: npt.NDArray[np.int64]
    """(C,) the checkpoints, trials learnt (0: the initial map)."""
    median_m: _F64
    """(C, K + 1): column k after k corrections (0: the gross move), metres."""
    p90_m: _F64
    worst_m: _F64
    within_1mm: _F64
    """(C, K + 1): the share of targets within 1 mm."""

class Origin(TypedDict):
    seed: int
    trials: int
    trainer: str

class Setup:
    """A validated setup (one TOML config, as vmc reads it). Immutable; array properties return copies."""

    @staticmethod
    def from_toml(path: _Path) -> "Setup":
        """Read and validate a config file. FileNotFoundError/OSError if unreadable, ValueError
        (file, line, field, what is accepted: vmc check's message) if invalid."""
    @staticmethod
    def from_str(text: str, name: str = "<string>") -> "Setup":
        """Parse and validate TOML text; `name` stands for the file in errors. ValueError if invalid."""
    @staticmethod
    def paper() -> "Setup":
        """The paper's setup, configs/redundant-5dof.toml as shipped."""
    @property
    def name(self) -> str: ...
    @property
    def trials(self) -> int:
        """The config's trials: what train() runs by default."""
    @property
    def joint_count(self) -> int: ...
    @property
    def lattice_shape(self) -> tuple[int, ...]: ...
    @property
    def neuron_count(self) -> int: ...
    @property
    def work_space(self) -> _F64:
        """A new (2, 3) float64 array: row 0 the minimum corner, row 1 the maximum (metres)."""
    @property
    def linear_dimension(self) -> float:
        """D, the work space's longest edge (metres)."""
    def to_toml(self) -> str:
        """The resolved config as TOML (as a map file's origin keeps it)."""
    def __eq__(self, other: object) -> bool: ...

class Reaches:
    """Map.reach's result for N targets. The arrays belong to this result (not copies)."""

    @property
    def targets(self) -> _F64:
        """(N, 3) float64, metres."""
    @property
    def winner(self) -> npt.NDArray[np.int64]:
        """(N,) int64, the winning neuron (-1 where the cameras did not see the target)."""
    @property
    def gross(self) -> _F64:
        """(N, joints) float64: the posture of the gross move (theta_s), radians."""
    @property
    def final(self) -> _F64:
        """(N, joints) float64: the posture the arm ends in, radians."""
    @property
    def position(self) -> _F64:
        """(N, 3) float64: where the end effector ends, metres."""
    @property
    def error_m(self) -> _F64:
        """(N,) float64: |position - target|, metres."""
    @property
    def error_d(self) -> _F64:
        """(N,) float64: the same as a fraction of the work space's size D."""
    @property
    def gross_error_m(self) -> _F64:
        """(N,) float64: the error after the gross move, metres."""
    @property
    def flagged(self) -> npt.NDArray[np.bool_]:
        """(N,) bool: whether the target has warnings."""
    @property
    def status(self) -> list[str]:
        """Per target: "reached", "target_unseen" (the arm did not move), "lost"
        (the cameras lost the end effector) or "out_of_reach" (no posture within the joint
        limits gets there; the error says how near the arm came)."""
    @property
    def corrections(self) -> npt.NDArray[np.int64]:
        """(N,) int64: the corrections each final posture holds."""
    @property
    def steps_error_m(self) -> _F64:
        """(N, corrections + 1) float64: the error after the gross move and after each
        correction, metres (after the reach stopped: its final error)."""
    @property
    def warnings(self) -> list[list[str]]:
        """Per target: the map did not converge, outside the work space, below the table,
        out of reach, not seen."""
    @property
    def d(self) -> float:
        """The work space's size D, metres."""
    def __len__(self) -> int: ...

class Map:
    """A trained map with its setup, origin and verdict. Immutable; array properties return copies."""

    @staticmethod
    def load(path: _Path) -> "Map":
        """Load a map.json written by vmc train or Map.save (with the setup it carries)."""
    def save(self, path: _Path) -> None:
        """Write the same map.json as vmc train (atomically)."""
    def to_json(self) -> str:
        """The text save() writes."""
    def reach(
        self,
        targets: npt.ArrayLike,
        corrections: int = 3,
        until_mm: Optional[float] = None,
    ) -> Reaches:
        """Reach targets (anything np.asarray(t, dtype=np.float64) accepts, shape (N, 3) or (3,)
        as (1, 3), metres), learning off, with up to `corrections` visual corrections (1: the
        paper's reach), each undone when it does not help, stopping once within `until_mm`.
        TypeError for what does not convert, ValueError for other shapes or non-finite values."""
    @property
    def setup(self) -> Setup: ...
    @property
    def lattice_shape(self) -> tuple[int, ...]: ...
    @property
    def neuron_count(self) -> int: ...
    @property
    def joint_count(self) -> int: ...
    @property
    def trials(self) -> int:
        """The learning trials the network has run."""
    @property
    def w(self) -> _F64:
        """(neurons, 4) float64: w_s in the cameras' input space (a copy)."""
    @property
    def theta(self) -> _F64:
        """(neurons, joints) float64: theta_s, radians (a copy)."""
    @property
    def a(self) -> _F64:
        """(neurons, joints, 4) float64: A_s (a copy)."""
    @property
    def learning_curve(self) -> Optional[_F64]:
        """(trials, 2) float64: error and gross error per trial, fractions of D, NaN where the
        target was unseen; None for a loaded map (a copy)."""
    @property
    def test_error(self) -> Optional[TestError]:
        """The test protocol of a map trained in this process; None for a loaded map."""
    @property
    def verdict(self) -> Optional[Verdict]: ...
    @property
    def origin(self) -> Optional[Origin]: ...
    @property
    def warnings(self) -> list[str]: ...

def train(
    setup: Setup,
    seed: int = 0,
    trials: Optional[int] = None,
    progress: Optional[Callable[[int, int], object]] = None,
    test: bool = True,
) -> Map:
    """Train a fresh map: the same numbers as `vmc train --seed SEED --trials TRIALS`, to the
    bit; with `test`, the map is tested as vmc train tests it (Map.test_error) and judged on
    that. Releases the GIL; every 1000 trials calls progress(done, total) and checks for Ctrl-C
    (KeyboardInterrupt). An exception from progress stops training and propagates. ValueError
    names `seed` or `trials` when out of range."""



# ---- A world of one's own ---------------------------------------------------------------------

_Image = Optional[npt.ArrayLike]
"""4 numbers (x_left, y_left, x_right, y_right) in the world's image units, or None when a camera
does not see the point."""

class World(Protocol):
    """What `Learner` drives: it shows targets and answers a posture with what the cameras see.
    A robot, another simulator (crates/python/examples/pybullet_world.py), anything."""

    joint_limits: npt.ArrayLike
    """(n, 2) [lo, hi] radians per joint: the learner never sends a posture outside them."""
    image_scale: float
    """The cameras' focal length in the image's units (pixels for cameras in pixels): every image
    is divided by it before the learner sees it, so that the recipe means the same for any camera."""

    def target(self, held_out: Optional[int] = None) -> _Image:
        """Show a target and say where the cameras see it: held_out None the next training target
        (a fresh one each call), held_out i the i-th held-out target (always the same point)."""
    def move(self, posture: _F64) -> _Image:
        """Put the joints at `posture` ((n,) float64, within joint_limits) and say where the cameras
        see the end effector."""

class WorldWithTruth(World, Protocol):
    """A world that can also say where things truly are, for measuring only (optional)."""

    home: npt.ArrayLike
    """Optional: (n,) a posture whose end effector the cameras see mid-work-space; the initial
    postures spread around it (default: the middle of the limits)."""

    def truth(self) -> Optional[tuple[Optional[npt.ArrayLike], Optional[npt.ArrayLike]]]:
        """(target, end effector): the 3-D positions (metres) of the target last shown and of the
        end effector after the last move, either None where unknown."""

class WorldFailed(RuntimeError):
    """A world's call failed, or answered what is not 4 finite numbers or None: the message names
    the call and the trial; __cause__ is the world's own exception. The learner keeps every trial
    learnt before."""

class OwnTest(TypedDict):
    """Learner.test's result: column k after k corrections (0: the gross move)."""

    image_median: _F64
    image_p90: _F64
    image_worst: _F64
    """(K + 1,) |target - seen| in image units."""
    median_m: _F64
    p90_m: _F64
    worst_m: _F64
    """(K + 1,) metres (NaN without world.truth())."""
    within_1mm: _F64
    unseen: int
    """Held-out targets the cameras did not see."""
    lost: int
    """Targets whose end effector the cameras did not see after the gross move."""
    trial: int

class OwnReach(TypedDict):
    final: _F64
    """(n,) the posture the arm ends in."""
    kept: int
    stop: str
    """"done", "tolerance", "no_progress" (undone) or "lost" (unseen; undone)."""
    postures: _F64
    """(steps, n) every executed step's posture."""
    seen: _F64
    """(steps, 4) what the cameras saw after each step (NaN: unseen), image units."""
    image_error: _F64
    error_m: _F64

class Learner:
    """The Kohonen-map controller in a world of one's own (the robust recipe by default)."""

    def __init__(
        self,
        joint_limits: npt.ArrayLike,
        image_scale: float,
        home: npt.ArrayLike,
        images: npt.ArrayLike,
        seed: int = 0,
        spread: float = 0.3,
        recipe: str = "robust",
        trials: int = 10000,
    ) -> None:
        """A fresh map for a loop you own: `images` (neurons, 4) the images of targets the world
        showed (336 for the paper's lattice), the initial postures within `spread` rad of `home`.
        `recipe` "robust", "adaptive" (the robust recipe that follows later changes of
        the body or the cameras), "paper" or a config file's path ([lattice], [learning]); `trials` the
        run the schedules are planned for (annealing, exploration)."""
    @staticmethod
    def for_world(
        world: World,
        seed: int = 0,
        home: Optional[npt.ArrayLike] = None,
        spread: float = 0.3,
        recipe: str = "robust",
        trials: int = 10000,
    ) -> "Learner":
        """A fresh map for `world`: its w the images of the first targets the world shows."""
    def train(
        self,
        world: World,
        trials: int,
        progress: Optional[Callable[[int, int], object]] = None,
        every: int = 100,
    ) -> None:
        """Learn `trials` trials through `world`; progress(done, total) every `every` trials (the
        learner is busy then); Ctrl-C after every trial; WorldFailed names a failing call."""
    def ask(self, target: _Image) -> Optional[_F64]:
        """Begin a trial for the target seen at `target`: the gross posture, or None (unseen)."""
    def tell(self, seen: _Image) -> Optional[_F64]:
        """Where the cameras saw the end effector after the move asked for: the next posture, or
        None when the trial is over (learnt). RuntimeError without a move asked for; ValueError
        for what is not 4 finite numbers or None (tell again)."""
    def reach(self, world: World, target: npt.ArrayLike, corrections: int = 3) -> OwnReach:
        """Reach the target seen at `target` through `world`, learning off, with up to
        `corrections` corrections, each undone when it does not help."""
    def test(self, world: World, targets: int = 100, corrections: int = 3) -> OwnTest:
        """The test protocol on the world's held-out targets 0 .. targets, learning off."""
    def save(self, path: _Path) -> None: ...
    def to_json(self) -> str: ...
    @staticmethod
    def load(path: _Path) -> "Learner": ...
    @staticmethod
    def from_json(text: str) -> "Learner": ...
    @property
    def joint_count(self) -> int: ...
    @property
    def neuron_count(self) -> int: ...
    @property
    def trials(self) -> int: ...
    @property
    def image_scale(self) -> float: ...
    @property
    def joint_limits(self) -> Optional[_F64]: ...
    @property
    def learning_curve(self) -> _F64:
        """(trials, 2) float64 of this process's training: |u - v_f| in image units, metres."""
