"""General value functions learned off-policy by TD(lambda) (paper 001, Hou et al., section II).

A general value function (GVF) asks a question about the future and learns its answer
from experience. The *question* has three parts:

- the cumulant (the paper's "pseudoreward") ``C_{t+1}`` -- e.g. a normalised force;
- the continuation (the paper's "general discount function") ``gamma_{t+1} = gamma(s_{t+1})``
  in ``[0, 1]``: a constant ``gamma`` sets the time scale ``T = 1 / (1 - gamma)`` (section
  II-B item 3, ``gamma = 1 - 1/T``), and ``gamma = 0`` at an event ends the question there
  (eq. 20: "gamma will be 0 when the pegs have hit the holes");
- the target policy ``pi(a | s)`` over the six motion directions (eqs. 22-23).

Its answer (eq. 5, with the cumulant index read as ``C_{k+1}``; the printed ``C_{t+1}`` is a
typo) is the expected return

    v(s_t) = E_pi[ G_t ],   G_t = C_{t+1} + gamma_{t+1} G_{t+1},

approximated linearly, ``V(s) = w . phi(s)``, over tile-coded features ``phi``
(:mod:`peginhole.learn.tiles`).

Learning rules, as implemented (``method``)
-------------------------------------------
``"td"`` -- the paper's off-policy TD(lambda), eqs. 7-8 (the on-policy eq. 7 is the case
``rho = 1``)::

    delta_t = C_{t+1} + gamma_{t+1} w . phi_{t+1} - w . phi_t               (7)
    z_t     = rho_t (gamma_t lambda z_{t-1} + phi_t)                         (8)
    w      += alpha delta_t z_t                                             (7), (8)
    rho_t   = pi(a_t | s_t) / mu(a_t | s_t)                                 (8)

The trace is *accumulating* and carries the per-decision importance ratio ``rho_t``: this
is eq. 8 exactly, and it is the off-policy TD(lambda) of Sutton & Barto (2nd ed., section
12.9) and of Precup, Sutton & Dasgupta (2001). Note the two discounts: the trace decays
with ``gamma_t`` (the continuation of the *current* state, i.e. the ``gamma_{t+1}`` of the
previous transition), the TD error bootstraps with ``gamma_{t+1}``, as eq. 7 prints them.
A continuation of 0 therefore both stops bootstrapping and clears the trace.

**Known risk.** With function approximation and off-policy data, this semi-gradient rule
has no convergence guarantee and can diverge (Baird's counterexample; Sutton & Barto
section 11.2). With tabular features it converges to the target policy's values (tested),
and with tile coding and a target close to the behaviour policy it is usually well behaved,
which is the paper's setting. The tests show the divergence on the two-state "w -> 2w"
example at the start of Sutton & Barto's section 11.2.

``"gtd"`` -- GTD(lambda) (Maei 2011), the learner of the Horde architecture that introduced
GVFs (Sutton et al. 2011; probably the paper's ref. [29], but the reference list is not in
the text we have). Same question, same trace, plus a second weight vector ``h`` with step
size ``beta`` that corrects the update so that it follows the gradient of the projected
Bellman error, which makes it convergent off-policy under linear function approximation::

    w += alpha (delta_t z_t - gamma_{t+1} (1 - lambda) (z_t . h) phi_{t+1})
    h += beta  (delta_t z_t - (h . phi_t) phi_t)

It is offered because eq. 8's divergence risk is real. The paper does not use it, so the
default here is ``"td"``; a notebook that switches to ``"gtd"`` must say so.

Everything else the paper leaves open (step size, lambda, the reading of the 1024-entry
hashing, episode boundaries) is listed in ``docs/gvf.md``.

Features
--------
A feature argument ``x`` is either an integer array of *active feature indices* (binary
features, as :meth:`peginhole.learn.tiles.TileCoder.indices` returns; a repeated index
counts twice, matching :meth:`~peginhole.learn.tiles.TileCoder.dense`) or a float array of
length ``n_features`` (dense features). Tabular features are one active index per state.

The learners hold no random state: given the same transitions they produce bit-identical
weights. Randomness belongs to the behaviour policy and the environment.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from peginhole.config import ParameterError, check_range

__all__ = [
    "BEHAVIOUR_POLICY",
    "GVF",
    "Horde",
    "TARGET_POLICY_1",
    "TARGET_POLICY_2",
    "gamma_for_time_scale",
    "scaled_cumulant",
    "time_scale",
    "to_signal_scale",
    "true_returns",
]

# Probabilities of choosing each motion direction, in the order of peginhole.axes.AXES
# (x, y, z, rx, ry, rz). They do not depend on the state in the paper.
BEHAVIOUR_POLICY = (0.1, 0.1, 0.5, 0.1, 0.1, 0.1)  # mu, eq. 19: "0.5 to move down along z"
TARGET_POLICY_1 = (0.3, 0.1, 0.3, 0.1, 0.1, 0.1)  # pi^1, eq. 22: more x than mu
TARGET_POLICY_2 = (0.05, 0.4, 0.4, 0.05, 0.05, 0.05)  # pi^2, eq. 23: far from mu

METHODS = ("td", "gtd")

Cumulant = float | Callable[[Any, Any, Any], float]
Continuation = float | Callable[[Any, Any, Any], float]
Target = Sequence[float] | Callable[[Any, Any], float] | None


# ALGO LOGIC: time scale and normalisation helpers (section II-B, eq. 20)
def time_scale(gamma: float | np.ndarray) -> float | np.ndarray:
    """Time scale ``T = 1 / (1 - gamma)`` of a constant continuation (section II-B item 3).

    This is also the return of a constant unit cumulant: ``gamma = 0.96`` gives 25 steps,
    the paper's example in section IV-B.
    """
    g = _probability_like("gamma", gamma)
    if np.any(g >= 1.0):
        raise ParameterError(f"gamma = {gamma!r} has no finite time scale: it must be < 1")
    return _same_kind(gamma, 1.0 / (1.0 - g))


def gamma_for_time_scale(steps: float | np.ndarray) -> float | np.ndarray:
    """Continuation ``gamma = 1 - 1/T`` for a time scale of ``T >= 1`` steps (section II-B)."""
    t = np.asarray(steps, dtype=float)
    if not np.all(np.isfinite(t)) or np.any(t < 1.0):
        raise ParameterError(f"time scale T = {steps!r} must be a finite number of steps >= 1")
    return _same_kind(steps, 1.0 - 1.0 / t)


def scaled_cumulant(signal: float | np.ndarray, gamma: float | np.ndarray) -> float | np.ndarray:
    """Cumulant ``C = (1 - gamma) F`` that puts a GVF's answer on the scale of ``F`` (eq. 20).

    With a constant ``gamma`` the answer is then an exponentially weighted average of ``F``
    over about ``1 / (1 - gamma)`` steps; with the paper's event continuation (``gamma = 0``
    when the pegs hit the holes, 1 otherwise) it is the value of ``F`` at the event.
    ``gamma`` is the continuation of the same time step as ``F``.
    """
    g = _probability_like("gamma", gamma)
    return _same_kind(signal, (1.0 - g) * np.asarray(signal, dtype=float))


def to_signal_scale(prediction: float | np.ndarray, gamma: float) -> float | np.ndarray:
    """Rescale the answer of a GVF with an *unscaled* cumulant ``F`` and constant ``gamma`` to
    the scale of ``F``: ``(1 - gamma) V`` (the same normalisation as eq. 20, applied after
    learning instead of in the cumulant)."""
    g = _probability_like("gamma", gamma)
    if np.ndim(g) != 0:
        raise ParameterError("to_signal_scale needs a constant gamma; for a state-dependent "
                             "continuation scale the cumulant instead (scaled_cumulant)")
    return _same_kind(prediction, (1.0 - float(g)) * np.asarray(prediction, dtype=float))


def true_returns(cumulants: Sequence[float] | np.ndarray,
                 continuations: Sequence[float] | np.ndarray | float, *,
                 final_value: float = 0.0) -> np.ndarray:
    """Returns ``G_t = C_{t+1} + gamma_{t+1} G_{t+1}`` along one recorded trajectory (eq. 5).

    Args:
        cumulants: ``C_{t+1}`` of each transition ``t`` (what the transition stores).
        continuations: ``gamma_{t+1}`` of each transition, or one constant.
        final_value: ``G`` after the last transition (0 if the record ends at an event with
            ``gamma = 0``; otherwise the tail is cut, which biases the last ``~1/(1-gamma)``
            returns low -- discard those when comparing).

    Following the data's own policy, these are samples of the on-policy answer: the "true
    value calculated by (3)" that the paper plots against its learned predictions.
    """
    c = np.asarray(cumulants, dtype=float)
    if c.ndim != 1 or not np.all(np.isfinite(c)):
        raise ParameterError(f"cumulants must be a finite 1-D sequence, got shape {c.shape}")
    g = np.broadcast_to(_probability_like("continuations", continuations), c.shape)
    out = np.empty_like(c)
    acc = float(final_value)
    for t in range(c.size - 1, -1, -1):
        acc = c[t] + g[t] * acc
        out[t] = acc
    return out


# ALGO LOGIC: one GVF and its off-policy TD(lambda) learner (eqs. 7-8)
class GVF:
    """One general value function: a question and its linearly approximated answer.

    Args:
        n_features: length of the weight vector (``TileCoder.n_features``).
        gamma: continuation ``gamma_{t+1}`` in ``[0, 1]``: a constant, or a callable
            ``gamma(obs, action, obs_next)`` for a state-dependent continuation (eq. 20).
        cumulant: ``C_{t+1}``: a constant, or a callable ``cumulant(obs, action, obs_next)``.
            Only :meth:`update` uses ``gamma``/``cumulant``; :meth:`learn` takes numbers.
        target: the target policy ``pi``: a probability per discrete action (eqs. 22-23),
            a callable ``target(obs, action) -> pi(action | obs)``, or ``None`` for an
            on-policy question (``rho = 1``: the target is the behaviour policy itself).
        alpha: step size of ``w`` (> 0). With tile coding, ``alpha0 / n_active`` makes
            ``alpha0`` the fraction of the TD error corrected per step. Not given in the
            paper: the caller chooses.
        lam: trace decay ``lambda`` in ``[0, 1]``. Not given in the paper.
        method: ``"td"`` (the paper's eq. 8) or ``"gtd"`` (GTD(lambda), see module docstring).
        beta: step size of the second weight vector ``h`` (``"gtd"`` only, > 0).
        name: used in error messages and by :class:`Horde`.
    """

    def __init__(self, n_features: int, *, gamma: Continuation, alpha: float, lam: float,
                 cumulant: Cumulant = 0.0, target: Target = None, method: str = "td",
                 beta: float | None = None, name: str = "gvf") -> None:
        if isinstance(n_features, bool) or not isinstance(n_features, (int, np.integer)) \
                or n_features < 1:
            raise ParameterError(f"{name}: n_features = {n_features!r} must be an integer >= 1")
        if method not in METHODS:
            raise ParameterError(f"{name}: method = {method!r} is not allowed: choose from "
                                 f"{list(METHODS)}")
        _check_number(f"{name}: alpha", alpha, lo=0.0, strict=True)
        _check_number(f"{name}: lam", lam, lo=0.0, hi=1.0)
        if method == "gtd":
            if beta is None:
                raise ParameterError(f"{name}: method 'gtd' needs the step size beta of its "
                                     f"second weight vector")
            _check_number(f"{name}: beta", beta, lo=0.0, strict=True)
        elif beta is not None:
            raise ParameterError(f"{name}: beta is only used by method 'gtd', not {method!r}")
        if not callable(gamma):
            _check_number(f"{name}: gamma", gamma, lo=0.0, hi=1.0)
        if not callable(cumulant):
            _check_number(f"{name}: cumulant", cumulant)
        if target is not None and not callable(target):
            target = _policy(f"{name}: target", target)
        self.name = name
        self.n_features = int(n_features)
        self.gamma = gamma if callable(gamma) else float(gamma)
        self.cumulant = cumulant if callable(cumulant) else float(cumulant)
        self.target = target
        self.alpha = float(alpha)
        self.lam = float(lam)
        self.method = method
        self.beta = None if beta is None else float(beta)
        self.w = np.zeros(self.n_features)
        self.h = np.zeros(self.n_features) if method == "gtd" else None
        self.z = np.zeros(self.n_features)
        self._gamma_t = 0.0  # continuation of the current state; 0 = a fresh episode

    # --- answers ------------------------------------------------------------------------
    def predict(self, x: np.ndarray | Sequence) -> float | np.ndarray:
        """``V(s) = w . phi(s)``; batched over leading axes of ``x`` (see module docstring)."""
        kind, a = self._features(x, batch=True)
        if kind == "index":
            v = self.w[a].sum(axis=-1)
        else:
            v = a @ self.w
        return float(v) if np.ndim(v) == 0 else v

    def start_episode(self) -> None:
        """Clear the trace: the next transition does not follow the previous one.

        Call it whenever the environment is reset (the paper resets the pegs at the desired
        depth or beyond the safety threshold). A transition into an event with continuation
        0 clears the trace by itself; a reset that is not such an event needs this call.
        """
        self.z[:] = 0.0
        self._gamma_t = 0.0

    # --- learning -----------------------------------------------------------------------
    def learn(self, x: np.ndarray | Sequence, cumulant: float, gamma_next: float,
              x_next: np.ndarray | Sequence | None, rho: float = 1.0) -> float:
        """One update from a transition given as numbers (eqs. 7-8); returns ``delta_t``.

        Args:
            x: features of ``s_t``.
            cumulant: ``C_{t+1}``.
            gamma_next: ``gamma_{t+1}`` (0 ends the question: no bootstrapping).
            x_next: features of ``s_{t+1}`` (ignored, and may be ``None``, if
                ``gamma_next == 0``).
            rho: importance ratio ``pi(a_t|s_t) / mu(a_t|s_t)`` (>= 0; 1 on-policy).
        """
        _check_number(f"{self.name}: cumulant", cumulant)
        _check_number(f"{self.name}: gamma_next", gamma_next, lo=0.0, hi=1.0)
        _check_number(f"{self.name}: rho", rho, lo=0.0)
        kind, a = self._features(x)
        v = self.w[a].sum() if kind == "index" else a @ self.w
        if gamma_next > 0.0:
            if x_next is None:
                raise ParameterError(f"{self.name}: x_next is needed when gamma_next > 0")
            kind_n, a_n = self._features(x_next)
            v_next = self.w[a_n].sum() if kind_n == "index" else a_n @ self.w
        else:
            kind_n, a_n, v_next = kind, None, 0.0
        delta = float(cumulant) + gamma_next * v_next - v  # eq. 7

        # eq. 8: z_t = rho_t (gamma_t lambda z_{t-1} + phi_t), an accumulating trace
        self.z *= rho * self._gamma_t * self.lam
        if kind == "index":
            np.add.at(self.z, a, rho)  # add.at: a hashed index may repeat
        else:
            self.z += rho * a

        if self.method == "td":
            self.w += self.alpha * delta * self.z
        else:  # GTD(lambda): gradient correction through h (Maei 2011)
            h_x = self.h[a].sum() if kind == "index" else a @ self.h
            correction = gamma_next * (1.0 - self.lam) * (self.z @ self.h)
            self.w += self.alpha * delta * self.z
            if a_n is not None and correction != 0.0:
                if kind_n == "index":
                    np.add.at(self.w, a_n, -self.alpha * correction)
                else:
                    self.w -= self.alpha * correction * a_n
            self.h += self.beta * delta * self.z
            if kind == "index":
                np.add.at(self.h, a, -self.beta * h_x)
            else:
                self.h -= self.beta * h_x * a
        self._gamma_t = float(gamma_next)
        return delta

    def update(self, x: np.ndarray | Sequence, x_next: np.ndarray | Sequence | None, *,
               obs: Any = None, action: Any = None, obs_next: Any = None,
               behaviour_prob: float | None = None, terminal: bool = False) -> float:
        """One update from an observed transition, asking this GVF's own question.

        Evaluates ``C_{t+1}`` and ``gamma_{t+1}`` (callables get ``(obs, action, obs_next)``)
        and ``rho_t = pi(action | obs) / behaviour_prob``, then calls :meth:`learn`.
        ``terminal=True`` forces ``gamma_{t+1} = 0``: the episode ended at ``s_{t+1}``.
        Returns ``delta_t``.
        """
        c = self.cumulant(obs, action, obs_next) if callable(self.cumulant) else self.cumulant
        if terminal:
            g = 0.0
        else:
            g = self.gamma(obs, action, obs_next) if callable(self.gamma) else self.gamma
        return self.learn(x, c, g, x_next, self.rho(obs, action, behaviour_prob))

    def rho(self, obs: Any, action: Any, behaviour_prob: float | None) -> float:
        """Importance ratio ``pi(a|s) / mu(a|s)`` (eq. 8); 1 for an on-policy question."""
        if self.target is None:
            return 1.0
        if behaviour_prob is None:
            raise ParameterError(f"{self.name}: an off-policy GVF needs behaviour_prob = "
                                 f"mu(action | obs) of the action taken")
        _check_number(f"{self.name}: behaviour_prob", behaviour_prob, lo=0.0, hi=1.0,
                      strict=True)
        if callable(self.target):
            p = self.target(obs, action)
            _check_number(f"{self.name}: target(obs, action)", p, lo=0.0, hi=1.0)
        else:
            if isinstance(action, bool) or not isinstance(action, (int, np.integer)) \
                    or not 0 <= action < len(self.target):
                raise ParameterError(f"{self.name}: action = {action!r} must be an integer in "
                                     f"[0, {len(self.target) - 1}] for a tabulated target policy")
            p = self.target[action]
        return float(p) / float(behaviour_prob)

    # --- boilerplate: feature validation ------------------------------------------------
    def _features(self, x: np.ndarray | Sequence, batch: bool = False) -> tuple[str, np.ndarray]:
        a = np.asarray(x)
        if a.dtype.kind in "iu":
            if a.ndim == 0 or (a.ndim > 1 and not batch):
                raise ParameterError(f"{self.name}: active feature indices must be a 1-D "
                                     f"integer array, got shape {a.shape}")
            if a.size and (a.min() < 0 or a.max() >= self.n_features):
                raise ParameterError(f"{self.name}: feature index out of range [0, "
                                     f"{self.n_features - 1}] (got {a.min()}..{a.max()})")
            return "index", a
        if a.dtype.kind in "fb":
            if a.ndim == 0 or a.shape[-1] != self.n_features or (a.ndim > 1 and not batch):
                raise ParameterError(f"{self.name}: dense features must have length "
                                     f"{self.n_features}, got shape {a.shape}")
            a = a.astype(float, copy=False)
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"{self.name}: dense features must be finite")
            return "dense", a
        raise ParameterError(f"{self.name}: features must be integer indices or a float "
                             f"vector, got dtype {a.dtype}")

    def __repr__(self) -> str:
        return (f"GVF({self.name!r}, method={self.method!r}, alpha={self.alpha}, "
                f"lam={self.lam}, off_policy={self.target is not None})")


class Horde:
    """Several GVFs learned in parallel from one stream of transitions (Algorithm 1).

    All GVFs share the features (the paper's six linear functions share one tile coding);
    each asks its own question -- cumulant, continuation, target policy -- of every
    transition and keeps its own weights and trace.

    Args:
        gvfs: the GVFs, with distinct names and the same ``n_features``.
    """

    def __init__(self, gvfs: Sequence[GVF]) -> None:
        gvfs = tuple(gvfs)
        if not gvfs or not all(isinstance(g, GVF) for g in gvfs):
            raise ParameterError("a Horde needs a non-empty sequence of GVF objects")
        names = [g.name for g in gvfs]
        if len(set(names)) != len(names):
            raise ParameterError(f"GVF names in a Horde must be distinct, got {names}")
        sizes = {g.n_features for g in gvfs}
        if len(sizes) != 1:
            raise ParameterError(f"all GVFs of a Horde must share n_features, got "
                                 f"{ {g.name: g.n_features for g in gvfs} }")
        self.gvfs = gvfs
        self.n_features = sizes.pop()
        self._by_name = {g.name: g for g in gvfs}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(g.name for g in self.gvfs)

    def __len__(self) -> int:
        return len(self.gvfs)

    def __iter__(self) -> Iterator[GVF]:
        return iter(self.gvfs)

    def __getitem__(self, name: str) -> GVF:
        try:
            return self._by_name[name]
        except KeyError:
            raise ParameterError(f"no GVF called {name!r} (GVFs: {list(self.names)})") from None

    def predict(self, x: np.ndarray | Sequence) -> np.ndarray:
        """Every GVF's answer, shape ``batch + (len(self),)``, in the order of ``names``."""
        return np.stack([np.asarray(g.predict(x)) for g in self.gvfs], axis=-1)

    def predict_dict(self, x: np.ndarray | Sequence) -> Mapping[str, float | np.ndarray]:
        return {g.name: g.predict(x) for g in self.gvfs}

    def start_episode(self) -> None:
        """Clear every GVF's trace (see :meth:`GVF.start_episode`)."""
        for g in self.gvfs:
            g.start_episode()

    def update(self, x: np.ndarray | Sequence, x_next: np.ndarray | Sequence | None, *,
               obs: Any = None, action: Any = None, obs_next: Any = None,
               behaviour_prob: float | None = None, terminal: bool = False) -> np.ndarray:
        """Update every GVF from the same transition (Algorithm 1, lines 17-21).

        Returns the TD errors, one per GVF in the order of ``names``.
        """
        return np.array([g.update(x, x_next, obs=obs, action=action, obs_next=obs_next,
                                  behaviour_prob=behaviour_prob, terminal=terminal)
                         for g in self.gvfs])

    @property
    def weights(self) -> np.ndarray:
        """A copy of the weights, shape ``(len(self), n_features)`` -- the paper's varpi."""
        return np.stack([g.w for g in self.gvfs])

    def __repr__(self) -> str:
        return f"Horde({', '.join(self.names)})"


# --- boilerplate: validation helpers ----------------------------------------------------
def _check_number(name: str, value: Any, lo: float | None = None, hi: float | None = None,
                  strict: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} = {value!r} must be a number")
    if not np.isfinite(value):
        raise ParameterError(f"{name} = {value!r} must be finite")
    if strict and lo is not None and value <= lo:
        raise ParameterError(f"{name} = {value!r} must be > {lo}")
    check_range(name, value, lo, hi)


def _probability_like(name: str, value: Any) -> np.ndarray:
    """``value`` as a float array with every entry in ``[0, 1]`` (continuations)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} = {value!r} must be a number or an array of numbers") from None
    if not np.all(np.isfinite(a)) or np.any(a < 0.0) or np.any(a > 1.0):
        shown = value if a.ndim == 0 else f"an array with range [{np.nanmin(a)}, {np.nanmax(a)}]"
        raise ParameterError(f"{name} = {shown} must lie in [0, 1]")
    return a


def _policy(name: str, probs: Sequence[float]) -> tuple[float, ...]:
    try:
        p = np.asarray(probs, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a sequence of probabilities, got {probs!r}") from None
    if p.ndim != 1 or p.size < 1 or not np.all(np.isfinite(p)) or np.any(p < 0):
        raise ParameterError(f"{name} must be a 1-D sequence of non-negative probabilities, "
                             f"got {probs!r}")
    if abs(p.sum() - 1.0) > 1e-9:
        raise ParameterError(f"{name} must sum to 1, got {p.sum():.6g} for {probs!r}")
    return tuple(float(v) for v in p)


def _same_kind(like: Any, value: np.ndarray) -> float | np.ndarray:
    """A Python float for a scalar result, an array otherwise."""
    return float(value) if np.ndim(value) == 0 else np.asarray(value)
