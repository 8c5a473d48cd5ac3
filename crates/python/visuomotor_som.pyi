"""Type stubs of visuomotor_som (the Rust extension module of crates/python).

Martinetz, Ritter & Schulten's self-organising visuomotor controller: a Kohonen map learns to
move a simulated redundant arm to where two cameras see a target. Arrays in and out are NumPy;
every float array is float64.
"""

import os
from typing import Callable, Optional, TypedDict, Union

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

