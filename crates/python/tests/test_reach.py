"""Map.reach: NumPy in and out, bad inputs, save and load."""

import json

import numpy as np
import pytest

import visuomotor_som as vs


def grid(setup, k=4):
    lo, hi = setup.work_space
    axes = [np.linspace(lo[i], hi[i], k) for i in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def test_reach_a_batch(short_map, paper):
    targets = grid(paper)
    r = short_map.reach(targets)
    n, j = len(targets), paper.joint_count
    assert len(r) == n
    assert r.winner.shape == (n,) and r.winner.dtype == np.int64
    assert np.all((0 <= r.winner) & (r.winner < paper.neuron_count))
    for name, shape in [
        ("gross", (n, j)),
        ("final", (n, j)),
        ("position", (n, 3)),
        ("error_m", (n,)),
        ("error_d", (n,)),
        ("gross_error_m", (n,)),
        ("targets", (n, 3)),
    ]:
        arr = getattr(r, name)
        assert arr.shape == shape and arr.dtype == np.float64, name
        assert np.all(np.isfinite(arr)), name
    np.testing.assert_array_equal(r.targets, targets)
    assert np.allclose(np.linalg.norm(r.position - targets, axis=1), r.error_m, rtol=1e-12)
    assert np.allclose(r.error_d, r.error_m / paper.linear_dimension, rtol=1e-12)
    # Inside the work space, after 2000 trials: a few percent of D at most, on the median.
    assert np.median(r.error_d) < 0.05
    assert r.flagged.dtype == np.bool_ and r.flagged.shape == (n,)
    assert r.warnings == [[] for _ in range(n)] or all(isinstance(w, list) for w in r.warnings)


def test_strides_do_not_matter(short_map, paper):
    targets = grid(paper, 3)
    contiguous = short_map.reach(targets)
    fortran = short_map.reach(np.asfortranarray(targets))
    strided = short_map.reach(np.repeat(targets, 2, axis=0)[::2])
    transposed = short_map.reach(np.ascontiguousarray(targets.T).T)
    for other in (fortran, strided, transposed):
        np.testing.assert_array_equal(other.final, contiguous.final)
        np.testing.assert_array_equal(other.error_m, contiguous.error_m)


def test_one_target_is_one_row(short_map):
    one = short_map.reach(np.array([0.5, 0.1, 0.1]))
    batch = short_map.reach(np.array([[0.5, 0.1, 0.1]]))
    assert one.final.shape == (1, short_map.joint_count)
    np.testing.assert_array_equal(one.final, batch.final)


def test_warnings_outside_the_work_space(short_map):
    r = short_map.reach(np.array([[0.5, 0.1, 0.1], [0.5, 0.1, -0.05], [3.0, 0.0, 0.1]]))
    # Every row carries the map's own warnings (if it did not converge) first.
    own = len(short_map.warnings)
    assert [len(w) > own for w in r.warnings] == [False, True, True]
    assert any("below the table" in w for w in r.warnings[1])
    assert any("outside the work space" in w for w in r.warnings[2])
    assert any("out of the arm's reach" in w for w in r.warnings[2])
    # The cameras do not see 3 m out; 1.2 m out they see, but the arm cannot get there.
    assert list(r.status) == ["reached", "reached", "target_unseen"]
    far = short_map.reach(np.array([1.2, 0.0, 0.3]))
    assert list(far.status) == ["out_of_reach"] and far.error_m[0] > 0.1


def test_an_unconverged_map_warns_on_every_reach(paper):
    m = vs.train(paper, seed=0, trials=300)
    assert not m.verdict["converged"] and m.warnings
    r = m.reach(np.array([[0.5, 0.1, 0.1], [0.4, 0.0, 0.1]]))
    assert all(m.warnings[0] in w for w in r.warnings)
    assert all(r.flagged)


def test_array_likes_are_converted(short_map):
    want = short_map.reach(np.array([[0.5, 0.1, 0.1], [0.4, -0.2, 0.15]]))
    for given in (
        [[0.5, 0.1, 0.1], [0.4, -0.2, 0.15]],
        ((0.5, 0.1, 0.1), (0.4, -0.2, 0.15)),
    ):
        np.testing.assert_array_equal(short_map.reach(given).final, want.final)
    # float32 and int arrays are converted as np.asarray(t, dtype=np.float64) converts them.
    f32 = np.array([[0.5, 0.1, 0.1]], dtype=np.float32)
    np.testing.assert_array_equal(
        short_map.reach(f32).final, short_map.reach(f32.astype(np.float64)).final
    )
    assert len(short_map.reach(np.array([[1, 0, 0]]))) == 1
    assert len(short_map.reach([0.5, 0.1, 0.1])) == 1


def test_corrections(short_map, paper):
    targets = grid(paper, 3)
    one = short_map.reach(targets, corrections=1)
    three = short_map.reach(targets, corrections=3)
    none = short_map.reach(targets, corrections=0)
    np.testing.assert_array_equal(none.final, none.gross)
    assert np.all(none.corrections == 0) and np.all(one.corrections <= 1)
    assert three.steps_error_m.shape == (len(targets), 4)
    # The steps of a three-correction reach begin with the one-correction reach's.
    np.testing.assert_array_equal(three.steps_error_m[:, 0], one.gross_error_m)
    assert np.median(three.error_m) < np.median(one.error_m)
    assert three.status == ["reached"] * len(targets)
    loose = short_map.reach(targets, corrections=10, until_mm=50.0)
    assert np.all(loose.corrections <= three.corrections + 7)
    with pytest.raises(ValueError, match="until"):
        short_map.reach(targets, until_mm=-1.0)
    with pytest.raises(ValueError, match="corrections"):
        short_map.reach(targets, corrections=1000)


def test_an_unseen_target_in_a_batch_is_its_own_row(short_map):
    r = short_map.reach([[0.5, 0.1, 0.1], [0.5, 100.0, 0.1], [0.4, -0.2, 0.15]])
    assert r.status == ["reached", "target_unseen", "reached"]
    assert r.winner[1] == -1 and np.isnan(r.error_m[1])
    assert np.isfinite(r.error_m[[0, 2]]).all()
    assert any("cannot see" in w for w in r.warnings[1])


@pytest.mark.parametrize(
    "targets, error, words",
    [
        ("not numbers", TypeError, "convertible to a float64 array"),
        ([[0.5, "x", 0.1]], TypeError, "convertible"),
        ([[0.5, 0.1], [0.1]], TypeError, "convertible"),
        (np.zeros((4, 2)), ValueError, r"shape \(N, 3\) or \(3,\).*\[4, 2\]"),
        (np.zeros((2, 3, 1)), ValueError, "shape"),
        (np.zeros(4), ValueError, "shape"),
        (np.array([[0.5, 0.1, 0.1], [np.nan, 0.0, 0.1]]), ValueError, r"targets\[1\].*not a finite"),
        (np.array([[0.5, np.inf, 0.1]]), ValueError, "not a finite"),
    ],
)
def test_bad_targets(short_map, targets, error, words):
    with pytest.raises(error, match=words):
        short_map.reach(targets)


def test_empty_batch(short_map):
    r = short_map.reach(np.zeros((0, 3)))
    assert len(r) == 0 and r.final.shape == (0, short_map.joint_count)


def test_save_load_round_trip(short_map, tmp_path):
    path = tmp_path / "map.json"
    short_map.save(path)
    text = path.read_text()
    assert text == short_map.to_json()
    loaded = vs.Map.load(path)
    assert loaded.to_json() == text
    assert loaded.learning_curve is None
    assert loaded.verdict == short_map.verdict
    assert loaded.origin == short_map.origin
    assert loaded.setup == short_map.setup
    assert loaded.warnings == short_map.warnings
    for name in ("w", "theta", "a"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(short_map, name))
    targets = np.array([[0.5, 0.1, 0.1], [0.4, -0.2, 0.15]])
    np.testing.assert_array_equal(loaded.reach(targets).final, short_map.reach(targets).final)
    assert json.loads(text)["origin"]["trials"] == 2000


def test_load_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        vs.Map.load(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"format_version": 1')
    with pytest.raises(ValueError, match="truncated"):
        vs.Map.load(bad)
