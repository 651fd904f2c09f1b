"""Notebook 02 (paper 000, inserting phase and entire process): its parameters and the thin
composition functions its cells call.

Mechanisms live elsewhere: the eq. (1) controller and its damping action space in
:mod:`peginhole.envs.impedance` (over ``peginhole/Insert-v0``); fuzzy Q-learning (eqs. 2-7) in
:mod:`peginhole.learn.fql`; the reward (eqs. 8-9, Table 2, Fig. 5) in
:mod:`peginhole.learn.fuzzy_reward`; one insertion episode (acting and learning) in
:mod:`peginhole.control.damping_insertion`; the entire process (approach, search, insertion in one
simulation) in :mod:`peginhole.control.entire_process`; notebook 01's search classifier in
:mod:`peginhole.learn.direction_mlp`. This module wires them into the paper's experiments:

- :func:`baseline_rollouts`, :func:`calibrate` -- the open choices set from the constant
  controller's rollouts at run time (FQL input ranges, the reward's force and moment scales,
  neutral initial q-values);
- :func:`best_fixed_damping` -- the best constant damping of the action set (the ceiling);
- :func:`train_seed` -- one learning seed (Fig. 10) with q-snapshots; :func:`evaluate_seed` -- its
  greedy policies (final and frozen at the end of exploration), the constant controller and the
  best fixed damping over several sensor-noise seeds and the tilt sweep (Figs. 11-12);
- :meth:`Config.sensitivity_arms` -- the hypotheses tested as arms;
- :func:`search_classifier`, :func:`entire_process_seed` -- Section IV-C;
- readers of the results for the claims (the learning-curve statistics are
  :func:`peginhole.stats.segment_summary` and :func:`peginhole.stats.settling_episode`; the
  tables, and the CSV and NPZ files beside the figures, are built in
  :mod:`peginhole.plotting.insertion`).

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
from peginhole import paths, stats
from peginhole.axes import AXES
from peginhole.config import NotebookConfig, ParameterError, bounded
from peginhole.control.damping_insertion import Episode, constant_policy, rollout
from peginhole.control.entire_process import run_arms
from peginhole.control.force_loop import PressSettings
from peginhole.control.measurement import MeasurementErrors
from peginhole.envs.impedance import VariableImpedanceWrapper, paper_gains_to_si
from peginhole.learn import direction_mlp as dm
from peginhole.learn.fql import DirectionalFQL, linear_epsilon, percentile_ranges
from peginhole.learn.fuzzy_reward import GRADE_CENTRES, FuzzyReward, fig5_inputs
from peginhole.ledger import paper_value
from peginhole.seeding import seed_everything, spawn_seeds
from peginhole.sim.ft_sensor import FTSensorSpec

# the paper's method settings (defaults of Config)
PAPER_CONSTANT_B = (500.0, 500.0, 500.0, 75.0, 75.0, 75.0)  # IV-B; 5 values printed, 6th = 75
GIF_FPS = 12.5  # [frames/s] of the insertion animations (80 ms per assembly step shown)
# the paper's results, read from the claim ledger (data/paper_claims.yaml): annotations
PAPER_CONVERGENCE = int(paper_value("p1.fig10.convergence_episodes"))  # [episodes] Fig. 10
PAPER_STEPS_REDUCTION = paper_value("p1.fig10.steps_reduction")  # [-] fraction
PAPER_REWARD_INCREASE = paper_value("p1.fig10.reward_increase")  # [-] fraction
# notebook 01's saved training collection, the search classifier's data (loaded by path and format)
SEARCH_DATASET = paths.RESULTS_DIR / "data" / "01_search_mlp" / "01_search_mlp_dataset.npz"
SEARCH_SEED = 0  # the classifier of notebook 01's seed 0 (its split and initial weights)
DEPTH_RANGE = (0.0, 1.0)  # [-] the depth input of the depth arm, as a fraction of the goal depth

INPUT_NAMES = {d: (f"V_{d}", ("F_" if d in "xyz" else "M_") + d[-1]) for d in AXES}


@dataclass
class Config(NotebookConfig):
    """Parameters of notebook 02 (mirrors its ``parameters`` cell)."""

    seeds: int = bounded(5, 1, 50)
    """independent learning seeds (0, 1, ..., seeds-1); every mean and CI is over these"""
    episodes: int = bounded(280, 4, 2000)
    """FQL training episodes per seed (1.75 x the paper's ~160: its convergence claim, at most 240, can fail)"""
    explore_episodes: int = bounded(60, 1, 2000)
    """exploration falls linearly from epsilon_start to 0 at this episode and stays 0 after it (the greedy phase)"""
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
    """the larger initial rotation of Fig. 12's claims [deg] (fixed as twice the training tilt)"""
    tilt_sweep_deg: list[float] = bounded([2.0, 6.0, 8.0, 10.0], 0.0, 10.0)
    """initial rotations about x at which the controllers are tested besides the training tilt [deg]"""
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
    """x, y, z damping action set: these factors times the baseline 500 (lowest: the press-stability bound)"""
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
    q_init: str = bounded("neutral", choices=("neutral", "zero"))
    """initial q-values: "neutral" (mean baseline reward per step / (1 - discount)) or "zero" (optimistic)"""
    calibration_runs: int = bounded(4, 1, 50)
    """constant-controller rollouts from the training start that set the ranges, scales and q0 below"""
    input_percentiles: list[float] = bounded([5.0, 95.0], 0.0, 100.0)
    """FQL input ranges: outer set centres at these percentiles of the baseline's observed states [%]"""
    load_percentile: float = bounded(99.0, 50.0, 100.0)
    """reward force / moment graded VB: this percentile of the baseline's step-peak force / moment components [%]"""
    eval_noise_seeds: int = bounded(10, 1, 200)
    """sensor-noise seeds over which each controller is run from the training start per learning seed (no learning)"""
    sweep_noise_seeds: int = bounded(2, 1, 50)
    """sensor-noise seeds per learning seed, controller and tilt of the tilt sweep"""
    ceiling_seeds: int = bounded(2, 1, 20)
    """sensor-noise seeds per candidate in the search for the best fixed damping of the action set"""
    sensitivity_seeds: int = bounded(3, 1, 20)
    """learning seeds per arm of the sensitivity study (seeds 0, 1, ...: the headline's first ones)"""
    sensitivity_episodes: int = bounded(100, 2, 2000)
    """training episodes per arm of the sensitivity study; its greedy phase runs from explore_episodes to here"""
    sensitivity_discounts: list[float] = bounded([0.9, 0.95], 0.0, 0.99)
    """the discounts gamma tried beside the paper's 0.5"""
    low_damping_scale: float = bounded(2 / 3, 0.05, 1.0)
    """lowest x, y, z damping factor of the low-damping arm (the paper's 50/75 ratio; the headline's is 0.8)"""
    sweep_scale: list[float] = bounded([0.5, 2 / 3, 0.8, 1.0, 4 / 3, 2.0], 0.05, 20.0)
    """factors on the constant baseline for the damping-unit sweep"""
    window: int = bounded(10, 2, 200)
    """episodes per first window and moving average of Fig. 10"""
    band: float = bounded(0.1, 0.01, 1.0)
    """convergence band: moving average within this fraction of its final value"""
    entire_tasks: int = bounded(25, 1, 200)
    """entire-process runs from random initial positions (paper: 25), dealt out over the seeds"""
    entire_range_mm: float = bounded(10.0, 0.0, 12.0)
    """initial xy error of the entire process, uniform in +-this per axis [mm] (the search data range)"""
    approach_height_mm: float = bounded(10.0, 0.5, 30.0)
    """start height of the entire process: tip of the peg above the plate [mm]"""
    max_search_steps: int = bounded(150, 5, 5000)
    """cap on 0.5 mm search moves per task"""
    search_train_stride: int = bounded(1, 1, 1000)
    """every n-th sample of notebook 01's dataset trains the search classifier (1: all, as notebook 01)"""
    render_gif: bool = True
    """write animated GIFs of one learned insertion and one entire process"""

    QUICK: ClassVar[dict[str, Any]] = {"seeds": 2, "episodes": 8, "explore_episodes": 4, "tilt_sweep_deg": [8.0],
                                       "goal_depth_mm": 12.0, "k_max": 20, "sweep_scale": [1.0], "window": 2,
                                       "calibration_runs": 2, "eval_noise_seeds": 2, "sweep_noise_seeds": 1,
                                       "ceiling_seeds": 1, "sensitivity_seeds": 1, "sensitivity_episodes": 6,
                                       "sensitivity_discounts": [0.9], "entire_tasks": 2, "entire_range_mm": 2.0,
                                       "approach_height_mm": 2.0, "max_search_steps": 40, "search_train_stride": 2,
                                       "render_gif": False}

    def check(self) -> None:
        if self.new_tilt_deg <= self.train_tilt_deg:
            raise ParameterError(f"new_tilt_deg = {self.new_tilt_deg} must be larger than "
                                 f"train_tilt_deg = {self.train_tilt_deg} (Fig. 12 tests a larger angle)")
        for name in ("episodes", "sensitivity_episodes"):
            if getattr(self, name) <= self.explore_episodes:
                raise ParameterError(f"{name} = {getattr(self, name)} must exceed explore_episodes = "
                                     f"{self.explore_episodes} (a greedy phase after the exploration)")
        if self.window > self.explore_episodes:
            raise ParameterError(f"window = {self.window} must fit in the exploration (explore_episodes = "
                                 f"{self.explore_episodes}): the first window is the start of training")
        if self.sensitivity_episodes > self.episodes:
            raise ParameterError(f"sensitivity_episodes = {self.sensitivity_episodes} may not exceed episodes = "
                                 f"{self.episodes} (the paper's arm is the headline's first episodes)")
        if self.sensitivity_seeds > self.seeds:
            raise ParameterError(f"sensitivity_seeds = {self.sensitivity_seeds} may not exceed seeds = {self.seeds}")
        if len(self.constant_b) != 6:
            raise ParameterError("constant_b needs six values [x, y, z, rx, ry, rz]")
        for name in ("action_scale_rot", "action_scale_trans"):
            if len(getattr(self, name)) < 2:
                raise ParameterError(f"{name} needs at least two factors (one action is no choice)")
        if self.low_damping_scale >= min(self.action_scale_trans):
            raise ParameterError(f"low_damping_scale = {self.low_damping_scale!r} must lie below the action set's "
                                 f"lowest factor {min(self.action_scale_trans)!r}")
        p = self.input_percentiles
        if len(p) != 2 or not p[0] < p[1]:
            raise ParameterError(f"input_percentiles = {p!r} must be two increasing percentiles [lo, hi]")

    # ---------------------------------------------------------------- derived
    def settings(self) -> Settings:
        return Settings(k_max=self.k_max, hold_steps=self.hold_steps, goal_depth=self.goal_depth_mm * 1e-3,
                        clearance=self.clearance_mm * 1e-3, force_target=self.force_target_n,
                        force_limit=self.force_limit_n, torque_limit=self.torque_limit_nm,
                        constant_b=tuple(self.constant_b),
                        action_scale=(tuple(self.action_scale_trans), tuple(self.action_scale_rot)),
                        inertia=self.inertia, lever=self.lever_m, learning_rate=self.learning_rate,
                        discount=self.discount, epsilon_start=self.epsilon_start,
                        explore_episodes=self.explore_episodes, q_init=self.q_init)

    def sensitivity_arms(self, settings: Settings, rollouts: Sequence[dict[str, np.ndarray]]) -> dict[str, Settings]:
        """The hypotheses of the sensitivity study, one change at a time from the calibrated
        ``settings`` (``rollouts``: the baseline rollouts they were calibrated on): the depth as
        a third input, the other discounts (recalibrated: q0 depends on gamma), the success bonus
        credited to every step, the lower translational damping limit, and that limit with a
        failure penalty. The paper's setting itself is the headline (not rerun here)."""
        arms = {"depth as 3rd input": replace(settings, depth_input=True)}
        for g in self.sensitivity_discounts:
            arms[f"gamma {g:g}"] = calibrate(replace(settings, discount=float(g)), rollouts,
                                             self.input_percentiles, self.load_percentile)
        arms["bonus on every step"] = replace(settings, bonus_credit="every step")
        trans, rot = settings.action_scale
        low = (float(self.low_damping_scale),) + tuple(trans[1:])
        arms[f"x,y,z lowest {self.low_damping_scale:.2f}x"] = replace(settings, action_scale=(low, rot))
        arms[f"x,y,z lowest {self.low_damping_scale:.2f}x + failure penalty"] = replace(
            settings, action_scale=(low, rot), failure_penalty=True)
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
    explore_episodes: int = 60  # [episodes] exploration ends here
    q_init: str = "neutral"  # "neutral" (q_neutral) or "zero"
    depth_input: bool = False  # the depth (fraction of the goal) as a third FQL input
    bonus_credit: str = "last step"  # where the learner is credited r1 (control.damping_insertion.BONUS_CREDITS)
    failure_penalty: bool = False  # an unsafe step costs gamma / (1 - gamma) (see reward())
    force_max: float = 30.0  # [N] placeholder until calibrate()
    moment_max: float = 3.0  # [N m] placeholder until calibrate()
    input_ranges: tuple | None = None  # calibrate(): per direction ((V lo, V hi), (F lo, F hi)), SI
    q_neutral: tuple | None = None  # calibrate(): per direction mean baseline reward / (1 - discount)

    @property
    def calibrated(self) -> bool:
        return self.input_ranges is not None and self.q_neutral is not None

    def epsilon(self, episode: int) -> float:
        """The exploration rate of training episode ``episode`` (0-based)."""
        return linear_epsilon(episode, self.epsilon_start, self.explore_episodes)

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

    def penalty(self) -> float:
        """The failure penalty of an unsafe step: ``gamma / (1 - gamma)`` if on, else 0. An unsafe
        end is then worth ``r2 - gamma / (1 - gamma)``, what going on would be worth if every
        later step earned the worst reward (-1): never more than going on."""
        return self.discount / (1.0 - self.discount) if self.failure_penalty else 0.0

    def reward(self) -> FuzzyReward:
        return FuzzyReward(goal_depth=self.goal_depth, k_max=self.k_max, force_max=self.force_max,
                           moment_max=self.moment_max, failure_penalty=self.penalty())

    def policy_kwargs(self) -> dict[str, Any]:
        """The :func:`peginhole.control.damping_insertion.rollout` options of this setting."""
        return {"depth_input": self.depth_input, "bonus_credit": self.bonus_credit}


# ---------------------------------------------------------------- the env, the learner, one episode
def make_env(settings: Settings, *, render: bool = False, init_height_mm: float = 1.0,
             terminate_on_unsafe: bool = True, sensor: FTSensorSpec | None = None) -> VariableImpedanceWrapper:
    """``peginhole/Insert-v0`` (30 mm peg, 40 mm hole, aluminium friction, F/T noise on) under the
    six-direction impedance controller of eq. (1) with the damping as the action; ``sensor``: the
    F/T sensor's figures (None: the env's default)."""
    s = settings
    inner = gym.make("peginhole/Insert-v0", clearance_mm=s.clearance * 1e3, goal_depth_mm=s.goal_depth * 1e3,
                     max_steps=10**9 if not terminate_on_unsafe else s.k_max * s.hold_steps + 1,
                     force_limit_n=s.force_limit, torque_limit_nm=s.torque_limit, init_height_mm=init_height_mm,
                     terminate_on_unsafe=terminate_on_unsafe, render_mode="rgb_array" if render else None,
                     sensor=sensor)
    sets = s.action_sets()
    lo = np.minimum([sets[d].min() for d in AXES], s.constant_si())
    hi = np.maximum([sets[d].max() for d in AXES], s.constant_si())
    return VariableImpedanceWrapper(inner, inertia=paper_gains_to_si(s.inertia, s.lever), damping_range=(lo, hi),
                                    target_wrench=(0.0, 0.0, s.force_target, 0.0, 0.0, 0.0),
                                    hold_steps=s.hold_steps, max_steps=s.k_max)


def build_learner(settings: Settings, rng: np.random.Generator, q: dict[str, np.ndarray] | None = None
                  ) -> DirectionalFQL:
    """One FQL per direction (5 sets on each of its inputs over the calibrated ranges -- 25 rules,
    125 with the depth input --, the direction's action set, q-values initialised per
    ``settings.q_init`` or taken from ``q``). An untrained rule's greedy action is the baseline
    damping, so the greedy policy before training is the constant controller."""
    s = settings
    if not s.calibrated:
        raise ParameterError("settings are not calibrated: call calibrate(settings, baseline_rollouts(...)) first")
    sets = s.action_sets()
    learners = {}
    for i, d in enumerate(AXES):
        q0 = s.q_neutral[i] if s.q_init == "neutral" else 0.0
        ranges = [tuple(r) for r in s.input_ranges[i]] + ([DEPTH_RANGE] if s.depth_input else [])
        names = INPUT_NAMES[d] + (("depth",) if s.depth_input else ())
        one = DirectionalFQL.build({d: ranges}, rng=rng, actions=sets[d], input_names={d: names},
                                   learning_rate=s.learning_rate, discount=s.discount, epsilon=s.epsilon_start,
                                   q_init=q0, default_action=s.baseline_index(i))
        learners[d] = one[d]
    out = DirectionalFQL(learners)
    for d in AXES if q is not None else ():
        out[d].q[:] = q[d]
    return out


def summary(ep: Episode, *, keep_trace: bool = False) -> dict[str, Any]:
    """The numbers of one episode (and its traces for Figs. 11-12 with ``keep_trace``)."""
    out = {"steps": ep.steps, "success": ep.success, "unsafe": ep.unsafe, "reward": ep.reward,
           "peak_force": ep.peak_force, "peak_moment": ep.peak_moment, "contact_cost": ep.contact_cost}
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
            ep = rollout(env, constant_policy(settings.constant_si()), reward, seed=int(rng.integers(2**31)),
                         tilt_deg=tilt_deg)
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
    ranges = tuple(tuple(percentile_ranges(states[:, i, :2], lo, hi, names=INPUT_NAMES[d]))
                   for i, d in enumerate(AXES))
    force_max = float(np.percentile(peaks[:, :3], load_percentile))
    moment_max = float(np.percentile(peaks[:, 3:], load_percentile))
    s = replace(settings, input_ranges=ranges, force_max=force_max, moment_max=moment_max)
    rewards = np.concatenate([baseline_rewards(s, r) for r in rollouts])
    return replace(s, q_neutral=tuple(float(v) for v in rewards.mean(axis=0) / (1.0 - s.discount)))


def baseline_rewards(settings: Settings, rollout_record: dict[str, np.ndarray]) -> np.ndarray:
    """The paper's reward (steps, 6) of one recorded rollout under ``settings``' reward."""
    reward = settings.reward()
    r = rollout_record
    force, moment = fig5_inputs(r["step_peak"])
    out = reward.r2(r["step_depth"][:, None], r["step_delta"][:, None], force, moment)
    if r["success"]:
        out[-1] += reward.r1(int(r["steps"]))
    return out


def contact_grades(settings: Settings, rollouts: Sequence[dict[str, np.ndarray]]) -> np.ndarray:
    """Table 2 (b)'s contact grade of every recorded step (steps, 6) under ``settings``' reward."""
    peaks = np.concatenate([r["step_peak"] for r in rollouts])
    return settings.reward().contact_grade(*fig5_inputs(peaks))


# ---------------------------------------------------------------- the ceiling: best fixed damping
def best_fixed_damping(settings: Settings, tilt_deg: float, seed: int, n_noise: int,
                       max_passes: int = 3) -> dict[str, Any]:
    """The best constant damping of the action set from the training start, by the learner's
    objective (the accumulated reward of Fig. 10, mean over ``n_noise`` sensor-noise seeds).

    Coordinate search: start from the baseline; for each direction in turn try its other
    actions with the rest fixed and keep the best; repeat until a pass changes nothing (at
    most ``max_passes``). Returns the chosen action indices, the damping in SI and paper
    numbers, and every candidate tried (indices, mean reward, steps, peak |F|, contact cost).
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
            eps = [rollout(env, constant_policy(b), reward, seed=n, tilt_deg=tilt_deg) for n in noise]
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
def train_seed(seed: int, settings: Settings, episodes: int, train_tilt_deg: float,
               snapshots: Sequence[int] = ()) -> dict[str, Any]:
    """FQL training (Fig. 10) from the fixed start: ``episodes`` episodes, exploration by
    ``settings.epsilon`` (it ends at ``settings.explore_episodes``), each episode with its own
    sensor-noise seed drawn from ``seed``.

    The schedule is fixed in episodes and the random streams do not depend on the run's length,
    so the first ``n`` episodes of a long run are those of an ``n``-episode run of the same seed.
    Returns per-episode ``train_steps``, ``train_reward``, ``train_success``, ``train_unsafe``,
    ``train_epsilon``; the final q-tables ``q``; ``q_at``: episode -> q-tables after that many
    training episodes, for each of ``snapshots``.
    """
    rng = seed_everything(seed)
    learner = build_learner(settings, np.random.default_rng([seed, 1]))
    reward = settings.reward()
    env = make_env(settings)
    cols = {k: [] for k in ("train_steps", "train_reward", "train_success", "train_unsafe", "train_epsilon")}
    q_at = {}
    try:
        for e in range(episodes):
            if e in snapshots:
                q_at[e] = learner.q_tables()
            learner.epsilon = settings.epsilon(e)
            ep = rollout(env, learner.act, reward, seed=int(rng.integers(2**31)), tilt_deg=train_tilt_deg,
                         learner=learner, **settings.policy_kwargs())
            for k, v in zip(cols, (ep.steps, ep.reward, ep.success, ep.unsafe, learner.epsilon)):
                cols[k].append(v)
    finally:
        env.close()
    if episodes in snapshots:
        q_at[episodes] = learner.q_tables()
    return {**{k: np.array(v) for k, v in cols.items()}, "q": learner.q_tables(), "q_at": q_at}


def evaluate_seed(seed: int, settings: Settings, policies: dict[str, dict[str, np.ndarray] | np.ndarray],
                  train_tilt_deg: float, n_noise: int, tilt_sweep_deg: Sequence[float] = (),
                  sweep_policies: Sequence[str] = (), sweep_noise: int = 1) -> dict[str, dict[float, list]]:
    """Each of ``policies`` (name -> q-tables of a greedy FQL policy, or six SI dampings of a
    constant controller) from the training start over ``n_noise`` sensor-noise seeds, and each of
    ``sweep_policies`` from every tilt of ``tilt_sweep_deg`` over the first ``sweep_noise`` of them.
    No learning; the noise seeds are drawn from ``seed`` and shared by all policies (paired runs).

    Returns ``name -> tilt -> list of episode summaries`` (the first run of each with its traces).
    """
    noise = [int(s) for s in spawn_seeds(int(seed) + 10_000, max(int(n_noise), int(sweep_noise)))]
    reward = settings.reward()
    env = make_env(settings)
    fns = {}
    for name, p in policies.items():
        if isinstance(p, dict):
            fns[name] = build_learner(settings, np.random.default_rng(0), q=p).greedy
        else:
            fns[name] = constant_policy(p)
    jobs = [(name, float(train_tilt_deg), noise[:n_noise]) for name in policies]
    jobs += [(name, float(t), noise[:sweep_noise]) for t in tilt_sweep_deg for name in sweep_policies
             if float(t) != float(train_tilt_deg)]
    out: dict[str, dict[float, list]] = {}
    try:
        for name, tilt, seeds in jobs:
            runs = [rollout(env, fns[name], reward, seed=n, tilt_deg=tilt, **settings.policy_kwargs()) for n in seeds]
            out.setdefault(name, {})[tilt] = [summary(r, keep_trace=(i == 0)) for i, r in enumerate(runs)]
    finally:
        env.close()
    return out


def headline_seed(seed: int, settings: Settings, episodes: int, train_tilt_deg: float, ceiling_b: Sequence[float],
                  n_noise: int, tilt_sweep_deg: Sequence[float], sweep_noise: int) -> dict[str, Any]:
    """One seed of the headline: :func:`train_seed` (with the q-tables at the end of exploration
    kept) and :func:`evaluate_seed` of the final greedy policy (``learned``), the policy frozen at
    the end of exploration (``frozen``), the constant controller and the best fixed damping
    (``ceiling``); the learned, constant and ceiling controllers also over the tilt sweep."""
    tr = train_seed(seed, settings, episodes, train_tilt_deg, snapshots=(settings.explore_episodes,))
    policies = {"learned": tr["q"], "frozen": tr["q_at"][settings.explore_episodes],
                "constant": settings.constant_si(), "ceiling": np.asarray(ceiling_b, float)}
    ev = evaluate_seed(seed, settings, policies, train_tilt_deg, n_noise, tilt_sweep_deg,
                       ("learned", "constant", "ceiling"), sweep_noise)
    return {**tr, "eval": ev}


def damping_sweep(settings: Settings, scales: Sequence[float], tilt_deg: float, seed: int = 0) -> dict[float, dict]:
    """The constant controller with the whole baseline damping scaled by each factor, from the
    training start: steps, success and peak force / moment per factor (the unit check)."""
    env = make_env(settings)
    reward = settings.reward()
    # a wider action box so that factors beyond the action set can be applied
    env.action_space = gym.spaces.Box((min(scales) * settings.constant_si()).astype(np.float32),
                                      (max(scales) * settings.constant_si()).astype(np.float32), dtype=np.float32)
    try:
        return {float(s): summary(rollout(env, constant_policy(settings.constant_si() * s), reward, seed=seed,
                                          tilt_deg=tilt_deg)) for s in scales}
    finally:
        env.close()


def insertion_frames(settings: Settings, q: dict[str, np.ndarray], tilt_deg: float, *, seed: int = 0) -> list:
    """RGB frames of one greedy insertion of a learned policy (for a GIF)."""
    env = make_env(settings, render=True)
    try:
        ep = rollout(env, build_learner(settings, np.random.default_rng(0), q=q).greedy, settings.reward(),
                     seed=seed, tilt_deg=tilt_deg, render=True, **settings.policy_kwargs())
    finally:
        env.close()
    return ep.frames


# ---------------------------------------------------------------- claim measures
def reduction(first: np.ndarray, later: np.ndarray) -> np.ndarray:
    """(first - later) / first: the steps saved, a fraction of the first window's."""
    first = np.asarray(first, float)
    return (first - np.asarray(later, float)) / first


def increase(first: np.ndarray, later: np.ndarray) -> np.ndarray:
    """(later - first) / |first|: the reward gained (the reward is negative), a fraction."""
    first = np.asarray(first, float)
    return (np.asarray(later, float) - first) / np.abs(first)


def failure_tilt(results: dict[float, list[dict]]) -> float:
    """The smallest tilt at which some run of the controller fails (inf if none does)."""
    failed = [t for t, runs in sorted(results.items()) if not all(r["success"] for r in runs)]
    return failed[0] if failed else math.inf


def fig12_tilt(success_by_tilt: dict[float, float], train_tilt: float, share: float = 0.8) -> float | None:
    """The largest tilt above the training tilt at which the learned policy succeeds in at
    least ``share`` of its runs (Fig. 12's premise); None if there is none."""
    ok = [t for t, s in success_by_tilt.items() if t > train_tilt and s >= share]
    return max(ok) if ok else None


# ---------------------------------------------------------------- reading the results
def curves(results: Sequence[dict[str, Any]], key: str, stop: int | None = None) -> np.ndarray:
    """A per-episode record (``train_steps``, ``train_reward`` ...) stacked over seeds (seeds x episodes)."""
    return np.array([r[key][:stop] for r in results], dtype=float)


def runs(results: Sequence[dict[str, Any]], controller: str, tilt: float, key: str) -> np.ndarray:
    """One metric of ``controller``'s evaluation runs at ``tilt`` [deg], seeds x runs."""
    return np.array([[e[key] for e in r["eval"][controller][float(tilt)]] for r in results], dtype=float)


def tilt_metrics(results: Sequence[dict[str, Any]], controller: str) -> tuple[list[float], dict[str, np.ndarray]]:
    """Tilts of the sweep and ``success`` / ``steps`` / ``peak_force`` / ``peak_moment`` as
    seeds x tilts arrays (each the mean over that seed's runs at that tilt)."""
    tilts = sorted(results[0]["eval"][controller])
    keys = ("success", "steps", "peak_force", "peak_moment")
    return tilts, {k: np.array([[np.mean([e[k] for e in r["eval"][controller][t]]) for t in tilts]
                                for r in results], dtype=float) for k in keys}


def reward_signal(results: Sequence[dict[str, Any]], tilt: float) -> dict[str, np.ndarray]:
    """How loudly the reward tells the dampings apart, per seed, from the first evaluation run at
    ``tilt``: ``gap`` = the best fixed damping's mean reward per step minus the constant
    controller's (mean over directions; what choosing better buys per step), ``spread`` = the
    standard deviation of the constant controller's reward over its steps (what the depth and
    the contacts change from step to step, with the damping held fixed)."""
    gap, spread = [], []
    for r in results:
        c = np.asarray(r["eval"]["constant"][float(tilt)][0]["rewards"]).mean(axis=1)
        b = np.asarray(r["eval"]["ceiling"][float(tilt)][0]["rewards"]).mean(axis=1)
        # the last step carries the success bonus r1: per-step comparison without it
        gap.append(b[:-1].mean() - c[:-1].mean())
        spread.append(c[:-1].std(ddof=1))
    return {"gap": np.array(gap), "spread": np.array(spread)}


# ---------------------------------------------------------------- the entire process
def search_classifier(path: str, stride: int = 1) -> dict[str, Any]:
    """Notebook 01's classifier: its saved training collection (``path``, the
    :meth:`~peginhole.learn.direction_mlp.DirectionDataset.load` format) and its fit (seed
    :data:`SEARCH_SEED`); with ``stride`` > 1 every ``stride``-th sample only (a quick run). The
    force loop it was pressed with is read from the dataset's metadata. Returns the ``model``,
    the ``press`` settings, its ``held_out_accuracy`` (on the fit's held-out split) and ``n_samples``."""
    data = dm.DirectionDataset.load(path)
    if stride > 1:
        data = dm.DirectionDataset(data.data[::stride], data.labels[::stride], dict(data.meta))
    missing = [k for k in ("force_target_n", "force_band_n", "steady_steps", "damping_z_n_s_per_m") if k not in data.meta]
    if missing:
        raise ParameterError(f"{path}: the dataset's metadata lacks {missing[0]!r} (the force loop it was pressed with)")
    m = data.meta
    press = PressSettings(force_target=float(m["force_target_n"]), force_band=float(m["force_band_n"]),
                          steady_steps=int(m["steady_steps"]), damping_z=float(m["damping_z_n_s_per_m"]))
    model = dm.train_direction_mlp(data, seed=SEARCH_SEED)
    test = model.test_index
    held_out = float(np.mean(model.predict_features(data.features[test]) == data.labels[test]))
    return {"model": model, "press": press, "held_out_accuracy": held_out, "n_samples": len(data)}


def tasks_per_seed(n_tasks: int, n_seeds: int) -> int:
    """Entire-process tasks each learning seed runs (``n_tasks`` dealt out, rounded up)."""
    return -(-int(n_tasks) // int(n_seeds))


def entire_process_seed(seed: int, settings: Settings, q: dict[str, np.ndarray], model, press: PressSettings,
                        n_tasks: int, half_range: float, approach_height: float, tilt_deg: float,
                        max_search_steps: int, render: bool = False) -> dict[str, Any]:
    """Section IV-C for one learning seed: ``n_tasks`` entire processes
    (:func:`peginhole.control.entire_process.run_arms`) from random start errors (uniform in
    +-``half_range`` [m] per axis), ``approach_height`` [m] above the plate, rotated ``tilt_deg``
    about x (held until the insertion), with the seed's learned policy (``learned``) and with the
    constant controller (``constant``) as the insertion. The scene's F/T sensor is the
    measurement-error model's at 1x (the sensor notebook 01's classifier was trained with), and
    the search meets the model's tare, drift and press tilts as in notebook 01. Returns per arm
    one record per task and the ``frames`` of the first learned task with ``render``."""
    rng = np.random.default_rng([seed, 4])
    tasks = [(rng.uniform(-half_range, half_range, 2), int(rng.integers(2**31))) for _ in range(int(n_tasks))]
    policies = {"learned": build_learner(settings, np.random.default_rng(0), q=q).greedy,
                "constant": constant_policy(settings.constant_si())}
    env = make_env(settings, render=render, init_height_mm=approach_height * 1e3, terminate_on_unsafe=False,
                   sensor=MeasurementErrors().sensor_spec())
    try:
        out, frames = run_arms(env, model, policies, settings.reward(), tasks, render_first=render, tilt_deg=tilt_deg,
                               press=press, max_search_steps=max_search_steps, depth_input=settings.depth_input)
    finally:
        env.close()
    return {**out, "frames": frames}


__all__ = ["Config", "Settings", "baseline_rewards", "baseline_rollouts", "best_fixed_damping", "build_learner",
           "calibrate", "contact_grades", "curves", "damping_sweep", "entire_process_seed", "evaluate_seed",
           "failure_tilt", "fig12_tilt", "headline_seed", "increase", "insertion_frames", "make_env", "reduction",
           "reward_signal", "runs", "search_classifier", "summary", "tasks_per_seed", "tilt_metrics", "train_seed"]
