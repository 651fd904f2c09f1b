"""The perturbation policy-gradient update of paper 002, Section IV-B, and the estimators it admits
(K rollouts, antithetic pairs, a decaying step): unbiased on a quadratic cost with a known
gradient, and with the variance each is meant to remove removed."""

from __future__ import annotations

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.learn.policy_gradient import (accumulate_eligibility, antithetic_partners, decayed_step,
                                             gradient_estimate, perturbation_update)


def test_update_formula():
    w = np.array([[1.0, 2.0]])
    e = np.array([[0.5, -1.0]])
    out = perturbation_update(w, e, cost_perturbed=np.array([3.0]), cost_nominal=np.array([1.0]),
                              eta=np.array([0.1, 0.2]))
    # w - eta (E+ - E0) e
    np.testing.assert_allclose(out, [[1.0 - 0.1 * 2 * 0.5, 2.0 + 0.2 * 2 * 1.0]])


def test_eligibility_is_spread_by_interpolation_weight():
    e = np.zeros((2, 5, 3))
    z = np.array([[1.0, -2.0, 0.5], [0.0, 0.0, 0.0]])
    sigma = np.array([0.5, 0.5, 0.1])
    idx = np.array([[0, 3], [1, 2]])
    wts = np.array([[0.25, 0.75], [0.5, 0.5]])
    accumulate_eligibility(e, z, sigma, idx, wts)
    np.testing.assert_allclose(e[0, 0], 0.25 * z[0] / sigma**2)
    np.testing.assert_allclose(e[0, 3], 0.75 * z[0] / sigma**2)
    assert np.count_nonzero(e[0]) == 6 and np.count_nonzero(e[1]) == 0
    # a masked learner takes no step
    accumulate_eligibility(e, z, sigma, idx, wts, mask=np.array([False, True]))
    np.testing.assert_allclose(e[0, 0], 0.25 * z[0] / sigma**2)


def test_reduces_a_toy_quadratic_cost():
    """Batch of 16 learners on E(w) = sum over N steps of |w + Z_n - w*|^2: the update
    drives the cost down to near its noise floor."""
    rng = np.random.default_rng(0)
    B, k, N = 16, 4, 10
    target = rng.normal(size=(B, k))
    sigma = np.full(k, 0.1)
    w = np.zeros((B, k))

    def cost(w, z):  # z: (B, N, k)
        return ((w[:, None, :] + z - target[:, None, :]) ** 2).sum(axis=(1, 2))

    start = cost(w, np.zeros((B, N, k))).mean()
    for _ in range(400):
        z = rng.normal(size=(B, N, k)) * sigma
        e = np.zeros((B, k))
        for n in range(N):
            accumulate_eligibility(e, z[:, n], sigma)
        w = perturbation_update(w, e, cost(w, z), cost(w, np.zeros_like(z)), eta=0.002)
    end = cost(w, np.zeros((B, N, k))).mean()
    assert end < 0.05 * start


def test_sigma_must_be_positive():
    with pytest.raises(ParameterError, match="sigma"):
        accumulate_eligibility(np.zeros((1, 2)), np.zeros((1, 2)), np.array([0.1, 0.0]))


# ---------------------------------------------------------------- the estimators the paper's update admits
def _quadratic_setup(seed: int = 0):
    """E(w + Z) = sum over N control steps of (w + Z_n - w*)^T A (w + Z_n - w*), Z_n ~ N(0, sigma^2):
    the smoothed cost J(w) = E_Z[E] has the known gradient 2 N A (w - w*)."""
    rng = np.random.default_rng(seed)
    k, N = 3, 8
    M = rng.normal(size=(k, k))
    A = M @ M.T + np.eye(k)
    target = rng.normal(size=k)
    sigma = np.array([0.3, 0.5, 0.2])

    def cost(w, z):  # w: (k,), z: (M, N, k) -> (M,)
        d = w + z - target
        return np.einsum("mni,ij,mnj->m", d, A, d)

    return rng, A, target, sigma, N, cost


def _estimates(rng, w, sigma, N, cost, n_draws, rollouts=1, antithetic=False):
    """``n_draws`` estimates from ``gradient_estimate``; each uses ``rollouts`` perturbed rollouts,
    in +-Z pairs when ``antithetic`` (the partners of ``antithetic_partners``)."""
    partner = antithetic_partners(rollouts, antithetic)
    z = rng.normal(size=(n_draws, rollouts, N, 3)) * sigma
    for k, p in enumerate(partner):
        if p >= 0:
            z[:, k] = -z[:, p]
    e = np.zeros((n_draws * rollouts, 3))
    for n in range(N):
        accumulate_eligibility(e, z.reshape(-1, N, 3)[:, n], sigma)
    cp = cost(w, z.reshape(-1, N, 3)).reshape(n_draws, rollouts)
    cn = cost(w, np.zeros((n_draws, N, 3)))
    return gradient_estimate(e.reshape(n_draws, rollouts, 3), cp, cn)


@pytest.mark.parametrize("rollouts, antithetic", [(1, False), (2, True), (4, False), (4, True)])
def test_gradient_estimate_is_unbiased_on_a_quadratic_cost(rollouts, antithetic):
    rng, A, target, sigma, N, cost = _quadratic_setup()
    w = np.array([0.4, -0.3, 0.8])
    truth = 2 * N * A @ (w - target)
    g = _estimates(rng, w, sigma, N, cost, 40000, rollouts, antithetic)
    se = g.std(axis=0) / np.sqrt(len(g))
    assert np.all(np.abs(g.mean(axis=0) - truth) < 4 * se), (g.mean(axis=0), truth, se)
    assert np.all(se < 0.1 * np.abs(truth))  # the test resolves the gradient, not just noise


def test_antithetic_pairs_have_less_variance_than_single_and_independent_rollouts():
    """Near the optimum the curvature term dominates the single-rollout noise; a +-Z pair cancels
    it exactly, so its variance is below one rollout's and below two independent rollouts'."""
    rng, A, target, sigma, N, cost = _quadratic_setup(1)
    w = target + np.array([0.05, -0.02, 0.03])
    var = {name: _estimates(rng, w, sigma, N, cost, 20000, k, anti).var(axis=0)
           for name, k, anti in (("single", 1, False), ("two", 2, False), ("pair", 2, True))}
    assert np.all(var["pair"] < var["single"])
    assert np.all(var["pair"] < var["two"])
    assert np.all(var["pair"] < 0.2 * var["two"])


def test_k_independent_rollouts_divide_the_variance_by_k():
    rng, A, target, sigma, N, cost = _quadratic_setup(2)
    w = np.array([0.4, -0.3, 0.8])
    v1 = _estimates(rng, w, sigma, N, cost, 20000, 1).var(axis=0)
    v4 = _estimates(rng, w, sigma, N, cost, 20000, 4).var(axis=0)
    np.testing.assert_allclose(v4 / v1, 0.25, rtol=0.15)


def test_perturbation_update_is_the_single_rollout_estimate():
    rng = np.random.default_rng(4)
    w, e = rng.normal(size=(3, 5, 3)), rng.normal(size=(3, 5, 3))
    cp, cn, eta = rng.normal(size=3), rng.normal(size=3), np.array([0.1, 0.2, 0.3])
    np.testing.assert_allclose(perturbation_update(w, e, cp, cn, eta),
                               w - eta * gradient_estimate(e[:, None], cp[:, None], cn))


def test_antithetic_partners_pair_neighbours():
    np.testing.assert_array_equal(antithetic_partners(4, True), [-1, 0, -1, 2])
    np.testing.assert_array_equal(antithetic_partners(3, False), [-1, -1, -1])
    with pytest.raises(ParameterError, match="even"):
        antithetic_partners(3, True)
    with pytest.raises(ParameterError, match="rollouts"):
        antithetic_partners(0, False)


def test_decayed_step_halves_at_the_half_life_and_is_constant_without_one():
    eta = np.array([0.2, 0.2, 1e-4])
    np.testing.assert_allclose(decayed_step(eta, 50, 50.0), eta / 2)
    np.testing.assert_allclose(decayed_step(eta, 0, 50.0), eta)
    np.testing.assert_allclose(decayed_step(eta, 299, 0.0), eta)
    with pytest.raises(ParameterError, match="half_life"):
        decayed_step(eta, 1, -1.0)


def test_gradient_estimate_names_mismatched_shapes():
    with pytest.raises(ParameterError, match="cost_perturbed"):
        gradient_estimate(np.zeros((2, 3, 4)), np.zeros((2, 2)), np.zeros(2))
