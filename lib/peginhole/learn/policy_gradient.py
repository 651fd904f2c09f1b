"""Perturbation policy gradient with an eligibility vector (paper 002, Section IV-B,
Algorithm 1), written for any batch of parameter arrays.

Each trial runs the policy unperturbed, giving ``E(w)``, and with Gaussian noise
``Z ~ N(0, sigma^2)`` added to the control input at every control step, giving ``E(w + Z)``.
The eligibility accumulates ``e_{k+1} = e_k + Z / sigma^2`` over the trial -- for a tile-coded
policy, spread over the parameters that produced the control, in proportion to their
interpolation weights -- and the paper's update is

    Delta w = -eta (E(w + Z) - E(w)) e_N.

With ``E(w)`` as the baseline this is a likelihood-ratio (REINFORCE-type) estimate of
``-eta dE/dw`` (paper ref. [16]): ``e_N`` is the score of the Gaussian policy, so
``E[(E(w + Z) - b) e_N] = dJ/dw`` for the noise-smoothed cost ``J(w) = E_Z[E(w + Z)]`` and any
baseline ``b`` that does not depend on this rollout's ``Z``.

The estimator admits, without changing what it estimates:

- ``K`` perturbed rollouts from the same start and one baseline ``E(w)``: the mean of ``K``
  such estimates (:func:`gradient_estimate`), ``K`` times less variance at ``K`` times the
  rollouts;
- antithetic pairs ``Z, -Z`` among them (:func:`antithetic_partners`): each rollout is still
  an unbiased estimate, and for a cost that is even in ``Z`` about ``w`` (the curvature term of
  a quadratic) the pair cancels that part of the noise exactly;
- a step that decays over the trials (:func:`decayed_step`), so that late updates average more
  noise out.

Arrays carry a leading batch axis ``B`` (independent learners updated at once); nothing here
knows about arms or pegs.
"""

from __future__ import annotations

import math

import numpy as np

from peginhole.config import ParameterError


def accumulate_eligibility(e: np.ndarray, z: np.ndarray, sigma: np.ndarray,
                           idx: np.ndarray | None = None, weights: np.ndarray | None = None,
                           mask: np.ndarray | None = None) -> None:
    """In place ``e_{k+1} = e_k + Z / sigma^2`` for one control step.

    Args:
        e: ``(B, n_params, k)`` eligibilities (or ``(B, k)`` for an untiled policy).
        z: ``(B, k)`` the perturbation added to the control input at this step.
        sigma: ``(k,)`` or ``(B, k)`` its standard deviations.
        idx, weights: ``(B, c)`` the parameters that produced this control and their
            interpolation weights; the increment is spread over them by weight.
        mask: ``(B,)`` booleans, learners that took a control step now (others unchanged).
    """
    sigma = np.asarray(sigma, dtype=float)
    if np.any(sigma <= 0):
        raise ParameterError(f"sigma must be > 0, got {sigma!r}")
    inc = z / sigma**2
    if mask is not None:
        inc = inc * np.asarray(mask, dtype=float)[:, None]
    if idx is None:
        e += inc
        return
    rows = np.arange(e.shape[0])[:, None]
    np.add.at(e, (rows, idx), weights[:, :, None] * inc[:, None, :])


def gradient_estimate(e: np.ndarray, cost_perturbed: np.ndarray, cost_nominal: np.ndarray) -> np.ndarray:
    """The likelihood-ratio estimate of ``dJ/dw`` from ``K`` perturbed rollouts per learner:
    ``(1/K) sum_k (E(w + Z_k) - E(w)) e_k``.

    Args:
        e: ``(B, K, ...)`` the eligibility ``e_N`` of each perturbed rollout.
        cost_perturbed: ``(B, K)`` their costs ``E(w + Z_k)``.
        cost_nominal: ``(B,)`` the unperturbed cost ``E(w)`` from the same start (the baseline).
    Returns:
        ``(B, ...)``.
    """
    cp = np.asarray(cost_perturbed, dtype=float)
    cn = np.asarray(cost_nominal, dtype=float)
    if cp.ndim != 2 or cn.shape != cp.shape[:1] or e.shape[:2] != cp.shape:
        raise ParameterError(f"cost_perturbed must be (B, K) and cost_nominal (B,) matching e's first two axes "
                             f"{e.shape[:2]}, got {cp.shape} and {cn.shape}")
    diff = (cp - cn[:, None]).reshape(cp.shape + (1,) * (e.ndim - 2))
    return (diff * e).mean(axis=1)


def perturbation_update(w: np.ndarray, e: np.ndarray, cost_perturbed: np.ndarray,
                        cost_nominal: np.ndarray, eta) -> np.ndarray:
    """Return ``w - eta (E(w + Z) - E(w)) e`` for a batch (leading axis ``B``): the paper's
    update, one perturbed rollout per learner (:func:`gradient_estimate` with ``K = 1``).

    ``eta`` broadcasts against the parameter axes (e.g. one rate per component ``(k,)``).
    """
    cp = np.asarray(cost_perturbed, dtype=float).reshape(-1, 1)
    g = gradient_estimate(e[:, None], cp, np.asarray(cost_nominal, dtype=float).reshape(-1))
    return w - np.asarray(eta, dtype=float) * g


def antithetic_partners(n_rollouts: int, antithetic: bool) -> np.ndarray:
    """For ``n_rollouts`` perturbed rollouts of one learner: the index of the rollout whose
    negated perturbation each one uses, or -1 for a fresh draw. Antithetic rollouts come in
    pairs ``(0, 1), (2, 3), ...``: rollout ``2j + 1`` runs ``-Z`` of rollout ``2j``."""
    if isinstance(n_rollouts, bool) or not isinstance(n_rollouts, (int, np.integer)) or n_rollouts < 1:
        raise ParameterError(f"rollouts must be an integer >= 1, got {n_rollouts!r}")
    if antithetic and n_rollouts % 2:
        raise ParameterError(f"rollouts = {n_rollouts} must be even for antithetic pairs")
    out = np.full(n_rollouts, -1)
    if antithetic:
        out[1::2] = np.arange(0, n_rollouts, 2)
    return out


def decayed_step(eta, trial: int, half_life: float):
    """``eta / (1 + trial / half_life)``: the step after ``trial`` updates (half of ``eta`` at
    ``trial = half_life``); ``half_life = 0`` keeps ``eta`` constant."""
    if not (math.isfinite(half_life) and half_life >= 0):
        raise ParameterError(f"half_life must be finite and >= 0, got {half_life!r}")
    eta = np.asarray(eta, dtype=float)
    return eta if half_life == 0 else eta / (1.0 + trial / half_life)
