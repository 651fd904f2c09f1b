"""GVFs by off-policy TD(lambda) (paper 001, eqs. 5, 7, 8, 20): known answers on small chains,
importance weighting, time scales, the horde, determinism and input validation."""

import numpy as np
import pytest

from peginhole.axes import AXES
from peginhole.config import ParameterError
from peginhole.learn.gvf import (BEHAVIOUR_POLICY, GVF, TARGET_POLICY_1,
                                 TARGET_POLICY_2, Horde, gamma_for_time_scale, scaled_cumulant,
                                 time_scale, to_signal_scale, true_returns)
from peginhole.learn.tiles import TileCoder

# --------------------------------------------------------------------------------------
# The random walk of Sutton & Barto (Example 6.2): five states 0..4, start in the middle;
# action 1 moves right, action 0 left; leaving on the right ends the episode with
# cumulant 1, leaving on the left with cumulant 0. Tabular features: one index per state.
N_STATES = 5
START = 2


def chain_values(p_right, gamma, right_value=1.0, left_value=0.0):
    """Exact v_pi by solving the Bellman equation v = r + gamma P v over the five states."""
    P = np.zeros((N_STATES, N_STATES))
    r = np.zeros(N_STATES)
    for s in range(N_STATES):
        if s > 0:
            P[s, s - 1] = 1.0 - p_right
        else:
            r[s] += (1.0 - p_right) * left_value
        if s < N_STATES - 1:
            P[s, s + 1] = p_right
        else:
            r[s] += p_right * right_value
    return np.linalg.solve(np.eye(N_STATES) - gamma * P, r)


def walk(rng, p_right, episodes):
    """Transitions (s, a, mu(a|s), s_next, terminal) of `episodes` episodes."""
    out = []
    for _ in range(episodes):
        s = START
        while True:
            a = int(rng.random() < p_right)
            s_next = s + (1 if a else -1)
            terminal = not 0 <= s_next < N_STATES
            out.append((s, a, p_right if a else 1.0 - p_right, s_next, terminal))
            if terminal:
                break
            s = s_next
    return out


def right_exit(obs, action, obs_next):
    return 1.0 if obs_next >= N_STATES else 0.0


def learn_chain(gvf, transitions):
    """Feed the transitions; return the final weights and their average over the second half."""
    total, count = np.zeros(gvf.n_features), 0
    for i, (s, a, mu, s_next, terminal) in enumerate(transitions):
        gvf.update(np.array([s]), None if terminal else np.array([s_next]), obs=s, action=a,
                   obs_next=s_next, behaviour_prob=mu, terminal=terminal)
        if terminal:
            gvf.start_episode()
        if i >= len(transitions) // 2:
            total += gvf.w
            count += 1
    return gvf.w.copy(), total / count


def test_chain_fixture_has_the_textbook_values():
    assert np.allclose(chain_values(0.5, 1.0), np.arange(1, 6) / 6)


@pytest.mark.parametrize("lam", [0.0, 0.5, 0.9])
def test_on_policy_td_lambda_converges_to_the_bellman_solution(lam):
    truth = chain_values(0.5, 1.0)
    gvf = GVF(N_STATES, gamma=1.0, cumulant=right_exit, alpha=0.02, lam=lam)
    last, averaged = learn_chain(gvf, walk(np.random.default_rng(0), 0.5, 2000))
    assert np.abs(averaged - truth).max() < 0.04
    assert np.abs(last - truth).max() < 0.05
    assert np.all(np.diff(last) > 0)  # ordered like the true values


@pytest.mark.parametrize("method, lam", [("td", 0.0), ("td", 0.7), ("gtd", 0.0), ("gtd", 0.7)])
def test_off_policy_learner_converges_to_the_target_values_not_the_behaviours(method, lam):
    gamma, p_mu, p_pi = 0.9, 0.5, 0.8
    v_pi, v_mu = chain_values(p_pi, gamma), chain_values(p_mu, gamma)
    assert np.abs(v_pi - v_mu).min() > 0.2  # the two policies' answers are far apart
    data = walk(np.random.default_rng(1), p_mu, 3000)
    gvf = GVF(N_STATES, gamma=gamma, cumulant=right_exit, target=(1 - p_pi, p_pi),
              alpha=0.02, lam=lam, method=method, beta=0.01 if method == "gtd" else None)
    _, averaged = learn_chain(gvf, data)
    assert np.abs(averaged - v_pi).max() < 0.04
    # without the importance ratio the same data teaches the behaviour policy's values
    plain = GVF(N_STATES, gamma=gamma, cumulant=right_exit, alpha=0.02, lam=lam)
    _, plain_avg = learn_chain(plain, data)
    assert np.abs(plain_avg - v_mu).max() < 0.04
    assert np.abs(plain_avg - v_pi).min() > 0.15


def test_eqs_7_and_8_by_hand():
    """Three steps with dense features, every term of eqs. 7-8 written out."""
    alpha, lam = 0.5, 0.8
    x0, x1, x2 = np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.array([1.0, 1.0])
    gvf = GVF(2, gamma=0.0, alpha=alpha, lam=lam)
    gvf.w[:] = [0.2, -0.4]
    w = np.array([0.2, -0.4])
    # step 0: fresh episode, so gamma_0 = 0 and z_0 = rho_0 x0
    rho, c, g1 = 2.0, 1.0, 0.9
    d = c + g1 * w @ x1 - w @ x0
    z = rho * x0
    w = w + alpha * d * z
    assert gvf.learn(x0, c, g1, x1, rho) == pytest.approx(d)
    assert np.allclose(gvf.w, w) and np.allclose(gvf.z, z)
    # step 1: the trace decays with gamma_1 = 0.9 (the continuation of the current state),
    # the TD error bootstraps with gamma_2 = 0.5
    rho, c, g2 = 0.5, -0.3, 0.5
    d = c + g2 * w @ x2 - w @ x1
    z = rho * (g1 * lam * z + x1)
    w = w + alpha * d * z
    assert gvf.learn(x1, c, g2, x2, rho) == pytest.approx(d)
    assert np.allclose(gvf.w, w) and np.allclose(gvf.z, z)
    # step 2: an event (gamma_3 = 0) -- no bootstrapping, and the next trace starts afresh
    rho, c = 1.0, 0.7
    d = c - w @ x2
    z = rho * (g2 * lam * z + x2)
    w = w + alpha * d * z
    assert gvf.learn(x2, c, 0.0, None, rho) == pytest.approx(d)
    assert np.allclose(gvf.w, w)
    gvf.learn(x0, 0.0, 0.5, x1, 1.0)
    assert np.allclose(gvf.z, x0)  # gamma_3 = 0 cleared the old trace


def test_start_episode_cuts_the_trace_of_a_truncated_episode():
    gvf = GVF(3, gamma=0.9, alpha=0.1, lam=0.9)
    gvf.learn(np.array([0]), 1.0, 0.9, np.array([1]))
    gvf.learn(np.array([1]), 1.0, 0.9, np.array([2]))
    assert gvf.z[0] > 0  # the trace still remembers state 0
    gvf.start_episode()  # a reset that is not an event (e.g. a time limit)
    w = gvf.w.copy()
    delta = gvf.learn(np.array([2]), 1.0, 0.9, np.array([0]), rho=0.5)
    assert np.array_equal(gvf.z, [0.0, 0.0, 0.5])
    assert np.allclose(gvf.w - w, [0.0, 0.0, 0.1 * delta * 0.5])


def test_index_and_dense_features_learn_identically():
    coder = TileCoder([0.0], [1.0], [4], n_tilings=4, memory_size=8)  # hashed: collisions
    assert coder.hashed == (True,)
    xs = np.random.default_rng(2).uniform(0, 1, (200, 1))
    a = GVF(coder.n_features, gamma=0.8, alpha=0.05, lam=0.6, method="gtd", beta=0.02)
    b = GVF(coder.n_features, gamma=0.8, alpha=0.05, lam=0.6, method="gtd", beta=0.02)
    for t in range(len(xs) - 1):
        c = float(np.sin(6 * xs[t + 1, 0]))
        a.learn(coder.indices(xs[t]), c, 0.8, coder.indices(xs[t + 1]), 1.3)
        b.learn(coder.dense(xs[t]), c, 0.8, coder.dense(xs[t + 1]), 1.3)
    assert np.allclose(a.w, b.w) and np.allclose(a.h, b.h)
    assert a.predict(coder.indices(xs[:5])) == pytest.approx(b.predict(coder.dense(xs[:5])))


@pytest.mark.parametrize("lam", [0.0, 0.9])
def test_constant_cumulant_converges_to_c_over_one_minus_gamma(lam):
    gamma = gamma_for_time_scale(25)  # the paper's example: gamma = 0.96
    coder = TileCoder([0.0], [1.0], [5], n_tilings=8)
    xs = coder.indices(np.random.default_rng(3).uniform(0, 1, (10000, 1)))
    probe = coder.indices(np.linspace(0, 1, 11)[:, None])
    unit = GVF(coder.n_features, gamma=gamma, cumulant=1.0, alpha=0.1 / coder.n_active, lam=lam)
    force = 0.7  # a constant signal, cumulant scaled as in eq. 20
    scaled = GVF(coder.n_features, gamma=gamma, cumulant=scaled_cumulant(force, gamma),
                 alpha=0.1 / coder.n_active, lam=lam)
    for t in range(len(xs) - 1):
        unit.update(xs[t], xs[t + 1])
        scaled.update(xs[t], xs[t + 1])
    assert unit.predict(probe) == pytest.approx(np.full(11, 1.0 / (1.0 - gamma)), rel=0.03)
    assert to_signal_scale(unit.predict(probe), gamma) == pytest.approx(np.ones(11), rel=0.03)
    assert scaled.predict(probe) == pytest.approx(np.full(11, force), rel=0.03)


def test_event_continuation_predicts_the_signal_at_the_event():
    """Eq. 20: C_t = (1 - gamma_t) F_t with gamma = 0 when the pegs hit the holes."""
    f_left, f_right, f_between = -0.5, 0.8, 0.3  # the signal away from the event must not count

    def hit(obs, action, obs_next):
        return 0.0 if not 0 <= obs_next < N_STATES else 1.0

    def signal(obs_next):
        return f_right if obs_next >= N_STATES else f_left if obs_next < 0 else f_between

    gvf = GVF(N_STATES, gamma=hit, alpha=0.02, lam=0.5,
              cumulant=lambda o, a, o2: scaled_cumulant(signal(o2), hit(o, a, o2)))
    for s, a, mu, s_next, terminal in walk(np.random.default_rng(4), 0.5, 2000):
        # no start_episode() and no terminal flag: gamma = 0 at the event does both jobs
        gvf.update(np.array([s]), np.array([min(max(s_next, 0), N_STATES - 1)]), obs=s,
                   action=a, obs_next=s_next)
    truth = chain_values(0.5, 1.0, right_value=f_right, left_value=f_left)
    assert np.abs(gvf.w - truth).max() < 0.05


def test_time_scale_helpers_follow_section_2b():
    assert time_scale(0.96) == pytest.approx(25.0)
    assert gamma_for_time_scale(25) == pytest.approx(0.96)
    assert gamma_for_time_scale(1) == 0.0
    ts = np.array([1.0, 2.0, 10.0, 200.0])
    assert np.allclose(time_scale(gamma_for_time_scale(ts)), ts)
    # the measured time scale: the return of a constant unit cumulant, from data
    g = true_returns(np.ones(3000), 0.96)
    assert g[0] == pytest.approx(25.0, rel=1e-6)
    with pytest.raises(ParameterError, match="no finite time scale"):
        time_scale(1.0)
    with pytest.raises(ParameterError, match=r"time scale T = 0\.5"):
        gamma_for_time_scale(0.5)


def test_scaled_cumulant_follows_eq_20():
    # away from the event (gamma = 1) the signal does not count; at the event it all does
    assert np.array_equal(scaled_cumulant(0.8, np.array([1.0, 1.0, 0.0])), [0.0, 0.0, 0.8])
    assert scaled_cumulant(np.array([2.0, -1.0]), 0.75) == pytest.approx([0.5, -0.25])
    assert isinstance(scaled_cumulant(2.0, 0.5), float)


def test_true_returns_by_hand():
    g = true_returns([1.0, 0.0, 2.0], [0.5, 0.5, 0.0])
    assert np.allclose(g, [1.0 + 0.5 * 1.0, 0.5 * 2.0, 2.0])
    assert np.allclose(true_returns([1.0, 1.0], 1.0, final_value=3.0), [5.0, 4.0])


# --------------------------------------------------------------------------------------
def test_off_policy_td_diverges_on_the_w_2w_example_and_gtd_does_not():
    """The two-state example opening Sutton & Barto section 11.2: features 1 -> 2, cumulant
    0, only this transition updated. Eq. 8 multiplies w by 1 + alpha (2 gamma - 1) per
    step; GTD(lambda) goes to 0."""
    x, x_next, gamma = np.array([1.0]), np.array([2.0]), 0.9
    td = GVF(1, gamma=gamma, alpha=0.1, lam=0.0)
    gtd = GVF(1, gamma=gamma, alpha=0.1, lam=0.0, method="gtd", beta=0.1)
    td.w[:] = gtd.w[:] = 1.0
    for _ in range(300):
        td.learn(x, 0.0, gamma, x_next)
    assert td.w[0] == pytest.approx((1 + 0.1 * (2 * gamma - 1)) ** 300)
    assert td.w[0] > 1e9
    # GTD's (w, h) is a damped oscillation here: its largest eigenvalue has modulus ~0.99
    for _ in range(2000):
        gtd.learn(x, 0.0, gamma, x_next)
    assert abs(gtd.w[0]) < 1e-4


# --------------------------------------------------------------------------------------
def paper_policy_stream(seed, steps, coder):
    """Transitions of a toy continuous process driven by the paper's behaviour policy (19):
    the six directions move a 2-D state; the cumulant depends on the action and the state."""
    rng = np.random.default_rng(seed)
    moves = np.array([[1, 0], [0, 1], [-1, 0], [0, -1], [1, 1], [-1, -1]]) * 0.05
    s = np.array([0.5, 0.5])
    out = []
    for _ in range(steps):
        a = int(rng.choice(6, p=BEHAVIOUR_POLICY))
        s_next = np.clip(s + moves[a] + rng.normal(0, 0.01, 2), 0.0, 1.0)
        out.append((coder.indices(s), s, a, BEHAVIOUR_POLICY[a], coder.indices(s_next), s_next))
        s = s_next
    return out


def make_horde(n_features):
    return Horde([
        GVF(n_features, name="Fx_pi1", gamma=0.9, target=TARGET_POLICY_1, alpha=0.01, lam=0.8,
            cumulant=lambda o, a, o2: float(o2[0] - 0.5)),
        GVF(n_features, name="hit_mu", gamma=lambda o, a, o2: 0.0 if o2[1] > 0.9 else 0.95,
            alpha=0.01, lam=0.5, cumulant=lambda o, a, o2: 1.0 if o2[1] > 0.9 else 0.0),
        GVF(n_features, name="Fy_pi2_gtd", gamma=0.5, target=TARGET_POLICY_2, alpha=0.01,
            lam=0.3, method="gtd", beta=0.005, cumulant=lambda o, a, o2: float(a == 1)),
    ])


def test_horde_updates_every_gvf_as_if_alone():
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], [6, 6], n_tilings=8)
    stream = paper_policy_stream(5, 1500, coder)
    horde, alone = make_horde(coder.n_features), make_horde(coder.n_features)
    deltas = []
    for x, s, a, mu, x_next, s_next in stream:
        deltas.append(horde.update(x, x_next, obs=s, action=a, obs_next=s_next, behaviour_prob=mu))
    for i, gvf in enumerate(alone):
        for j, (x, s, a, mu, x_next, s_next) in enumerate(stream):
            assert gvf.update(x, x_next, obs=s, action=a, obs_next=s_next,
                              behaviour_prob=mu) == deltas[j][i]
        assert np.array_equal(gvf.w, horde.gvfs[i].w)
    assert np.array_equal(horde.weights, np.stack([g.w for g in alone]))
    probe = coder.indices(np.array([[0.2, 0.3], [0.8, 0.6]]))
    preds = horde.predict(probe)
    assert preds.shape == (2, 3)
    for i, gvf in enumerate(alone):
        assert np.array_equal(preds[:, i], gvf.predict(probe))
    # the questions really differ: three different answers at the same state
    assert len(set(np.round(preds[0], 6))) == 3
    assert horde["hit_mu"] is horde.gvfs[1]
    assert set(horde.predict_dict(probe[0])) == set(horde.names)


def run_horde(seed):
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], [6, 6], n_tilings=8)
    horde = make_horde(coder.n_features)
    for x, s, a, mu, x_next, s_next in paper_policy_stream(seed, 800, coder):
        horde.update(x, x_next, obs=s, action=a, obs_next=s_next, behaviour_prob=mu)
    return horde.weights


def test_same_seed_gives_bit_identical_weights():
    first, again, other = run_horde(11), run_horde(11), run_horde(12)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)
    assert np.abs(first).sum() > 0  # something was learned


def test_paper_target_policies_are_learned_from_behaviour_data_with_tile_coding():
    """Eqs. 19, 22, 23 over a continuous 2-D state: the cumulant is 1 when the action moves
    along x (or y), so the answer is pi(x) / (1 - gamma) everywhere -- 0.6 under pi1 but 0.2
    under mu; 0.8 for y under pi2 (rho = 4 on y) but 0.2 under mu."""
    gamma, steps = 0.5, 10000
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], [2, 2], n_tilings=4)
    rng = np.random.default_rng(7)
    xs = coder.indices(rng.uniform(0, 1, (steps + 1, 2)))
    actions = rng.choice(6, size=steps, p=BEHAVIOUR_POLICY)
    moves_along = lambda d: (lambda o, a, o2: float(a == AXES.index(d)))
    alpha = 0.05 / coder.n_active
    horde = Horde([
        GVF(coder.n_features, name="x_pi1", gamma=gamma, target=TARGET_POLICY_1, alpha=alpha,
            lam=0.5, cumulant=moves_along("x")),
        GVF(coder.n_features, name="y_pi2", gamma=gamma, target=TARGET_POLICY_2, alpha=alpha,
            lam=0.5, cumulant=moves_along("y")),
        GVF(coder.n_features, name="x_mu", gamma=gamma, alpha=alpha, lam=0.5,
            cumulant=moves_along("x")),
    ])
    averaged = np.zeros((3, coder.n_features))
    for t in range(steps):
        a = int(actions[t])
        horde.update(xs[t], xs[t + 1], action=a, behaviour_prob=BEHAVIOUR_POLICY[a])
        if t >= steps // 2:
            averaged += horde.weights / (steps - steps // 2)
    truth = np.array([TARGET_POLICY_1[0], TARGET_POLICY_2[1], BEHAVIOUR_POLICY[0]]) / (1 - gamma)
    assert np.allclose(truth, [0.6, 0.8, 0.2])
    learned = coder.dense(rng.uniform(0, 1, (50, 2))) @ averaged.T
    assert np.abs(learned.mean(axis=0) - truth).max() < 0.08


def test_paper_policies():
    assert AXES == ("x", "y", "z", "rx", "ry", "rz")
    for p in (BEHAVIOUR_POLICY, TARGET_POLICY_1, TARGET_POLICY_2):
        assert sum(p) == pytest.approx(1.0) and min(p) > 0
    assert BEHAVIOUR_POLICY[AXES.index("z")] == 0.5  # "0.5 to move down along z"
    assert TARGET_POLICY_1[0] > BEHAVIOUR_POLICY[0]  # pi1 translates along x more often
    # pi2 is further from mu than pi1 (total variation), as Fig. 10(b) discusses
    tv = lambda p: 0.5 * np.abs(np.subtract(p, BEHAVIOUR_POLICY)).sum()
    assert tv(TARGET_POLICY_2) > tv(TARGET_POLICY_1)
    gvf = GVF(1, gamma=0.5, alpha=0.1, lam=0.0, target=TARGET_POLICY_1)
    assert gvf.rho(None, 0, BEHAVIOUR_POLICY[0]) == pytest.approx(3.0)
    assert gvf.rho(None, 2, BEHAVIOUR_POLICY[2]) == pytest.approx(0.6)


# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    (dict(gamma=1.5), r"gamma = 1\.5 is out of range"),
    (dict(gamma=-0.1), "gamma = -0.1 is out of range"),
    (dict(alpha=0.0), "alpha = 0.0 must be > 0"),
    (dict(lam=1.2), r"lam = 1\.2 is out of range"),
    (dict(method="q"), "method = 'q' is not allowed"),
    (dict(method="gtd"), "needs the step size beta"),
    (dict(beta=0.1), "beta is only used by method 'gtd'"),
    (dict(target=(0.5, 0.6)), "must sum to 1"),
    (dict(target=(1.5, -0.5)), "non-negative probabilities"),
    (dict(cumulant=float("nan")), "cumulant = nan must be finite"),
    (dict(n_features=0), "n_features = 0"),
])
def test_bad_construction_raises_one_line_errors(kwargs, match):
    args = dict(n_features=3, gamma=0.5, alpha=0.1, lam=0.5) | kwargs
    n = args.pop("n_features")
    with pytest.raises(ParameterError, match=match) as e:
        GVF(n, name="Fx", **args)
    assert "\n" not in str(e.value) and str(e.value).startswith("Fx")


@pytest.mark.parametrize("call, match", [
    (lambda g: g.learn(np.array([3]), 0.0, 0.5, np.array([0])), "feature index out of range"),
    (lambda g: g.learn(np.ones(4), 0.0, 0.5, np.ones(3)), "dense features must have length 3"),
    (lambda g: g.learn(np.array([0]), 0.0, 1.2, np.array([1])), "gamma_next = 1.2"),
    (lambda g: g.learn(np.array([0]), 0.0, 0.5, None), "x_next is needed"),
    (lambda g: g.learn(np.array([0]), 0.0, 0.5, np.array([1]), -1.0), "rho = -1.0"),
    (lambda g: g.learn(np.array(["a"]), 0.0, 0.5, np.array([1])), "integer indices or a float"),
    (lambda g: g.update(np.array([0]), np.array([1]), action=0), "needs behaviour_prob"),
    (lambda g: g.update(np.array([0]), np.array([1]), action=0, behaviour_prob=0.0),
     "behaviour_prob = 0.0 must be > 0"),
    (lambda g: g.update(np.array([0]), np.array([1]), action=2, behaviour_prob=0.5),
     r"action = 2 must be an integer in \[0, 1\]"),
])
def test_bad_learning_input_raises_one_line_errors(call, match):
    gvf = GVF(3, gamma=0.5, alpha=0.1, lam=0.5, target=(0.5, 0.5), name="Fz")
    with pytest.raises(ParameterError, match=match) as e:
        call(gvf)
    assert "\n" not in str(e.value)


def test_bad_horde_and_helper_inputs():
    a = GVF(3, gamma=0.5, alpha=0.1, lam=0.0, name="a")
    with pytest.raises(ParameterError, match="distinct"):
        Horde([a, GVF(3, gamma=0.5, alpha=0.1, lam=0.0, name="a")])
    with pytest.raises(ParameterError, match="share n_features"):
        Horde([a, GVF(4, gamma=0.5, alpha=0.1, lam=0.0, name="b")])
    with pytest.raises(ParameterError, match="non-empty"):
        Horde([])
    with pytest.raises(ParameterError, match="no GVF called 'b'"):
        Horde([a])["b"]
    with pytest.raises(ParameterError, match=r"must lie in \[0, 1\]"):
        scaled_cumulant(1.0, 1.5)
    with pytest.raises(ParameterError, match="constant gamma"):
        to_signal_scale(np.ones(2), np.array([0.5, 0.5]))
    with pytest.raises(ParameterError, match="cumulants must be a finite 1-D"):
        true_returns([[1.0]], 0.5)
