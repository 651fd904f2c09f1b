"""Notebook 02 (paper 000, inserting phase and entire process): its parameters and the thin
composition functions its cells call.

Mechanisms live elsewhere: the eq. (1) controller and its damping action space in
:mod:`peginhole.envs.impedance` (over ``peginhole/Insert-v0``), fuzzy Q-learning (eqs. 2-7)
in :mod:`peginhole.learn.fql`, the reward (eqs. 8-9, Table 2, Fig. 5) in
:mod:`peginhole.learn.fuzzy_reward`. This module wires them into the paper's experiments:

- :func:`rollout` -- one insertion episode with any damping policy ``policy(twist, wrench)``;
- :func:`baseline_rollouts`, :func:`calibrate` -- the open choices set from the constant
  controller's rollouts at run time: FQL input ranges (percentiles of the observed states),
  the reward's force and moment scales (percentile of the step loads) and the neutral
  initial q-values (mean reward / (1 - gamma));
- :func:`best_fixed_damping` -- the best constant damping within the action set (coordinate
  search), the ceiling a learner of this action set could reach;
- :func:`train_and_evaluate_seed` -- one learning seed: FQL training from the fixed start
  (Fig. 10) with greedy evaluation episodes kept apart, then the greedy policy, the constant
  controller and the best fixed damping over the tilt sweep (Figs. 11-12);
- :func:`damping_sweep` -- constant damping scaled around the baseline: steps and peak force
  (the damping-unit check);
- :func:`convergence_episode`, :func:`early_late` -- the Fig. 10 claim tests.

Units: SI at every function boundary (m, N, N m, s, rad); ``Config`` fields carry their unit in
the name (``_mm``, ``_deg``, ``_n``) because papermill parameters are literals a reader types.
Damping values in ``Config`` are in the paper's (unitless) numbers, converted once by
:func:`peginhole.envs.impedance.paper_gains_to_si`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

import peginhole  # noqa: F401  (registers the envs)
from peginhole.axes import AXES
from peginhole.config import NotebookConfig, ParameterError, bounded
from peginhole.envs.impedance import VariableImpedanceWrapper, paper_gains_to_si
from peginhole.learn.fql import DirectionalFQL, linear_epsilon, percentile_ranges, state_inputs
from peginhole.learn.fuzzy_reward import GRADE_CENTRES, FuzzyReward, fig5_inputs
from peginhole import stats
from peginhole.ledger import paper_value
from peginhole.seeding import seed_everything

# the paper's method settings (defaults of Config)
PAPER_CONSTANT_B = (500.0, 500.0, 500.0, 75.0, 75.0, 75.0)  # IV-B; 5 values printed, 6th = 75
PAPER_ACTIONS_RX = (50.0, 75.0, 100.0)  # IV-B, the example direction r_x
GIF_FPS = 12.5  # [frames/s] of the insertion animations (80 ms per assembly step shown)
# the paper's results, read from the claim ledger (data/paper_claims.yaml): annotations
PAPER_CONVERGENCE = int(paper_value("p1.fig10.convergence_episodes"))  # [episodes] Fig. 10
PAPER_STEPS_REDUCTION = paper_value("p1.fig10.steps_reduction")  # [-] fraction
PAPER_REWARD_INCREASE = paper_value("p1.fig10.reward_increase")  # [-] fraction

# The FQL input ranges, the reward's force and moment scales and the initial q-values are not
# typed here: :func:`calibrate` sets them at run time from the constant controller's rollouts
# (the paper's were "determined according to prior knowledge").
INPUT_NAMES = {d: (f"V_{d}", ("F_" if d in "xyz" else "M_") + d[-1]) for d in AXES}


@dataclass
class Config(NotebookConfig):
    """Parameters of notebook 02 (mirrors its ``parameters`` cell)."""

    seeds: int = bounded(5, 1, 50)
    """independent learning seeds (0, 1, ..., seeds-1); every mean and CI is over these"""
    episodes: int = bounded(240, 4, 2000)
    """FQL training episodes per seed (paper: converged after ~160; 1.5 x that shows where the curve settles)"""
    k_max: int = bounded(50, 5, 500)
    """maximum assembly steps per episode (paper: 50)"""
    hold_steps: int = bounded(4, 1, 50)
    """control periods (8 ms each) that one assembly step holds its damping"""
    goal_depth_mm: float = bounded(36.0, 1.0, 38.0)
    """insertion depth counted as success [mm] (paper: 36 mm)"""
    clearance_mm: float = bounded(1.0, 0.02, 5.0)
    """diametral clearance [mm] (paper: 1 mm)"""
    train_tilt_deg: float = bounded(4.0, 0.0, 10.0)
    """fixed initial rotation about x in training [deg] (paper: "small"; authors' code: 4)"""
    new_tilt_deg: float = bounded(8.0, 0.0, 10.0)
    """the larger initial rotation of Fig. 12 [deg] (fixed as twice the training tilt)"""
    tilt_sweep_deg: list[float] = bounded([2.0, 6.0, 8.0, 10.0], 0.0, 10.0)
    """initial rotations about x at which both controllers are tested [deg]"""
    force_target_n: float = bounded(15.0, 1.0, 60.0)
    """insertion force of the z impedance loop [N] (authors' code: 15 N)"""
    force_limit_n: float = bounded(80.0, 5.0, 500.0)
    """safety bound on any force component [N]; beyond it the episode ends as a failure"""
    torque_limit_nm: float = bounded(5.0, 0.1, 50.0)
    """safety bound on any moment component [N m]"""
    constant_b: list[float] = bounded(list(PAPER_CONSTANT_B), 1.0, 1e5)
    """the constant-impedance baseline B_d, paper numbers [x, y, z, rx, ry, rz]"""
    action_scale_rot: list[float] = bounded([2 / 3, 1.0, 4 / 3], 0.05, 20.0)
    """rx, ry, rz damping action set: these factors times the baseline 75, the paper's {50, 75, 100}"""
    action_scale_trans: list[float] = bounded([0.8, 1.0, 4 / 3], 0.05, 20.0)
    """x, y, z damping action set: these factors times the baseline 500 (lowest: the contact-stability bound)"""
    inertia: float = bounded(0.008, 1e-5, 10.0)
    """M_d of eq. (1) in every direction, paper number (paper: 0.008)"""
    lever_m: float = bounded(0.1, 0.01, 1.0)
    """lever [m] that turns the paper's rotational gains into SI (B_rot is B times lever^2)"""
    learning_rate: float = bounded(0.3, 1e-3, 1.0)
    """beta of eq. 6 (paper: 0.3)"""
    discount: float = bounded(0.5, 0.0, 0.99)
    """gamma of eq. 7 (paper: 0.5)"""
    epsilon_start: float = bounded(0.2, 0.0, 1.0)
    """exploration probability of each rule in the first training episode, standard meaning (paper: not stated)"""
    explore_fraction: float = bounded(0.5, 0.01, 1.0)
    """exploration falls linearly from epsilon_start to 0 over this fraction of the training episodes, then stays 0"""
    q_init: str = bounded("neutral", choices=("neutral", "zero"))
    """initial q-values: "neutral" (mean baseline reward per step / (1 - discount)) or "zero" (optimistic)"""
    calibration_runs: int = bounded(4, 1, 50)
    """constant-controller rollouts from the training start that set the ranges, scales and q0 below"""
    input_percentiles: list[float] = bounded([5.0, 95.0], 0.0, 100.0)
    """FQL input ranges: outer set centres at these percentiles of the baseline's observed states [%]"""
    load_percentile: float = bounded(99.0, 50.0, 100.0)
    """reward force / moment graded VB: this percentile of the baseline's step-peak force / moment components [%]"""
    eval_every: int = bounded(20, 1, 1000)
    """training episodes between greedy evaluation episodes (no exploration, no learning)"""
    ceiling_seeds: int = bounded(2, 1, 20)
    """sensor-noise seeds per candidate in the search for the best fixed damping of the action set"""
    sensitivity_seeds: int = bounded(3, 1, 20)
    """learning seeds per setting of the sensitivity study"""
    sensitivity_episodes: int = bounded(40, 4, 2000)
    """training episodes per run of the sensitivity study (a reduced budget)"""
    sensitivity_betas: list[float] = bounded([0.05], 1e-3, 1.0)
    """learning rates tried beside the paper's in the sensitivity study"""
    sensitivity_percentiles: list[float] = bounded([0.0, 100.0], 0.0, 100.0)
    """the other input-range percentiles tried in the sensitivity study [%] (0-100: the whole observed span)"""
    sensitivity_epsilon: float = bounded(0.1, 0.0, 1.0)
    """the constant exploration rate tried instead of the schedule in the sensitivity study"""
    sweep_scale: list[float] = bounded([0.5, 2 / 3, 0.8, 1.0, 4 / 3, 2.0], 0.05, 20.0)
    """factors on the constant baseline for the damping-unit sweep"""
    window: int = bounded(10, 2, 200)
    """episodes per early/late window and moving average of Fig. 10"""
    band: float = bounded(0.1, 0.01, 1.0)
    """convergence band: moving average within this fraction of its final value"""
    entire_tasks: int = bounded(25, 1, 200)
    """entire-process runs from random initial positions (paper: 25), dealt out over the seeds"""
    entire_range_mm: float = bounded(10.0, 0.0, 12.0)
    """initial xy error of the entire process, uniform in +-this per axis [mm] (the search data range)"""
    approach_height_mm: float = bounded(10.0, 1.0, 30.0)
    """start height of the approach above the plate [mm]"""
    search_grid_mm: float = bounded(1.0, 0.2, 5.0)
    """grid spacing of the search classifier's data collection [mm] (paper: 0.2; notebook 01)"""
    max_search_steps: int = bounded(150, 5, 5000)
    """cap on 0.5 mm search moves per task"""
    render_gif: bool = True
    """write an animated GIF of one learned insertion"""

    QUICK: ClassVar[dict[str, Any]] = {"seeds": 2, "episodes": 6, "tilt_sweep_deg": [8.0], "goal_depth_mm": 8.0,
                                       "k_max": 12, "approach_height_mm": 4.0, "sweep_scale": [1.0], "window": 2, "entire_tasks": 2,
                                       "search_grid_mm": 2.0, "entire_range_mm": 4.0, "max_search_steps": 30,
                                       "calibration_runs": 2, "eval_every": 3, "ceiling_seeds": 1,
                                       "sensitivity_seeds": 1, "sensitivity_episodes": 4, "sensitivity_betas": [0.1],
                                       "render_gif": False}

    def check(self) -> None:
        if self.new_tilt_deg <= self.train_tilt_deg:
            raise ParameterError(f"new_tilt_deg = {self.new_tilt_deg} must be larger than "
                                 f"train_tilt_deg = {self.train_tilt_deg} (Fig. 12 tests a larger angle)")
        if 2 * self.window > self.episodes:
            raise ParameterError(f"window = {self.window} needs episodes >= {2 * self.window} "
                                 "(an early and a late window)")
        k = self.entire_range_mm / self.search_grid_mm
        if abs(k - round(k)) > 1e-6:
            raise ParameterError(f"search_grid_mm = {self.search_grid_mm!r} must divide "
                                 f"entire_range_mm = {self.entire_range_mm!r} into whole steps")
        if len(self.constant_b) != 6:
            raise ParameterError("constant_b needs six values [x, y, z, rx, ry, rz]")
        for name in ("action_scale_rot", "action_scale_trans"):
            if len(getattr(self, name)) < 2:
                raise ParameterError(f"{name} needs at least two factors (one action is no choice)")
        for name in ("input_percentiles", "sensitivity_percentiles"):
            p = getattr(self, name)
            if len(p) != 2 or not p[0] < p[1]:
                raise ParameterError(f"{name} = {p!r} must be two increasing percentiles [lo, hi]")
        if 2 * self.window > self.sensitivity_episodes:
            raise ParameterError(f"window = {self.window} needs sensitivity_episodes >= {2 * self.window} "
                                 "(an early and a late window)")

    # ---------------------------------------------------------------- derived
    def settings(self) -> Settings:
        return Settings(k_max=self.k_max, hold_steps=self.hold_steps, goal_depth=self.goal_depth_mm * 1e-3,
                        clearance=self.clearance_mm * 1e-3, force_target=self.force_target_n,
                        force_limit=self.force_limit_n, torque_limit=self.torque_limit_nm,
                        constant_b=tuple(self.constant_b),
                        action_scale=(tuple(self.action_scale_trans), tuple(self.action_scale_rot)),
                        inertia=self.inertia, lever=self.lever_m, learning_rate=self.learning_rate,
                        discount=self.discount, epsilon_start=self.epsilon_start,
                        explore_fraction=self.explore_fraction, q_init=self.q_init, eval_every=self.eval_every)

    def sensitivity_arms(self, settings: Settings, rollouts: Sequence[dict[str, np.ndarray]]) -> dict[str, Settings]:
        """The settings of the sensitivity study (calibrated ``settings`` = this config's
        defaults, ``rollouts`` = the baseline rollouts they were calibrated on), one open
        choice changed at a time: the learning rate, the schedule, q0, the input ranges."""
        arms = {"defaults": settings}
        for beta in self.sensitivity_betas:
            arms[f"beta {beta:g}"] = replace(settings, learning_rate=float(beta))
        lo, hi = self.sensitivity_percentiles
        arms[f"ranges {lo:g}-{hi:g} %"] = calibrate(settings, rollouts, (lo, hi), self.load_percentile)
        arms[f"constant eps {self.sensitivity_epsilon:g}"] = replace(
            settings, epsilon_schedule="constant", epsilon_start=float(self.sensitivity_epsilon))
        arms["q0 = 0 (optimistic)"] = replace(settings, q_init="zero")
        if settings.q_init == "zero":
            arms["q0 neutral"] = replace(settings, q_init="neutral")
            del arms["q0 = 0 (optimistic)"]
        return arms


@dataclass(frozen=True)
class Settings:
    """Everything an insertion episode and a learner depend on (hashable: a cache key)."""

    k_max: int = 50
    hold_steps: int = 4
    goal_depth: float = 0.036  # [m]
    clearance: float = 1e-3  # [m]
    force_target: float = 15.0  # [N]
    force_limit: float = 80.0  # [N]
    torque_limit: float = 5.0  # [N m]
    constant_b: tuple = PAPER_CONSTANT_B  # paper numbers
    action_scale: tuple = ((0.8, 1.0, 4 / 3), (2 / 3, 1.0, 4 / 3))  # (translations, rotations)
    inertia: float = 0.008  # paper number
    lever: float = 0.1  # [m]
    learning_rate: float = 0.3
    discount: float = 0.5
    epsilon_start: float = 0.2
    explore_fraction: float = 0.5
    epsilon_schedule: str = "linear"  # "linear" (ends at explore_fraction) or "constant" (epsilon_start always)
    q_init: str = "neutral"  # "neutral" (q_neutral) or "zero"
    eval_every: int = 20  # [episodes] between greedy evaluation episodes
    force_max: float = 30.0  # [N] placeholder until calibrate()
    moment_max: float = 3.0  # [N m] placeholder until calibrate()
    input_ranges: tuple | None = None  # calibrate(): per direction ((V lo, V hi), (F lo, F hi)), SI
    q_neutral: tuple | None = None  # calibrate(): per direction mean baseline reward / (1 - discount)

    @property
    def calibrated(self) -> bool:
        return self.input_ranges is not None and self.q_neutral is not None

    def epsilon(self, episode: int, episodes: int) -> float:
        """The exploration rate of training episode ``episode`` (0-based) of ``episodes``."""
        if self.epsilon_schedule == "constant":
            return self.epsilon_start
        return linear_epsilon(episode, episodes, self.epsilon_start, self.explore_fraction)

    def baseline_index(self, i: int) -> int:
        """Index of the baseline damping (factor closest to 1) in direction ``i``'s action set."""
        return int(np.argmin(np.abs(self.scales(i) - 1.0)))

    def constant_si(self) -> np.ndarray:
        """The baseline damping in SI [N s/m x3, N m s/rad x3]."""
        return paper_gains_to_si(self.constant_b, self.lever)

    def scales(self, i: int) -> np.ndarray:
        """The action-set factors of direction ``i`` (0-2 translations, 3-5 rotations)."""
        return np.asarray(self.action_scale[0 if i < 3 else 1], dtype=float)

    def action_sets(self) -> dict[str, np.ndarray]:
        """Each direction's damping action set, SI (paper numbers x lever^2 for rotations)."""
        b = self.constant_si()
        return {d: b[i] * self.scales(i) for i, d in enumerate(AXES)}

    def action_sets_paper(self) -> dict[str, np.ndarray]:
        """The same sets in the paper's numbers."""
        return {d: self.constant_b[i] * self.scales(i) for i, d in enumerate(AXES)}

    def reward(self) -> FuzzyReward:
        return FuzzyReward(goal_depth=self.goal_depth, k_max=self.k_max, force_max=self.force_max,
                           moment_max=self.moment_max)


# ---------------------------------------------------------------- the env and one episode
def make_env(settings: Settings, *, render: bool = False) -> VariableImpedanceWrapper:
    """``peginhole/Insert-v0`` (30 mm peg, 40 mm hole, aluminium friction, F/T noise on) under
    the six-direction impedance controller of eq. (1) with the damping as the action."""
    s = settings
    inner = gym.make("peginhole/Insert-v0", clearance_mm=s.clearance * 1e3, goal_depth_mm=s.goal_depth * 1e3,
                     max_steps=s.k_max * s.hold_steps + 1, force_limit_n=s.force_limit,
                     torque_limit_nm=s.torque_limit, render_mode="rgb_array" if render else None)
    sets = s.action_sets()
    lo = np.minimum([sets[d].min() for d in AXES], s.constant_si())
    hi = np.maximum([sets[d].max() for d in AXES], s.constant_si())
    return VariableImpedanceWrapper(inner, inertia=paper_gains_to_si(s.inertia, s.lever), damping_range=(lo, hi),
                                    target_wrench=(0.0, 0.0, s.force_target, 0.0, 0.0, 0.0),
                                    hold_steps=s.hold_steps, max_steps=s.k_max)


def build_learner(settings: Settings, rng: np.random.Generator) -> DirectionalFQL:
    """One FQL per direction (25 rules over its (V, F) pair on the calibrated input ranges, the
    direction's action set, q-values initialised per ``settings.q_init``). An untrained rule's
    greedy action is the baseline damping, so the greedy policy before training is the
    constant controller."""
    s = settings
    if not s.calibrated:
        raise ParameterError("settings are not calibrated: call calibrate(settings, baseline_rollouts(...)) first")
    sets = s.action_sets()
    learners = {}
    for i, d in enumerate(AXES):
        q0 = s.q_neutral[i] if s.q_init == "neutral" else 0.0
        one = DirectionalFQL.build({d: [tuple(r) for r in s.input_ranges[i]]}, rng=rng, actions=sets[d],
                                   input_names={d: INPUT_NAMES[d]}, learning_rate=s.learning_rate,
                                   discount=s.discount, epsilon=s.epsilon_start, q_init=q0,
                                   default_action=s.baseline_index(i))
        learners[d] = one[d]
    return DirectionalFQL(learners)


@dataclass
class Episode:
    """What one insertion episode leaves behind (SI unless the name says otherwise)."""

    steps: int  # assembly steps: the steps to success, or k_max (the cap) if the episode failed
    steps_run: int  # steps actually run (fewer than steps if a safety bound ended a failed episode)
    success: bool
    unsafe: bool
    reward: float  # summed over steps and averaged over the six directions' rewards
    depth_mm: np.ndarray  # (steps_run + 1,) depth at each step boundary
    damping: np.ndarray  # (steps_run, 6) SI damping applied
    wrench: np.ndarray  # (periods, 6) wrench at the TCP every control period
    peak_force: float  # [N] largest |F| at the TCP
    peak_moment: float  # [N m] largest |M| at the TCP
    states: np.ndarray  # (steps_run, 6, 2) the FQL state (V_j, F_j) at which each step's damping was chosen
    step_peak: np.ndarray  # (steps_run, 6) largest |wrench component| of each step [N, N m]
    step_delta: np.ndarray  # (steps_run,) downward translation of each step [m]
    step_depth: np.ndarray  # (steps_run,) depth at the end of each step, clipped at 0 [m]
    rewards: np.ndarray  # (steps_run, 6) reward r1 + r2 of each direction
    contact_cost: float  # reward lost to the contact grade: sum over steps of mean_j [r2(VG contact) - r2]
    frames: list | None = None


def rollout(env: VariableImpedanceWrapper, policy: Callable[[np.ndarray], np.ndarray], reward: FuzzyReward, *,
            seed: int | None, tilt_deg: float = 0.0, learner: DirectionalFQL | None = None,
            render: bool = False, resume: bool = False) -> Episode:
    """One insertion from the fixed start (peg over the hole, rotated ``tilt_deg`` about x),
    or, with ``resume``, from wherever the env is now (after a search; no reset).

    ``policy(states)`` maps the (6, 2) FQL states to six SI dampings. With ``learner`` given,
    each step is also a fuzzy Q-learning update (eqs. 5-7) with the reward ``r1 + r2`` of each
    direction (eq. 8; r2 from Table 2 over the depth, the step's translation and that
    direction's Fig. 5 force and moment, taken as the step's peak magnitudes).
    """
    if resume:
        _, info = env.continue_episode()
    else:
        _, info = env.reset(seed=seed, options={"tilt_deg": (tilt_deg, 0.0), "offset_mm": (0.0, 0.0)})
    state = state_inputs(info["twist"], info["wrench_tcp"])
    depths, dampings, wrenches, frames = [info["depth_mm"]], [], [info["wrench_tcp"][None]], []
    states, peaks, deltas, step_depths, rewards = [], [], [], [], []
    total = contact_cost = 0.0
    if render:
        frames.append(env.render())
    while True:
        states.append(state)
        b = np.asarray(policy(state), dtype=float)
        _, _, terminated, truncated, info = env.step(b.astype(np.float32))
        k = info["steps"]
        state = state_inputs(info["twist"], info["wrench_tcp"])
        peak = np.abs(info["trace"]["wrench_tcp"]).max(axis=0)
        force, moment = fig5_inputs(peak)
        depth = max(info["depth_mm"], 0.0) * 1e-3
        r = reward.reward(depth, info["step_mm"] * 1e-3, force, moment, k=k, success=info["success"])
        if learner is not None:
            learner.update(r, state, terminal=bool(terminated))
        total += float(np.mean(r))
        motion = reward.motion_grade(depth, info["step_mm"] * 1e-3)
        contact_cost += float(np.mean(reward.combine(motion, GRADE_CENTRES[-1])
                                      - reward.combine(motion, reward.contact_grade(force, moment))))
        peaks.append(peak)
        deltas.append(info["step_mm"] * 1e-3)
        step_depths.append(depth)
        rewards.append(r)
        depths.append(info["depth_mm"])
        dampings.append(info["damping"])
        wrenches.append(info["trace"]["wrench_tcp"])
        if render:
            frames.append(env.render())
        if terminated or truncated:
            break
    w = np.concatenate(wrenches)
    return Episode(steps=k if info["success"] else int(env.max_steps), steps_run=k, success=bool(info["success"]),
                   unsafe=bool(info["unsafe"]), reward=total,
                   depth_mm=np.array(depths), damping=np.array(dampings), wrench=w,
                   peak_force=float(np.linalg.norm(w[:, :3], axis=1).max()),
                   peak_moment=float(np.linalg.norm(w[:, 3:], axis=1).max()), states=np.array(states),
                   step_peak=np.array(peaks), step_delta=np.array(deltas), step_depth=np.array(step_depths),
                   rewards=np.array(rewards), contact_cost=contact_cost, frames=frames or None)


def constant_policy(settings: Settings, scale: float = 1.0, damping: Sequence[float] | None = None
                    ) -> Callable[[np.ndarray], np.ndarray]:
    """The constant controller: the baseline damping x ``scale``, or the SI ``damping`` given."""
    b = settings.constant_si() * scale if damping is None else np.asarray(damping, dtype=float)
    return lambda state: b


def _summary(ep: Episode, *, keep_trace: bool) -> dict[str, Any]:
    out = {"steps": ep.steps, "success": ep.success, "unsafe": ep.unsafe, "reward": ep.reward,
           "peak_force": ep.peak_force, "peak_moment": ep.peak_moment, "contact_cost": ep.contact_cost,
           "mean_damping": ep.damping.mean(axis=0)}
    if keep_trace:
        out.update(depth_mm=ep.depth_mm, damping=ep.damping, wrench=ep.wrench, rewards=ep.rewards)
    return out


# ---------------------------------------------------------------- the open choices, from the baseline
def baseline_rollouts(settings: Settings, n: int, tilt_deg: float, seed: int) -> list[dict[str, np.ndarray]]:
    """``n`` episodes of the constant controller from the training start, each with its own
    sensor-noise seed (drawn from ``seed``): per step the FQL state, the step's peak wrench
    components, its downward translation and depth, and its steps/success (for the reward)."""
    rng = seed_everything(seed)
    env = make_env(settings)
    reward = settings.reward()
    out = []
    try:
        for _ in range(int(n)):
            ep = rollout(env, constant_policy(settings), reward, seed=int(rng.integers(2**31)), tilt_deg=tilt_deg)
            out.append({"states": ep.states, "step_peak": ep.step_peak, "step_delta": ep.step_delta,
                        "step_depth": ep.step_depth, "steps": ep.steps_run, "success": ep.success})
    finally:
        env.close()
    return out


def calibrate(settings: Settings, rollouts: Sequence[dict[str, np.ndarray]], input_percentiles: Sequence[float],
              load_percentile: float) -> Settings:
    """``settings`` with the open choices set from the constant controller's ``rollouts``:

    - FQL input ranges: per direction and input, the ``input_percentiles`` (lo, hi) of the
      states the baseline visited (:func:`peginhole.learn.fql.percentile_ranges`);
    - reward scales: ``force_max`` / ``moment_max`` (graded VB) = the ``load_percentile`` of the
      step-peak magnitudes of the force / moment components over all baseline steps;
    - neutral q0: per direction, the mean reward per step of the baseline under that reward,
      divided by ``1 - discount`` (the value of a state if every step were an average step).
    """
    states = np.concatenate([r["states"] for r in rollouts])
    peaks = np.concatenate([r["step_peak"] for r in rollouts])
    lo, hi = input_percentiles
    ranges = tuple(tuple(percentile_ranges(states[:, i, :], lo, hi, names=INPUT_NAMES[d]))
                   for i, d in enumerate(AXES))
    force_max = float(np.percentile(peaks[:, :3], load_percentile))
    moment_max = float(np.percentile(peaks[:, 3:], load_percentile))
    s = replace(settings, input_ranges=ranges, force_max=force_max, moment_max=moment_max)
    rewards = np.concatenate([baseline_rewards(s, r) for r in rollouts])
    return replace(s, q_neutral=tuple(float(v) for v in rewards.mean(axis=0) / (1.0 - s.discount)))


def baseline_rewards(settings: Settings, rollout_record: dict[str, np.ndarray]) -> np.ndarray:
    """The reward (steps, 6) of one recorded rollout under ``settings``' reward."""
    reward = settings.reward()
    r = rollout_record
    force, moment = fig5_inputs(r["step_peak"])
    out = reward.r2(r["step_depth"][:, None], r["step_delta"][:, None], force, moment)
    if r["success"]:
        out[-1] += reward.r1(int(r["steps"]))
    return out


def calibration_table(settings: Settings, rollouts: Sequence[dict[str, np.ndarray]],
                      input_percentiles: Sequence[float]) -> str:
    """Markdown: per direction and input, the calibrated range beside the whole span (min .. max)
    of the states the baseline visited."""
    states = np.concatenate([r["states"] for r in rollouts])
    lo, hi = input_percentiles
    rows = [f"| direction | input | range ({lo:g}-{hi:g} %) | observed min .. max | unit |",
            "|---|---|---|---|---|"]
    for i, d in enumerate(AXES):
        for k, name in enumerate(INPUT_NAMES[d]):
            a, b = settings.input_ranges[i][k]
            unit = ("m/s" if i < 3 else "rad/s") if k == 0 else ("N" if i < 3 else "N m")
            rows.append(f"| {d} | {name} | {a:.3g} .. {b:.3g} | {states[:, i, k].min():.3g} .. "
                        f"{states[:, i, k].max():.3g} | {unit} |")
    return "\n".join(rows)


def dominant_rule_share(settings: Settings, states: np.ndarray) -> dict[str, float]:
    """Per direction, the fraction of ``states`` (n, 6, 2) in which the most frequent
    strongest-firing rule is the strongest (1 = one rule does everything)."""
    learner = build_learner(settings, np.random.default_rng(0))
    out = {}
    for i, d in enumerate(AXES):
        top = np.array([int(np.argmax(learner[d].rule_base.firing(x))) for x in states[:, i, :]])
        out[d] = float(np.bincount(top).max() / top.size)
    return out


# ---------------------------------------------------------------- the ceiling: best fixed damping
def best_fixed_damping(settings: Settings, tilt_deg: float, seed: int, n_noise: int,
                       max_passes: int = 3) -> dict[str, Any]:
    """The best constant damping of the action set from the training start, by the learner's
    objective (the accumulated reward of Fig. 10, mean over ``n_noise`` sensor-noise seeds).

    Coordinate search: start from the baseline; for each direction in turn try its other
    actions with the rest fixed and keep the best; repeat until a pass changes nothing (at
    most ``max_passes``). Returns the chosen action indices, the damping in SI and paper
    numbers, and every candidate tried (indices, mean reward, mean steps, mean peak |F|,
    mean contact cost).
    """
    rng = seed_everything(seed)
    noise = [int(rng.integers(2**31)) for _ in range(int(n_noise))]
    sets, paper = settings.action_sets(), settings.action_sets_paper()
    env = make_env(settings)
    reward = settings.reward()
    tried: dict[tuple, dict[str, float]] = {}

    def score(idx: tuple) -> float:
        if idx not in tried:
            b = np.array([sets[d][j] for d, j in zip(AXES, idx)])
            eps = [rollout(env, constant_policy(settings, damping=b), reward, seed=n, tilt_deg=tilt_deg) for n in noise]
            tried[idx] = {"reward": float(np.mean([e.reward for e in eps])),
                          "steps": float(np.mean([e.steps for e in eps])),
                          "success": float(np.mean([e.success for e in eps])),
                          "peak_force": float(np.mean([e.peak_force for e in eps])),
                          "contact_cost": float(np.mean([e.contact_cost for e in eps]))}
        return tried[idx]["reward"]

    try:
        best = tuple(settings.baseline_index(i) for i in range(6))
        score(best)
        for _ in range(max_passes):
            changed = False
            for i, d in enumerate(AXES):
                for j in range(len(sets[d])):
                    cand = best[:i] + (j,) + best[i + 1:]
                    if score(cand) > score(best):
                        best, changed = cand, True
            if not changed:
                break
    finally:
        env.close()
    return {"index": best, "damping": np.array([sets[d][j] for d, j in zip(AXES, best)]),
            "damping_paper": np.array([paper[d][j] for d, j in zip(AXES, best)]),
            "tried": [{"index": k, **v} for k, v in tried.items()], "noise_seeds": noise}


# ---------------------------------------------------------------- one learning seed
def train_and_evaluate_seed(seed: int, settings: Settings, episodes: int, train_tilt_deg: float,
                            tilt_sweep_deg: Sequence[float], ceiling_b: Sequence[float] | None = None
                            ) -> dict[str, Any]:
    """FQL training (Fig. 10) from the fixed start with the exploration schedule of
    ``settings``; every ``settings.eval_every`` episodes (and after the last) one greedy
    evaluation episode (no exploration, no learning, the same sensor-noise seed each time);
    then the greedy policy, the constant controller and, if ``ceiling_b`` (SI) is given, that
    fixed damping from every tilt of the sweep and the training tilt, all on one env seeded by
    ``seed``.

    Returns plain arrays: per-episode ``train_steps``, ``train_reward``, ``train_success``,
    ``train_epsilon``; ``eval_episode`` (training episodes done before each greedy
    evaluation), ``eval_steps``, ``eval_reward``; the learned ``q`` tables; ``learned`` /
    ``constant`` / ``ceiling`` dicts tilt -> episode summary (with traces).
    """
    rng = seed_everything(seed)
    eval_seed = int(rng.integers(2**31))  # same sensor noise for every evaluation and controller
    learner = build_learner(settings, np.random.default_rng([seed, 1]))
    reward = settings.reward()
    env = make_env(settings)
    try:
        steps, rewards, success, eps = [], [], [], []
        ev_at, ev_steps, ev_reward = [], [], []

        def evaluate(done: int) -> None:
            ep = rollout(env, learner.greedy, reward, seed=eval_seed, tilt_deg=train_tilt_deg)
            ev_at.append(done)
            ev_steps.append(ep.steps)
            ev_reward.append(ep.reward)

        for e in range(episodes):
            if e % settings.eval_every == 0:
                evaluate(e)
            learner.epsilon = settings.epsilon(e, episodes)
            ep = rollout(env, learner.act, reward, seed=int(rng.integers(2**31)), tilt_deg=train_tilt_deg,
                         learner=learner)
            steps.append(ep.steps)
            rewards.append(ep.reward)
            success.append(ep.success)
            eps.append(learner.epsilon)
        evaluate(episodes)
        tilts = sorted(set(float(t) for t in tilt_sweep_deg) | {float(train_tilt_deg)})
        controllers = {"learned": learner.greedy, "constant": constant_policy(settings)}
        if ceiling_b is not None:
            controllers["ceiling"] = constant_policy(settings, damping=ceiling_b)
        evals = {name: {t: _summary(rollout(env, pol, reward, seed=eval_seed, tilt_deg=t), keep_trace=True)
                        for t in tilts} for name, pol in controllers.items()}
    finally:
        env.close()
    return {"train_steps": np.array(steps), "train_reward": np.array(rewards),
            "train_success": np.array(success), "train_epsilon": np.array(eps),
            "eval_episode": np.array(ev_at), "eval_steps": np.array(ev_steps), "eval_reward": np.array(ev_reward),
            "q": learner.q_tables(), **evals}


def damping_sweep(settings: Settings, scales: Sequence[float], tilt_deg: float, seed: int = 0) -> dict[str, Any]:
    """The constant controller with the whole baseline damping scaled by each factor, from the
    training start: steps, success and peak force / moment per factor (the unit check)."""
    env = make_env(settings)
    reward = settings.reward()
    # a wider action box so that factors beyond the action set can be applied
    env.action_space = gym.spaces.Box((min(scales) * settings.constant_si()).astype(np.float32),
                                      (max(scales) * settings.constant_si()).astype(np.float32),
                                      dtype=np.float32)
    try:
        out = {float(s): _summary(rollout(env, constant_policy(settings, s), reward, seed=seed, tilt_deg=tilt_deg),
                                  keep_trace=False) for s in scales}
    finally:
        env.close()
    return out


def insertion_gif(settings: Settings, q: dict[str, np.ndarray], tilt_deg: float, path, *, seed: int = 0) -> int:
    """Render one greedy insertion of a learned policy to an animated GIF (:data:`GIF_FPS`); returns
    the number of frames."""
    from peginhole.plotting.planar import save_gif

    learner = build_learner(settings, np.random.default_rng(0))
    for d in AXES:
        learner[d].q[:] = q[d]
    env = make_env(settings, render=True)
    try:
        ep = rollout(env, learner.greedy, settings.reward(), seed=seed, tilt_deg=tilt_deg, render=True)
    finally:
        env.close()
    save_gif(ep.frames, path, fps=GIF_FPS)
    return len(ep.frames)


# ---------------------------------------------------------------- claim tests
def moving_average(x: np.ndarray, window: int) -> np.ndarray:
    k = np.ones(window) / window
    return np.convolve(np.asarray(x, float), k, mode="valid")


def convergence_episode(steps: np.ndarray, window: int, band: float) -> int:
    """First episode after which the ``window``-episode moving average of the assembly steps
    stays within ``band`` (a fraction) of its final value (the mean of the last window).
    The episode counted is the last one of the first such window (1-based)."""
    ma = moving_average(steps, window)
    final = ma[-1]
    outside = np.nonzero(np.abs(ma - final) > band * abs(final))[0]
    first_in = 0 if outside.size == 0 else int(outside[-1]) + 1
    return first_in + window


def early_late(values: np.ndarray, window: int) -> tuple[float, float]:
    """Means of the first and the last ``window`` episodes."""
    v = np.asarray(values, float)
    return float(v[:window].mean()), float(v[-window:].mean())


def steps_reduction(steps: np.ndarray, window: int) -> float:
    early, late = early_late(steps, window)
    return (early - late) / early


def reward_increase(rewards: np.ndarray, window: int) -> float:
    early, late = early_late(rewards, window)
    return (late - early) / abs(early)


def failure_tilt(results: dict[float, dict[str, Any]]) -> float:
    """The smallest tilt of the sweep at which the controller fails (inf if it never does)."""
    failed = [t for t, r in sorted(results.items()) if not r["success"]]
    return failed[0] if failed else math.inf


# ---------------------------------------------------------------- reading the results
def train_curves(results: Sequence[dict[str, Any]], key: str) -> np.ndarray:
    """``train_steps`` / ``train_reward`` / ``train_success`` stacked over seeds (seeds x episodes)."""
    return np.array([r[key] for r in results], dtype=float)


def evaluation(results: Sequence[dict[str, Any]], controller: str, tilt: float, key: str) -> np.ndarray:
    """One evaluation metric (``steps``, ``success``, ``peak_force`` ...) of ``controller``
    (``"learned"`` or ``"constant"``) at ``tilt`` [deg], one value per seed."""
    return np.array([r[controller][float(tilt)][key] for r in results], dtype=float)


def tilt_metrics(results: Sequence[dict[str, Any]], controller: str) -> tuple[list[float], dict[str, np.ndarray]]:
    """Tilts of the sweep and ``success`` / ``steps`` / ``peak_force`` / ``peak_moment`` as
    seeds x tilts arrays."""
    tilts = sorted(results[0][controller])
    keys = ("success", "steps", "peak_force", "peak_moment")
    return tilts, {k: np.array([[r[controller][t][k] for t in tilts] for r in results], dtype=float)
                   for k in keys}


def mean_ci_text(values: Sequence[float], *, pct: bool = True) -> str:
    """``mean +- 95% half-width (n)`` of per-seed values (:func:`peginhole.stats.t_interval`),
    as a percentage if ``pct``; ``mean (n=1)`` for one seed."""
    s = stats.t_interval(values)
    if pct:
        return f"{100 * s.mean:+.1f}% (n=1)" if s.half is None else \
            f"{100 * s.mean:+.1f}% +- {100 * s.half:.1f}% (n={s.n})"
    return f"{s.mean:.3g} (n=1)" if s.half is None else f"{s.mean:.3g} +- {s.half:.2g} (n={s.n})"


def contact_grades(settings: Settings, rollouts: Sequence[dict[str, np.ndarray]]) -> np.ndarray:
    """Table 2 (b)'s contact grade of every recorded step (steps, 6) under ``settings``' reward."""
    reward = settings.reward()
    peaks = np.concatenate([r["step_peak"] for r in rollouts])
    return reward.contact_grade(*fig5_inputs(peaks))


def ceiling_table(ceiling: dict[str, Any], settings: Settings) -> str:
    """Markdown: every candidate of :func:`best_fixed_damping` (paper numbers), best reward first."""
    paper = settings.action_sets_paper()
    rows = ["| " + " | ".join(AXES) + " | accumulated reward | steps | success | peak abs F [N] | lost to contact |",
            "|" + "---|" * (len(AXES) + 5)]
    for c in sorted(ceiling["tried"], key=lambda c: -c["reward"]):
        mark = " **(chosen)**" if tuple(c["index"]) == tuple(ceiling["index"]) else ""
        vals = " | ".join(f"{paper[d][j]:.4g}" for d, j in zip(AXES, c["index"]))
        rows.append(f"| {vals} | {c['reward']:.3f}{mark} | {c['steps']:.1f} | {c['success']:.2f} | "
                    f"{c['peak_force']:.1f} | {c['contact_cost']:.3f} |")
    return "\n".join(rows)


def contact_ranking_table(ceiling: dict[str, Any]) -> str:
    """Markdown: over the constant dampings tried by :func:`best_fixed_damping`, the Kendall
    rank correlation of the accumulated reward with the steps, with the peak force and with
    the contact cost, and the contact cost's share of the reward's spread."""
    from scipy import stats

    tried = ceiling["tried"]
    rew = np.array([c["reward"] for c in tried])
    rows = ["| reward ranked against | Kendall tau over the candidates |", "|---|---|"]
    for key, label in (("steps", "steps"), ("peak_force", "peak abs F"), ("contact_cost", "reward lost to contact")):
        v = np.array([c[key] for c in tried])
        tau = stats.kendalltau(rew, v).statistic if np.ptp(v) > 0 and np.ptp(rew) > 0 else float("nan")
        rows.append(f"| {label} | {tau:+.2f} |")
    cost = np.array([c["contact_cost"] for c in tried])
    share = float(np.std(cost) / np.std(rew)) if np.std(rew) > 0 else float("nan")
    rows.append(f"| (spread of the contact cost / spread of the reward) | {share:.2f} |")
    return "\n".join(rows)


def sensitivity_table(jobs: Sequence[tuple[str, int]], results: Sequence[dict[str, Any]], window: int
                      ) -> dict[str, dict[str, list[float]]]:
    """Per setting of the sensitivity study, one value per seed of: ``train_reduction`` (the
    training curve's steps reduction, first vs last ``window``), ``greedy_reduction`` (greedy
    policy after training vs the constant controller, same start and noise),
    ``greedy_reward_increase`` and ``ceiling_reduction`` (best fixed damping vs constant)."""
    out: dict[str, dict[str, list[float]]] = {}
    for (name, _), r in zip(jobs, results):
        m = out.setdefault(name, {"train_reduction": [], "greedy_reduction": [], "greedy_reward_increase": [],
                                  "ceiling_reduction": []})
        t = next(iter(r["constant"]))
        cs, cr = r["constant"][t]["steps"], r["constant"][t]["reward"]
        m["train_reduction"].append(steps_reduction(r["train_steps"], window))
        m["greedy_reduction"].append((cs - r["eval_steps"][-1]) / cs)
        m["greedy_reward_increase"].append((r["eval_reward"][-1] - cr) / abs(cr))
        m["ceiling_reduction"].append((cs - r["ceiling"][t]["steps"]) / cs)
    return out


def reward_signal(results: Sequence[dict[str, Any]], tilt: float) -> dict[str, np.ndarray]:
    """How loudly the reward tells the dampings apart, per seed, from the evaluation episodes
    at ``tilt``: ``gap`` = the best fixed damping's mean reward per step minus the constant
    controller's (mean over directions; what choosing better buys per step), ``spread`` = the
    standard deviation of the constant controller's reward over its steps (what the depth and
    the contacts change from step to step, with the damping held fixed)."""
    gap, spread = [], []
    for r in results:
        c = np.asarray(r["constant"][float(tilt)]["rewards"]).mean(axis=1)
        b = np.asarray(r["ceiling"][float(tilt)]["rewards"]).mean(axis=1)
        # the last step carries the success bonus r1: per-step comparison without it
        gap.append(b[:-1].mean() - c[:-1].mean())
        spread.append(c[:-1].std(ddof=1))
    return {"gap": np.array(gap), "spread": np.array(spread)}


def action_table(settings: Settings) -> str:
    """Markdown table: per direction, the baseline and the action set in paper numbers and SI."""
    paper, si, b = settings.action_sets_paper(), settings.action_sets(), settings.constant_si()
    rows = ["| direction | baseline (paper) | action set (paper) | action set (SI) | unit |", "|---|---|---|---|---|"]
    for i, d in enumerate(AXES):
        unit = "N s/m" if i < 3 else "N m s/rad"
        rows.append(f"| {d} | {settings.constant_b[i]:g} | {', '.join(f'{v:.4g}' for v in paper[d])} | "
                    f"{', '.join(f'{v:.4g}' for v in si[d])} (baseline {b[i]:.4g}) | {unit} |")
    return "\n".join(rows)


# ---------------------------------------------------------------- the entire process
def tasks_per_seed(n_tasks: int, n_seeds: int) -> int:
    """Entire-process tasks each learning seed runs (``n_tasks`` dealt out, rounded up)."""
    return -(-int(n_tasks) // int(n_seeds))


def entire_process_available() -> dict[str, Any]:
    """Whether notebook 01's documented search function exists yet (section 7 runs only then)."""
    from peginhole.control import search

    ok = hasattr(search, "search_hole")
    msg = ("notebook 01's search_hole is available" if ok else
           "NOT RUN: notebook 01's search function (peginhole.control.search.search_hole) does "
           "not exist yet, so the entire process is not run and nothing is recorded for p1.sec4c.*")
    return {"available": ok, "message": msg}


def search_model(seed: int, half_range: float, spacing: float, clearance: float, n_jobs: int = 1):
    """Notebook 01's classifier for the entire process: its data collection (Section III-A-2)
    on a ``spacing`` [m] grid over +-``half_range`` [m], then the paper's MLP fit."""
    import functools

    from peginhole.control.collection import collect_dataset
    from peginhole.control.force_loop import PressSettings
    from peginhole.envs.insert import search_env
    from peginhole.learn import direction_mlp as dm

    # notebook 01's collection with its default measurement-error model (1x)
    out = collect_dataset(seed, half_range, spacing, PressSettings(),
                          functools.partial(search_env, clearance_mm=clearance * 1e3), n_jobs=n_jobs, progress=False)
    model = dm.train_direction_mlp(out["dataset"], seed=seed)
    return {"model": model, "metrics": dm.evaluate(model, out["dataset"]).macro, "n_samples": len(out["dataset"])}


def entire_process_seed(seed: int, settings: Settings, q: dict[str, np.ndarray], model, n_tasks: int,
                        half_range: float, approach_height: float, max_search_steps: int,
                        render_seeds: Sequence[int] = ()) -> dict[str, Any]:
    """Section IV-C for one learning seed: ``n_tasks`` runs from random initial positions
    (uniform in +-``half_range`` [m] per axis, ``approach_height`` [m] above the plate):

    1. approach -- the z impedance loop (constant baseline) lowers the peg until it touches;
    2. search -- notebook 01's :func:`peginhole.control.search.search_hole` (MLP +
       hybrid force/position control, 0.5 mm moves) from that xy, until the peg drops 3 mm;
    3. insertion -- the learned FQL policy of this seed continues on the same env (no reset)
       until 36 mm or ``k_max`` steps.

    A task succeeds if all three phases do and no step is unsafe. Returns per-task success and
    phase outcomes, the mean wrench magnitudes of each phase (tasks x 3 x 6) and, if ``seed``
    is in ``render_seeds``, the frames of its first task.
    """
    from peginhole.control.force_loop import APPROACH_HEIGHT, MM
    from peginhole.control.search import search_hole
    from peginhole.envs.insert import InsertEnv

    s = settings
    render = seed in tuple(render_seeds)
    rng = np.random.default_rng([seed, 4])
    learner = build_learner(s, np.random.default_rng(0))
    for d in AXES:
        learner[d].q[:] = q[d]
    mode = "rgb_array" if render else None
    common = dict(clearance_mm=s.clearance * 1e3, goal_depth_mm=s.goal_depth * 1e3, terminate_on_unsafe=False,
                  max_steps=10**9, force_limit_n=s.force_limit, torque_limit_nm=s.torque_limit, render_mode=mode)
    approach_env = InsertEnv(init_height_mm=approach_height * 1e3, **common)
    task_env = InsertEnv(init_height_mm=APPROACH_HEIGHT / MM, **common)
    wrap = dict(inertia=paper_gains_to_si(s.inertia, s.lever),
                damping_range=(0.5 * s.constant_si(), 2.0 * s.constant_si()),
                target_wrench=(0.0, 0.0, s.force_target, 0.0, 0.0, 0.0))
    approach = VariableImpedanceWrapper(approach_env, hold_steps=1, max_steps=10**6, **wrap)
    insert = VariableImpedanceWrapper(task_env, hold_steps=s.hold_steps, max_steps=s.k_max, **wrap)
    reward = s.reward()
    out = {"success": [], "search_success": [], "search_steps": [], "insert_success": [], "insert_steps": [],
           "unsafe": [], "offset_mm": [], "phase_mean": [], "frames": []}
    try:
        for i in range(n_tasks):
            offset = rng.uniform(-half_range, half_range, 2)
            task_seed = int(rng.integers(2**31))
            frames = [] if (render and i == 0) else None
            # 1. approach: constant impedance along z until the plate pushes back
            _, info = approach.reset(seed=task_seed, options={"offset_mm": tuple(offset * 1e3), "tilt_deg": (0.0, 0.0)})
            w_app = [info["wrench_tcp"]]
            for _ in range(int(2 * approach_height / (s.force_target / s.constant_si()[2] * approach.dt)) + 50):
                _, _, _, _, info = approach.step(s.constant_si().astype(np.float32))
                w_app.append(info["wrench_tcp"])
                if frames is not None and info["steps"] % 5 == 0:
                    frames.append(approach.render())
                if info["wrench_tcp"][2] > 0.5 * s.force_target:
                    break
            # 2. search (notebook 01)
            res = search_hole(task_env, model, offset, seed=task_seed, max_steps=max_search_steps,
                              render=frames is not None)
            if frames is not None:
                frames.extend(res.frames)
            ok_search = bool(res.success)
            w_search = np.asarray(res.wrenches, float)
            # 3. insertion with the learned policy, continuing on the same env
            if ok_search:
                ep = rollout(insert, learner.greedy, reward, seed=None, resume=True, render=frames is not None)
                if frames is not None:
                    frames.extend(ep.frames or [])
                ok_insert, unsafe, k, w_ins = ep.success, ep.unsafe, ep.steps, ep.wrench
            else:
                ok_insert, unsafe, k, w_ins = False, False, 0, np.full((1, 6), np.nan)
            out["success"].append(ok_search and ok_insert and not unsafe)
            out["search_success"].append(ok_search)
            out["search_steps"].append(int(res.steps))
            out["insert_success"].append(bool(ok_insert))
            out["insert_steps"].append(int(k))
            out["unsafe"].append(bool(unsafe))
            out["offset_mm"].append(offset * 1e3)
            out["phase_mean"].append(np.stack([np.mean(np.abs(w_app), axis=0), np.mean(np.abs(w_search), axis=0),
                                               np.mean(np.abs(w_ins), axis=0)]))
            if frames is not None:
                out["frames"] = frames
    finally:
        approach.close()
        insert.close()
    return {k: (v if k == "frames" else np.array(v)) for k, v in out.items()}


# ---------------------------------------------------------------- tabular records
def write_evaluation_csv(results: Sequence[dict[str, Any]], seeds: Sequence[int], path) -> None:
    """One row per seed, controller (learned, constant, ceiling = the best fixed damping) and tilt:
    steps, success, unsafe, peak |F| [N], peak |M| [N m]
    (full float precision, so that the ledger's paired entries can be rederived from the file)."""
    import csv

    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "controller", "tilt_deg", "steps", "success", "unsafe", "peak_force_n", "peak_moment_nm"])
        for seed, r in zip(seeds, results):
            for c in ("learned", "constant", "ceiling"):
                for t, e in sorted(r.get(c, {}).items()):
                    w.writerow([seed, c, t, e["steps"], int(e["success"]), int(e["unsafe"]),
                                repr(float(e["peak_force"])), repr(float(e["peak_moment"]))])


def write_entire_csv(tasks: Sequence[dict[str, Any]], seeds: Sequence[int], path) -> None:
    """One row per entire-process task: start error [mm], search and insertion outcomes."""
    import csv

    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "task", "offset_x_mm", "offset_y_mm", "search_success", "search_moves",
                    "insert_success", "insert_steps", "unsafe", "success"])
        for seed, t in zip(seeds, tasks):
            for i in range(len(t["success"])):
                w.writerow([seed, i, f"{t['offset_mm'][i][0]:.3f}", f"{t['offset_mm'][i][1]:.3f}",
                            int(t["search_success"][i]), int(t["search_steps"][i]), int(t["insert_success"][i]),
                            int(t["insert_steps"][i]), int(t["unsafe"][i]), int(t["success"][i])])
