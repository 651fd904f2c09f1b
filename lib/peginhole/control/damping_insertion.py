"""Paper 000's inserting phase as one control loop (Sections III-B, IV-B): an insertion episode
under a damping policy on the variable-impedance env of eq. (1)
(:class:`peginhole.envs.impedance.VariableImpedanceWrapper` over ``peginhole/Insert-v0``),
optionally learning by fuzzy Q-learning (eqs. 2-7, :mod:`peginhole.learn.fql`) from the fuzzy
reward (eqs. 8-9, Table 2, Fig. 5, :mod:`peginhole.learn.fuzzy_reward`).

The paper's learner sees ``X = {V, F_e}`` and is rewarded ``r1 + r2`` with the success bonus
``r1`` on the last step. Two variants of the learning signal, used as sensitivity arms by
notebook 02, are options of :func:`rollout`:

- ``depth_input``: the insertion depth (a fraction of the goal depth, clipped to [0, 1]) as a
  third input of every direction's state (the reward depends on the depth, the paper's state
  does not carry it);
- ``bonus_credit = "every step"``: the success bonus ``r1`` of a successful episode of ``k``
  steps is credited as ``r1 / k`` to every step's transition at the episode's end
  (:meth:`peginhole.learn.fql.DirectionalFQL.credit`) instead of as a reward of the last step:
  the same total, placed on all the steps that earned it.

A failure penalty on an unsafe step is part of the reward
(:attr:`peginhole.learn.fuzzy_reward.FuzzyReward.failure_penalty`). The accumulated reward an
:class:`Episode` reports is always the paper's, ``sum (r1 + r2)`` averaged over the six
directions, whatever the learner was credited, so that the arms are measured alike.

Units: SI (m, N, N m, s) except where a name says ``_mm``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError
from peginhole.learn.fql import DirectionalFQL, state_inputs
from peginhole.learn.fuzzy_reward import GRADE_CENTRES, FuzzyReward, fig5_inputs

BONUS_CREDITS = ("last step", "every step")
"""where the learner is credited the success bonus r1 (the paper: the last step)"""


@dataclass
class Episode:
    """What one insertion episode leaves behind (SI unless the name says otherwise)."""

    steps: int  # assembly steps: the steps to success, or k_max (the cap) if the episode failed
    steps_run: int  # steps actually run (fewer than steps if a safety bound ended a failed episode)
    success: bool
    unsafe: bool  # some step broke the safety bound
    reward: float  # the paper's reward r1 + r2, summed over steps and averaged over the six directions
    depth_mm: np.ndarray  # (steps_run + 1,) depth at each step boundary
    damping: np.ndarray  # (steps_run, 6) SI damping applied
    wrench: np.ndarray  # (periods, 6) wrench at the TCP every control period
    peak_force: float  # [N] largest |F| at the TCP
    peak_moment: float  # [N m] largest |M| at the TCP
    states: np.ndarray  # (steps_run, 6, 2 or 3) the FQL state at which each step's damping was chosen
    step_peak: np.ndarray  # (steps_run, 6) largest |wrench component| of each step [N, N m]
    step_delta: np.ndarray  # (steps_run,) downward translation of each step [m]
    step_depth: np.ndarray  # (steps_run,) depth at the end of each step, clipped at 0 [m]
    rewards: np.ndarray  # (steps_run, 6) the paper's reward r1 + r2 of each direction
    contact_cost: float  # reward lost to the contact grade: sum over steps of mean_j [r2(VG contact) - r2]
    frames: list | None = None


def fql_state(info: dict, goal_depth: float, depth_input: bool) -> np.ndarray:
    """The FQL state of every direction from a wrapper ``info``: ``(V_j, F_j)`` (Section IV-B),
    plus the depth as a fraction of ``goal_depth`` [m] (clipped to [0, 1]) with ``depth_input``."""
    depth = None
    if depth_input:
        depth = float(np.clip(info["depth_mm"] * 1e-3 / goal_depth, 0.0, 1.0))
    return state_inputs(info["twist"], info["wrench_tcp"], depth)


def constant_policy(damping: Sequence[float]) -> Callable[[np.ndarray], np.ndarray]:
    """The constant impedance controller: the SI ``damping`` whatever the state."""
    b = np.asarray(damping, dtype=float)
    return lambda state: b


# ALGO LOGIC: one insertion, acting and (optionally) learning every step
def rollout(env, policy: Callable[[np.ndarray], np.ndarray], reward: FuzzyReward, *,
            seed: int | None, tilt_deg: float = 0.0, learner: DirectionalFQL | None = None,
            render: bool = False, resume: bool = False, depth_input: bool = False,
            bonus_credit: str = "last step") -> Episode:
    """One insertion from the fixed start (peg over the hole, rotated ``tilt_deg`` about x), or,
    with ``resume``, from wherever the env is now (after an approach and a search; no reset).

    ``policy(states)`` maps the FQL states (6, 2), or (6, 3) with ``depth_input``, to six SI
    dampings. With ``learner`` given, each step is also a fuzzy Q-learning update (eqs. 5-7)
    with each direction's reward: ``r2`` from Table 2 over the depth, the step's downward
    translation and that direction's Fig. 5 force and moment (the step's peak magnitudes),
    minus the reward's failure penalty on an unsafe step, plus ``r1`` on success as
    ``bonus_credit`` says.
    """
    if bonus_credit not in BONUS_CREDITS:
        raise ParameterError(f"bonus_credit = {bonus_credit!r} is not allowed: choose {', '.join(BONUS_CREDITS)}")
    if resume:
        _, info = env.continue_episode()
    else:
        _, info = env.reset(seed=seed, options={"tilt_deg": (tilt_deg, 0.0), "offset_mm": (0.0, 0.0)})
    goal = reward.goal_depth
    state = fql_state(info, goal, depth_input)
    depths, dampings, wrenches, frames = [info["depth_mm"]], [], [info["wrench_tcp"][None]], []
    states, peaks, deltas, step_depths, rewards, transitions = [], [], [], [], [], []
    total = contact_cost = 0.0
    unsafe = False
    if render:
        frames.append(env.render())
    while True:
        states.append(state)
        b = np.asarray(policy(state), dtype=float)
        _, _, terminated, truncated, info = env.step(b.astype(np.float32))
        k = info["steps"]
        state = fql_state(info, goal, depth_input)
        peak = np.abs(info["trace"]["wrench_tcp"]).max(axis=0)
        force, moment = fig5_inputs(peak)
        depth = max(info["depth_mm"], 0.0) * 1e-3
        r2 = reward.r2(depth, info["step_mm"] * 1e-3, force, moment)
        r1 = reward.r1(k) if info["success"] else 0.0
        unsafe = unsafe or bool(info["unsafe"])
        if learner is not None:  # eq. 8 with the reward's failure penalty, the bonus where credited
            signal = reward.reward(depth, info["step_mm"] * 1e-3, force, moment, k=k, unsafe=bool(info["unsafe"]),
                                   success=bool(info["success"]) and bonus_credit == "last step")
            learner.update(signal, state, terminal=bool(terminated))
            transitions.append(learner.last_transitions())
        total += float(np.mean(r2 + r1))
        motion = reward.motion_grade(depth, info["step_mm"] * 1e-3)
        contact_cost += float(np.mean(reward.combine(motion, GRADE_CENTRES[-1]) - r2))
        peaks.append(peak)
        deltas.append(info["step_mm"] * 1e-3)
        step_depths.append(depth)
        rewards.append(r2 + r1)
        depths.append(info["depth_mm"])
        dampings.append(info["damping"])
        wrenches.append(info["trace"]["wrench_tcp"])
        if render:
            frames.append(env.render())
        if terminated or truncated:
            break
    if learner is not None and bonus_credit == "every step" and info["success"]:
        learner.credit(transitions, reward.r1(k) / k)
    w = np.concatenate(wrenches)
    return Episode(steps=k if info["success"] else int(env.max_steps), steps_run=k, success=bool(info["success"]),
                   unsafe=unsafe, reward=total,
                   depth_mm=np.array(depths), damping=np.array(dampings), wrench=w,
                   peak_force=float(np.linalg.norm(w[:, :3], axis=1).max()),
                   peak_moment=float(np.linalg.norm(w[:, 3:], axis=1).max()), states=np.array(states),
                   step_peak=np.array(peaks), step_delta=np.array(deltas), step_depth=np.array(step_depths),
                   rewards=np.array(rewards), contact_cost=contact_cost, frames=frames or None)


__all__ = ["BONUS_CREDITS", "Episode", "constant_policy", "fql_state", "rollout"]
