"""The paper-002 task and learner on the planar arm (peginhole.sim.planar_task, peginhole.control.insertion_pg)."""

from __future__ import annotations

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control import insertion_pg as L
from peginhole.sim import planar_task

SHORT = planar_task.Settings(duration=0.3)


def test_stage_cost_adds_the_force_term_only_above_the_threshold():
    s = planar_task.Settings(c1=100.0, c2=0.1, gamma=3.0)
    pose = np.array([[0.01, -0.03 + 0.02, 0.3], [0.0, -0.03, 0.0]])
    below = np.array([[1.0, -1.0, 0.5], [0.0, 0.0, 0.0]])  # sum |k phi| = 2.5 < 3
    above = np.array([[2.0, -1.5, 0.5], [0.0, 0.0, 0.0]])  # 4 >= 3
    pos = 100.0 * (0.01**2 + 0.02**2)
    np.testing.assert_allclose(planar_task.stage_cost(pose, below, s), [pos, 0.0])
    np.testing.assert_allclose(planar_task.stage_cost(pose, above, s), [pos + 0.1 * 4.0, 0.0])


def test_same_seed_same_learning_curve():
    conds = [L.Condition(1.0), L.Condition(2.0, noise_sigma=0.01), L.Condition(1.0, control_period=0.1)]

    def run(seed):
        return L.train(conds, SHORT, 4, np.random.default_rng(seed))

    a, b = run(3), run(3)
    np.testing.assert_array_equal(a.curves, b.curves)
    np.testing.assert_array_equal(a.W, b.W)
    assert not np.array_equal(run(4).curves, a.curves)
    assert np.any(a.W != 0)  # the policy did move


def test_conditions_in_one_batch_do_not_interact():
    """A condition learns the same alone as beside others (separate arms, same stream order)."""
    rng = np.random.default_rng(0)
    grid = L.paper_grid()
    W = np.zeros((2, grid.n_nodes, 3))
    W[:, :, 1] = -2.0  # push down everywhere
    starts = np.array([[0.0, 0.06, 0.0], [0.03, 0.05, 0.0]])
    both = L.evaluate(W, [L.Condition(1.0), L.Condition(1.0)], SHORT, 2, rng, starts=starts,
                      record=True)
    one = L.evaluate(W[:1], [L.Condition(1.0)], SHORT, 2, np.random.default_rng(0),
                     starts=starts, record=True)
    np.testing.assert_allclose(both.poses[:2], one.poses, atol=1e-12)


def test_control_period_must_be_a_multiple_of_the_base_period():
    with pytest.raises(ParameterError, match="control_period"):
        L.Condition(control_period=0.025)


def test_learning_lowers_the_cost_at_original_stiffness():
    """A loose check that Algorithm 1 learns: over four independent 1x learners, the
    unperturbed cost of the last 10 of 40 trials is below that of the first 10."""
    settings = planar_task.Settings()
    r = L.train([L.Condition(1.0)] * 4, settings, 40, np.random.default_rng(0))
    first, last = r.curves[:, :10].mean(), r.curves[:, -10:].mean()
    assert last < 0.85 * first, (first, last)


def test_hand_policy_is_represented_exactly_by_the_grid():
    """w = (-50 x, -3, -0.5 theta) is linear in the pose, so the grid's interpolation returns it
    at any point inside the box; clipped to w_max it still does where |0.5 theta| <= 0.1 Nm."""
    grid = L.paper_grid()
    rng = np.random.default_rng(0)
    pts = rng.uniform(grid.lows, grid.highs, size=(200, 3))
    want = np.stack([-50.0 * pts[:, 0], np.full(200, -3.0), -0.5 * pts[:, 2]], axis=1)
    np.testing.assert_allclose(grid.interpolate(L.hand_policy(grid), pts), want, atol=1e-12)
    clipped = L.hand_policy(grid, w_max=(5.0, 5.0, 0.1))
    assert np.abs(clipped[:, 2]).max() == pytest.approx(0.1)
    inner = np.abs(pts[:, 2]) < np.radians(6.0)  # all eight neighbours within |theta| <= 12 deg
    np.testing.assert_allclose(grid.interpolate(clipped, pts[inner]), want[inner], atol=1e-12)


def test_learning_from_the_hand_policy_keeps_it():
    """Started at the clipped hand policy, the paper's learner and a 4-rollout learner keep
    inserting (every unperturbed trial succeeds) and move the weights little."""
    settings = planar_task.Settings(contact="penalty", duration=1.5)
    hand = L.hand_policy(w_max=settings.w_max)
    learners = [L.Learner.coupled(), L.Learner.scaled((1.0, 1.0, 0.04), 0.1, 0.012, rollouts=4, antithetic=True)]
    conds = [L.Condition(1.0, learner=lr) for lr in learners]
    r = L.train(conds, settings, 6, np.random.default_rng(1), W0=hand)
    assert r.success.all(), r.success
    assert np.abs(r.W - hand).max(axis=(0, 1))[:2].max() < 0.5  # [N]
    assert not np.array_equal(r.W[0], hand)  # it did learn


def test_a_condition_learns_the_same_alone_as_beside_others():
    """Each trial's start and perturbation draws are shared by the conditions of a batch and the
    encoders draw from their own stream, so a noise-free condition's learning does not depend
    on what else is in the batch."""
    alone = L.train([L.Condition(1.0)], SHORT, 3, np.random.default_rng(2))
    beside = L.train([L.Condition(4.0, noise_sigma=0.01), L.Condition(1.0)], SHORT, 3, np.random.default_rng(2))
    np.testing.assert_array_equal(alone.curves[0], beside.curves[1])
    np.testing.assert_array_equal(alone.W[0], beside.W[1])


def test_plan_lays_out_antithetic_pairs_and_shared_noise_rows():
    pair = L.Learner(rollouts=4, antithetic=True)
    p = L.plan([L.Condition(1.0), L.Condition(2.0, learner=pair)], SHORT, L.Learner())
    np.testing.assert_array_equal(p.nominal, [0, 2])
    np.testing.assert_array_equal(p.perturbed[1], [3, 4, 5, 6])
    np.testing.assert_array_equal(p.noise_row[[1, 3, 4, 5, 6]], [0, 0, 0, 1, 1])  # K=1 shares row 0 with pair 0
    np.testing.assert_array_equal(p.noise_sign[[3, 4, 5, 6]], [1, -1, 1, -1])
    assert np.all(p.sigma_z[p.nominal] == 0) and np.all(p.sigma_z[p.perturbed[1]] > 0)


def test_more_rollouts_cost_more_arms_per_trial():
    assert L.Learner().rollouts_per_trial == 2
    assert L.Learner(rollouts=4, antithetic=True).rollouts_per_trial == 5
    r = L.train([L.Condition(1.0, learner=L.Learner(rollouts=2, antithetic=True))], SHORT, 2,
                np.random.default_rng(0))
    assert r.curves.shape == (1, 2) and np.any(r.W != 0)


def test_seed_records_keep_a_column_for_a_condition_only_the_first_seeds_ran(tmp_path):
    """The open-choice studies run on the first seeds only: the success table has their column,
    empty for the later seeds, instead of failing on a seed that lacks it."""
    from peginhole.experiments import passive_compliance as pc

    class FakeRun:
        def data_path(self, name):
            return tmp_path / name

    def seed(names, ok):
        return {"names": names, "curves": {n: np.array([2.0, 1.0]) for n in names},
                "success": {n: np.array([ok, 1.0]) for n in names}}

    written = pc.write_seed_records(FakeRun(), [seed(["table2/1x", "sum/table4/1x"], 0.0), seed(["table2/1x"], 1.0)], [0, 5])
    assert [p.name for p in written] == ["learning_curves_seed0.csv", "learning_curves_seed5.csv", "test_success.csv"]
    lines = (tmp_path / "test_success.csv").read_text().splitlines()
    assert lines[0] == "seed,table2/1x,sum/table4/1x"
    assert lines[1:] == ["0,0.5,0.5", "5,1,nan"]
