"""Notebook 02's open choices (paper 000, IV-B): set from the constant controller's rollouts,
an exploration schedule that ends, neutral q0, learning that still finds known answers, the
sensitivity arms' learning signals (the bonus credited to every step, the depth input, the
failure penalty) and the greedy evaluation over several noise seeds."""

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
    eps = [linear_epsilon(e, 0.2, 50) for e in range(100)]
    assert eps[0] == 0.2
    assert eps[25] == pytest.approx(0.1)
    assert np.all(np.diff(eps) <= 0)
    assert all(e == 0.0 for e in eps[50:])  # exploration has ended at episode 50, and stays ended
    assert linear_epsilon(99, 0.3, 100) == pytest.approx(0.003)
    assert linear_epsilon(10**6, 0.3, 100) == 0.0  # fixed in episodes: a longer run only adds greedy episodes
    for bad, match in ((lambda: linear_epsilon(-1, 0.2, 50), "episode"),
                       (lambda: linear_epsilon(0, 1.2, 50), "start"),
                       (lambda: linear_epsilon(0, 0.2, 0), "end_episode"),
                       (lambda: linear_epsilon(0, 0.2, 2.5), "end_episode")):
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
            learner.epsilon = linear_epsilon(e, cfg.epsilon_start, episodes // 2)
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


# ---------------------------------------------------------------- the variants' learning signals
def test_credit_adds_the_amount_to_each_transition_without_bootstrapping():
    """FuzzyQLearner.credit is eq. 6 with a TD error of ``amount`` on each given transition:
    q(S_i, a'_i) += beta * amount * phi_i, nothing else changes (the bonus-on-every-step arm)."""
    learner = FuzzyQLearner(paper_rule_base(), PAPER_ACTIONS, rng=np.random.default_rng(0),
                            learning_rate=0.3, q_init=0.0)
    n = learner.n_rules
    phi1, phi2 = np.zeros(n), np.zeros(n)
    phi1[[0, 1]] = 0.25, 0.75
    phi2[[1, 24]] = 0.5, 0.5
    chosen1, chosen2 = np.zeros(n, int), np.full(n, 2)
    learner.credit([(phi1, chosen1), (phi2, chosen2)], 2.0)
    expected = np.zeros((n, 3))
    expected[[0, 1], 0] = 0.3 * 2.0 * np.array([0.25, 0.75])
    expected[[1, 24], 2] = 0.3 * 2.0 * 0.5
    np.testing.assert_allclose(learner.q, expected)
    with pytest.raises(ParameterError, match="amount"):
        learner.credit([(phi1, chosen1)], float("nan"))


def test_update_keeps_its_transition_for_a_later_credit():
    learner = FuzzyQLearner(paper_rule_base(), PAPER_ACTIONS, rng=np.random.default_rng(1), q_init=0.0)
    learner.epsilon = 0.0
    learner.act(STATES[0])
    learner.update(-0.5, STATES[1])
    phi, chosen = learner.last_transition
    assert phi.sum() == pytest.approx(1.0) and chosen.shape == (learner.n_rules,)
    before = learner.q.copy()
    learner.credit([learner.last_transition], 1.0)
    np.testing.assert_allclose((learner.q - before)[np.arange(learner.n_rules), chosen], learner.learning_rate * phi)


def test_state_inputs_with_the_depth_add_a_shared_third_input():
    from peginhole.learn.fql import state_inputs

    twist, wrench = np.arange(6.0), np.arange(6.0) + 10
    s = state_inputs(twist, wrench, 0.4)
    assert s.shape == (6, 3)
    np.testing.assert_array_equal(s[:, :2], state_inputs(twist, wrench))
    assert np.all(s[:, 2] == 0.4)
    with pytest.raises(ParameterError, match="depth"):
        state_inputs(twist, wrench, float("inf"))


def test_failure_penalty_is_subtracted_on_an_unsafe_step_only():
    r = FuzzyReward(goal_depth=0.036, k_max=50, failure_penalty=1.0)
    plain = FuzzyReward(goal_depth=0.036, k_max=50)
    args = (0.01, 0.001, np.full(6, 0.5), np.full(6, 0.5))
    np.testing.assert_allclose(r.reward(*args, k=3, success=False, unsafe=True),
                               plain.reward(*args, k=3, success=False) - 1.0)
    np.testing.assert_array_equal(r.reward(*args, k=3, success=False), plain.reward(*args, k=3, success=False))
    for bad in (-0.1, float("nan"), True):
        with pytest.raises(ParameterError, match="failure_penalty"):
            FuzzyReward(failure_penalty=bad)
    with pytest.raises(ParameterError, match="unsafe"):
        r.reward(*args, k=3, success=False, unsafe=1)


@pytest.mark.parametrize("kw, match", [({"low_damping_scale": 0.9}, "low_damping_scale"),
                                       ({"sensitivity_episodes": 300}, "sensitivity_episodes"),
                                       ({"episodes": 50}, "episodes"),
                                       ({"sensitivity_seeds": 6}, "sensitivity_seeds")])
def test_config_refuses_budgets_that_leave_no_greedy_phase_or_no_lower_limit(kw, match):
    from peginhole.experiments import fuzzy_q_insert as fq

    with pytest.raises(ParameterError, match=match):
        fq.Config.create(**kw)


# ---------------------------------------------------------------- the simulator: a quick run learns
@pytest.fixture(scope="module")
def quick():
    """Notebook 02's quick budget (12 mm goal, 20 steps) calibrated on its baseline rollouts."""
    from peginhole.experiments import fuzzy_q_insert as fq

    cfg = fq.Config.create(quick=True)
    s0 = cfg.settings()
    base = fq.baseline_rollouts(s0, cfg.calibration_runs, cfg.train_tilt_deg, seed=0)
    return cfg, fq.calibrate(s0, base, cfg.input_percentiles, cfg.load_percentile)


def test_quick_training_improves_and_a_short_run_is_the_start_of_a_long_one(quick):
    """Two seeds of the quick budget (8 episodes, exploration ending at episode 4): the final greedy
    policy needs fewer steps than the first two training episodes on average; exploration follows
    the schedule and has ended in the greedy phase; the first 4 episodes of a run are a 4-episode
    run of the same seed, bit for bit (its q-tables are the long run's snapshot at 4); the same
    seed gives the same q-tables."""
    from peginhole.experiments import fuzzy_q_insert as fq

    cfg, s = quick
    E, t = cfg.explore_episodes, cfg.train_tilt_deg
    first, final = [], []
    for seed in range(2):
        r = fq.train_seed(seed, s, cfg.episodes, t, snapshots=(E,))
        assert r["train_epsilon"][0] == cfg.epsilon_start and np.all(r["train_epsilon"][E:] == 0.0)
        ev = fq.evaluate_seed(seed, s, {"learned": r["q"]}, t, 2)
        first.append(r["train_steps"][:2].mean())
        final.append(np.mean([e["steps"] for e in ev["learned"][t]]))
    assert np.mean(final) < np.mean(first), (first, final)
    short = fq.train_seed(1, s, E, t)
    np.testing.assert_array_equal(short["train_reward"], r["train_reward"][:E])
    again = fq.train_seed(1, s, cfg.episodes, t)
    for d in fq.AXES:
        np.testing.assert_array_equal(short["q"][d], r["q_at"][E][d])
        np.testing.assert_array_equal(again["q"][d], r["q"][d])


def test_greedy_evaluation_runs_every_policy_over_the_same_noise_seeds(quick):
    """evaluate_seed pairs the controllers: an untrained learner's greedy policy (every rule at the
    baseline) is the constant controller run for run over the same 3 noise seeds, the noise seeds
    differ from each other, and the tilt sweep runs only the sweep's policies over the first
    sweep_noise seeds (the first run keeps its traces)."""
    from peginhole.experiments import fuzzy_q_insert as fq

    cfg, s = quick
    t = cfg.train_tilt_deg
    untrained = fq.build_learner(s, np.random.default_rng(0)).q_tables()
    ev = fq.evaluate_seed(3, s, {"untrained": untrained, "constant": s.constant_si()}, t, 3,
                          tilt_sweep_deg=(8.0,), sweep_policies=("constant",), sweep_noise=1)
    assert set(ev["untrained"]) == {t} and set(ev["constant"]) == {t, 8.0}
    assert [len(ev["constant"][t]), len(ev["untrained"][t]), len(ev["constant"][8.0])] == [3, 3, 1]
    assert [e["reward"] for e in ev["untrained"][t]] == [e["reward"] for e in ev["constant"][t]]
    assert len({e["reward"] for e in ev["constant"][t]}) == 3
    assert "wrench" in ev["constant"][t][0] and "wrench" not in ev["constant"][t][1]


def test_an_unsafe_step_costs_the_learner_the_failure_penalty(quick):
    """With a 1 N force bound the first contact is unsafe and ends the episode. Two greedy learners
    that differ only in the failure penalty run the same episode; their q-tables differ by eq. 6
    with the penalty on that last step, -beta * gamma / (1 - gamma) * phi on its chosen actions,
    and the episode's reported (the paper's) reward is the same."""
    from peginhole.control.damping_insertion import rollout
    from peginhole.experiments import fuzzy_q_insert as fq

    cfg, s = quick
    out = []
    for penalty in (False, True):
        st = replace(s, force_limit=1.0, failure_penalty=penalty)
        env = fq.make_env(st)
        learner = fq.build_learner(st, np.random.default_rng(0))
        learner.epsilon = 0.0
        try:
            ep = rollout(env, learner.act, st.reward(), seed=0, tilt_deg=cfg.train_tilt_deg, learner=learner)
        finally:
            env.close()
        out.append((ep, learner, st))
    (ea, la, _), (eb, lb, sb) = out
    assert ea.unsafe and eb.unsafe and not eb.success and ea.steps_run == eb.steps_run < cfg.k_max
    assert ea.reward == eb.reward
    pen = sb.penalty()
    assert pen == pytest.approx(sb.discount / (1 - sb.discount))
    for d in fq.AXES:
        phi, chosen = lb[d].last_transition
        expected = np.zeros_like(lb[d].q)
        expected[np.arange(phi.size), chosen] = -sb.learning_rate * pen * phi
        np.testing.assert_allclose(lb[d].q - la[d].q, expected, atol=1e-12)
