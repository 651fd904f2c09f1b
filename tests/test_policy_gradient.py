"""The perturbation policy-gradient update of paper 002, Section IV-B."""

from __future__ import annotations

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.learn.policy_gradient import accumulate_eligibility, perturbation_update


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
