"""Fuzzy Q-learning (paper 000, Zou et al., section III-B-1, eqs. 2-7).

A fuzzy rule base over a continuous state ``X`` (here two inputs per controlled direction,
e.g. ``{V_rx, M_x}`` for the damping ``B_d^rx``) replaces the discrete states of Q-learning.
Rule ``R_i`` reads "IF X is S_i THEN a_1 with q(S_i, a_1) OR ... OR a_m with q(S_i, a_m)":
each rule keeps its own q-value for every action of a discrete action set ``A``. One step:

1. Firing strengths ``phi_i(X_t)`` (normalised, ``sum_i phi_i = 1``;
   :meth:`peginhole.learn.fuzzy.RuleBase.firing`).
2. Eq. 2 -- every rule picks its own action ``a'_i`` epsilon-greedily from its q-values.
   **The paper's eq. 2 swaps the probabilities** (greedy "with probability epsilon", random
   "with probability 1 - epsilon"). Here epsilon has its standard meaning: a rule acts at
   random with probability ``epsilon`` and greedily with probability ``1 - epsilon``.
   Ties between equal q-values are broken uniformly at random (from the owned generator),
   so untrained rules (all q equal) do not all default to the first action.
3. Eq. 3 -- the global action is the firing-weighted sum of the rules' chosen actions,
   ``U_t = sum_i phi_i a'_i``. With ``A = {50, 75, 100}`` (damping values) and
   ``sum_i phi_i = 1``, ``U_t`` is a convex combination of the chosen dampings: a continuous
   damping anywhere in ``[50, 100]``. If the state fires one rule only (it sits on a set
   centre of both inputs), ``U_t`` is that rule's action, 50, 75 or 100; between centres
   it blends the (at most four, with two inputs) firing rules' choices, e.g. 0.7 x 50 +
   0.3 x 100 = 65.
4. Eq. 4 -- the value of what was done, ``Q_t(X_t, U_t) = sum_i phi_i(X_t) q_t(S_i, a'_i)``.
5. Eq. 5 -- the greedy value of a state, ``Q*_t(X) = sum_i phi_i(X) max_j q_t(S_i, a_j)``.
6. Eq. 7 -- TD error ``eps_{t+1} = r_{t+1} + gamma Q*_t(X_{t+1}) - Q_t(X_t, U_t)``, with
   ``Q*`` of a terminal state taken as 0 (the paper is silent; this is the standard choice
   and makes the r1 bonus of eq. 9 a true episode end).
7. Eq. 6 -- update of every rule's chosen q-value,
   ``q_{t+1}(S_i, a'_i) = q_t(S_i, a'_i) + beta eps_{t+1} phi_i(X_t)``. The paper prints
   the update without ``phi_i``; the factor ``phi_i`` is the standard FQL update (Glorennec
   & Jouffe, 1997; the gradient of eq. 4 with respect to ``q(S_i, a'_i)``). Without it a
   rule that did not fire at all (``phi_i = 0``) would be credited with the whole TD error.

Defaults are the paper's: learning rate ``beta = 0.3`` and discount ``gamma = 0.5``. The
exploration rate is not stated in the paper; the default 0.1 is a choice, and ``epsilon``
can be changed between episodes (:func:`linear_epsilon` is a schedule that ends). The initial
q-values and the input ranges are not stated either: ``q_init`` is an argument, and
:func:`percentile_ranges` sets input ranges from observed inputs.

Note on the authors' public code (``pengzou1/RL_PEG_IN_HOLE``, ``docs/fql.md``): its greedy-action
and max search keeps a running maximum that is never updated, so it returns the *last*
action whose q-value beats the first one rather than the best. Here the greedy choice and
eq. 5 use ``numpy`` maxima over the whole action axis.

The learner owns an ``np.random.Generator`` passed in by the caller and never seeds
itself; with the same generator state and the same transitions, learning is bit-identical.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from peginhole.config import ParameterError, check_range
from peginhole.learn.fuzzy import RuleBase, TriangularSets

__all__ = [
    "PAPER_ACTIONS",
    "DirectionalFQL",
    "FuzzyQLearner",
    "linear_epsilon",
    "percentile_ranges",
    "state_inputs",
]

# Section IV-B: the damping action set of every rule. The paper gives no unit; the notebook
# that uses these states its unit system.
PAPER_ACTIONS = (50.0, 75.0, 100.0)

LEARNING_RATE = 0.3  # beta of eq. 6 (section IV-B)
DISCOUNT = 0.5  # gamma of eq. 7 (section IV-B)
EPSILON = 0.1  # exploration rate: not stated in the paper (a choice)


# ALGO LOGIC: fuzzy Q-learning, eqs. 2-7
class FuzzyQLearner:
    """Fuzzy Q-learning for one controlled quantity (paper 000, eqs. 2-7).

    Usage per episode step: ``u = learner.act(x_t)`` (eqs. 2-4), apply ``u``, then
    ``learner.update(r, x_next, terminal)`` (eqs. 5-7). ``learner.greedy(x)`` is the
    learned policy without exploration (for evaluation; it neither learns nor draws
    random numbers).

    Args:
        rule_base: the fuzzy premises over the learner's inputs (25 rules for two inputs
            with five sets each, as in the paper).
        actions: the discrete action set ``A`` shared by all rules (the paper's damping
            values ``{50, 75, 100}`` by default).
        rng: the generator this learner draws its exploration from (owned by the caller).
        learning_rate: ``beta`` of eq. 6, in (0, 1].
        discount: ``gamma`` of eq. 7, in [0, 1).
        epsilon: exploration probability of each rule in eq. 2 (standard meaning), in [0, 1].
        q_init: initial q-value of every (rule, action), or an array ``(n_rules, n_actions)``.
        default_action: index of the action :meth:`greedy` takes in a rule whose q-values tie
            for the maximum (an untrained rule); 0, the first action, unless given.
        name: used in error messages.
    """

    def __init__(self, rule_base: RuleBase, actions: Sequence[float] = PAPER_ACTIONS, *,
                 rng: np.random.Generator, learning_rate: float = LEARNING_RATE,
                 discount: float = DISCOUNT, epsilon: float = EPSILON,
                 q_init: float | np.ndarray = 0.0, default_action: int = 0, name: str = "fql") -> None:
        if not isinstance(rule_base, RuleBase):
            raise ParameterError(f"{name}: rule_base must be a RuleBase, got {type(rule_base).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise ParameterError(f"{name}: rng must be a numpy Generator, got {type(rng).__name__}")
        a = np.asarray(actions, dtype=float)
        if a.ndim != 1 or a.size < 1 or not np.all(np.isfinite(a)):
            raise ParameterError(
                f"{name}: actions must be a non-empty 1-D sequence of finite numbers, got {actions!r}")
        _check_open_closed(f"{name}: learning_rate", learning_rate, 0.0, 1.0)
        _check_number(f"{name}: discount", discount)
        if not 0.0 <= discount < 1.0:
            raise ParameterError(f"{name}: discount = {discount!r} is out of range: allowed [0, 1)")
        self.name = name
        self.rule_base = rule_base
        self.actions = a
        self.actions.flags.writeable = False
        self.rng = rng
        self.learning_rate = float(learning_rate)
        self.discount = float(discount)
        self.epsilon = epsilon  # validated by the property
        shape = (rule_base.n_rules, a.size)
        q0 = np.asarray(q_init, dtype=float)
        if q0.ndim == 0:
            q0 = np.full(shape, float(q0))
        if q0.shape != shape or not np.all(np.isfinite(q0)):
            raise ParameterError(f"{name}: q_init must be a finite number or an array of shape {shape}")
        self.q = q0.copy()
        if isinstance(default_action, bool) or not isinstance(default_action, (int, np.integer)) \
                or not 0 <= default_action < a.size:
            raise ParameterError(f"{name}: default_action = {default_action!r} must be an action index in "
                                 f"[0, {a.size - 1}]")
        self.default_action = int(default_action)
        self._pending: tuple[np.ndarray, np.ndarray] | None = None
        self.last_transition: tuple[np.ndarray, np.ndarray] | None = None
        """``(phi(X_t), chosen action indices)`` of the transition the last :meth:`update` learned from"""

    # -- parameters ---------------------------------------------------------------------
    @property
    def epsilon(self) -> float:
        """Probability that a rule explores (picks a uniformly random action), eq. 2."""
        return self._epsilon

    @epsilon.setter
    def epsilon(self, value: float) -> None:
        _check_number(f"{self.name}: epsilon", value)
        check_range(f"{self.name}: epsilon", value, 0.0, 1.0)
        self._epsilon = float(value)

    @property
    def n_rules(self) -> int:
        return self.rule_base.n_rules

    # -- eqs. 2-4 -----------------------------------------------------------------------
    def act(self, x: np.ndarray | Sequence[float]) -> float:
        """Eq. 2-3: every rule picks an action epsilon-greedily; return ``U_t = sum phi_i a'_i``.

        Remembers ``phi(X_t)`` and the chosen actions for the next :meth:`update`. Always
        draws the same amount of random numbers, whatever ``epsilon`` and the q-values.
        """
        phi = self._phi(x)
        explore = self.rng.random(self.n_rules) < self._epsilon
        random_choice = self.rng.integers(self.actions.size, size=self.n_rules)
        tie_break = self.rng.random(self.q.shape)
        is_best = self.q == self.q.max(axis=1, keepdims=True)
        greedy_choice = np.argmax(np.where(is_best, tie_break, -1.0), axis=1)
        chosen = np.where(explore, random_choice, greedy_choice)
        self._pending = (phi, chosen)
        return float(phi @ self.actions[chosen])

    def greedy(self, x: np.ndarray | Sequence[float]) -> float:
        """The learned policy: ``sum phi_i a*_i`` with ``a*_i = argmax_j q(S_i, a_j)``.

        A rule whose maximum is shared by several actions takes :attr:`default_action` if it
        is among them, else the first of them; no learning, no random draws.
        """
        phi = self._phi(x)
        return float(phi @ self.actions[self.greedy_actions()])

    def greedy_actions(self) -> np.ndarray:
        """Every rule's greedy action index (ties as in :meth:`greedy`), shape ``(n_rules,)``."""
        is_best = self.q == self.q.max(axis=1, keepdims=True)
        return np.where(is_best[:, self.default_action], self.default_action, np.argmax(self.q, axis=1))

    def q_value(self, x: np.ndarray | Sequence[float], chosen: np.ndarray) -> float:
        """Eq. 4: ``Q(X, U) = sum_i phi_i(X) q(S_i, a_chosen_i)`` for per-rule action indices."""
        chosen = np.asarray(chosen)
        if chosen.shape != (self.n_rules,):
            raise ParameterError(f"{self.name}: chosen must hold one action index per rule ({self.n_rules})")
        return float(self._phi(x) @ self.q[np.arange(self.n_rules), chosen])

    def value(self, x: np.ndarray | Sequence[float]) -> float:
        """Eq. 5: ``Q*(X) = sum_i phi_i(X) max_j q(S_i, a_j)``."""
        return float(self._phi(x) @ self.q.max(axis=1))

    # -- eqs. 5-7 -----------------------------------------------------------------------
    def update(self, reward: float, x_next: np.ndarray | Sequence[float], terminal: bool = False) -> float:
        """Eqs. 5-7 for the transition started by the last :meth:`act`; return the TD error.

        Args:
            reward: ``r_{t+1}``.
            x_next: the state ``X_{t+1}`` reached (still validated if ``terminal``).
            terminal: the episode ended at ``X_{t+1}``; then ``Q*(X_{t+1}) = 0``.
        """
        if self._pending is None:
            raise RuntimeError(f"{self.name}: update() needs a preceding act() for this transition")
        _check_number(f"{self.name}: reward", reward)
        phi, chosen = self._pending
        rows = np.arange(self.n_rules)
        q_taken = float(phi @ self.q[rows, chosen])  # eq. 4, with q_t
        next_value = 0.0 if terminal else self.value(x_next)  # eq. 5, with q_t
        if terminal:
            self._phi(x_next)  # same input contract whether or not it is used
        td = float(reward) + self.discount * next_value - q_taken  # eq. 7
        self.q[rows, chosen] += self.learning_rate * td * phi  # eq. 6 (phi-weighted)
        self.last_transition = (phi, chosen)
        self._pending = None
        return td

    def credit(self, transitions: Sequence[tuple[np.ndarray, np.ndarray]], amount: float) -> None:
        """Add a reward of ``amount`` to each of ``transitions`` (``(phi, chosen)`` pairs, as
        :attr:`last_transition` holds after each :meth:`update`), without bootstrapping:
        ``q(S_i, a'_i) += beta * amount * phi_i`` per transition -- eq. 6 with a TD error of
        ``amount``. Used to place a reward that is known only at the end of an episode (the
        success bonus of eq. 9) on the steps that earned it instead of on the last one.
        """
        _check_number(f"{self.name}: amount", amount)
        rows = np.arange(self.n_rules)
        for phi, chosen in transitions:
            self.q[rows, chosen] += self.learning_rate * float(amount) * phi

    def _phi(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.rule_base.n_inputs,):
            names = ", ".join(s.name for s in self.rule_base.inputs)
            raise ParameterError(f"{self.name}: state must be a vector of {self.rule_base.n_inputs} "
                                 f"inputs ({names}), got shape {x.shape}")
        return self.rule_base.firing(x)

    def __repr__(self) -> str:
        return (f"FuzzyQLearner({self.name!r}, {self.rule_base!r}, actions={self.actions.tolist()}, "
                f"beta={self.learning_rate}, gamma={self.discount}, epsilon={self._epsilon})")


# BOILERPLATE: one learner per controlled direction
class DirectionalFQL:
    """One independent :class:`FuzzyQLearner` per controlled direction (paper 000, IV-B).

    "The damping parameters of six directions are optimized separately": each direction has
    its own rule base over its own input pair, its own q-table and its own reward. States
    and rewards are passed as arrays ordered like :attr:`names`.

    Args:
        learners: direction name -> learner, in the order states and actions are listed.
    """

    def __init__(self, learners: Mapping[str, FuzzyQLearner]) -> None:
        if not learners or not all(isinstance(v, FuzzyQLearner) for v in learners.values()):
            raise ParameterError("learners must be a non-empty mapping of name -> FuzzyQLearner")
        self.learners = dict(learners)
        self.names = tuple(self.learners)

    @classmethod
    def build(cls, input_ranges: Mapping[str, Sequence[tuple[float, float]]], *,
              rng: np.random.Generator, n_sets: int = 5,
              actions: Sequence[float] = PAPER_ACTIONS,
              input_names: Mapping[str, Sequence[str]] | None = None,
              **learner_kwargs) -> DirectionalFQL:
        """Learners with ``n_sets`` uniform triangular sets on each input range.

        Args:
            input_ranges: direction -> one ``(lo, hi)`` per input (SI units of that input),
                e.g. ``{"rx": [(-0.05, 0.05), (-2.0, 2.0)]}`` for ``{V_rx [rad/s], M_x [N m]}``.
            rng: one generator shared by all learners (they draw in :attr:`names` order).
            n_sets: triangular sets per input (5 in the paper: 25 rules per direction).
            actions: the action set of every learner.
            input_names: optional direction -> input names, for error messages.
            **learner_kwargs: passed to every :class:`FuzzyQLearner`.
        """
        learners = {}
        for direction, ranges in input_ranges.items():
            names = (input_names or {}).get(direction) or [f"{direction}.in{k}" for k in range(len(ranges))]
            if len(names) != len(ranges):
                raise ParameterError(f"{direction}: {len(names)} input names for {len(ranges)} inputs")
            sets = []
            for name, rng_k in zip(names, ranges):
                if len(rng_k) != 2:
                    raise ParameterError(f"{name}: input range must be a (lo, hi) pair, got {rng_k!r}")
                sets.append(TriangularSets.uniform(rng_k[0], rng_k[1], n_sets, name=name))
            learners[direction] = FuzzyQLearner(RuleBase(sets), actions, rng=rng, name=direction,
                                                **learner_kwargs)
        return cls(learners)

    def __len__(self) -> int:
        return len(self.names)

    def __getitem__(self, name: str) -> FuzzyQLearner:
        return self.learners[name]

    @property
    def epsilon(self) -> float:
        """The exploration rate (set on all learners at once)."""
        values = {lr.epsilon for lr in self.learners.values()}
        if len(values) != 1:
            raise RuntimeError("learners have different epsilons; read them one by one")
        return values.pop()

    @epsilon.setter
    def epsilon(self, value: float) -> None:
        for lr in self.learners.values():
            lr.epsilon = value

    def act(self, states: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
        """Eqs. 2-3 for every direction: the global actions ``U_t``, shape ``(len(self),)``."""
        states = self._states(states)
        return np.array([lr.act(s) for lr, s in zip(self.learners.values(), states)])

    def greedy(self, states: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
        """The learned policy of every direction, shape ``(len(self),)``."""
        states = self._states(states)
        return np.array([lr.greedy(s) for lr, s in zip(self.learners.values(), states)])

    def update(self, rewards: float | Sequence[float], next_states: np.ndarray | Sequence[Sequence[float]],
               terminal: bool = False) -> np.ndarray:
        """Eqs. 5-7 for every direction; ``rewards`` is one per direction or one shared scalar."""
        next_states = self._states(next_states)
        r = np.asarray(rewards, dtype=float)
        if r.ndim == 0:
            r = np.full(len(self), float(r))
        if r.shape != (len(self),):
            raise ParameterError(f"rewards must be a scalar or {len(self)} values "
                                 f"({', '.join(self.names)}), got shape {r.shape}")
        return np.array([lr.update(ri, s, terminal)
                         for lr, ri, s in zip(self.learners.values(), r, next_states)])

    def last_transitions(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Every direction's :attr:`FuzzyQLearner.last_transition`, in :attr:`names` order."""
        return [lr.last_transition for lr in self.learners.values()]

    def credit(self, transitions: Sequence[Sequence[tuple[np.ndarray, np.ndarray]]],
               amounts: float | Sequence[float]) -> None:
        """:meth:`FuzzyQLearner.credit` for every direction: ``transitions`` one list per step of
        :meth:`last_transitions`, ``amounts`` one per direction or one shared scalar."""
        a = np.broadcast_to(np.asarray(amounts, dtype=float), (len(self),))
        for k, lr in enumerate(self.learners.values()):
            lr.credit([step[k] for step in transitions], float(a[k]))

    def q_tables(self) -> dict[str, np.ndarray]:
        """A copy of every direction's q-table (for saving a learned policy)."""
        return {n: lr.q.copy() for n, lr in self.learners.items()}

    def _states(self, states: np.ndarray | Sequence[Sequence[float]]) -> list[np.ndarray]:
        if isinstance(states, Mapping):
            missing = [n for n in self.names if n not in states]
            if missing:
                raise ParameterError(f"states has no entry for direction {missing[0]!r}")
            return [np.asarray(states[n], dtype=float) for n in self.names]
        if len(states) != len(self):
            raise ParameterError(f"states must hold one state per direction "
                                 f"({', '.join(self.names)}), got {len(states)}")
        return [np.asarray(s, dtype=float) for s in states]


def state_inputs(twist: np.ndarray | Sequence[float], wrench: np.ndarray | Sequence[float],
                 depth: float | None = None) -> np.ndarray:
    """The state pair of every direction, shape ``(6, 2)``: ``(V_j, F_j)`` in :data:`peginhole.axes.AXES` order;
    with ``depth`` given, ``(6, 3)``: ``(V_j, F_j, depth)`` (the same third input for all six).

    Section IV-B gives the state of ``B_d^rx`` as ``{V_rx, M_x}`` and says "the other
    directions' parameters are similar"; read literally, direction ``j`` uses its own velocity
    and its own wrench component: ``{V_x, F_x}``, ..., ``{V_rz, M_z}``. Fig. 5 lists the
    force/moment inputs of the *reward* system per direction
    (:func:`peginhole.learn.fuzzy_reward.fig5_inputs`); direction ``j``'s own wrench
    component is always one of its two Fig. 5 inputs (``B_d^rx``: ``F_y, M_x``), so this
    reading agrees with both passages.

    Args:
        twist: ``[Vx, Vy, Vz, Vrx, Vry, Vrz]`` in [m/s] and [rad/s].
        wrench: ``[Fx, Fy, Fz, Mx, My, Mz]`` in [N] and [N m].
        depth: an extra input shared by all directions (not in the paper's state; e.g. the
            insertion depth as a fraction of the goal depth), or None.
    """
    v = np.asarray(twist, dtype=float)
    f = np.asarray(wrench, dtype=float)
    if v.shape != (6,) or f.shape != (6,):
        raise ParameterError(
            f"twist and wrench must have 6 components each, got shapes {v.shape} and {f.shape}")
    if depth is None:
        return np.stack([v, f], axis=1)
    _check_number("depth", depth)
    return np.stack([v, f, np.full(6, float(depth))], axis=1)


def linear_epsilon(episode: int, start: float, end_episode: int) -> float:
    """An exploration schedule that ends: ``start`` at episode 0, falling linearly to 0 at
    episode ``end_episode`` and 0 from there on (0-based ``episode``). The schedule is fixed in
    episodes, so the first episodes of a long run explore exactly as a short run does.

    Args:
        episode: the episode about to run, ``>= 0``.
        start: epsilon of the first episode, in [0, 1].
        end_episode: the first episode without exploration, ``>= 1``.
    """
    for name, v in (("episode", episode), ("end_episode", end_episode)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ParameterError(f"{name} = {v!r} must be an integer")
    if episode < 0:
        raise ParameterError(f"episode = {episode!r} must be >= 0")
    if end_episode < 1:
        raise ParameterError(f"end_episode = {end_episode!r} must be >= 1")
    _check_number("start", start)
    check_range("start", start, 0.0, 1.0)
    return float(start * max(0.0, 1.0 - episode / end_episode))


def percentile_ranges(samples: np.ndarray | Sequence[Sequence[float]], lo: float, hi: float,
                      *, names: Sequence[str] | None = None) -> list[tuple[float, float]]:
    """Input ranges for :meth:`DirectionalFQL.build` from observed inputs: the ``lo``-th and
    ``hi``-th percentiles of every column of ``samples`` (one row per observed state).

    With five uniform sets on each range, the outer set centres sit on these percentiles,
    so ``hi - lo`` percent of the observed values fall between them and the rest in the end
    sets (inputs outside a range are clipped to its end sets).

    Args:
        samples: ``(n, k)`` observed values of ``k`` inputs.
        lo, hi: percentiles, ``0 <= lo < hi <= 100``.
        names: input names for error messages.
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim != 2 or x.shape[0] < 2 or not np.all(np.isfinite(x)):
        raise ParameterError(f"samples must be a finite (n >= 2, k) array of observed inputs, got shape {x.shape}")
    _check_number("lo", lo)
    _check_number("hi", hi)
    if not 0.0 <= lo < hi <= 100.0:
        raise ParameterError(f"percentiles lo = {lo!r}, hi = {hi!r} must satisfy 0 <= lo < hi <= 100")
    names = list(names) if names is not None else [f"input {k}" for k in range(x.shape[1])]
    out = []
    for k, name in enumerate(names):
        a, b = np.percentile(x[:, k], [lo, hi])
        if not b > a:
            raise ParameterError(f"{name}: its {lo:g}th and {hi:g}th percentiles are equal ({a!r}); "
                                 "the samples do not vary, so no range can be set from them")
        out.append((float(a), float(b)))
    return out


def _check_number(name: str, value: float) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not np.isfinite(value):
        raise ParameterError(f"{name} = {value!r} must be a finite number")


def _check_open_closed(name: str, value: float, lo: float, hi: float) -> None:
    _check_number(name, value)
    if not lo < value <= hi:
        raise ParameterError(f"{name} = {value!r} is out of range: allowed ({lo}, {hi}]")
