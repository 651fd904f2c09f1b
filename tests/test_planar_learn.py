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
