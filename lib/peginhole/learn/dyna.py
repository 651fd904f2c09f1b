"""DDPG helped by a fitted dynamics model: Dyna-DDPG and BE-DDPG (paper 001, section IV-C.3).

Paper 001 compares FLDVTSP-DDPG with "Dyna-DDPG [24], BE-DDPG (DDPG with better exploration based
on dynamic model)", both learning from a model fitted on the replay buffer ``D = {(s_t, a_t,
s_{t+1})}``. It gives no further detail; the authors' public code (summarised in
``papers/NOTES.md``) does this, and we follow it:

- **Dyna** (``scheme="dyna"``, Sutton 1991): after ``warmup_episodes`` real episodes, at the end of
  every episode the dynamics and reward models are refitted on all real transitions, then
  ``n_rollouts`` imagined rollouts of ``rollout_length`` steps are added to the replay buffer and
  ``extra_updates`` extra gradient steps are taken (code: 30 episodes, 5 × 50, 60). Imagined
  rollouts start from real states drawn uniformly from the buffer and follow the current actor
  plus Gaussian noise of ``action_noise_std``.
- **BE** (``scheme="branch"``, "better exploration"): the paper names the idea only; the authors'
  code variant "adds 5-10 model-predicted transitions per real step". So after the warm-up, at
  every real step ``branches_per_step`` one-step transitions from the real state are added, with
  the executed action perturbed by Gaussian noise of ``action_noise_std``: the model answers
  "what if I had acted a little differently here", which widens exploration around visited states
  at no cost in real steps. The model is refitted at the end of every episode as in Dyna.

Both are one callback, :class:`ImaginedTransitions`, over SB3's DDPG with
:class:`FlaggedReplayBuffer`, which records for every entry whether it was imagined and its step
inside the episode (the time index the time-varying model needs). The simulator is never stepped
for imagination. Actions everywhere are SB3's buffer actions (scaled to [-1, 1]). The reward of an
imagined step comes from ``reward_fn(s, a, s')`` (or ``reward_fn(s, a, s', t)``, ``t`` the step index of
``s`` inside the episode, for a reward that depends on time, e.g. eq. 11) when given, else from a ridge-regression reward
model on ``[s, a, s']`` fitted with the dynamics (the authors' code fits "dynamics + reward");
imagined steps end an episode only through ``done_fn(s, a, s')`` (none when not given). Predicted
states are clipped to the observation space.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback

from peginhole.config import ParameterError, check_number, check_range
from peginhole.learn.dynamics import DynamicsModel, ridge_affine


# ----------------------------------------------------------------------------- replay buffer
class FlaggedReplayBuffer(ReplayBuffer):
    """SB3's :class:`ReplayBuffer` that also records, per entry, ``imagined`` (``True`` for model
    transitions) and ``times`` (the step index inside the real episode). One env only."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        if self.n_envs != 1:
            raise ParameterError(f"n_envs = {self.n_envs} must be 1 for FlaggedReplayBuffer")
        if self.optimize_memory_usage:
            raise ParameterError("optimize_memory_usage must be False for FlaggedReplayBuffer "
                                 "(an imagined next state has no slot of its own otherwise)")
        self.imagined = np.zeros(self.buffer_size, dtype=bool)
        self.times = np.zeros(self.buffer_size, dtype=np.int64)
        self.episode_step = 0
        """the step index of the next real transition"""

    def add(self, obs, next_obs, action, reward, done, infos) -> None:
        """A real transition (called by SB3)."""
        self.imagined[self.pos] = False
        self.times[self.pos] = self.episode_step
        super().add(obs, next_obs, action, reward, done, infos)
        self.episode_step = 0 if bool(np.asarray(done).reshape(-1)[0]) else self.episode_step + 1

    def add_imagined(self, obs, next_obs, action, reward, done, times) -> None:
        """Model transitions, one row each (``obs`` ``(k, n)``, ``reward``, ``done``, ``times`` ``(k,)``)."""
        for i in range(len(obs)):
            self.imagined[self.pos] = True
            self.times[self.pos] = int(times[i])
            super().add(obs[i:i + 1], next_obs[i:i + 1], action[i:i + 1], np.array([reward[i]]),
                        np.array([done[i]]), [{}])

    def _valid(self) -> np.ndarray:
        n = self.buffer_size if self.full else self.pos
        return np.arange(n)

    def real_transitions(self) -> tuple[np.ndarray, ...]:
        """``(states, actions, next_states, times, rewards)`` of the real entries held."""
        idx = self._valid()
        idx = idx[~self.imagined[idx]]
        return (self.observations[idx, 0].astype(float), self.actions[idx, 0].astype(float),
                self.next_observations[idx, 0].astype(float), self.times[idx], self.rewards[idx, 0].astype(float))

    @property
    def n_imagined(self) -> int:
        """Imagined entries currently held."""
        return int(self.imagined[self._valid()].sum())


# ----------------------------------------------------------------------------- reward model
class LinearReward:
    """``r ≈ wᵀ[s, a, s'] + b`` by ridge least squares (per-sample ridge ``ridge``)."""

    def __init__(self, ridge: float = 1e-6):
        self.ridge = ridge
        self.w = self.b = None

    def fit(self, s, a, s2, r) -> "LinearReward":
        self.w, self.b = ridge_affine(np.hstack([s, a, s2]), np.asarray(r, float)[:, None], self.ridge)
        return self

    def __call__(self, s, a, s2) -> np.ndarray:
        return (np.hstack([s, a, s2]) @ self.w + self.b)[:, 0]


def _positional_arity(fn) -> int:
    """Positional parameters ``fn`` takes (a large number for ``*args``)."""
    import inspect

    params = inspect.signature(fn).parameters.values()
    if any(p.kind is p.VAR_POSITIONAL for p in params):
        return 99
    return sum(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) for p in params)


# ----------------------------------------------------------------------------- settings
@dataclass
class ImaginationSettings:
    """How a fitted model feeds DDPG (defaults: the authors' code's Dyna numbers)."""

    scheme: str = "dyna"
    """'dyna' (imagined rollouts after each episode) or 'branch' (BE: model steps per real step)"""
    warmup_episodes: int = 30
    """real episodes before the model is first fitted"""
    n_rollouts: int = 5
    """Dyna: imagined rollouts after each episode"""
    rollout_length: int = 50
    """Dyna: steps per imagined rollout"""
    extra_updates: int = 60
    """Dyna: extra gradient steps after each imagination (0: none)"""
    branches_per_step: int = 5
    """BE: model transitions added per real step"""
    action_noise_std: float = 0.2
    """Gaussian noise on imagined actions, in the scaled action space [-1, 1]"""
    refit_every: int = 1
    """refit the models every this many episodes after the warm-up"""

    def __post_init__(self):
        if self.scheme not in ("dyna", "branch"):
            raise ParameterError(f"scheme = {self.scheme!r} is not allowed: choose from ['dyna', 'branch']")
        for name, lo in (("warmup_episodes", 1), ("n_rollouts", 1), ("rollout_length", 1), ("extra_updates", 0),
                         ("branches_per_step", 1), ("refit_every", 1)):
            check_number(name, getattr(self, name), integer=True)
            check_range(name, getattr(self, name), lo)
        check_range("action_noise_std", self.action_noise_std, 0.0)


# ----------------------------------------------------------------------------- ALGO LOGIC: imagination
class ImaginedTransitions(BaseCallback):
    """Adds model transitions to an SB3 off-policy learner's :class:`FlaggedReplayBuffer`.

    Args:
        model: the dynamics model (refitted in place on the real transitions).
        settings: :class:`ImaginationSettings`.
        seed: seed of the callback's own generator (start states, imagined action noise).
        reward_fn: ``reward_fn(s, a, s') -> r`` or ``reward_fn(s, a, s', t) -> r`` on batches (``t``:
            the step index of ``s`` inside its episode); ``None``: a fitted :class:`LinearReward`.
        done_fn: ``done_fn(s, a, s') -> bool`` on batches; ``None``: imagined steps never terminate.
    """

    def __init__(self, model: DynamicsModel, settings: ImaginationSettings, seed: int = 0,
                 reward_fn: Callable | None = None, done_fn: Callable | None = None):
        super().__init__()
        if not isinstance(model, DynamicsModel):
            raise ParameterError(f"model must be a DynamicsModel, got {type(model).__name__}")
        if not isinstance(settings, ImaginationSettings):
            raise ParameterError(f"settings must be an ImaginationSettings, got {type(settings).__name__}")
        check_number("seed", seed, integer=True)
        self.dynamics, self.settings = model, settings
        self.reward_fn, self.done_fn = reward_fn, done_fn
        self._reward_takes_time = reward_fn is not None and _positional_arity(reward_fn) >= 4
        self.rng = np.random.default_rng(seed)
        self.reward_model = None
        self.episodes = 0
        self.fits = 0
        self.n_imagined = 0
        """imagined transitions added so far"""
        self.n_real = 0
        """real env steps seen so far"""
        self._episode_ended = False

    def _on_training_start(self) -> None:
        if not isinstance(self.model.replay_buffer, FlaggedReplayBuffer):
            raise ParameterError("the learner's replay_buffer_class must be FlaggedReplayBuffer")
        if self.model.get_vec_normalize_env() is not None:
            # the buffer holds raw observations, the actor sees normalised ones: imagination would mix them
            raise ParameterError("env must not be wrapped in VecNormalize for ImaginedTransitions "
                                 "(normalise inside the env instead)")

    @property
    def ready(self) -> bool:
        return self.fits > 0

    def _refit(self) -> None:
        s, a, s2, t, r = self.model.replay_buffer.real_transitions()
        self.dynamics.fit(s, a, s2, t)
        if self.reward_fn is None:
            self.reward_model = LinearReward().fit(s, a, s2, r)
        self.fits += 1

    def _reward_done(self, s, a, s2, t):
        if self._reward_takes_time:
            r = self.reward_fn(s, a, s2, t)
        else:
            r = (self.reward_fn or self.reward_model)(s, a, s2)
        d = np.zeros(len(s), bool) if self.done_fn is None else np.asarray(self.done_fn(s, a, s2), bool)
        return np.asarray(r, float).reshape(len(s)), d.reshape(len(s))

    def _actor(self, s: np.ndarray) -> np.ndarray:
        import torch

        with torch.no_grad():
            a = self.model.actor(self.model.policy.obs_to_tensor(s.astype(np.float32))[0]).cpu().numpy()
        return a.astype(float)

    def _noisy(self, a: np.ndarray) -> np.ndarray:
        return np.clip(a + self.settings.action_noise_std * self.rng.standard_normal(a.shape), -1.0, 1.0)

    def _predict(self, s, a, t) -> np.ndarray:
        # a prediction outside the observation space is no state the env can be in: clip it there
        space = self.model.observation_space
        return np.clip(self.dynamics.predict(s, a, t), space.low, space.high)

    def _add(self, s, a, s2, t):
        r, d = self._reward_done(s, a, s2, t)
        self.model.replay_buffer.add_imagined(s, s2, a, r, d, t)
        self.n_imagined += len(s)
        return d

    def _dyna_rollouts(self) -> None:
        cfg = self.settings
        s, _, _, t, _ = self.model.replay_buffer.real_transitions()
        pick = self.rng.integers(len(s), size=cfg.n_rollouts)
        x, tt = s[pick], t[pick]
        alive = np.ones(cfg.n_rollouts, bool)
        for _ in range(cfg.rollout_length):
            a = self._noisy(self._actor(x[alive]))
            x2 = self._predict(x[alive], a, tt[alive])
            d = self._add(x[alive], a, x2, tt[alive])
            x[alive], tt[alive] = x2, tt[alive] + 1
            alive[np.flatnonzero(alive)[d]] = False
            if not alive.any():
                break
        if cfg.extra_updates:
            self.model.train(gradient_steps=cfg.extra_updates, batch_size=self.model.batch_size)

    def _on_step(self) -> bool:
        self.n_real += 1
        cfg = self.settings
        if cfg.scheme == "branch" and self.ready:
            s = np.repeat(np.asarray(self.model._last_obs, float).reshape(1, -1), cfg.branches_per_step, 0)
            a0 = np.asarray(self.locals["buffer_actions"], float).reshape(1, -1)
            a = self._noisy(np.repeat(a0, cfg.branches_per_step, 0))
            t = np.full(cfg.branches_per_step, self.model.replay_buffer.episode_step)
            self._add(s, a, self._predict(s, a, t), t)
        if bool(np.asarray(self.locals["dones"]).reshape(-1)[0]):
            self.episodes += 1
            after = self.episodes - cfg.warmup_episodes
            self._episode_ended = after >= 0 and after % cfg.refit_every == 0
        return True

    def _on_rollout_end(self) -> None:
        # called after SB3 has stored the step's transition, so the finished episode is complete
        if self._episode_ended:
            self._episode_ended = False
            self._refit()
            if self.settings.scheme == "dyna":
                self._dyna_rollouts()

    def summary(self) -> dict[str, Any]:
        """Counts for the record: real steps, imagined transitions, model fits."""
        return {"real_steps": self.n_real, "imagined": self.n_imagined, "fits": self.fits,
                "episodes": self.episodes}


__all__ = ["FlaggedReplayBuffer", "ImaginationSettings", "ImaginedTransitions", "LinearReward"]
