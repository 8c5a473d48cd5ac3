"""Shared fixtures: the workspace root, the `vmc` binary, a short trained map."""

import os
import subprocess
from pathlib import Path

import pytest

import visuomotor_som as vs

ROOT = Path(__file__).resolve().parents[3]
PAPER = ROOT / "configs" / "redundant-5dof.toml"
SHORT = 2000


@pytest.fixture(scope="session")
def vmc() -> Path:
    """The `vmc` binary: $VMC if set (.ci/run sets it), else built here in release mode."""
    given = os.environ.get("VMC")
    if given:
        path = Path(given)
        assert path.is_file(), f"VMC={given} is not a file"
        return path
    subprocess.run(
        ["cargo", "build", "--release", "-p", "vmc"],
        cwd=ROOT,
        check=True,
    )
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    return target / "release" / "vmc"


@pytest.fixture(scope="session")
def paper() -> "vs.Setup":
    return vs.Setup.paper()


@pytest.fixture(scope="session")
def short_map(paper) -> "vs.Map":
    """The paper's setup trained for 2000 trials from seed 0."""
    return vs.train(paper, seed=0, trials=SHORT)
