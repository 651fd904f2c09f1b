"""Fuzzy Q-learning (paper 000, eqs. 2-7): known answers, exploration semantics, determinism."""

import numpy as np
import pytest

from peginhole.axes import AXES
from peginhole.config import ParameterError
from peginhole.learn.fql import PAPER_ACTIONS, DirectionalFQL, FuzzyQLearner, state_inputs
from peginhole.learn.fuzzy import RuleBase, TriangularSets

GAMMA = 0.5  # the paper's discount


def paper_rule_base():
    """Two inputs, five sets each: the paper's 25-rule layout."""
    return RuleBase([TriangularSets.uniform(0.0, 1.0, 5, name="v"),
                     TriangularSets.uniform(0.0, 1.0, 5, name="m")])


# A deterministic two-state MDP with three actions. The state is crisp: state 0 sits on the
# centre (0, 0), state 1 on (1, 1), so each fires exactly one rule and FQL is tabular
# Q-learning there. With gamma = 0.5 the optimal action is the middle one in both states,
# and the last action is second best and better than the first -- exactly the case the
# public code's "running max never updated" search gets wrong (it returns the last action
# that beats the first one).
#   state 0: a0 -> r 0,   stay     a1 -> r 0, go to 1     a2 -> r 0.2, stay
#   state 1: a0 -> r 0,   go to 0  a1 -> r 1, stay        a2 -> r 0.6, stay
STATES = np.array([[0.0, 0.0], [1.0, 1.0]])
REWARD = np.array([[0.0, 0.0, 0.2], [0.0, 1.0, 0.6]])
NEXT = np.array([[0, 1, 0], [0, 1, 1]])
# Bellman optimality by hand: V1 = 1 / (1 - 0.5) = 2; Q(0, a1) = 0.5 * 2 = 1 = V0
Q_STAR = np.array([[0.5 * 1.0, 0.5 * 2.0, 0.2 + 0.5 * 1.0],
                   [0.5 * 1.0, 1.0 + 0.5 * 2.0, 0.6 + 0.5 * 2.0]])


def buggy_argmax(row):
    """The public code's greedy search: the running max is never updated."""
    best, best_q = 0, row[0]
    for j in range(1, len(row)):
        if row[j] > best_q:
            best = j  # best_q stays row[0]
    return best


def run_toy_mdp(seed, steps=3000, epsilon=0.3):
    rule_base = paper_rule_base()
    learner = FuzzyQLearner(rule_base, PAPER_ACTIONS, rng=np.random.default_rng(seed),
                            epsilon=epsilon)
    s = 0
    for _ in range(steps):
        u = learner.act(STATES[s])
        a = PAPER_ACTIONS.index(u)  # one rule fires, so U_t is that rule's action
        learner.update(REWARD[s, a], STATES[NEXT[s, a]])
        s = NEXT[s, a]
    rules = [rule_base.rule_index(0, 0), rule_base.rule_index(4, 4)]
    return learner, rules


def test_toy_mdp_converges_to_the_optimal_q_values_and_action():
    assert [int(np.argmax(r)) for r in Q_STAR] == [1, 1]
    # the fixture really discriminates: the buggy search picks the wrong action in both states
    assert [buggy_argmax(r) for r in Q_STAR] == [2, 2]
    learner, rules = run_toy_mdp(seed=0)
    np.testing.assert_allclose(learner.q[rules], Q_STAR, atol=1e-3)  # action gaps are >= 0.3
    assert learner.greedy(STATES[0]) == 75.0 and learner.greedy(STATES[1]) == 75.0
    # eq. 5 uses the true maximum
    assert learner.value(STATES[0]) == pytest.approx(1.0, abs=1e-3)
    assert learner.value(STATES[1]) == pytest.approx(2.0, abs=1e-3)
    # rules that never fired are untouched
    others = np.setdiff1d(np.arange(learner.n_rules), rules)
    assert np.all(learner.q[others] == 0.0)


def test_continuous_state_learns_a_state_dependent_damping():
    # states between the set centres fire several rules that share the credit of one
    # global action; the reward asks for low damping at small v and high damping at large v
    learner = FuzzyQLearner(paper_rule_base(), PAPER_ACTIONS, rng=np.random.default_rng(4),
                            epsilon=0.2)
    data = np.random.default_rng(9)
    x = data.uniform(0.0, 1.0, size=2)
    for _ in range(2000):  # robust: 1500 suffice for seeds 0-5
        u = learner.act(x)
        target = 50.0 + 50.0 * x[0]  # [same unit as the actions]
        x_next = data.uniform(0.0, 1.0, size=2)
        learner.update(-abs(u - target) / 50.0, x_next)
        x = x_next
    for v in (0.0, 0.5, 1.0):
        for m in (0.0, 1.0):
            assert learner.greedy([v, m]) == pytest.approx(50.0 + 50.0 * v), (v, m)


def test_greedy_choice_and_eq5_use_the_true_maximum():
    s = TriangularSets([0.0, 1.0], name="x")
    learner = FuzzyQLearner(RuleBase([s]), PAPER_ACTIONS, rng=np.random.default_rng(0),
                            epsilon=0.0, q_init=np.array([[1.0, 3.0, 2.0], [0.0, 0.0, 0.0]]))
    assert buggy_argmax([1.0, 3.0, 2.0]) == 2
    assert learner.greedy([0.0]) == 75.0
    assert learner.act([0.0]) == 75.0
    assert learner.value([0.0]) == 3.0


def test_one_step_matches_eqs_3_to_7_by_hand():
    s = TriangularSets([0.0, 1.0], name="x")
    q0 = np.array([[0.2, 0.5, 0.1],
                   [0.4, -0.3, 0.9]])
    learner = FuzzyQLearner(RuleBase([s]), PAPER_ACTIONS, rng=np.random.default_rng(0),
                            learning_rate=0.3, discount=0.5, epsilon=0.0, q_init=q0)
    phi = np.array([0.75, 0.25])  # x = 0.25
    u = learner.act([0.25])
    assert u == pytest.approx(0.75 * 75.0 + 0.25 * 100.0)  # eq. 3: greedy a'_0 = 75, a'_1 = 100
    q_taken = 0.75 * 0.5 + 0.25 * 0.9  # eq. 4
    phi_next = np.array([0.4, 0.6])  # x' = 0.6
    q_star_next = 0.4 * 0.5 + 0.6 * 0.9  # eq. 5
    r = -0.4
    td = r + 0.5 * q_star_next - q_taken  # eq. 7
    assert learner.update(r, [0.6]) == pytest.approx(td)
    expected = q0.copy()
    expected[0, 1] += 0.3 * td * phi[0]  # eq. 6, phi-weighted
    expected[1, 2] += 0.3 * td * phi[1]
    np.testing.assert_allclose(learner.q, expected)
    assert phi_next.sum() == 1.0


def test_terminal_transition_does_not_bootstrap():
    s = TriangularSets([0.0, 1.0], name="x")
    learner = FuzzyQLearner(RuleBase([s]), PAPER_ACTIONS, rng=np.random.default_rng(0),
                            epsilon=0.0, q_init=np.array([[0.0, 0.0, 0.0], [5.0, 5.0, 5.0]]))
    learner.act([0.0])
    assert learner.update(0.7, [1.0], terminal=True) == pytest.approx(0.7)
    learner.act([0.0])
    assert learner.update(0.0, [1.0], terminal=False) == pytest.approx(0.5 * 5.0 - 0.3 * 0.7)


def test_epsilon_has_its_standard_meaning():
    # the paper's eq. 2 swaps epsilon and 1 - epsilon; here epsilon is the exploration rate
    s = TriangularSets([0.0, 1.0], name="x")
    eps = 0.1
    learner = FuzzyQLearner(RuleBase([s]), PAPER_ACTIONS, rng=np.random.default_rng(5),
                            epsilon=eps, q_init=np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]))
    n = 6000
    non_greedy = sum(learner.act([0.0]) != 75.0 for _ in range(n)) / n
    expected = eps * 2 / 3  # a random pick is the greedy action one time in three
    assert abs(non_greedy - expected) < 0.015  # binomial sd ~ 0.0032; the swap would give 0.6


def test_ties_are_broken_at_random_and_global_action_spans_the_action_set():
    learner = FuzzyQLearner(paper_rule_base(), PAPER_ACTIONS, rng=np.random.default_rng(2),
                            epsilon=0.0)
    counts = {a: 0 for a in PAPER_ACTIONS}
    for _ in range(600):
        counts[learner.act([0.0, 0.0])] += 1
    assert all(150 < c < 250 for c in counts.values()), counts
    x = np.random.default_rng(3).uniform(0.0, 1.0, size=(300, 2))
    u = np.array([learner.act(xi) for xi in x])
    assert u.min() >= 50.0 and u.max() <= 100.0
    assert np.unique(u).size > 100  # a continuous damping between the centres, not only 50/75/100


def test_same_seed_same_learning_and_another_seed_differs():
    def train(seed):
        rng = np.random.default_rng(seed)
        bank = DirectionalFQL.build({d: [(-1.0, 1.0), (-5.0, 5.0)] for d in AXES}, rng=rng,
                                    epsilon=0.2)
        data = np.random.default_rng(123)  # the same "environment" for every learner seed
        states = data.uniform(-1.0, 1.0, size=(6, 2)) * [1.0, 5.0]
        actions = []
        for t in range(200):
            actions.append(bank.act(states))
            states = data.uniform(-1.0, 1.0, size=(6, 2)) * [1.0, 5.0]
            bank.update(data.uniform(-1.0, 0.0, size=6), states, terminal=(t % 50 == 49))
        return np.array(actions), bank.q_tables()

    a1, q1 = train(7)
    a2, q2 = train(7)
    a3, q3 = train(8)
    np.testing.assert_array_equal(a1, a2)
    for d in AXES:
        np.testing.assert_array_equal(q1[d], q2[d])
    assert not np.array_equal(a1, a3)


def test_directional_container_composes_six_paper_learners():
    rng = np.random.default_rng(0)
    bank = DirectionalFQL.build({d: [(-0.01, 0.01), (-10.0, 10.0)] for d in AXES}, rng=rng)
    assert bank.names == AXES and len(bank) == 6
    assert all(bank[d].q.shape == (25, 3) for d in AXES)
    assert bank["rx"].learning_rate == 0.3 and bank["rx"].discount == 0.5
    bank.epsilon = 0.0
    assert bank.epsilon == 0.0
    states = state_inputs(np.zeros(6), np.zeros(6))
    assert states.shape == (6, 2)
    u = bank.act(states)
    assert u.shape == (6,) and set(u) <= set(PAPER_ACTIONS)
    td = bank.update(-0.2, states)  # a shared scalar reward
    np.testing.assert_allclose(td, -0.2)
    by_name = bank.greedy({d: s for d, s in zip(AXES, states)})
    np.testing.assert_array_equal(by_name, bank.greedy(states))


def test_bad_inputs_raise_one_line_errors():
    rb = paper_rule_base()
    rng = np.random.default_rng(0)
    cases = [
        (lambda: FuzzyQLearner(rb, rng=rng, learning_rate=0.0), "learning_rate"),
        (lambda: FuzzyQLearner(rb, rng=rng, learning_rate=1.5), "learning_rate"),
        (lambda: FuzzyQLearner(rb, rng=rng, discount=1.0), "discount"),
        (lambda: FuzzyQLearner(rb, rng=rng, epsilon=-0.1), "epsilon"),
        (lambda: FuzzyQLearner(rb, rng=rng, epsilon=float("nan")), "epsilon"),
        (lambda: FuzzyQLearner(rb, (), rng=rng), "actions"),
        (lambda: FuzzyQLearner(rb, rng=None), "rng"),
        (lambda: FuzzyQLearner(rb, rng=rng, q_init=np.zeros((25, 2))), "q_init"),
        (lambda: FuzzyQLearner(rb, rng=rng).act([0.1, 0.2, 0.3]), "2 inputs"),
        (lambda: FuzzyQLearner(rb, rng=rng).act([0.1, np.nan]), "m must be finite"),
        (lambda: DirectionalFQL.build({"x": [(0.0, 1.0)]}, rng=rng).act([[0.1], [0.2]]), "one state per direction"),
        (lambda: DirectionalFQL.build({"x": [(1.0, 0.0)]}, rng=rng), "lo < hi"),
    ]
    for call, name in cases:
        with pytest.raises(ParameterError, match=name) as err:
            call()
        assert "\n" not in str(err.value)
    learner = FuzzyQLearner(rb, rng=rng)
    with pytest.raises(RuntimeError, match="preceding act"):
        learner.update(0.0, [0.0, 0.0])
    learner.act([0.0, 0.0])
    with pytest.raises(ParameterError, match="reward"):
        learner.update(float("inf"), [0.0, 0.0])
    bank = DirectionalFQL.build({"x": [(0.0, 1.0)], "y": [(0.0, 1.0)]}, rng=rng)
    bank.act([[0.1], [0.2]])
    with pytest.raises(ParameterError, match="rewards"):
        bank.update([0.0, 0.0, 0.0], [[0.1], [0.2]])


# ---------------------------------------------------------------- notebook 02's Fig. 10 measures
def test_fig10_and_fig12_measures_on_known_answers():
    """Fig. 10's steps reduction and reward increase (first window -> greedy phase, the curves'
    statistics are peginhole.stats.segment_summary and settling_episode, tested there), the first
    failing tilt of a controller and the tilt Fig. 12's loads are read at."""
    from peginhole.experiments import fuzzy_q_insert as fq

    np.testing.assert_allclose(fq.reduction([50.0, 40.0], [40.0, 40.0]), [0.2, 0.0])
    np.testing.assert_allclose(fq.increase([-10.0], [-8.0]), [0.2])  # (-8 - -10) / |-10|: the reward is negative
    ok, bad = {"success": True}, {"success": False}
    assert fq.failure_tilt({2.0: [ok, ok], 6.0: [ok, bad], 8.0: [bad, bad]}) == 6.0  # one failed run is a failure
    assert fq.failure_tilt({2.0: [ok]}) == float("inf")
    # the largest tilt above the training tilt with >= 80 % successful runs, wherever it lies
    assert fq.fig12_tilt({4.0: 1.0, 6.0: 1.0, 8.0: 0.5, 10.0: 0.9}, 4.0) == 10.0
    assert fq.fig12_tilt({2.0: 1.0, 4.0: 1.0, 6.0: 0.5}, 4.0) is None


def test_notebook02_learners_use_the_paper_action_set_for_rotations():
    from peginhole.experiments import fuzzy_q_insert as fq

    s = fq.Settings(input_ranges=(((-0.01, 0.01), (-1.0, 1.0)),) * 6, q_neutral=(-0.4,) * 6)
    sets = s.action_sets_paper()
    np.testing.assert_allclose(sets["rx"], [50.0, 75.0, 100.0])
    np.testing.assert_allclose(s.action_sets()["rx"], [0.5, 0.75, 1.0])  # x (0.1 m)^2 [N m s/rad]
    learner = fq.build_learner(s, np.random.default_rng(0))
    assert learner.names == AXES
    assert all(learner[d].n_rules == 25 for d in AXES)
    # the damping of each direction stays inside its action set's hull for any state
    u = learner.act(np.zeros((6, 2)))
    for i, d in enumerate(AXES):
        assert sets[d].min() * (0.01 if i >= 3 else 1) - 1e-9 <= u[i] <= sets[d].max() * (0.01 if i >= 3 else 1) + 1e-9
