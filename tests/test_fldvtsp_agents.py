"""Paper 001's action spaces and learners (eqs. 12, 13, 16; Tables II-III): gymnasium's env checker on
every wrapper, a few hundred SB3 learning steps on each, eq. 16's clip and eq. 13's masks on known
inputs, eq. 12 on a known force error, same-seed determinism, and one-line errors at the boundary."""

import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

from peginhole.axes import AXES
from peginhole.config import ParameterError
from peginhole.envs.dual_peg import DualPegTask, make_dual_peg_env
from peginhole.envs.fldvtsp import (DIRECTION_MASKS, CartesianBoxWrapper, CartesianDiscreteWrapper,
                                    ImpedanceDirectionWrapper, ImpedanceResidualWrapper, PredictionGains,
                                    residual_command)
from peginhole.experiments import gvf_fldvtsp as ex
from peginhole.learn.fls_gains import GAIN_MAX, FuzzyGainMap
from peginhole.learn.sb3_agents import DDPG_HYPER, DQN_HYPER, Hyper, build_ddpg, build_dqn, train_episodes
from peginhole.seeding import seed_everything

KP = 0.25 * np.asarray(GAIN_MAX)
DT = 0.002  # [s] part 2's physics step


def _task(max_steps=40, **kw):
    return DualPegTask(make_dual_peg_env(max_steps=max_steps, physics_dt=DT, **kw))


def _predictor():
    """PredictionGains over random but fixed GVF weights (small, like learned ones)."""
    coder = ex.make_coder(n_tilings=4, tile_bins=5, memory_size=64)
    w = np.random.default_rng(0).normal(0.0, 0.02, (6, coder.n_features))
    return PredictionGains(w, coder, FuzzyGainMap("weighted_average"))


WRAPPERS = {
    "fldvtsp-dqn": lambda t: ImpedanceDirectionWrapper(t, _predictor()),
    "fldvtsp-ddpg": lambda t: ImpedanceResidualWrapper(t, _predictor()),
    "dqn": lambda t: CartesianDiscreteWrapper(t),
    "ddpg": lambda t: CartesianBoxWrapper(t),
}


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped version")
@pytest.mark.parametrize("name", sorted(WRAPPERS))
def test_env_checker_passes(name):
    env = WRAPPERS[name](_task())
    check_env(env, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("name", ["dqn", "fldvtsp-ddpg"])  # one Discrete, one Box action space
def test_sb3_learns_past_its_warm_up_and_the_networks_change(name):
    import torch

    seed_everything(0)
    env = WRAPPERS[name](_task(max_steps=30))
    small = Hyper(learning_starts=50, hidden=(16, 16))
    steps = 120  # 70 steps past the 50-step warm-up: gradient steps at each agent's train frequency
    model = (build_dqn(env, seed=0, hyper=small, total_steps=steps) if isinstance(env.action_space, spaces.Discrete)
             else build_ddpg(env, seed=0, hyper=small))
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=steps)
    after = list(model.policy.parameters())
    assert model.num_timesteps == steps
    assert any(not torch.equal(a, b) for a, b in zip(after, before))  # gradient steps happened
    env.close()


def test_hyperparameters_are_tables_ii_and_iii():
    env = CartesianBoxWrapper(_task())
    m = build_ddpg(env, seed=0)
    assert (m.batch_size, m.tau, m.buffer_size) == (64, 1e-3, 100_000)
    m.learn(total_timesteps=m.learning_starts + 2)  # the rates are set at each gradient step
    assert m.actor.optimizer.param_groups[0]["lr"] == pytest.approx(1e-4)
    assert m.critic.optimizer.param_groups[0]["lr"] == pytest.approx(1e-3)
    assert m.actor.mu[0].in_features == 12 and m.actor.mu[0].out_features == DDPG_HYPER.hidden[0]
    env.close()
    env = CartesianDiscreteWrapper(_task())
    q = build_dqn(env, seed=0, total_steps=20_000)
    assert (q.batch_size, q.tau, q.buffer_size, q.target_update_interval) == (64, 1e-3, 100_000, 1)
    assert q.learning_rate == pytest.approx(1e-3)
    assert q.exploration_fraction == pytest.approx(DQN_HYPER.exploration_steps / 20_000)
    assert q.q_net.q_net[0].out_features == DQN_HYPER.hidden[0] and q.q_net.q_net[-1].out_features == 12
    env.close()


def test_eq16_clips_the_actor_output_to_plus_minus_b():
    ue = np.array([1.0, -2.0, 0.5, 0.1, -0.1, 0.0])
    a = np.array([0.5, -0.5, 0.1, -1.0, 1.0, 0.7])
    u = residual_command(a, ue, 0.2)
    np.testing.assert_allclose(u, np.array([1.2, -1.6, 0.55, 0.08, -0.12, 0.0]))
    assert np.all(np.abs(u - ue) <= 0.2 * np.abs(ue) + 1e-12)
    # the authors' code's variant maps the whole [-1, 1] onto [-b, b]
    np.testing.assert_allclose(residual_command(a, ue, 0.2, "scale"), ue + 0.2 * a * ue)
    np.testing.assert_allclose(residual_command(np.zeros(6), ue, 0.2), ue)  # a = 0: the expert alone


def test_eq13_masks_move_along_the_chosen_direction_and_z():
    z = AXES.index("z")
    for k in range(6):
        expect = np.zeros(6)
        expect[k] = expect[z] = 1.0
        np.testing.assert_array_equal(DIRECTION_MASKS[k], expect)
    env = ImpedanceDirectionWrapper(_task(ft_noise=False), KP)
    env.reset(seed=1)
    for k in (0, 2, 4):
        kp, ue = env.expert()
        _, _, term, trunc, info = env.step(k)
        np.testing.assert_allclose(info["command"], DIRECTION_MASKS[k] * ue)
        np.testing.assert_allclose(info["expert"], ue)
        assert not (term or trunc)
    one_hot = ImpedanceDirectionWrapper(_task(ft_noise=False), KP, z_in_every_action=False)
    one_hot.reset(seed=1)
    _, ue = one_hot.expert()
    _, _, _, _, info = one_hot.step(3)
    np.testing.assert_allclose(info["command"], np.eye(6)[3] * ue)
    env.close(), one_hot.close()


def test_eq12_on_a_known_force_error_in_free_space():
    """At reset the pegs are in free space: F = 0 (noise off), e = F_d = (0, 0, -50 N, 0, 0, 0),
    ė = 0, so u^e = K_p∘F_d: down by K_p^z · 50 N and nothing else."""
    env = ImpedanceResidualWrapper(_task(ft_noise=False), KP)
    env.reset(seed=0, options={"offset_mm": (0.0, 0.0), "tilt_deg": (0.0, 0.0)})
    np.testing.assert_allclose(env.env.force_error(), [0, 0, -50.0, 0, 0, 0], atol=1e-6)
    _, ue = env.expert()
    np.testing.assert_allclose(ue, [0, 0, -50.0 * KP[2], 0, 0, 0], atol=1e-6)
    _, _, _, _, info = env.step(np.zeros(6, np.float32))
    np.testing.assert_allclose(info["command"], ue)  # a = 0: u = u^e
    assert info["depth_mm"] < 0  # still above the plate after one 0.25 mm step from 2 mm
    env.close()


def test_cartesian_actions_are_fixed_steps_along_one_axis():
    env = CartesianDiscreteWrapper(_task(), step_mm=0.5, step_deg=0.25)
    env.reset(seed=0)
    _, _, _, _, info = env.step(3)  # -y
    np.testing.assert_allclose(info["command"], [0, -0.5, 0, 0, 0, 0])
    _, _, _, _, info = env.step(6)  # +rx
    np.testing.assert_allclose(info["command"], [0, 0, 0, 0.25, 0, 0])
    box = CartesianBoxWrapper(_task(), step_mm=0.5, step_deg=0.25)
    box.reset(seed=0)
    _, _, _, _, info = box.step(np.array([1, -0.5, 2, 0, 0, -1], np.float32))  # beyond 1 is clipped
    np.testing.assert_allclose(info["command"], [0.5, -0.25, 0.5, 0, 0, -0.25])
    env.close(), box.close()


def test_prediction_gains_on_hand_set_weights():
    """Each channel's weight is the same on every feature, so its prediction is that weight times
    the 24 active tiles (12 inputs x 2 tilings) wherever the state is, clipped to [-1, 1]: Fx 0.5
    (PS), Fy -0.5 (NS), Fz 0 (ZE), Mx 1 (PB), My 2 -> 1 (PB), Mz -3 -> -1 (NB). At set centres the
    weighted-average FLS gives its rule's output centre (Table I's maxima 15, 15, 20, 15, 15, 15 x
    1e-3): K_p^x = M(PS, PB) = 7.5e-3, K_p^y = L(NS, PB) = 0, K_p^z = M(PS, NS) = 10e-3,
    K_p^rx = L(NS, PB) = 0, K_p^ry = H(PS, PB) = 15e-3, K_p^rz = L(NB, PB) = 0."""
    coder = ex.make_coder(n_tilings=2, tile_bins=3, memory_size=64)
    assert coder.n_active == 24
    sums = np.array([0.5, -0.5, 0.0, 1.0, 2.0, -3.0])
    g = PredictionGains(np.repeat(sums[:, None] / 24, coder.n_features, axis=1), coder,
                        FuzzyGainMap("weighted_average"))
    states = np.random.default_rng(1).uniform(-1, 1, (3, 12))
    np.testing.assert_allclose(g.predictions(states), np.tile([0.5, -0.5, 0.0, 1.0, 1.0, -1.0], (3, 1)), atol=1e-12)
    np.testing.assert_allclose(g(states[0]), [7.5e-3, 0.0, 10e-3, 0.0, 15e-3, 0.0], atol=1e-12)
    w = np.zeros((6, coder.n_features))
    w[0, coder.indices(states[0])] = 0.01  # Fx weights on the tiles of one state only
    one = PredictionGains(w, coder, FuzzyGainMap("weighted_average")).predictions(states[0])
    np.testing.assert_allclose(one, [0.24, 0, 0, 0, 0, 0], atol=1e-12)


def _rollout(seed, steps=15):
    env = ImpedanceResidualWrapper(_task(), _predictor())
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        out.append(np.r_[obs, r, info["command"]])
        if term or trunc:
            break
    env.close()
    return out


def test_same_seed_gives_bit_identical_rollouts_of_a_wrapper():
    a, b, c = _rollout(3), _rollout(3), _rollout(4)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


def test_same_seed_gives_identical_training_and_evaluation():
    cfg = ex.Config.create(quick=True)
    kw = cfg.agent_kwargs(train_episodes=2, eval_runs=1, max_steps=20)
    r1 = ex.train_and_evaluate("DDPG", 5, weights=None, learn_kwargs=cfg.learn_kwargs(), **kw)
    r2 = ex.train_and_evaluate("DDPG", 5, weights=None, learn_kwargs=cfg.learn_kwargs(), **kw)
    for part in ("train", "eval", "tight"):
        for key in ("reward", "steps", "final_depth"):
            np.testing.assert_array_equal(r1[part][key], r2[part][key])
    np.testing.assert_array_equal(r1["commands"], r2["commands"])


def test_episode_budget_is_counted_in_episodes():
    env = ex.make_agent_env("DQN", env_kwargs=ex.Config.create().env_kwargs(physics_dt=DT), max_steps=10)
    model = build_dqn(env, seed=0, hyper=Hyper(learning_starts=5, hidden=(8, 8)), total_steps=100)
    train_episodes(model, 3, 10)
    assert len(env.episodes) == 3 and all(e["steps"] <= 10 for e in env.episodes)
    env.close()


@pytest.mark.parametrize("make, message", [
    (lambda: ImpedanceDirectionWrapper(make_dual_peg_env(), KP), "env must be a DualPegTask"),
    (lambda: ImpedanceResidualWrapper(_task(), -KP), "Kp must be 6 finite gains"),
    (lambda: ImpedanceResidualWrapper(_task(), KP, b=1.5), "b = 1.5"),
    (lambda: ImpedanceResidualWrapper(_task(), KP, mode="tanh"), "mode = 'tanh'"),
    (lambda: CartesianDiscreteWrapper(_task(), step_mm=0.0), "step_mm"),
    (lambda: build_dqn(CartesianBoxWrapper(_task()), seed=0), "DQN needs a Discrete action space"),
    (lambda: build_ddpg(CartesianDiscreteWrapper(_task()), seed=0), "DDPG needs a Box action space"),
    (lambda: PredictionGains(np.zeros((5, 3)), ex.make_coder(n_tilings=2, tile_bins=2, memory_size=8),
                             FuzzyGainMap()), "weights must have shape"),
    (lambda: ex.make_agent_env("PPO", env_kwargs=ex.Config.create().env_kwargs(), max_steps=10), "agent = 'PPO'"),
    (lambda: ex.make_agent_env("FLDVTSP-DQN", env_kwargs=ex.Config.create().env_kwargs(), max_steps=10),
     "needs gains"),
])
def test_bad_construction_gives_a_one_line_error(make, message):
    with pytest.raises(ParameterError, match=message) as e:
        make()
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("name, action, message", [
    ("fldvtsp-dqn", 6, "must be an integer in"), ("fldvtsp-dqn", 1.5, "must be an integer in"),
    ("dqn", 12, r"must be an integer in \[0, 11\]"), ("fldvtsp-ddpg", np.zeros(5), "6 finite numbers"),
    ("ddpg", np.full(6, np.nan), "6 finite numbers"),
])
def test_bad_actions_give_a_one_line_error(name, action, message):
    env = WRAPPERS[name](_task())
    env.reset(seed=0)
    with pytest.raises(ParameterError, match=message) as e:
        env.step(action)
    assert "\n" not in str(e.value)
    env.close()
