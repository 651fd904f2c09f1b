"""Guided policy search on a noisy double integrator whose optimum is known: the KL-bounded
trajectory step, cost improvement to near the LQR optimum, the distilled policy, determinism."""

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.envs.linear_system import LinearSystemEnv
from peginhole.experiments.model_based_rl import train_gps
from peginhole.learn.dynamics import LinearDynamics, TVLGDynamics, collect_episodes
import peginhole.learn.gps as gps
from peginhole.learn.gps import GPSSettings, _propagate, episode_cost, kl_trajectory_update, trajectory_kl
from peginhole.learn.ilqg import LinearGaussianController, QuadraticCost, ilqg

A = np.array([[1.0, 0.1], [0.0, 1.0]])
B = np.array([[0.005], [0.1]])
T = 30
COST = QuadraticCost(np.eye(2), 0.1 * np.eye(1))
X0 = np.array([1.0, 0.0])
SETTINGS = GPSSettings(iterations=6, n_samples=5, horizon=T, kl_step=0.5, init_std=0.5, policy_epochs=50)


def make_env():
    return LinearSystemEnv(A, B, noise_std=0.01, x0_mean=X0, x0_std=0.05, max_steps=T)


@pytest.fixture(scope="module")
def run():
    return train_gps(make_env, COST, SETTINGS, seed=0)


@pytest.fixture(scope="module")
def optimum():
    return ilqg(LinearDynamics.from_matrices(A, B), COST, X0, np.zeros((T, 1))).cost


def _tv(noise=1e-4):
    return TVLGDynamics.from_matrices(np.tile(A, (T, 1, 1)), np.tile(B, (T, 1, 1)),
                                      noise_cov=np.tile(noise * np.eye(2), (T, 1, 1)))


def test_trajectory_kl_of_a_controller_with_itself_is_zero():
    c = LinearGaussianController.constant(T, 2, [0.3], [0.5])
    assert trajectory_kl(c, c, _tv(), X0, 1e-3 * np.eye(2)) == pytest.approx(0.0, abs=1e-12)


def test_kl_step_meets_its_bound_and_a_loose_bound_gives_the_lqr_solution(optimum):
    old = LinearGaussianController.constant(T, 2, [0.0], [0.5])
    dyn = _tv()
    new, eta, kl = kl_trajectory_update(COST, old, dyn, X0, 1e-4 * np.eye(2), kl_bound=2.0)
    assert 0.9 * 2.0 <= kl <= 2.0 + 1e-9
    assert kl == pytest.approx(trajectory_kl(new, old, dyn, X0, 1e-4 * np.eye(2)))
    loose, _, _ = kl_trajectory_update(COST, old, dyn, X0, 1e-4 * np.eye(2), kl_bound=1e9)
    lqr = ilqg(LinearDynamics.from_matrices(A, B), COST, X0, np.zeros((T, 1))).controller
    np.testing.assert_allclose(loose.K, lqr.K, rtol=1e-3, atol=1e-4)
    # the bounded step moves part of the way: its mean trajectory costs between the old and the optimum
    mean_cost = lambda c: COST.total(*_mean_rollout(c))  # noqa: E731
    assert optimum < mean_cost(new) < mean_cost(old)


def _mean_rollout(c):
    X, U = [X0], []
    for t in range(T):
        U.append(c.mean(X[-1], t))
        X.append(A @ X[-1] + B @ U[-1])
    return np.array(X), np.array(U)


def test_gps_improves_the_real_cost_to_near_the_lqr_optimum(run, optimum):
    costs = [h["sample_cost"] for h in run.history]
    assert costs[-1] < 0.7 * costs[0], costs
    assert costs[-1] < 1.15 * optimum, (costs[-1], optimum)
    assert all(h["kl"] <= SETTINGS.kl_step * T * (1 + 1e-9) for h in run.history)
    assert run.env_steps == SETTINGS.iterations * SETTINGS.n_samples * T


def test_the_distilled_policy_performs_like_the_controller(run, optimum):
    episodes = collect_episodes(make_env(), run.policy.behaviour, 10, np.random.default_rng(1), max_steps=T)
    cost = episode_cost(COST, episodes).mean()
    assert cost < 1.2 * optimum, (cost, optimum)
    assert cost < 0.7 * run.history[0]["sample_cost"]


def test_an_episode_that_ends_early_is_costed_as_held_at_its_last_state():
    from peginhole.learn.dynamics import Episode

    e = Episode(np.array([[2.0, 0.0], [1.0, 0.0]]), np.zeros((1, 1)), np.zeros(1))
    held = np.array([[2.0, 0.0]] + [[1.0, 0.0]] * 4)
    assert episode_cost(COST, [e], horizon=4)[0] == pytest.approx(COST.total(held, np.zeros((4, 1))))
    assert episode_cost(COST, [e])[0] == pytest.approx(COST.total(e.states, e.actions))


def test_gps_is_deterministic_for_a_seed(run):
    again = train_gps(make_env, COST, SETTINGS, seed=0)
    assert again.history == run.history
    np.testing.assert_array_equal(again.controller.K, run.controller.K)


@pytest.mark.parametrize(("call", "name"), [
    (lambda: GPSSettings(horizon=0), "horizon"),
    (lambda: GPSSettings(kl_step=0.0), "kl_step"),
    (lambda: GPSSettings(n_samples=2.5), "n_samples"),
    (lambda: train_gps(make_env, QuadraticCost(np.eye(3), np.eye(1)), SETTINGS), "cost"),
    (lambda: train_gps(make_env, COST, {"iterations": 2}), "settings"),
    (lambda: train_gps(make_env(), COST, SETTINGS), "env_fn"),
])
def test_bad_input_gets_one_line_naming_the_argument(call, name):
    with pytest.raises(ParameterError) as exc:
        call()
    assert "\n" not in str(exc.value) and name in str(exc.value), str(exc.value)


def test_an_eta_whose_backward_pass_is_not_positive_definite_counts_as_too_small(monkeypatch):
    """Where the augmented Q_uu loses positive definiteness (in floating point, at a small η with an
    ill-conditioned fit) the bisection moves to larger η, as the reference implementation does,
    and still returns a step inside its bound."""
    real, tried = gps._augmented_lqr, []

    def fails_below(cost, old, dyn, eta):
        tried.append(eta)
        if eta < 1e-2:
            raise FloatingPointError(f"the augmented Q_uu is not positive definite at eta = {eta:g}")
        return real(cost, old, dyn, eta)

    monkeypatch.setattr(gps, "_augmented_lqr", fails_below)
    old = LinearGaussianController.constant(T, 2, [0.0], [0.5])
    new, eta, kl = kl_trajectory_update(COST, old, _tv(), X0, 1e-4 * np.eye(2), kl_bound=2.0)
    assert min(tried) < 1e-2 <= eta
    assert kl <= 2.0 + 1e-9
    assert kl == pytest.approx(trajectory_kl(new, old, _tv(), X0, 1e-4 * np.eye(2)))


def test_a_backward_pass_that_fails_at_every_eta_is_a_one_line_error(monkeypatch):
    def never(cost, old, dyn, eta):
        raise FloatingPointError(f"the augmented Q_uu is not positive definite at eta = {eta:g}")

    monkeypatch.setattr(gps, "_augmented_lqr", never)
    old = LinearGaussianController.constant(T, 2, [0.0], [0.5])
    with pytest.raises(FloatingPointError, match=r"not positive definite at any eta up to 1e\+12"):
        kl_trajectory_update(COST, old, _tv(), X0, 1e-4 * np.eye(2), kl_bound=2.0)


def test_beyond_the_fitted_horizon_the_kl_step_holds_the_last_state_instead_of_extrapolating():
    """Samples that all ended after 5 steps give a 5-step fit; over a 100-step controller the
    unstable last step (A = 3 I) extrapolated would grow V_xx like 9^95. Held at the last state,
    as episode_cost charges it, the step is finite and inside its bound."""
    n_fit, horizon = 5, 100
    A3 = np.tile(3.0 * np.eye(2), (n_fit, 1, 1))
    dyn = TVLGDynamics.from_matrices(A3, np.tile(B, (n_fit, 1, 1)), noise_cov=np.tile(1e-4 * np.eye(2), (n_fit, 1, 1)))
    old = LinearGaussianController.constant(horizon, 2, [0.0], [0.5])
    new, eta, kl = kl_trajectory_update(COST, old, dyn, X0, 1e-4 * np.eye(2), kl_bound=2.0)
    assert np.all(np.isfinite(new.K)) and np.all(np.isfinite(new.k))
    assert 0.0 < kl <= 2.0 + 1e-9
    mu, sig = X0.copy(), 1e-4 * np.eye(2)
    held = _propagate(new, dyn, n_fit, mu, sig)
    np.testing.assert_array_equal(held[0], mu)
    np.testing.assert_array_equal(held[1], sig)
