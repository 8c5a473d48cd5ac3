"""The same seed gives the same numbers as `vmc train`, and `vmc reach` reads Python's maps."""

import json
import subprocess

import numpy as np
import pytest

import visuomotor_som as vs
from conftest import PAPER


def without_trainer(text):
    """The map file's text with its origin's trainer name blanked (vmc and Python differ there)."""
    data = json.loads(text)
    trainer = data["origin"]["trainer"]
    needle = json.dumps(trainer)
    assert text.count(needle) == 1
    return text.replace(needle, '"TRAINER"'), trainer


@pytest.mark.parametrize("config, seed, trials", [(PAPER, 3, 2500), (PAPER, 11, 1200)])
def test_same_seed_same_bytes_as_vmc_train(vmc, tmp_path, config, seed, trials):
    out = tmp_path / "run"
    subprocess.run(
        [str(vmc), "train", "--config", str(config), "--seed", str(seed),
         "--trials", str(trials), "--out", str(out)],
        check=True, capture_output=True,
    )
    m = vs.train(vs.Setup.from_toml(config), seed=seed, trials=trials)
    theirs, their_trainer = without_trainer((out / "map.json").read_text())
    ours, our_trainer = without_trainer(m.to_json())
    assert their_trainer.startswith("vmc ") and our_trainer.startswith("visuomotor_som ")
    assert ours == theirs
    # The learning curve, bit for bit (the CSV holds Rust's shortest round-trip digits).
    csv = np.genfromtxt(out / "learning_curve.csv", delimiter=",", names=True)
    curve = m.learning_curve
    np.testing.assert_array_equal(csv["trial"], np.arange(trials))
    for col, name in [(0, "error"), (1, "error_gross")]:
        a, b = curve[:, col], csv[name]
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        seen = ~np.isnan(a)
        assert np.array_equal(a[seen].view(np.uint64), b[seen].view(np.uint64)), name


def test_vmc_reach_reads_python_maps(vmc, short_map, tmp_path):
    path = tmp_path / "map.json"
    short_map.save(path)
    targets = np.array([[0.5, 0.1, 0.1], [0.4, -0.2, 0.15], [0.65, 0.25, 0.02]])
    csv = tmp_path / "targets.csv"
    csv.write_text("x,y,z\n" + "".join(f"{float(x)!r},{float(y)!r},{float(z)!r}\n" for x, y, z in targets))
    run = subprocess.run(
        [str(vmc), "reach", "--map", str(path), "--targets", str(csv), "--json"],
        check=True, capture_output=True, text=True,
    )
    rows = [json.loads(line) for line in run.stdout.splitlines()]
    r = short_map.reach(targets)
    assert [row["winner"] for row in rows] == list(r.winner)
    np.testing.assert_array_equal(np.array([row["final_posture"] for row in rows]), r.final)
    np.testing.assert_array_equal(np.array([row["gross_posture"] for row in rows]), r.gross)
    np.testing.assert_array_equal(np.array([row["error_m"] for row in rows]), r.error_m)
    np.testing.assert_array_equal(
        np.array([row["error_fraction_of_d"] for row in rows]), r.error_d
    )
    assert [row["warnings"] for row in rows] == r.warnings


def test_python_loads_vmc_maps(vmc, tmp_path):
    out = tmp_path / "run"
    subprocess.run(
        [str(vmc), "train", "--config", str(PAPER), "--seed", "5", "--trials", "800",
         "--out", str(out)],
        check=True, capture_output=True,
    )
    m = vs.Map.load(out / "map.json")
    assert m.origin == {"seed": 5, "trials": 800, "trainer": m.origin["trainer"]}
    assert m.origin["trainer"].startswith("vmc ")
    assert not m.verdict["converged"] and m.warnings and "did not converge" in m.warnings[0]
    assert m.to_json() == (out / "map.json").read_text()
