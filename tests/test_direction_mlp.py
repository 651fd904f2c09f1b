"""Direction labels, dataset files, the MLP classifier and its metrics (paper 000, III-A-2)."""

import numpy as np
import pytest

from peginhole.axes import MOVES
from peginhole.config import ParameterError
from peginhole.learn.direction_mlp import (
    COLUMNS, DOWN, LEFT, RIGHT, UP, DirectionDataset, MLPSettings, classification_metrics, curve_below_split,
    direction_field, direction_labels, evaluate, grid_offsets, learning_curve, train_direction_mlp,
)
from support.toy_contact import toy_dataset

MM = 1e-3  # [m]


# ----------------------------------------------------------------------------- labels
def paper_rules(px, py):
    """The paper's four inequalities, literally; -1 where none applies."""
    out = []
    for x, y in zip(px, py):
        hits = []
        if y < x and y < -x:
            hits.append(UP)
        if y >= x and y >= -x:
            hits.append(DOWN)
        if y > -x and y < x:
            hits.append(LEFT)
        if y > x and y < -x:
            hits.append(RIGHT)
        assert len(hits) <= 1, (x, y, hits)   # the paper's regions never overlap
        out.append(hits[0] if hits else -1)
    return np.array(out)


def test_labels_match_the_papers_rules_off_the_diagonals():
    rng = np.random.default_rng(0)
    p = rng.uniform(-10 * MM, 10 * MM, size=(5000, 2))
    p = p[np.abs(np.abs(p[:, 0]) - np.abs(p[:, 1])) > 1e-9]
    expected = paper_rules(p[:, 0], p[:, 1])
    assert np.all(expected >= 0)
    np.testing.assert_array_equal(direction_labels(p[:, 0], p[:, 1]), expected)
    # every region is hit, and each label is the move that shrinks the offset most
    assert set(expected.tolist()) == {UP, DOWN, LEFT, RIGHT}
    moves = MOVES[expected] * 0.5 * MM
    shrink = np.linalg.norm(p, axis=1) - np.linalg.norm(p + moves, axis=1)
    best = np.max([np.linalg.norm(p, axis=1) - np.linalg.norm(p + d * 0.5 * MM, axis=1)
                   for d in MOVES], axis=0)
    np.testing.assert_allclose(shrink, best)


@pytest.mark.parametrize("px, py, label", [
    (3.0, 9.0, DOWN), (-2.0, 9.0, DOWN),        # top wedge
    (3.0, -9.0, UP), (-2.0, -9.0, UP),          # bottom wedge
    (9.0, 3.0, LEFT), (9.0, -2.0, LEFT),        # right wedge
    (-9.0, 3.0, RIGHT), (-9.0, -2.0, RIGHT),    # left wedge
])
def test_one_point_in_every_region(px, py, label):
    assert direction_labels(px * MM, py * MM) == label
    assert paper_rules([px], [py])[0] == label


def test_tie_rule_on_the_diagonals_and_at_the_centre():
    d = np.arange(1, 51) * 0.2 * MM
    # upper diagonals: the paper's ">=" gives them to down
    assert np.all(paper_rules(d, d) == DOWN) and np.all(paper_rules(-d, d) == DOWN)
    assert np.all(direction_labels(d, d) == DOWN) and np.all(direction_labels(-d, d) == DOWN)
    # lower diagonals: no paper rule applies; our tie rule gives them to up (vertical wins)
    assert np.all(paper_rules(d, -d) == -1) and np.all(paper_rules(-d, -d) == -1)
    assert np.all(direction_labels(d, -d) == UP) and np.all(direction_labels(-d, -d) == UP)
    # centre: the paper's ">=" makes it down
    assert paper_rules([0.0], [0.0])[0] == DOWN
    assert direction_labels(0.0, 0.0) == DOWN


def test_labels_on_the_full_paper_grid_are_balanced_up_to_the_diagonals():
    xy = grid_offsets()                                  # ±10 mm at 0.2 mm
    assert xy.shape == (101 * 101, 2)
    counts = np.bincount(direction_labels(xy[:, 0], xy[:, 1]), minlength=4)
    # 2500 interior points per wedge; down takes 2×50 upper-diagonal points and the centre,
    # up the 2×50 lower-diagonal points
    assert counts.tolist() == [2600, 2601, 2500, 2500]


def test_labels_reject_non_finite_input():
    with pytest.raises(ParameterError, match="finite"):
        direction_labels([0.0, np.nan], [0.0, 1.0])


def test_grid_rejects_bad_spacing():
    with pytest.raises(ParameterError, match="spacing"):
        grid_offsets(10 * MM, 0.0)
    with pytest.raises(ParameterError, match="multiple"):
        grid_offsets(10 * MM, 0.3 * MM)


# ----------------------------------------------------------------------------- dataset
@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_dataset_round_trips_exactly(tmp_path, suffix):
    rng = np.random.default_rng(1)
    ds = toy_dataset(rng, half_range=2 * MM, spacing=0.2 * MM)
    # labels that are not the position rule survive the round trip too
    labels = ds.labels.copy()
    labels[:7] = (labels[:7] + 1) % 4
    ds = DirectionDataset(ds.data * np.pi, labels, {"seed": 3, "noise": 0.05, "sim": "toy"})
    path = ds.save(tmp_path / f"data{suffix}")
    back = DirectionDataset.load(path)
    assert back.data.dtype == np.float64
    np.testing.assert_array_equal(back.data, ds.data)      # bit-exact, not allclose
    np.testing.assert_array_equal(back.labels, ds.labels)
    assert back.meta == {"seed": 3, "noise": 0.05, "sim": "toy"}
    assert type(back.meta["seed"]) is int


def test_npz_has_named_columns(tmp_path):
    ds = toy_dataset(np.random.default_rng(2), half_range=1 * MM, spacing=0.5 * MM)
    path = ds.save(tmp_path / "d.npz")
    with np.load(path) as f:
        for name in COLUMNS + ("label",):
            assert f[name].shape == (len(ds),)
        np.testing.assert_array_equal(f["Mx"], ds.column("Mx"))


def test_dataset_labels_default_to_the_position_rule():
    ds = toy_dataset(np.random.default_rng(3), half_range=2 * MM, spacing=0.5 * MM)
    np.testing.assert_array_equal(ds.labels, direction_labels(ds.column("Px"), ds.column("Py")))
    np.testing.assert_array_equal(ds.features, ds.data[:, [0, 1, 3, 4]])


def test_dataset_rejects_bad_input(tmp_path):
    good = np.zeros((4, 9))
    with pytest.raises(ParameterError, match=r"shape \(n, 9\)") as e:
        DirectionDataset(np.zeros((4, 8)))
    assert "\n" not in str(e.value)
    bad = good.copy()
    bad[2, 4] = np.inf
    with pytest.raises(ParameterError, match="non-finite.*row 2 column My"):
        DirectionDataset(bad)
    with pytest.raises(ParameterError, match="labels must be in 0..3"):
        DirectionDataset(good, np.array([0, 1, 2, 4]))
    with pytest.raises(ParameterError, match="labels must have shape"):
        DirectionDataset(good, np.array([0, 1]))
    with pytest.raises(ParameterError, match="wrench must have shape"):
        DirectionDataset.from_samples(np.zeros((4, 5)), np.zeros((4, 3)))
    with pytest.raises(ParameterError, match=".npz or .csv"):
        DirectionDataset(good).save(tmp_path / "d.txt")
    (tmp_path / "broken.csv").write_text("Fx,Fy\n1,2\n")
    with pytest.raises(ParameterError, match="header"):
        DirectionDataset.load(tmp_path / "broken.csv")


# ----------------------------------------------------------------------------- classifier
@pytest.fixture(scope="module")
def trained():
    ds = toy_dataset(np.random.default_rng(4))      # 41 × 41 grid at 0.5 mm over ±10 mm
    model = train_direction_mlp(ds, seed=7, settings=MLPSettings(max_iter=300))
    return ds, model


def test_mlp_is_well_above_chance_on_the_toy_contact_model(trained):
    ds, model = trained
    m = evaluate(model, ds)                          # held-out, stratified
    # four roughly balanced classes: chance is ~0.25. Measured on this toy model (2026-12-20):
    # held-out accuracy 0.929, recall per label 0.90 / 0.91 / 0.96 / 0.95 (errors sit at the
    # diagonals and near the centre, where the moment is below the noise); seeds 8 and 9 give
    # 0.950 and 0.948. Bounds: accuracy 0.03 below the measured value (about the spread over those
    # seeds), recall 0.05 below the lowest label's (1.7 binomial SEs of ~100 test points per label).
    assert m.accuracy > 0.90, m.accuracy
    assert np.all(m.recall > 0.85), m.recall
    assert m.confusion.sum() == len(model.test_index)
    np.testing.assert_array_equal(m.confusion.sum(axis=1), m.support)
    # the split is stratified: each label's share is the same in both parts
    share_test = np.bincount(ds.labels[model.test_index], minlength=4) / len(model.test_index)
    share_all = ds.counts() / len(ds)
    np.testing.assert_allclose(share_test, share_all, atol=0.01)
    assert not set(model.test_index) & set(model.train_index)


def test_mlp_does_not_learn_from_shuffled_labels():
    """Control: with the labels permuted the inputs carry no label information -> ~chance."""
    rng = np.random.default_rng(5)
    ds = toy_dataset(rng)
    shuffled = DirectionDataset(ds.data, rng.permutation(ds.labels))
    model = train_direction_mlp(shuffled, seed=7, settings=MLPSettings(max_iter=50))
    assert evaluate(model, shuffled).accuracy < 0.35


def test_same_seed_same_model_different_seed_different_model(trained):
    ds, _ = trained
    short = MLPSettings(max_iter=10)                 # determinism needs no converged fit
    a, b = (train_direction_mlp(ds, seed=7, settings=short) for _ in range(2))
    np.testing.assert_array_equal(a.test_index, b.test_index)
    for wa, wb in zip(a.classifier.coefs_, b.classifier.coefs_):
        np.testing.assert_array_equal(wa, wb)
    other = train_direction_mlp(ds, seed=8, settings=short)
    assert not np.array_equal(other.test_index, a.test_index)
    assert not np.array_equal(other.classifier.coefs_[0], a.classifier.coefs_[0])


def test_model_predicts_from_a_wrench(trained):
    ds, model = trained
    w = ds.wrench[:10]
    np.testing.assert_array_equal(model.predict_wrench(w), model.predict_features(ds.features[:10]))
    assert model(w[0]) == model.predict_wrench(w)[0]
    with pytest.raises(ParameterError, match="wrench must have shape"):
        model(np.zeros(4))
    with pytest.raises(ParameterError, match="finite"):
        model.predict_features(np.full((2, 4), np.nan))


def test_held_out_split_is_tied_to_the_training_data(trained):
    ds, model = trained
    other = toy_dataset(np.random.default_rng(99))
    with pytest.raises(ParameterError, match="split = 'test' needs the dataset the model was trained on"):
        evaluate(model, other)
    assert evaluate(model, other, split="all").confusion.sum() == len(other)


def test_quadrant_means_of_the_toy_moments_point_round_the_hole():
    ds = toy_dataset(np.random.default_rng(6), noise=0.0)
    q = ds.quadrant_means()
    # toy model M = c Fz (Py, -Px): quadrant (+,+) gives (+, -), (-,+) (+, +), ...
    np.testing.assert_array_equal(np.sign(q), [[1, -1], [1, 1], [-1, 1], [-1, -1]])


def test_training_rejects_bad_input(trained):
    ds, _ = trained
    with pytest.raises(ParameterError, match="seed"):
        train_direction_mlp(ds, seed=-1)
    with pytest.raises(ParameterError, match="test_fraction"):
        train_direction_mlp(ds, seed=0, settings=MLPSettings(test_fraction=0.0))
    one_label = DirectionDataset(ds.data[:5], np.zeros(5, dtype=int))
    with pytest.raises(ParameterError, match="counts per label"):
        train_direction_mlp(one_label, seed=0)


# ----------------------------------------------------------------------------- metrics
def test_metrics_on_a_known_confusion():
    true = np.array([0, 0, 0, 0, 1, 1, 2, 2, 3, 3])
    pred = np.array([0, 0, 0, 1, 1, 1, 2, 3, 3, 3])
    m = classification_metrics(true, pred)
    np.testing.assert_allclose(m.precision, [1.0, 2 / 3, 1.0, 2 / 3])
    np.testing.assert_allclose(m.recall, [0.75, 1.0, 0.5, 1.0])
    np.testing.assert_allclose(m.f1, [6 / 7, 0.8, 2 / 3, 0.8])
    assert m.accuracy == 0.8
    np.testing.assert_array_equal(m.confusion, [[3, 1, 0, 0], [0, 2, 0, 0], [0, 0, 1, 1], [0, 0, 0, 2]])
    paper = np.array([[0.70, 0.80, 0.74], [0.88, 0.91, 0.90], [0.77, 0.74, 0.75], [0.83, 0.71, 0.76]])
    rows = m.table1_rows(paper)
    assert [r["paper_f1"] for r in rows] == [0.74, 0.90, 0.75, 0.76]
    assert "0.80 / 0.79" in m.table1_markdown(paper, 0.79)
    assert "paper_f1" not in m.table1_rows()[0] and "| all | accuracy | 0.80 |" in m.table1_markdown()
    with pytest.raises(ValueError, match="shape"):
        m.table1_rows(paper[:2])


def test_direction_field_lays_predictions_on_the_grid(trained):
    ds, model = trained
    f = direction_field(model, ds, spacing=0.5 * MM)
    assert f.predicted.shape == (41, 41) and np.all(f.count == 1)
    np.testing.assert_allclose(f.x, np.arange(-20, 21) * 0.5 * MM)
    # the field is the per-sample prediction, placed at its own node
    row = np.round(ds.column("Py") / (0.5 * MM)).astype(int) + 20
    col = np.round(ds.column("Px") / (0.5 * MM)).astype(int) + 20
    np.testing.assert_array_equal(f.predicted[row, col], model.predict_features(ds.features))
    np.testing.assert_array_equal(f.true[row, col], ds.labels)
    overall = np.nanmean(f.correct)
    acc, n = f.accuracy_by_radius([0.0, 2 * MM, 20 * MM])
    assert n.sum() == len(ds)
    np.testing.assert_allclose((acc * n).sum() / n.sum(), overall)
    # near the centre the moment is at the noise level: worse than far out
    assert acc[0] < acc[1]


def test_learning_curve_ends_at_the_models_own_accuracy_and_repeats(trained):
    """The last entry is the model's held-out accuracy; the refits are as reproducible as the
    model; a tiny training set scores lower than the whole split on the toy contact model."""
    ds, model = trained
    curve = learning_curve(model, ds, [8, 200])
    assert curve[-1] == evaluate(model, ds, split="test").accuracy
    np.testing.assert_array_equal(curve, learning_curve(model, ds, [8, 200]))
    assert curve[0] < curve[-1]
    below = curve_below_split(model, ds, [8, 200, 10**6])
    assert below["sizes"] == [8, 200, len(model.train_index)]
    np.testing.assert_array_equal(below["accuracy"], curve)


def test_learning_curve_rejects_sizes_outside_the_split_and_another_dataset(trained):
    ds, model = trained
    with pytest.raises(ParameterError, match=r"sizes = \[2\] must lie in \[4, "):
        learning_curve(model, ds, [2])
    with pytest.raises(ParameterError, match="sizes = .* must lie in"):
        learning_curve(model, ds, [len(model.train_index)])
    other = toy_dataset(np.random.default_rng(99), half_range=2 * MM)
    with pytest.raises(ParameterError, match="dataset must be the one the model was trained on"):
        learning_curve(model, other, [8])
