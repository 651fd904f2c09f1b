"""One-step dynamics models fitted on recorded transitions ``(s, a, s')`` (paper 001, section IV-C.3).

Paper 001 fits "the dynamic model via the collected data in replay buffer D" three ways --
"linear approximation, nonlinear approximation with a neural network, and time-varying
linear-Gaussian approximation" -- and argues that such one-step models drift when rolled out over
many steps. This module holds the three models behind one interface, and the measurement of that
drift:

- :class:`LinearDynamics` -- ``s' = A s + B a + c + w``, ``w ~ N(0, Σ)``: ridge least squares over
  all transitions (time-invariant linear-Gaussian);
- :class:`MLPDynamics` -- ``s' = s + f_θ(s, a)``, a small torch MLP (100 ReLU units, as the authors'
  code) on standardised inputs, output of state width;
- :class:`TVLGDynamics` -- ``s'_t = A_t s + B_t a + c_t + w_t``, ``w_t ~ N(0, Σ_t)``, one fit per time
  step, each shrunk towards the pooled fit over all steps (a Gaussian prior worth ``prior_strength``
  pseudo-samples; Levine & Abbeel 2014 use a GMM prior, the authors' code a 20-cluster GMM);
- :func:`prediction_error` -- one-step and open-loop multi-step error on held-out episodes;
- :func:`collect_episodes` -- episodes of any Gymnasium env with Box spaces under a given policy.

Every model has ``fit(states, actions, next_states, times=None)``, ``predict(states, actions,
times=None)`` (one step, batched) and ``rollout(s0, actions, t0=0)`` (open loop along a recorded
action sequence). ``times`` is the step index inside the episode; only the time-varying model uses
it. Arrays are float64 ``(n, state_dim)``, ``(n, action_dim)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError, check_number, check_range, finite_array, fixed_vector


# ----------------------------------------------------------------------------- input checks
def _matrix(x, name: str, width: int | None = None, rows: int | None = None) -> np.ndarray:
    a = finite_array(x, name)
    if a.ndim == 1 and width is not None and a.shape[0] == width:
        a = a[None, :]
    if a.ndim != 2:
        raise ParameterError(f"{name} must be a 2-D array (n, dim), got shape {a.shape}")
    if width is not None and a.shape[1] != width:
        raise ParameterError(f"{name} must have {width} columns, got shape {a.shape}")
    if rows is not None and a.shape[0] != rows:
        raise ParameterError(f"{name} must have {rows} rows (one per transition), got shape {a.shape}")
    return a


def _times(times, n: int) -> np.ndarray:
    if times is None:
        raise ParameterError("times must be given (the step index of each transition) for a time-varying model")
    t = np.asarray(times)
    if t.ndim == 0:
        t = np.full(n, t)
    if t.shape != (n,) or not np.issubdtype(t.dtype, np.integer) or np.any(t < 0):
        raise ParameterError(f"times must be {n} non-negative integers, got {np.asarray(times)!r:.60}")
    return t.astype(np.int64)


class DynamicsModel:
    """The common interface. Subclasses implement ``_fit`` and ``_predict``."""

    state_dim: int | None = None
    action_dim: int | None = None

    def fit(self, states, actions, next_states, times=None) -> "DynamicsModel":
        """Fit on ``n`` transitions; returns ``self``."""
        s = _matrix(states, "states")
        if s.shape[0] < 2:
            raise ParameterError(f"states must hold at least 2 transitions, got {s.shape[0]}")
        a = _matrix(actions, "actions", rows=s.shape[0])
        s2 = _matrix(next_states, "next_states", width=s.shape[1], rows=s.shape[0])
        t = None if times is None else _times(times, s.shape[0])
        self.state_dim, self.action_dim = s.shape[1], a.shape[1]
        self._fit(s, a, s2, t)
        return self

    def predict(self, states, actions, times=None) -> np.ndarray:
        """Predicted mean next state for each row (a single ``(state_dim,)`` row is accepted)."""
        if self.state_dim is None:
            raise ParameterError(f"{type(self).__name__} must be fitted before predict")
        single = np.ndim(states) == 1
        s = _matrix(states, "states", width=self.state_dim)
        a = _matrix(actions, "actions", width=self.action_dim, rows=s.shape[0])
        t = None if times is None else _times(times, s.shape[0])
        out = self._predict(s, a, t)
        return out[0] if single else out

    def rollout(self, s0, actions, t0: int = 0) -> np.ndarray:
        """Open-loop prediction along ``actions`` ``(H, action_dim)`` from ``s0``: ``(H + 1, state_dim)``,
        row 0 is ``s0``. Each step feeds the model its own previous prediction."""
        s0 = _matrix(s0, "s0", width=self.state_dim)
        if s0.shape[0] != 1:
            raise ParameterError(f"s0 must be one state, got shape {s0.shape}")
        u = _matrix(actions, "actions", width=self.action_dim)
        check_number("t0", t0, integer=True)
        out = np.empty((u.shape[0] + 1, self.state_dim))
        out[0] = s0[0]
        for k in range(u.shape[0]):
            out[k + 1] = self._predict(out[k:k + 1], u[k:k + 1], np.array([t0 + k]))[0]
        return out

    def _fit(self, s, a, s2, t):  # pragma: no cover - interface
        raise NotImplementedError

    def _predict(self, s, a, t):  # pragma: no cover - interface
        raise NotImplementedError


# ----------------------------------------------------------------------------- ALGO LOGIC: linear
def ridge_affine(x: np.ndarray, y: np.ndarray, ridge: float) -> tuple[np.ndarray, np.ndarray]:
    """``y ≈ x W + c`` minimising ``|Y - XW - c|² + ridge · n · |W|²`` (the bias is not penalised;
    the penalty scales with ``n`` so ``ridge`` is per sample). Returns ``(W, c)``."""
    mx, my = x.mean(0), y.mean(0)
    xc, yc = x - mx, y - my
    n = x.shape[0]
    gram = xc.T @ xc + ridge * n * np.eye(x.shape[1])
    w = np.linalg.solve(gram, xc.T @ yc)
    return w, my - mx @ w


@dataclass
class LinearDynamics(DynamicsModel):
    """Time-invariant linear-Gaussian model ``s' = A s + B a + c + w``, ``w ~ N(0, Σ)``.

    Fit: ridge least squares over all transitions (:func:`ridge_affine`); ``Σ`` is the residual
    covariance (divisor ``n``).
    """

    ridge: float = 1e-6
    """ridge on the coefficients of ``[s, a]`` per sample, >= 0 (the bias is not penalised)"""

    def __post_init__(self):
        check_range("ridge", self.ridge, 0.0)
        self.A = self.B = self.c = self.noise_cov = None

    @classmethod
    def from_matrices(cls, A, B, c=None, noise_cov=None) -> "LinearDynamics":
        """A model with given ``A`` ``(n, n)``, ``B`` ``(n, m)``, ``c`` ``(n,)`` and ``Σ`` (zero if omitted)."""
        m = cls()
        m.A, m.B = finite_array(A, "A"), finite_array(B, "B")
        n = m.A.shape[0] if m.A.ndim == 2 else -1
        if m.A.shape != (n, n) or m.B.ndim != 2 or m.B.shape[0] != n:
            raise ParameterError(f"A, B must have shapes (n, n), (n, m); got {m.A.shape}, {m.B.shape}")
        m.c = np.zeros(n) if c is None else fixed_vector(c, "c", n)
        m.noise_cov = np.zeros((n, n)) if noise_cov is None else finite_array(noise_cov, "noise_cov")
        if m.noise_cov.shape != (n, n):
            raise ParameterError(f"noise_cov must have shape ({n}, {n}), got shape {m.noise_cov.shape}")
        m.state_dim, m.action_dim = n, m.B.shape[1]
        return m

    def _fit(self, s, a, s2, t):
        x = np.hstack([s, a])
        w, c = ridge_affine(x, s2, self.ridge)
        self.A, self.B, self.c = w[:s.shape[1]].T, w[s.shape[1]:].T, c
        r = s2 - x @ w - c
        self.noise_cov = r.T @ r / r.shape[0]

    def _predict(self, s, a, t):
        return s @ self.A.T + a @ self.B.T + self.c


# ----------------------------------------------------------------------------- ALGO LOGIC: time-varying
@dataclass
class TVLGDynamics(DynamicsModel):
    """Time-varying linear-Gaussian model ``s'_t = A_t s + B_t a + c_t + w_t``, ``w_t ~ N(0, Σ_t)``.

    For each step ``t`` the joint Gaussian of ``[s, a, s']`` is estimated from that step's samples and
    a prior -- the pooled Gaussian over all steps -- worth ``prior_strength`` pseudo-samples
    (normal-inverse-Wishart update, the scheme of Levine & Abbeel 2014 with one Gaussian in place of
    their GMM). Conditioning it on ``[s, a]`` gives ``A_t, B_t, c_t`` and ``Σ_t``. ``ridge`` is added
    to the diagonal of the ``[s, a]`` covariance so that a step with fewer samples than dimensions
    still has a unique fit. Steps beyond the fitted horizon use the last fitted step.
    """

    prior_strength: float = 1.0
    """weight of the pooled fit as a number of pseudo-samples per step, >= 0"""
    ridge: float = 1e-6
    """added to the diagonal of the ``[s, a]`` covariance, >= 0"""

    def __post_init__(self):
        check_range("prior_strength", self.prior_strength, 0.0)
        check_range("ridge", self.ridge, 0.0)
        self.A = self.B = self.c = self.noise_cov = None

    @property
    def horizon(self) -> int:
        return 0 if self.A is None else self.A.shape[0]

    @classmethod
    def from_matrices(cls, A, B, c=None, noise_cov=None) -> "TVLGDynamics":
        """A model with given ``A`` ``(T, n, n)``, ``B`` ``(T, n, m)``, ``c`` ``(T, n)`` and ``Σ``
        ``(T, n, n)`` (zero if omitted)."""
        m = cls()
        m.A, m.B = finite_array(A, "A"), finite_array(B, "B")
        if m.A.ndim != 3 or m.A.shape[1] != m.A.shape[2] or m.B.ndim != 3 or m.B.shape[:2] != m.A.shape[:2]:
            raise ParameterError(f"A, B must have shapes (T, n, n), (T, n, m); got {m.A.shape}, {m.B.shape}")
        T, n = m.A.shape[:2]
        m.c = np.zeros((T, n)) if c is None else finite_array(c, "c")
        m.noise_cov = np.zeros((T, n, n)) if noise_cov is None else finite_array(noise_cov, "noise_cov")
        if m.c.shape != (T, n) or m.noise_cov.shape != (T, n, n):
            raise ParameterError(f"c, noise_cov must have shapes ({T}, {n}), ({T}, {n}, {n}); got "
                                 f"{m.c.shape}, {m.noise_cov.shape}")
        m.state_dim, m.action_dim = n, m.B.shape[2]
        return m

    def _fit(self, s, a, s2, t):
        if t is None:
            raise ParameterError("times must be given (the step index of each transition) for TVLGDynamics")
        xy = np.hstack([s, a, s2])
        mu0 = xy.mean(0)
        cov0 = np.cov(xy.T, bias=True)
        horizon = int(t.max()) + 1
        ns, nx = s.shape[1], s.shape[1] + a.shape[1]
        self.A = np.empty((horizon, ns, ns))
        self.B = np.empty((horizon, ns, a.shape[1]))
        self.c = np.empty((horizon, ns))
        self.noise_cov = np.empty((horizon, ns, ns))
        m = self.prior_strength
        for k in range(horizon):
            d = xy[t == k]
            n = d.shape[0]
            if n == 0:
                mu, cov = mu0, cov0
            else:
                mu_k = d.mean(0)
                cov_k = (d - mu_k).T @ (d - mu_k) / n
                mu = (n * mu_k + m * mu0) / (n + m)
                diff = (mu_k - mu0)[:, None]
                cov = (n * cov_k + m * cov0 + (n * m / (n + m)) * diff @ diff.T) / (n + m)
            sxx = cov[:nx, :nx] + self.ridge * np.eye(nx)
            syx = cov[nx:, :nx]
            gain = np.linalg.solve(sxx, syx.T).T
            self.A[k], self.B[k] = gain[:, :ns], gain[:, ns:]
            self.c[k] = mu[nx:] - gain @ mu[:nx]
            sig = cov[nx:, nx:] - gain @ syx.T
            self.noise_cov[k] = 0.5 * (sig + sig.T)

    def _predict(self, s, a, t):
        if t is None:
            raise ParameterError("times must be given for TVLGDynamics.predict")
        k = np.minimum(t, self.horizon - 1)
        return np.einsum("nij,nj->ni", self.A[k], s) + np.einsum("nij,nj->ni", self.B[k], a) + self.c[k]


# ----------------------------------------------------------------------------- ALGO LOGIC: neural network
@dataclass
class MLPDynamics(DynamicsModel):
    """``s' = s + f_θ(s, a)``: an MLP on standardised ``[s, a]`` predicting the standardised change
    of state (output width = state width), trained by Adam on the mean squared error.

    Randomness (weight initialisation, minibatch order) comes from a ``torch.Generator`` seeded with
    ``seed``: the same seed and data give bit-identical weights on one thread.
    """

    hidden: tuple[int, ...] = (100,)
    """hidden layer widths (ReLU); the authors' code uses one layer of 100 units"""
    epochs: int = 200
    """passes over the data"""
    batch_size: int = 64
    """minibatch size"""
    lr: float = 1e-3
    """Adam learning rate"""
    weight_decay: float = 0.0
    """Adam weight decay (L2)"""
    seed: int = 0
    """seed of the model's own torch generator"""

    def __post_init__(self):
        if not isinstance(self.hidden, (tuple, list)) or not self.hidden or not all(
                isinstance(h, int) and not isinstance(h, bool) and h > 0 for h in self.hidden):
            raise ParameterError(f"hidden = {self.hidden!r} must be a non-empty list of positive integers")
        for name in ("epochs", "batch_size", "seed"):
            check_number(name, getattr(self, name), integer=True)
        check_range("epochs", self.epochs, 1)
        check_range("batch_size", self.batch_size, 1)
        check_range("seed", self.seed, 0)
        check_range("lr", self.lr, 0.0)
        if self.lr <= 0:
            raise ParameterError(f"lr = {self.lr!r} must be > 0")
        check_range("weight_decay", self.weight_decay, 0.0)
        self.net = None

    def _fit(self, s, a, s2, t):
        import torch

        x = np.hstack([s, a])
        y = s2 - s
        self._x_mean, self._x_std = x.mean(0), x.std(0) + 1e-8
        self._y_mean, self._y_std = y.mean(0), y.std(0) + 1e-8
        gen = torch.Generator().manual_seed(self.seed)
        layers, width = [], x.shape[1]
        for h in self.hidden:
            layers += [torch.nn.Linear(width, h), torch.nn.ReLU()]
            width = h
        layers.append(torch.nn.Linear(width, s.shape[1]))
        net = torch.nn.Sequential(*layers).double()
        with torch.no_grad():
            for layer in net:
                if isinstance(layer, torch.nn.Linear):  # PyTorch's default init, from our generator
                    bound = 1.0 / np.sqrt(layer.in_features)
                    layer.weight.uniform_(-bound, bound, generator=gen)
                    layer.bias.uniform_(-bound, bound, generator=gen)
        xt = torch.from_numpy((x - self._x_mean) / self._x_std)
        yt = torch.from_numpy((y - self._y_mean) / self._y_std)
        opt = torch.optim.Adam(net.parameters(), lr=self.lr, weight_decay=self.weight_decay)
        n = xt.shape[0]
        for _ in range(self.epochs):
            order = torch.randperm(n, generator=gen)
            for i in range(0, n, self.batch_size):
                idx = order[i:i + self.batch_size]
                loss = torch.mean((net(xt[idx]) - yt[idx]) ** 2)
                opt.zero_grad()
                loss.backward()
                opt.step()
        self.net = net

    def _predict(self, s, a, t):
        import torch

        x = (np.hstack([s, a]) - self._x_mean) / self._x_std
        with torch.no_grad():
            dy = self.net(torch.from_numpy(x)).numpy()
        return s + dy * self._y_std + self._y_mean


MODELS = {"linear": LinearDynamics, "mlp": MLPDynamics, "tvlg": TVLGDynamics}
"""The three model kinds of paper 001, section IV-C.3, by name."""


def make_model(kind: str, **kwargs) -> DynamicsModel:
    """A fresh model of ``kind`` (``"linear"``, ``"mlp"`` or ``"tvlg"``) with its settings."""
    if kind not in MODELS:
        raise ParameterError(f"kind = {kind!r} is not a model: choose from {list(MODELS)}")
    return MODELS[kind](**kwargs)


def seeded_model(kind: str, seed: int) -> DynamicsModel:
    """A fresh model of ``kind`` with default settings; the neural network takes ``seed``."""
    return make_model(kind, seed=seed) if kind == "mlp" else make_model(kind)


# ----------------------------------------------------------------------------- episodes and drift
@dataclass
class Episode:
    """One recorded episode: ``states`` ``(T + 1, n)`` (the last is the final state), ``actions``
    ``(T, m)``, ``rewards`` ``(T,)``."""

    states: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray


def transitions(episodes: list[Episode]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stack episodes into ``(states, actions, next_states, times)`` for :meth:`DynamicsModel.fit`."""
    if not episodes:
        raise ParameterError("episodes must not be empty")
    s = np.vstack([e.states[:-1] for e in episodes])
    a = np.vstack([e.actions for e in episodes])
    s2 = np.vstack([e.states[1:] for e in episodes])
    t = np.concatenate([np.arange(len(e.actions)) for e in episodes])
    return s, a, s2, t


def collect_episodes(env, policy, n_episodes: int, rng: np.random.Generator, max_steps: int | None = None
                     ) -> list[Episode]:
    """Run ``n_episodes`` of ``env`` (Box observation and action spaces) under ``policy(obs, t, rng)``
    -> action; each reset takes a seed drawn from ``rng``. Episodes end at termination, truncation
    or ``max_steps``."""
    check_number("n_episodes", n_episodes, integer=True)
    check_range("n_episodes", n_episodes, 1)
    if not isinstance(rng, np.random.Generator):
        raise ParameterError(f"rng must be a numpy Generator, got {type(rng).__name__}")
    out = []
    for _ in range(n_episodes):
        obs, _ = env.reset(seed=int(rng.integers(2**31)))
        states, actions, rewards = [np.asarray(obs, float)], [], []
        t = 0
        while True:
            u = np.asarray(policy(states[-1], t, rng), float)
            obs, r, term, trunc, _ = env.step(u.astype(env.action_space.dtype))
            states.append(np.asarray(obs, float))
            actions.append(u)
            rewards.append(float(r))
            t += 1
            if term or trunc or (max_steps is not None and t >= max_steps):
                break
        out.append(Episode(np.array(states), np.array(actions), np.array(rewards)))
    return out


def prediction_error(model: DynamicsModel, episodes: list[Episode], horizons=(1, 5, 10)) -> dict[int, float]:
    """Root-mean-square state error of ``model`` on held-out ``episodes`` after ``h`` open-loop steps.

    For each ``h`` in ``horizons`` and every start step ``k`` with ``k + h <= T`` of each episode, the
    model is rolled out from the recorded ``s_k`` along the recorded ``a_k … a_{k+h-1}`` and compared
    with the recorded ``s_{k+h}``; ``h = 1`` is the one-step error. Returns ``{h: rms}`` over all
    state components (standardise the state first if its components differ in scale); a horizon no
    episode is long enough for is left out.
    """
    if not episodes:
        raise ParameterError("episodes must not be empty")
    hs = [int(h) for h in horizons]
    if not hs or any(h < 1 for h in hs):
        raise ParameterError(f"horizons = {horizons!r} must be positive integers")
    hmax = max(hs)
    sq = {h: [] for h in hs}
    for e in episodes:
        T = len(e.actions)
        start = np.arange(T)
        x = np.asarray(e.states[:T], float).copy()  # all start steps rolled out side by side
        for j in range(1, min(hmax, T) + 1):
            live = start + j <= T
            k = start[live] + j - 1
            x[live] = model.predict(x[live], e.actions[k], k)
            if j in sq:
                sq[j].extend(np.mean((x[live] - e.states[k + 1]) ** 2, axis=1))
    return {h: float(np.sqrt(np.mean(v))) for h, v in sq.items() if v}


__all__ = ["DynamicsModel", "Episode", "LinearDynamics", "MLPDynamics", "MODELS", "TVLGDynamics", "ridge_affine",
           "collect_episodes", "make_model", "prediction_error", "seeded_model", "transitions"]
