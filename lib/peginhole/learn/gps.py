"""Guided policy search with time-varying linear-Gaussian dynamics (paper 001, section IV-C.3, ref. [15]).

Paper 001: "GPS-like RL algorithms learn the parameterized policies in an imaginary assembly
environment from a dynamic model. Afterward, the trajectory is optimized and the dynamic model is
also improved in the realistic assembly environment." It gives no settings. We follow the GPS of
Levine & Abbeel (2014, "Learning neural network policies with guided policy search under unknown
dynamics") in its simplest, mirror-descent form (Montgomery & Levine 2016). Each iteration:

1. run ``n_samples`` episodes of ``horizon`` steps on the real env with the current linear-Gaussian
   controller ``p̄(u|x)`` (actions clipped to the action space; the clipped action is recorded);
2. fit :class:`~peginhole.learn.dynamics.TVLGDynamics` to those samples (prior: their pooled fit);
3. trajectory update: the controller ``p`` minimising the expected quadratic cost under the fitted
   dynamics subject to ``KL(p || p̄) <= kl_step · horizon`` (KL of the trajectory distributions,
   initial state Gaussian from the samples). The Lagrangian is solved exactly: for a multiplier
   ``η``, the maximum-entropy LQR on the cost ``l/η - log p̄(u|x)`` (:func:`kl_trajectory_update`),
   with ``η`` found by bisection in ``log η`` so that the KL meets the bound;
4. supervised distillation: a torch MLP policy ``π(x)`` is trained (warm-started) by mean squared
   error on the sample states, labelled with the new controller's mean action ``K_t x + k_t``.

Deviations from the GPS literature, stated: one initial-state distribution (the env's reset) and
one local controller; the dynamics prior is the samples' own pooled Gaussian instead of a GMM over
all data (the authors' code uses a 20-cluster GMM prior); the step bound ``kl_step`` is fixed (no
step-size adaptation); the policy does not feed back into the trajectory update (no BADMM or
policy-linearisation term): the controller is bounded against its own previous iterate.
The cost is a :class:`~peginhole.learn.ilqg.QuadraticCost` on the observation, not the env's
reward. An episode that terminates before the horizon is costed as if held at its last state
(:func:`episode_cost`); its missing steps leave the later per-step fits to the prior.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from peginhole.config import ParameterError, check_number, check_range
from peginhole.learn.dynamics import Episode, TVLGDynamics, collect_episodes, transitions
from peginhole.learn.ilqg import LinearGaussianController, QuadraticCost, lqr_backward


# ----------------------------------------------------------------------------- ALGO LOGIC: KL step
def trajectory_kl(new: LinearGaussianController, old: LinearGaussianController, dynamics: TVLGDynamics,
                  x0_mean, x0_cov) -> float:
    """``KL(p || p̄)`` of the trajectory distributions of controllers ``new`` (p) and ``old`` (p̄) under
    the same linear-Gaussian ``dynamics`` and initial state ``N(x0_mean, x0_cov)``: the sum over steps
    of ``E_{x_t ~ p}[KL(p(u|x_t) || p̄(u|x_t))]`` (the dynamics terms cancel)."""
    mu, sig = np.asarray(x0_mean, float), np.asarray(x0_cov, float)
    m = new.k.shape[1]
    kl = 0.0
    for t in range(new.horizon):
        S, Sb = new.cov[t], old.cov[t]
        Sb_inv = np.linalg.inv(Sb)
        dK, dk = new.K[t] - old.K[t], new.k[t] - old.k[t]
        dmu = dK @ mu + dk
        kl += 0.5 * (np.trace(Sb_inv @ S) - m + np.linalg.slogdet(Sb)[1] - np.linalg.slogdet(S)[1]
                     + dmu @ Sb_inv @ dmu + np.trace(dK.T @ Sb_inv @ dK @ sig))
        mu, sig = _propagate(new, dynamics, t, mu, sig)
    return float(kl)


def _propagate(ctrl: LinearGaussianController, dyn: TVLGDynamics, t: int, mu, sig):
    if t >= dyn.horizon:  # beyond the samples: held at the last state (see _planning_dynamics)
        return mu, sig
    K = ctrl.K[t]
    mu_u = K @ mu + ctrl.k[t]
    sxu = sig @ K.T
    suu = K @ sig @ K.T + ctrl.cov[t]
    F = np.hstack([dyn.A[t], dyn.B[t]])
    sz = np.block([[sig, sxu], [sxu.T, suu]])
    mu2 = F @ np.concatenate([mu, mu_u]) + dyn.c[t]
    sig2 = F @ sz @ F.T + dyn.noise_cov[t]
    return mu2, 0.5 * (sig2 + sig2.T)


def _planning_dynamics(dyn: TVLGDynamics, T: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A_t, B_t, c_t`` for ``t < T``: the fit where the samples reach, and beyond its horizon
    (every sample ended earlier) the absorbing state that :func:`episode_cost` charges, held with
    no effect of the action (``A = I, B = 0, c = 0``, no noise). Extrapolating the last fitted
    step instead lets an unstable fit of a few samples grow ``V_xx`` without bound."""
    n, m = dyn.B.shape[1], dyn.B.shape[2]
    h = min(dyn.horizon, T)
    A, B, c = np.tile(np.eye(n), (T, 1, 1)), np.zeros((T, n, m)), np.zeros((T, n))
    A[:h], B[:h], c[:h] = dyn.A[:h], dyn.B[:h], dyn.c[:h]
    return A, B, c


def _augmented_lqr(cost: QuadraticCost, old: LinearGaussianController, dyn: TVLGDynamics, eta: float):
    T, n = old.horizon, cost.state_dim
    C, cv = cost.quadratic(T)
    C, cv = C / eta, cv / eta
    for t in range(T):  # -log p̄(u|x) = ½(Mz - k̄)ᵀS̄⁻¹(Mz - k̄) + const, M = [-K̄, I]
        M = np.hstack([-old.K[t], np.eye(old.k.shape[1])])
        P = np.linalg.inv(old.cov[t])
        C[t] += M.T @ P @ M
        cv[t] -= M.T @ P @ old.k[t]
    out = lqr_backward(*_planning_dynamics(dyn, T), C, cv)
    if out is None:  # C_uu holds S̄⁻¹ > 0, so Q_uu > 0 in exact arithmetic; in floating point a
        # small η with a poorly conditioned fit can lose it (seen on the dual-peg task)
        raise FloatingPointError(f"the augmented Q_uu is not positive definite at eta = {eta:g}")
    K, k, cov = out
    return LinearGaussianController(K, k, cov)


def kl_trajectory_update(cost: QuadraticCost, old: LinearGaussianController, dynamics: TVLGDynamics,
                         x0_mean, x0_cov, kl_bound: float, eta_range=(1e-6, 1e12), iterations: int = 60
                         ) -> tuple[LinearGaussianController, float, float]:
    """The controller minimising expected ``cost`` under ``dynamics`` with ``KL(p || old) <= kl_bound``.

    Bisection on ``log η`` over ``eta_range`` (larger ``η``: closer to ``old``); when even the
    smallest ``η`` stays inside the bound, its controller (nearly the unconstrained LQG optimum)
    is returned. An ``η`` at which the backward pass loses positive definiteness counts as too
    small, as in the reference implementation (which raises ``η`` until ``Q_uu`` is positive
    definite). When no ``η`` meets the bound, the controller at the largest is returned with its
    KL above the bound, as the reference implementation does (it warns and goes on); the caller
    sees the KL. Returns ``(controller, η, KL)``.
    """
    check_range("kl_bound", kl_bound, 0.0)
    lo, hi = np.log(eta_range[0]), np.log(eta_range[1])
    first = _update_at(cost, old, dynamics, float(np.exp(lo)), x0_mean, x0_cov)
    if first is not None and first[1] <= kl_bound:
        return first[0], float(np.exp(lo)), first[1]
    best = None
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        res = _update_at(cost, old, dynamics, float(np.exp(mid)), x0_mean, x0_cov)
        if res is None or res[1] > kl_bound:  # too far from old, or not positive definite: η too small
            lo = mid
        else:
            hi, best = mid, (res[0], float(np.exp(mid)), res[1])
            if res[1] > 0.9 * kl_bound:
                break
    if best is None:
        res = _update_at(cost, old, dynamics, float(np.exp(hi)), x0_mean, x0_cov)
        if res is None:
            raise FloatingPointError(
                f"the KL step's Q_uu is not positive definite at any eta up to {eta_range[1]:g}: "
                "the fitted dynamics are too ill-conditioned for the backward pass")
        best = (res[0], float(np.exp(hi)), res[1])
    return best


def _update_at(cost: QuadraticCost, old: LinearGaussianController, dynamics: TVLGDynamics, eta: float,
               x0_mean, x0_cov) -> tuple[LinearGaussianController, float] | None:
    """The augmented-LQR controller at ``eta`` and its ``KL(p || old)``, or ``None`` where its
    backward pass is not positive definite."""
    try:
        new = _augmented_lqr(cost, old, dynamics, eta)
    except FloatingPointError:
        return None
    return new, trajectory_kl(new, old, dynamics, x0_mean, x0_cov)


# ----------------------------------------------------------------------------- the neural policy
class MLPPolicy:
    """Deterministic torch MLP policy ``u = π(x)`` (tanh hidden layers, linear output) trained by
    regression; inputs standardised by the statistics of its first training set. Weight
    initialisation and minibatch order come from its own ``torch.Generator`` seeded with ``seed``."""

    def __init__(self, state_dim: int, action_dim: int, hidden=(64, 64), seed: int = 0, lr: float = 1e-3):
        import torch

        check_number("seed", seed, integer=True)
        self.gen = torch.Generator().manual_seed(int(seed))
        layers, width = [], state_dim
        for h in hidden:
            layers += [torch.nn.Linear(width, h), torch.nn.Tanh()]
            width = h
        layers.append(torch.nn.Linear(width, action_dim))
        self.net = torch.nn.Sequential(*layers).double()
        with torch.no_grad():
            for layer in self.net:
                if isinstance(layer, torch.nn.Linear):
                    b = 1.0 / np.sqrt(layer.in_features)
                    layer.weight.uniform_(-b, b, generator=self.gen)
                    layer.bias.uniform_(-b, b, generator=self.gen)
        self.opt = torch.optim.Adam(self.net.parameters(), lr=lr)
        self.x_mean = self.x_std = None

    def fit(self, X, U, epochs: int = 100, batch_size: int = 64) -> float:
        """Regress ``π(X)`` on ``U``; returns the final epoch's mean squared error."""
        import torch

        X, U = np.asarray(X, float), np.asarray(U, float)
        if self.x_mean is None:
            self.x_mean, self.x_std = X.mean(0), X.std(0) + 1e-8
        xt = torch.from_numpy((X - self.x_mean) / self.x_std)
        ut = torch.from_numpy(U)
        loss_sum = 0.0
        for _ in range(epochs):
            order = torch.randperm(xt.shape[0], generator=self.gen)
            loss_sum = 0.0
            for i in range(0, xt.shape[0], batch_size):
                idx = order[i:i + batch_size]
                loss = torch.mean((self.net(xt[idx]) - ut[idx]) ** 2)
                self.opt.zero_grad()
                loss.backward()
                self.opt.step()
                loss_sum += loss.item() * len(idx)
        return loss_sum / xt.shape[0]

    def __call__(self, x) -> np.ndarray:
        import torch

        x = (np.asarray(x, float) - self.x_mean) / self.x_std
        with torch.no_grad():
            return self.net(torch.from_numpy(np.atleast_2d(x))).numpy().reshape(np.shape(x)[:-1] + (-1,))

    def behaviour(self, obs, t, rng):
        """The ``policy(obs, t, rng)`` form of :func:`~peginhole.learn.dynamics.collect_episodes`."""
        return self(obs)


# ----------------------------------------------------------------------------- ALGO LOGIC: GPS loop
@dataclass
class GPSSettings:
    """Settings of :func:`guided_policy_search`."""

    iterations: int = 10
    """GPS iterations (sampling, fit, trajectory update, distillation)"""
    n_samples: int = 5
    """real episodes per iteration"""
    horizon: int = 50
    """steps per episode (the controller's horizon)"""
    kl_step: float = 0.5
    """trajectory KL bound per step; the bound is kl_step · horizon"""
    init_std: float = 0.5
    """standard deviation of the initial controller's actions (mean zero, no feedback)"""
    prior_strength: float = 1.0
    """pseudo-samples of the pooled fit in each step's dynamics fit"""
    policy_hidden: tuple[int, ...] = (64, 64)
    """hidden widths of the distilled policy (tanh)"""
    policy_epochs: int = 100
    """regression epochs per iteration"""

    def __post_init__(self):
        for name in ("iterations", "n_samples", "horizon", "policy_epochs"):
            check_number(name, getattr(self, name), integer=True)
            check_range(name, getattr(self, name), 1)
        check_range("kl_step", self.kl_step, 0.0)
        check_range("init_std", self.init_std, 0.0)
        if self.init_std <= 0 or self.kl_step <= 0:
            raise ParameterError(f"init_std = {self.init_std!r} and kl_step = {self.kl_step!r} must be > 0")
        check_range("prior_strength", self.prior_strength, 0.0)
        if not isinstance(self.policy_hidden, (tuple, list)) or not self.policy_hidden or not all(
                isinstance(h, int) and not isinstance(h, bool) and h > 0 for h in self.policy_hidden):
            raise ParameterError(f"policy_hidden = {self.policy_hidden!r} must be a non-empty list of positive integers")


@dataclass
class GPSResult:
    """What :func:`guided_policy_search` returns."""

    policy: MLPPolicy
    """the distilled neural policy"""
    controller: LinearGaussianController
    """the last local controller"""
    dynamics: TVLGDynamics
    """the last fitted dynamics"""
    history: list[dict] = field(default_factory=list)
    """per iteration: mean real cost of the samples, η, KL, distillation loss"""
    env_steps: int = 0
    """real env steps taken"""


def _clip(env, u):
    return np.clip(u, env.action_space.low, env.action_space.high)


def guided_policy_search(env, cost: QuadraticCost, settings: GPSSettings, rng: np.random.Generator,
                         policy_seed: int = 0) -> GPSResult:
    """Guided policy search on ``env`` (Box spaces; observation = state) with ``cost``.

    Every reset draws its seed from ``rng``. Returns a :class:`GPSResult`; evaluate ``result.policy``
    with :func:`~peginhole.learn.dynamics.collect_episodes` and ``result.policy.behaviour``.
    """
    if not isinstance(settings, GPSSettings):
        raise ParameterError(f"settings must be a GPSSettings, got {type(settings).__name__}")
    if not isinstance(cost, QuadraticCost):
        raise ParameterError(f"cost must be a QuadraticCost, got {type(cost).__name__}")
    n, m = env.observation_space.shape[0], env.action_space.shape[0]
    if (cost.state_dim, cost.action_dim) != (n, m):
        raise ParameterError(f"cost has dimensions ({cost.state_dim}, {cost.action_dim}), the env ({n}, {m})")
    T = settings.horizon
    ctrl = LinearGaussianController.constant(T, n, np.zeros(m), np.full(m, settings.init_std))
    policy = MLPPolicy(n, m, settings.policy_hidden, seed=policy_seed)
    history, steps, dyn = [], 0, None
    for it in range(settings.iterations):
        episodes = collect_episodes(env, lambda x, t, r: _clip(env, ctrl.act(x, t, r)), settings.n_samples,
                                    rng, max_steps=T)
        steps += sum(len(e.actions) for e in episodes)
        sample_cost = float(episode_cost(cost, episodes, T).mean())
        s, a, s2, t = transitions(episodes)
        dyn = TVLGDynamics(prior_strength=settings.prior_strength).fit(s, a, s2, t)
        x0 = np.array([e.states[0] for e in episodes])
        x0_mean = x0.mean(0)
        x0_cov = np.cov(x0.T, bias=True).reshape(n, n) + 1e-6 * np.eye(n)
        ctrl, eta, kl = kl_trajectory_update(cost, ctrl, dyn, x0_mean, x0_cov, settings.kl_step * T)
        labels = np.array([ctrl.mean(x, ti) for x, ti in zip(s, t)])
        loss = policy.fit(s, labels, epochs=settings.policy_epochs)
        history.append({"iteration": it, "sample_cost": sample_cost, "eta": eta, "kl": kl,
                        "policy_loss": loss})
    return GPSResult(policy, ctrl, dyn, history, steps)


def episode_cost(cost: QuadraticCost, episodes: list[Episode], horizon: int | None = None) -> np.ndarray:
    """``cost.total`` of each episode over ``horizon`` steps (default: each episode's own length).

    An episode that ended earlier (termination) is held at its last state with zero action for the
    remaining steps, so that ending early (e.g. on a safety limit) is not cheaper than going on.
    """
    out = []
    for e in episodes:
        X, U = e.states, e.actions
        missing = 0 if horizon is None else max(0, int(horizon) - len(U))
        if missing:
            X = np.vstack([X, np.repeat(X[-1:], missing, 0)])
            U = np.vstack([U, np.zeros((missing, U.shape[1]))])
        out.append(cost.total(X, U))
    return np.array(out)


__all__ = ["GPSResult", "GPSSettings", "MLPPolicy", "episode_cost", "guided_policy_search",
           "kl_trajectory_update", "trajectory_kl"]
