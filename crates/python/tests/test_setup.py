"""Setup: loading, validation errors (the same as `vmc check`), properties."""

import subprocess

import numpy as np
import pytest

import visuomotor_som as vs
from conftest import PAPER


def test_paper_is_the_shipped_config(paper):
    assert paper == vs.Setup.from_toml(PAPER)
    assert paper == vs.Setup.from_toml(str(PAPER))
    assert paper.name == "redundant-5dof"
    assert paper.trials == 10000
    assert paper.joint_count == 5
    assert paper.lattice_shape == (7, 12, 4)
    assert paper.neuron_count == 7 * 12 * 4


def test_work_space_is_a_2x3_float64_copy(paper):
    ws = paper.work_space
    assert ws.shape == (2, 3) and ws.dtype == np.float64
    assert np.all(ws[0] < ws[1])
    assert paper.linear_dimension == pytest.approx(np.max(ws[1] - ws[0]))
    ws[:] = 0.0
    assert np.any(paper.work_space != 0.0), "work_space must return a copy"


def test_to_toml_round_trips(paper):
    again = vs.Setup.from_str(paper.to_toml())
    assert again == paper
    assert again.to_toml() == paper.to_toml()


def bad_config(text_edit):
    text = PAPER.read_text()
    return text_edit(text)


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda t: t.replace("trials = 10000", "trials = 0"), "trials"),
        (lambda t: t.replace("base_height = 0.30", "base_heigth = 0.30"), "base_height"),
        (lambda t: t.replace("focal_length = 1.0", "focal_length = -1.0", 1), "focal_length"),
    ],
)
def test_bad_config_raises_value_error_naming_the_field(tmp_path, vmc, edit, field):
    path = tmp_path / "bad.toml"
    path.write_text(bad_config(edit))
    with pytest.raises(ValueError) as e:
        vs.Setup.from_toml(path)
    message = str(e.value)
    assert field in message and str(path) in message, message
    # The same words as `vmc check`.
    check = subprocess.run(
        [str(vmc), "check", "--config", str(path)], capture_output=True, text=True
    )
    assert check.returncode == 1
    assert check.stderr.strip() == message
    # from_str names the file it is given.
    with pytest.raises(ValueError, match=field):
        vs.Setup.from_str(path.read_text(), name="mine.toml")


def test_syntax_error_names_the_line():
    with pytest.raises(ValueError, match=r"<string>: line 1"):
        vs.Setup.from_str("name = ")


def test_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read"):
        vs.Setup.from_toml(tmp_path / "nope.toml")


def test_docstrings_explain():
    assert "GIL" in vs.train.__doc__
    assert "(N, 3)" in vs.Map.reach.__doc__
    assert "ValueError" in vs.Setup.from_toml.__doc__
    assert "copy" in vs.Map.w.__doc__
