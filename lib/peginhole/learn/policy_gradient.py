"""Perturbation policy gradient with an eligibility vector (paper 002, Section IV-B,
Algorithm 1), written for any batch of parameter arrays.

Each trial runs the policy twice from the same start: once unperturbed, giving ``E(w)``,
and once with Gaussian noise ``Z ~ N(0, sigma^2)`` added to the control input at every
control step, giving ``E(w + Z)``. The eligibility accumulates ``e_{k+1} = e_k + Z / sigma^2``
over the trial -- for a tile-coded policy, spread over the parameters that produced the
control, in proportion to their interpolation weights -- and the update is

    Delta w = -eta (E(w + Z) - E(w)) e_N.

With ``E(w)`` as the baseline this is a likelihood-ratio (REINFORCE-type) estimate of
``-eta dE/dw`` (paper ref. [16]). Arrays carry a leading batch axis ``B`` (independent
learners updated at once); nothing here knows about arms or pegs.
"""

from __future__ import annotations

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


def perturbation_update(w: np.ndarray, e: np.ndarray, cost_perturbed: np.ndarray,
                        cost_nominal: np.ndarray, eta) -> np.ndarray:
    """Return ``w - eta (E(w + Z) - E(w)) e`` for a batch (leading axis ``B``).

    ``eta`` broadcasts against the parameter axes (e.g. one rate per component ``(k,)``).
    """
    diff = np.asarray(cost_perturbed, dtype=float) - np.asarray(cost_nominal, dtype=float)
    diff = diff.reshape(diff.shape + (1,) * (w.ndim - diff.ndim))
    return w - np.asarray(eta, dtype=float) * diff * e
