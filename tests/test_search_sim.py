"""The searching phase of paper 000 on the 3D simulator: the physics the MLP relies on, the
collection's independence of history, and a quick end-to-end run (collect, train, search).

Kept small (a ±3 mm grid at 0.5 mm, a handful of searches): under a minute on one core.
"""

import functools

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control import collection, map_probe, search
from peginhole.control import force_loop as fl
from peginhole.control.measurement import MeasurementErrors
from peginhole.envs.insert import search_env
from peginhole.experiments import measurement_sensitivity, press_wrench
from peginhole.experiments import search_mlp as sm
from peginhole.learn import direction_mlp as dm

IDEAL = MeasurementErrors(scale=0.0)

MM = 1e-3  # [m]
QUADRANTS = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=float)


@pytest.fixture(scope="module")
def quiet_env():
    env = search_env(sensor=None)
    yield env
    env.close()


def test_moment_about_the_tip_points_away_from_the_hole_in_every_quadrant(quiet_env):
    """With the sensor noise off, a peg pressed 2 mm (per axis) off the hole centre rests on the
    crescent of its face outside the hole, on the far side: the moment about the tip,
    (-My, Mx), has a clear positive component along the offset in every quadrant. The
    reading is the sensor's, moved from the sensor origin to the tip (``M - r x F``)."""
    loop = fl.ForceLoop(quiet_env)
    for q in QUADRANTS:
        info = loop.touch_down(2 * MM * q, seed=0)
        assert loop.settled
        assert abs(info["wrench"][2] - loop.press.force_target) <= loop.press.force_band
        m_tip = press_wrench.moments_about_tip(loop.wrench, quiet_env.sim.tcp_offset)[0]
        v = np.array([-m_tip[1], m_tip[0]])
        cos = v @ q / (np.linalg.norm(v) * np.linalg.norm(q))
        assert cos > 0.3, f"quadrant {q}: moment direction {v} is not along the offset (cos {cos:.2f})"


FLAT_PRESS_OFFSETS_MM = [(5, 5), (-5, 5), (-5, -5), (5, -5), (7, 0), (0, 7), (-7, 0), (0, -7)]


@pytest.mark.parametrize("offset_mm", FLAT_PRESS_OFFSETS_MM)
def test_a_flat_press_carries_the_support_geometry(quiet_env, offset_mm):
    """A flat press at 5 N beside the hole (noise off), in every quadrant and on the axes: the
    plate carries the peg on the crescent of its face outside the hole, so the moment about
    the tip, (-My, Mx), points along the offset (cosine >= 0.8). With a rigid plate top the
    servo's z-tilt coupling decided this moment instead (docs/sim3d.md, flat presses)."""
    loop = fl.ForceLoop(quiet_env)
    off = np.array(offset_mm, float) * MM
    info = loop.touch_down(off, seed=0)
    assert loop.settled and abs(info["wrench"][2] - loop.press.force_target) <= loop.press.force_band
    w = info["wrench_tcp"]
    v = np.array([-w[4], w[3]])
    cos = v @ off / (np.linalg.norm(v) * np.linalg.norm(off))
    assert cos >= 0.8, f"offset {offset_mm} mm: moment direction {v} (cos {cos:.2f})"
    assert info["max_top_penetration_mm"] < 0.05  # the top gives way by tens of µm at most


def test_mean_moment_signs_over_each_quadrant_point_towards_the_hole():
    """With the sensor noise off, over the whole ±10 mm grid (2 mm spacing here, to keep the
    test short; the notebook's grid is 0.2 mm) minus the points where the peg lies fully inside
    the hole, the mean moment about the tip in each open quadrant has the signs of a support on
    the far side from the hole: Mx ~ +Py, My ~ -Px."""
    out = collection.collect_dataset(0, 10 * MM, 2 * MM, fl.PressSettings(), search_env, errors=IDEAL,
                                     progress=False)
    ds = out["dataset"]
    inside = np.hypot(ds.column("Px"), ds.column("Py")) <= 0.5 * 1.0 * MM  # peg within the 1 mm clearance
    rows = press_wrench.quadrant_moment_table(ds.subset(np.flatnonzero(~inside)))
    assert [r["samples"] for r in rows] == [25] * 4
    for r in rows:
        assert r["tip signs match"], r


def test_a_press_does_not_depend_on_the_previous_press(quiet_env):
    """Resetting near the plate must not inherit Bullet's cached contacts: the same grid point
    gives a bit-identical reading whatever was pressed before it (and so whatever the split of
    the grid between processes)."""
    loop = fl.ForceLoop(quiet_env)
    first = loop.touch_down(np.array([3 * MM, 2 * MM]), seed=1)["wrench"].copy()
    loop.touch_down(np.array([-5 * MM, 1 * MM]), seed=2)
    loop.touch_down(np.array([3.5 * MM, 2 * MM]), seed=3)
    again = loop.touch_down(np.array([3 * MM, 2 * MM]), seed=1)["wrench"]
    np.testing.assert_array_equal(first, again)


def test_peg_over_the_hole_falls_and_counts_as_a_drop(quiet_env):
    """At the hole centre the force loop cannot settle: the peg keeps going down, and the probe
    reports a drop beyond the paper's 3 mm success threshold."""
    loop = fl.ForceLoop(quiet_env, fl.PressSettings(settle_max_steps=200))
    probe = search.SimProbe(loop, seed=0)
    probe(np.zeros(2))
    assert not loop.settled
    assert -loop.tip_z > 3 * MM


def test_a_collection_without_a_scene_builder_is_a_one_line_error():
    with pytest.raises(ParameterError, match="env_factory = {'ft_noise': False} must be a function"):
        collection.collect_dataset(0, 1 * MM, 1 * MM, fl.PressSettings(), {"ft_noise": False}, progress=False)


def test_bad_probe_mode_is_a_one_line_error(quiet_env):
    with pytest.raises(ParameterError, match="mode"):
        search.SimProbe(fl.ForceLoop(quiet_env), seed=0, mode="hover")


def test_map_probe_interpolates_nodes_and_drops_where_the_peg_fell():
    xy = dm.grid_offsets(2 * MM, 1 * MM)
    wrench = np.zeros((len(xy), 6))
    wrench[:, 3] = xy[:, 0]  # Mx = Px, linear: bilinear interpolation must be exact
    pz = np.where(np.all(xy == 0, axis=1), -2 * MM, 0.0)
    ds = dm.DirectionDataset.from_samples(wrench, np.column_stack([xy, pz]))
    probe = map_probe.MapProbe(ds, 1 * MM, np.random.default_rng(0), IDEAL)
    w, drop = probe(np.array([0.3 * MM, 1.7 * MM]))
    assert w[3] == pytest.approx(0.3 * MM)
    assert drop == 0.0
    assert probe(np.array([0.2 * MM, -0.3 * MM]))[1] > search.DROP_THRESHOLD
    with pytest.raises(ParameterError, match="square grid"):
        map_probe.MapProbe(ds.subset(np.arange(len(ds) - 1)), 1 * MM, np.random.default_rng(0))


def test_quick_run_learns_above_chance_and_finds_the_hole_from_every_quadrant():
    """A quick run: a coarse grid with the measurement-error model on (1x) trains an MLP clearly
    above chance on four balanced classes, and the MLP-guided search in the simulator, meeting
    the same errors, drops the peg into the hole from at least one of two starts in each quadrant."""
    out = collection.collect_dataset(3, 3 * MM, 0.5 * MM, fl.PressSettings(), search_env, progress=False)
    ds = out["dataset"]
    assert out["settled"].mean() > 0.9
    model = sm.train_seed(0, ds)
    assert dm.evaluate(model, ds).accuracy > 0.4
    env = search_env()
    try:
        for q in QUADRANTS:
            ok = False
            for start in (2.5 * MM * q, np.array([1.5, 2.5]) * MM * q):
                r = search.search_hole(env, model, start, seed=5, max_steps=30)
                assert np.all(r.trajectory[1:] - r.trajectory[:-1] != 0, axis=1).sum() == 0  # one axis per move
                if r.success:
                    assert r.drops[-1] > search.DROP_THRESHOLD
                    assert np.all(r.drops[:-1] <= search.DROP_THRESHOLD)
                    ok = True
                    break
            assert ok, f"no search from quadrant {q} reached the hole"
    finally:
        env.close()


# ----------------------------------------------------------------------------- pure helpers of the notebook
def test_moments_about_the_tip_remove_the_lever_of_a_force_at_the_tip():
    """A force applied at the tip of a vertical tool, read at the sensor origin L above it,
    has zero moment about the tip."""
    lever = 0.1  # [m]
    f = np.array([1.5, -2.0, 5.0])  # [N] at the tip
    r = np.array([0.0, 0.0, -lever])  # sensor origin -> tip
    sensor = np.concatenate([f, np.cross(r, f)])
    np.testing.assert_allclose(press_wrench.moments_about_tip(sensor, lever), [[0.0, 0.0]], atol=1e-15)


def test_map_probe_adds_the_error_models_reading_noise_and_a_tare_per_search():
    """On a constant map the probe's readings scatter by the model's reading noise around an
    offset that is the same within a search (the tare's residual plus a slow drift) and
    fresh after ``reset`` (a new tare)."""
    xy = dm.grid_offsets(2 * MM, 1 * MM)
    ds = dm.DirectionDataset.from_samples(np.zeros((len(xy), 6)), np.column_stack([xy, np.zeros(len(xy))]))
    errors = MeasurementErrors(tare_readings=1)  # a large residual, to see it
    probe = map_probe.MapProbe(ds, 1 * MM, np.random.default_rng(0), errors)
    offsets, noise = [], []
    for _ in range(400):
        probe.reset()
        w = np.array([probe(np.zeros(2))[0] for _ in range(20)])
        offsets.append(w.mean(axis=0))
        noise.append(w - w.mean(axis=0))
    noise = np.concatenate(noise)
    np.testing.assert_allclose(noise.std(axis=0) * np.sqrt(20 / 19), errors.reading_noise, rtol=0.05)
    # per search the mean carries the tare's residual (std = the reading noise here, 1 reading)
    # and the reading noise's mean over 20 readings
    expect = errors.reading_noise * np.sqrt(1 + 1 / 20)
    np.testing.assert_allclose(np.std(offsets, axis=0), expect, rtol=0.1)


def test_random_starts_are_nodes_of_the_search_lattice_and_cover_the_square():
    step, half = 0.5 * MM, 10 * MM
    starts = sm.random_starts(np.random.default_rng(3), 5000, half, step)
    k = starts / step
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)
    assert np.all(np.abs(starts) <= half + 1e-12)
    assert starts.min() == pytest.approx(-half) and starts.max() == pytest.approx(half)
    assert len(np.unique(np.round(k).astype(int), axis=0)) > 0.9 * 41 * 41  # most of the 41 x 41 nodes


def test_map_readings_at_lattice_nodes_are_the_recorded_presses():
    """On its own nodes the probe returns the recorded wrench (plus only the added noise)."""
    xy = dm.grid_offsets(2 * MM, 0.5 * MM)
    wrench = np.random.default_rng(1).normal(size=(len(xy), 6))
    ds = dm.DirectionDataset.from_samples(wrench, np.column_stack([xy, np.zeros(len(xy))]))
    probe = map_probe.MapProbe(ds, 0.5 * MM, np.random.default_rng(0), IDEAL)
    for i in (0, 7, 40, len(xy) - 1):
        np.testing.assert_allclose(probe(xy[i])[0], wrench[i], atol=1e-12)


def test_direct_moves_and_point_seeds():
    assert search.min_moves(np.array([2.0, -1.0]) * MM, 0.5 * MM) == 6
    assert search.min_moves(np.array([0.2, 0.0]) * MM, 0.5 * MM) == 1
    assert search.min_moves(np.array([2.0, 0.0]) * MM, 0.5 * MM, capture=0.5 * MM) == 3
    seeds = {collection.point_seed(0, i) for i in range(1000)}
    assert len(seeds) == 1000
    assert collection.point_seed(0, 5) == collection.point_seed(0, 5) != collection.point_seed(1, 5)


def test_config_rules_are_one_line_errors():
    with pytest.raises(ParameterError, match="fig8_offset_mm"):
        sm.Config.create(fig8_offset_mm=8.0, grid_half_range_mm=5.0)
    with pytest.raises(ParameterError, match="grid_spacing_mm"):
        sm.Config.create(grid_spacing_mm=0.3)
    with pytest.raises(ParameterError, match="fig8_offset_mm = 6.2 must be a whole number of search steps"):
        sm.Config.create(fig8_offset_mm=6.2)
    with pytest.raises(ParameterError, match="search_step_mm = 0.3 must divide grid_half_range_mm"):
        sm.Config.create(search_step_mm=0.3)
    with pytest.raises(ParameterError, match="map_half_range_mm = 8.0 must cover the starts"):
        sm.Config.create(map_half_range_mm=8.0)
    with pytest.raises(ParameterError, match="paper_grid_spacing_mm = 0.3 must divide grid_half_range_mm"):
        sm.Config.create(paper_grid_spacing_mm=0.3)
    assert sm.Config.create(paper_grid_spacing_mm=0.0).paper_grid_spacing_mm == 0.0  # 0: no paper-grid collection
    assert sm.Config.create().paper_grid_spacing_mm == 0.2  # the paper's grid, beside the coarser per-seed ones
    with pytest.raises(ParameterError, match="seeds"):
        sm.Config.create(seeds=0)
    quick = sm.Config.create(quick=True)
    assert quick.seeds == 1  # the quick budget's one seed
    assert sm.Config.create(quick=True, seeds=3).seeds == 3
    starts = sm.Config.create().fig8_starts
    assert np.all(np.sign(starts) == [[-1, 1], [1, 1], [-1, -1], [1, -1]])


def test_map_reading_residuals_compare_flat_plate_readings_only():
    from types import SimpleNamespace

    xy = dm.grid_offsets(4 * MM, 0.5 * MM)
    wrench = np.random.default_rng(2).normal(size=(len(xy), 6))
    ds = dm.DirectionDataset.from_samples(wrench, np.column_stack([xy, np.zeros(len(xy))]))
    node = {tuple(np.round(p / MM, 3)): w for p, w in zip(xy, wrench)}
    traj = [np.array([3.0, 3.0]) * MM, np.array([3.0, 2.5]) * MM, np.array([0.5, 0.0]) * MM]
    live = [node[(3.0, 3.0)] + 0.1, node[(3.0, 2.5)] - 0.1, node[(0.5, 0.0)] + 50.0]  # last: near the hole
    search = SimpleNamespace(trajectory=traj, wrenches=live, drops=[0.0, 0.0, 3.2 * MM])
    res = sm.map_reading_residuals([{"searches": [search]}], ds, 0.5 * MM, MeasurementErrors())
    assert res["readings"] == 2
    np.testing.assert_allclose(res["median"], 0.1, atol=1e-9)
    assert res["noise"].shape == (6,)


def test_heldout_accuracy_by_true_labels_scores_the_held_out_split_only():
    """Scored by the training labels it is Table 1's accuracy; flipping the true label of every
    held-out sample the model gets right gives 0, and changing training samples changes nothing."""
    from support.toy_contact import toy_dataset

    ds = toy_dataset(np.random.default_rng(0), half_range=4 * MM)
    model = dm.train_direction_mlp(ds, seed=0, settings=dm.MLPSettings(max_iter=100))
    acc = dm.evaluate(model, ds, split="test").accuracy
    assert measurement_sensitivity.heldout_true_accuracy(model, ds, ds.labels) == pytest.approx(acc)
    true = ds.labels.copy()
    pred = model.predict_features(ds.features[model.test_index])
    right = model.test_index[pred == ds.labels[model.test_index]]
    true[right] = (true[right] + 1) % dm.N_LABELS
    true[model.train_index] = (true[model.train_index] + 2) % dm.N_LABELS
    assert measurement_sensitivity.heldout_true_accuracy(model, ds, true) == 0.0
