"""Notebook 02's open choices (paper 000, IV-B): set from the constant controller's rollouts,
an exploration schedule that ends, neutral q0, and learning that still finds known answers."""

from dataclasses import replace

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.learn.fql import PAPER_ACTIONS, FuzzyQLearner, linear_epsilon, percentile_ranges
from peginhole.learn.fuzzy import RuleBase, TriangularSets
from peginhole.learn.fuzzy_reward import FuzzyReward, fig5_inputs

from test_fql import NEXT, Q_STAR, REWARD, STATES, paper_rule_base


# ---------------------------------------------------------------- the schedule and the tie rule
def test_linear_epsilon_starts_falls_and_ends_at_zero():
    eps = [linear_epsilon(e, 100, 0.2, 0.5) for e in range(100)]
    assert eps[0] == 0.2
    assert eps[25] == pytest.approx(0.1)
    assert np.all(np.diff(eps) <= 0)
    assert all(e == 0.0 for e in eps[50:])  # exploration has ended at half the training
    assert linear_epsilon(99, 100, 0.3, 1.0) == pytest.approx(0.003)
    for bad, match in ((lambda: linear_epsilon(100, 100, 0.2, 0.5), "episode"),
                       (lambda: linear_epsilon(0, 100, 1.2, 0.5), "start"),
                       (lambda: linear_epsilon(0, 100, 0.2, 0.0), "end_fraction")):
        with pytest.raises(ParameterError, match=match):
            bad()


def test_untrained_rules_act_greedily_with_the_default_action():
    learner = FuzzyQLearner(paper_rule_base(), PAPER_ACTIONS, rng=np.random.default_rng(0),
                            q_init=-0.4, default_action=1)
    assert learner.greedy([0.3, 0.7]) == 75.0  # all q tie: the baseline action
    learner.q[:, 2] = -0.1  # a strictly better action wins over the default
    assert learner.greedy([0.3, 0.7]) == 100.0
    with pytest.raises(ParameterError, match="default_action"):
        FuzzyQLearner(paper_rule_base(), PAPER_ACTIONS, rng=np.random.default_rng(0), default_action=3)


def test_toy_mdp_converges_with_the_notebook_defaults():
    # the two-state MDP of test_fql (optimal action a1 in both states, the public code's max
    # search would pick a2) under notebook 02's defaults: the paper's beta 0.3 and gamma 0.5,
    # neutral q0 (the mean reward of a uniformly random policy / (1 - gamma)), epsilon 0.2
    # falling to 0 at half the training, episodes of 20 steps from state 0
    from peginhole.experiments.fuzzy_q_insert import Config

    cfg = Config()
    q0 = REWARD.mean() / (1 - cfg.discount)
    episodes, length = 150, 20
    for seed in range(5):
        learner = FuzzyQLearner(paper_rule_base(), PAPER_ACTIONS, rng=np.random.default_rng(seed),
                                learning_rate=cfg.learning_rate, discount=cfg.discount, q_init=q0,
                                default_action=1)
        for e in range(episodes):
            learner.epsilon = linear_epsilon(e, episodes, cfg.epsilon_start, cfg.explore_fraction)
            s = 0
            for _ in range(length):
                a = PAPER_ACTIONS.index(learner.act(STATES[s]))
                learner.update(REWARD[s, a], STATES[NEXT[s, a]])
                s = NEXT[s, a]
        rules = [0, 24]  # the rules on the two crisp states
        assert np.argmax(learner.q[rules], axis=1).tolist() == [1, 1], seed
        np.testing.assert_allclose(learner.q[rules, 1], Q_STAR[:, 1], atol=0.02)  # the greedy values converge
        assert learner.greedy(STATES[0]) == 75.0 and learner.greedy(STATES[1]) == 75.0


# ---------------------------------------------------------------- calibration from rollouts
def test_percentile_ranges_put_the_outer_set_centres_on_the_stated_percentiles():
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.normal(0.0, 0.01, 4000), rng.exponential(2.0, 4000)])
    ranges = percentile_ranges(x, 5.0, 95.0, names=["v", "f"])
    for k, (lo, hi) in enumerate(ranges):
        inside = np.mean((x[:, k] >= lo) & (x[:, k] <= hi))
        assert inside == pytest.approx(0.90, abs=0.002)
        sets = TriangularSets.uniform(lo, hi, 5)
        assert sets.centres[0] == lo and sets.centres[-1] == hi
    with pytest.raises(ParameterError, match="f: its 5th and 95th percentiles are equal"):
        percentile_ranges(np.column_stack([x[:, 0], np.ones(4000)]), 5.0, 95.0, names=["v", "f"])
    with pytest.raises(ParameterError, match="percentiles"):
        percentile_ranges(x, 95.0, 5.0)


def synthetic_rollouts(rng, n=3, steps=30):
    """Recorded baseline rollouts without a simulator: states, step peaks, depths, success."""
    out = []
    for _ in range(n):
        depth = np.linspace(0.0012, 0.036, steps)
        out.append({"states": rng.normal(0.0, [[0.01, 1.0]] * 6, size=(steps, 6, 2)),
                    "step_peak": np.abs(rng.normal(0.0, [2.0, 2.0, 5.0, 0.05, 0.05, 0.01], size=(steps, 6))),
                    "step_delta": np.full(steps, 0.0012), "step_depth": depth, "steps": steps, "success": True})
    return out


def test_calibration_sets_ranges_scales_and_neutral_q0_from_the_rollouts():
    from peginhole.experiments import fuzzy_q_insert as fq

    cfg = fq.Config()
    rollouts = synthetic_rollouts(np.random.default_rng(0))
    s = fq.calibrate(cfg.settings(), rollouts, cfg.input_percentiles, cfg.load_percentile)
    states = np.concatenate([r["states"] for r in rollouts])
    peaks = np.concatenate([r["step_peak"] for r in rollouts])
    lo, hi = cfg.input_percentiles
    for i in range(6):
        for k in range(2):
            a, b = s.input_ranges[i][k]
            assert (a, b) == pytest.approx(tuple(np.percentile(states[:, i, k], [lo, hi])))
            inside = np.mean((states[:, i, k] >= a) & (states[:, i, k] <= b))
            assert inside >= (hi - lo) / 100 - 0.02
    assert s.force_max == pytest.approx(np.percentile(peaks[:, :3], cfg.load_percentile))
    assert s.moment_max == pytest.approx(np.percentile(peaks[:, 3:], cfg.load_percentile))
    # q0 = mean reward per step under the calibrated reward / (1 - gamma), computed independently
    reward = FuzzyReward(goal_depth=0.036, k_max=50, force_max=s.force_max, moment_max=s.moment_max)
    r = []
    for ro in rollouts:
        f, m = fig5_inputs(ro["step_peak"])
        for t in range(ro["steps"]):
            last = t == ro["steps"] - 1
            r.append(reward.reward(ro["step_depth"][t], ro["step_delta"][t], f[t], m[t], k=t + 1, success=last))
    np.testing.assert_allclose(s.q_neutral, np.mean(r, axis=0) / (1 - cfg.discount))
    # the learner starts there, and its untrained greedy policy is the constant controller
    learner = fq.build_learner(s, np.random.default_rng(0))
    np.testing.assert_allclose([learner[d].q.mean() for d in fq.AXES], s.q_neutral)
    np.testing.assert_allclose(learner.greedy(states[0]), s.constant_si())
    zero = fq.build_learner(replace(s, q_init="zero"), np.random.default_rng(0))
    assert all(np.all(zero[d].q == 0.0) for d in fq.AXES)


def test_uncalibrated_settings_cannot_build_a_learner():
    from peginhole.experiments import fuzzy_q_insert as fq

    with pytest.raises(ParameterError, match="calibrate"):
        fq.build_learner(fq.Config().settings(), np.random.default_rng(0))


# ---------------------------------------------------------------- the simulator: a quick run learns
def test_quick_run_greedy_policy_improves_on_the_first_training_episodes():
    """The quick budget with a 12 mm goal and 20 steps (6 episodes, 2 seeds): on average over the
    seeds the greedy policy after training needs fewer steps than the first training episodes did,
    and its first greedy evaluation (before any training) is the constant controller."""
    from peginhole.experiments import fuzzy_q_insert as fq

    cfg = fq.Config.create(quick=True, goal_depth_mm=12.0, k_max=20)
    s0 = cfg.settings()
    base = fq.baseline_rollouts(s0, cfg.calibration_runs, cfg.train_tilt_deg, seed=0)
    s = fq.calibrate(s0, base, cfg.input_percentiles, cfg.load_percentile)
    first, final = [], []
    for seed in range(2):
        r = fq.train_and_evaluate_seed(seed, s, cfg.episodes, cfg.train_tilt_deg, [])
        assert r["eval_episode"].tolist() == list(range(0, cfg.episodes, cfg.eval_every)) + [cfg.episodes]
        assert r["eval_steps"][0] == r["constant"][cfg.train_tilt_deg]["steps"]
        assert r["train_epsilon"][0] == cfg.epsilon_start and r["train_epsilon"][-1] == 0.0
        first.append(r["train_steps"][:2].mean())
        final.append(r["eval_steps"][-1])
    assert np.mean(final) < np.mean(first), (first, final)
    again = fq.train_and_evaluate_seed(1, s, cfg.episodes, cfg.train_tilt_deg, [])  # same seed: bit-identical
    np.testing.assert_array_equal(again["train_reward"], r["train_reward"])
    for d in fq.AXES:
        np.testing.assert_array_equal(again["q"][d], r["q"][d])
