"""Notebook 03 (paper 001, Hou et al., FLDVTSP-RL): part 1, variable time-scale predictions
(GVFs learned by on- and off-policy TD(λ), section II and IV-B) and the fuzzy gain map
(section III-B, Table I) on the dual peg-in-hole task (section IV-A); part 2, FLDVTSP-DQN and
FLDVTSP-DDPG against typical DQN and DDPG (sections III-C/D, IV-C.1-2, Algorithm 2, Figs. 11-18).

The mechanisms live elsewhere: the task in :mod:`peginhole.envs.dual_peg`, eq. (12) in
:mod:`peginhole.control.impedance`, GVFs in :mod:`peginhole.learn.gvf`, tile coding in
:mod:`peginhole.learn.tiles`, the gain map in :mod:`peginhole.learn.fls_gains`. This module
wires them into Algorithm 1 and the paper's Figs. 7-10:

- :func:`make_env` builds the task with the motion of the behaviour policy (one direction a
  step, magnitude from eq. 12);
- :func:`collect` runs a policy over the six directions for a number of steps (Algorithm 1,
  lines 2-13) and returns a :class:`Record`;
- :func:`questions` turns a record into cumulants and continuations (eqs. 20, 21, and the
  force at a time scale) and :func:`make_horde` builds the GVFs that ask them;
- :func:`learn_horde` runs TD(λ) over a record in time order (lines 14-22);
- :func:`collect_seed` gathers one seed's records (training, held-out, Fig. 7), the
  expensive part; :func:`learn_and_evaluate` learns from the training record and measures
  every error against the true returns of the held-out records; :func:`fig7_measures`
  reads Fig. 7 off the records.

Part 2 (the action spaces are in :mod:`peginhole.envs.fldvtsp`, the learners in
:mod:`peginhole.learn.sb3_agents`):

- :func:`force_predictor` learns the six force GVFs of one seed (Algorithm 2's input ϖ);
- :func:`make_agent_env` builds one agent's env, wrapped in :class:`EpisodeLog`;
- :func:`train_and_evaluate` trains one agent for one seed and evaluates it at both fits (one
  job of the agent × seed fan-out); :func:`evaluate_fixed` runs a fixed action (the expert alone,
  the positive control); :func:`rollouts` measures deterministic runs;
- :func:`command_spread` and :func:`embed_commands` measure and draw the explored action space;
  :func:`assembly_frames` renders one assembly.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from peginhole.axes import AXES
from peginhole.config import NotebookConfig, ParameterError, bounded, check_number, check_range
from peginhole.envs.dual_peg import (INIT_POSES, DirectionImpedanceWrapper, DualPegTask,
                                     make_dual_peg_env)
from peginhole.envs.fldvtsp import (CartesianBoxWrapper, CartesianDiscreteWrapper, ImpedanceDirectionWrapper,
                                    ImpedanceResidualWrapper, PredictionGains)
from peginhole.learn import sb3_agents
from peginhole.learn.dynamics import MODELS, DynamicsModel, Episode, prediction_error, seeded_model, transitions
from peginhole.learn.fls_gains import GAIN_MAX, FuzzyGainMap
from peginhole.learn.gps import GPSSettings, guided_policy_search
from peginhole.learn.ilqg import QuadraticCost
from peginhole.learn.gvf import (BEHAVIOUR_POLICY, GVF, TARGET_POLICY_1, TARGET_POLICY_2, Horde,
                                 scaled_cumulant, true_returns)
from peginhole.learn.sb3_agents import DDPG_HYPER, build_ddpg, build_dqn
from peginhole.learn.tiles import TileCoder
from peginhole.seeding import seed_everything

CHANNELS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")  # the six predictions, state entries 6-11
POLICIES = {"mu": BEHAVIOUR_POLICY, "pi1": TARGET_POLICY_1, "pi2": TARGET_POLICY_2}


@dataclass
class Config(NotebookConfig):
    """Parameters of notebook 03 (mirrors its ``parameters`` cell)."""

    seeds: int = bounded(5, 1, 50)
    """independent seeds (0, 1, ..., seeds-1); every error is a mean over these with a 95% CI"""
    train_steps: int = bounded(1000, 10, 100000)
    """steps of behaviour-policy data per seed that the GVFs learn from (paper: 1000)"""
    test_steps: int = bounded(300, 10, 100000)
    """steps of each held-out record (behaviour policy, pi1, pi2) for true returns

    Each record is completed to the end of the episode under way; learned predictions meet
    true returns on it."""
    eval_steps: int = bounded(200, 10, 100000)
    """the last steps of a held-out record on which errors are measured (the paper plots 200)"""
    fig7_episodes: int = bounded(3, 2, 1000)
    """episodes of each Fig. 7 record (fixed vs random initial pose, per chamfer size)"""
    scene: str = bounded("nominal", choices=("nominal", "tight"))
    """fit: nominal 29.96/30.00 mm (0.04 mm) or tight 29.98/30.00 mm (0.02 mm)"""
    chamfer_mm: float = bounded(1.0, 0.0, 5.0)
    """radial chamfer width of both holes used by Figs. 8-10 [mm] (the middle of the three)"""
    chamfers_mm: list[float] = bounded([0.5, 1.0, 2.0], 0.0, 5.0)
    """the three chamfer sizes of Fig. 6 (no numbers in the paper: our choice) [mm], each run in Fig. 7"""
    hole_depth_mm: float = bounded(12.0, 5.0, 40.0)
    """bore depth [mm]"""
    goal_depth_mm: float = bounded(6.0, 1.0, 35.0)
    """depth of the shallower peg tip that ends an episode as a success [mm]"""
    init_height_mm: float = bounded(2.0, 0.0, 20.0)
    """height of the peg tips above the plate at reset [mm]"""
    init_pose: str = bounded("paper", choices=tuple(INIT_POSES))
    """initial-pose noise of Figs. 8-10: paper (+-0.03 mm, +-0.5 deg) or code (+-0.3 mm, 0 deg)"""
    physics_dt: float = bounded(0.001, 0.0005, 0.002)
    """simulator step [s]; the control step is 8 ms"""
    target_force_n: float = bounded(50.0, 1.0, 79.0)
    """F_d^z: downward force the expert command of eq. (12) regulates [N] (authors' code: 50 N)"""
    collect_gain_fraction: float = bounded(0.5, 0.01, 1.0)
    """K_p during data collection as a fraction of Table I's maxima (0.5: the M set's centre)"""
    kd_ratio: float = bounded(0.3, 0.0, 5.0)
    """K_d as a multiple of K_p (the paper derives K_d from K_p without saying how)"""
    hit_force_n: float = bounded(5.0, 0.5, 79.0)
    """the pegs 'hit the holes' (eqs. 20-21) while the measured force magnitude exceeds this [N]"""
    n_tilings: int = bounded(10, 1, 64)
    """tilings per state dimension (paper: ten)"""
    tile_bins: int = bounded(10, 1, 100)
    """tiles per tiling across [-1, 1] of one state dimension (not in the paper)"""
    memory_size: int = bounded(1024, 16, 65536)
    """feature entries per state dimension (paper: 1024)"""
    alpha0: float = bounded(0.1, 1e-4, 1.0)
    """TD(lambda) step size times the number of active tiles (alpha is alpha0 / n_active)"""
    lam: float = bounded(0.6, 0.0, 1.0)
    """trace decay lambda (authors' code default 0.6)"""
    passes: int = bounded(1, 1, 100)
    """passes over the training record in time order (Algorithm 1 reads it once)"""
    gammas: list[float] = bounded([0.4, 0.8, 0.9, 0.96], 0.0, 0.999)
    """discount rates of the Fig. 9 time-scale predictions (the authors' stored results use these)"""
    force_gamma: float = bounded(0.9, 0.0, 0.999)
    """discount of the Fig. 10 force predictions, cumulant (1 - gamma) F (time scale 10 steps)"""

    train_episodes: int = bounded(100, 1, 1000)
    """training episodes per agent and seed (paper: 100)"""
    eval_runs: int = bounded(30, 1, 200)
    """evaluation runs per agent, seed and fit (paper: 30 at 29.96 mm and 30 at 29.98 mm)"""
    max_steps: int = bounded(200, 10, 1000)
    """episode cap [steps] (paper: 200)"""
    rl_physics_dt: float = bounded(0.002, 0.0005, 0.002)
    """simulator step of part 2's training and evaluation [s] (part 1 keeps physics_dt)"""
    defuzzification: str = bounded("weighted_average", choices=("weighted_average", "centroid"))
    """FLS defuzzification of the FLDVTSP agents (paper: weighted average; authors' code: centroid)"""
    fls_gain_scale: float = bounded(1.0, 0.01, 1.0)
    """FLDVTSP agents: the FLS output maxima as a multiple of Table I's (1: Table I)"""
    residual_b: float = bounded(0.2, 0.0, 1.0)
    """eq. (16)'s action threshold b of FLDVTSP-DDPG (paper: 0.2)"""
    residual_mode: str = bounded("clip", choices=("clip", "scale"))
    """eq. (16) as printed (clip a to +-b) or the authors' code (scale a by b)"""
    z_in_every_action: bool = True
    """FLDVTSP-DQN: every action of eq. (13) moves along z too (the paper's rows); False: plain one-hot"""
    cart_step_mm: float = bounded(0.5, 0.01, 1.0)
    """typical agents: translation step [mm] (DQN: the +-step of one action; DDPG: the bound of |u|)"""
    cart_step_deg: float = bounded(0.25, 0.01, 0.5)
    """typical agents: rotation step [deg]"""
    sensitivity_seeds: int = bounded(1, 0, 50)
    """seeds of each sensitivity variant (0: no sensitivity study)"""
    render_gif: bool = True
    """render the GIF of one dual-peg assembly (pybullet TinyRenderer)"""

    fig19_runs: int = bounded(100, 1, 1000)
    """evaluation runs of every Fig. 19 policy at the training fit (paper: 100)"""
    mb_model: str = bounded("tvlg", choices=("linear", "mlp", "tvlg"))
    """dynamics model of Dyna-DDPG and BE-DDPG (paper: linear-Gaussian for all baselines)"""
    mb_warmup_episodes: int = bounded(30, 1, 1000)
    """real episodes before Dyna-/BE-DDPG first fit the model (authors' code: 30)"""
    gps_samples: int = bounded(5, 1, 100)
    """GPS: real episodes per iteration; the iterations are train_episodes divided by this, rounded down"""
    gps_kl_step: float = bounded(0.5, 0.001, 100.0)
    """GPS: bound on the trajectory KL per step of the horizon"""
    gps_action_weight: float = bounded(0.1, 1e-4, 100.0)
    """GPS: weight of the scaled action in the quadratic cost (pose weights are 1)"""

    # quick: a pipeline check, not a measurement. train_steps 60 gives each training record a second
    # episode (Fig. 7's spread); train_episodes * max_steps = 104 > SB3's learning_starts (100), so the
    # typical agents and Dyna/BE-DDPG (episodes to the cap) make gradient updates; the 26-step cap leaves
    # room for successes (the expert at 0.5 x Table I needs about 20 steps); gps_samples divides
    # train_episodes (two GPS iterations); physics_dt 0.002 (part 2's step) halves part 1's simulator
    # cost; no GIF (its writer has a unit test)
    QUICK: ClassVar[dict[str, Any]] = {"seeds": 2, "train_steps": 60, "test_steps": 10, "eval_steps": 10,
                                       "fig7_episodes": 2, "chamfers_mm": [1.0], "physics_dt": 0.002,
                                       "train_episodes": 4, "eval_runs": 1, "max_steps": 26, "fig19_runs": 1,
                                       "mb_warmup_episodes": 1, "gps_samples": 2,
                                       "render_gif": False}

    def check(self) -> None:
        if self.goal_depth_mm > self.hole_depth_mm - 1.0:
            raise ParameterError(f"goal_depth_mm = {self.goal_depth_mm!r} must be at least 1 mm above the "
                                 f"hole floor (hole_depth_mm = {self.hole_depth_mm!r})")
        if len(self.gammas) < 2 or list(self.gammas) != sorted(set(self.gammas)):
            raise ParameterError("gammas must list at least two distinct discount rates in increasing order")
        if self.chamfer_mm not in self.chamfers_mm:
            raise ParameterError(f"chamfer_mm = {self.chamfer_mm!r} must be one of chamfers_mm {self.chamfers_mm!r}")
        if self.gps_samples > self.train_episodes:
            raise ParameterError(f"gps_samples = {self.gps_samples!r} must be <= train_episodes = {self.train_episodes!r}")
        if self.eval_steps > self.test_steps:
            raise ParameterError(f"eval_steps = {self.eval_steps!r} must be <= test_steps = {self.test_steps!r}")

    # ---------------------------------------------------------------- derived
    def model_based_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`train_model_based` besides the method and seed."""
        return dict(env_kwargs=self.env_kwargs(physics_dt=self.rl_physics_dt), train_episodes=self.train_episodes,
                    fig19_runs=self.fig19_runs, max_steps=self.max_steps, cart_step_mm=self.cart_step_mm,
                    cart_step_deg=self.cart_step_deg, model=self.mb_model, warmup_episodes=self.mb_warmup_episodes,
                    gps_samples=self.gps_samples, gps_kl_step=self.gps_kl_step,
                    gps_action_weight=self.gps_action_weight)

    def env_kwargs(self, **overrides) -> dict[str, Any]:
        """Keyword arguments of :func:`make_env` (and of :func:`make_dual_peg_env`)."""
        kw = dict(scene=self.scene, chamfer_mm=self.chamfer_mm, hole_depth_mm=self.hole_depth_mm,
                  goal_depth_mm=self.goal_depth_mm, init_height_mm=self.init_height_mm,
                  init_pose=self.init_pose, physics_dt=self.physics_dt,
                  target_force_n=self.target_force_n, gain_fraction=self.collect_gain_fraction,
                  kd_ratio=self.kd_ratio)
        kw.update(overrides)
        return kw

    def learn_kwargs(self) -> dict[str, Any]:
        return dict(n_tilings=self.n_tilings, tile_bins=self.tile_bins, memory_size=self.memory_size,
                    alpha0=self.alpha0, lam=self.lam, passes=self.passes, gammas=tuple(self.gammas),
                    force_gamma=self.force_gamma, hit_force_n=self.hit_force_n)


    def agent_kwargs(self, **overrides) -> dict[str, Any]:
        """Keyword arguments of :func:`train_and_evaluate` besides the agent, seed and predictor."""
        kw = dict(env_kwargs=self.env_kwargs(physics_dt=self.rl_physics_dt), train_episodes=self.train_episodes,
                  eval_runs=self.eval_runs, max_steps=self.max_steps, defuzzification=self.defuzzification,
                  fls_gain_scale=self.fls_gain_scale, residual_b=self.residual_b, residual_mode=self.residual_mode,
                  z_in_every_action=self.z_in_every_action, cart_step_mm=self.cart_step_mm,
                  cart_step_deg=self.cart_step_deg)
        kw.update(overrides)
        return kw


# ---------------------------------------------------------------- the task
def make_env(*, target_force_n: float = 50.0, gain_fraction: float = 0.5, kd_ratio: float = 0.3,
             **scene) -> DirectionImpedanceWrapper:
    """The dual peg-in-hole task with the behaviour policy's motion: one direction a step with
    the magnitude of eq. (12) at fixed gains ``K_p = gain_fraction * GAIN_MAX`` (Table I) and
    ``K_d = kd_ratio * K_p``. ``scene`` goes to :func:`make_dual_peg_env`."""
    task = DualPegTask(make_dual_peg_env(**scene), target_force=(0.0, 0.0, -target_force_n, 0.0, 0.0, 0.0))
    return DirectionImpedanceWrapper(task, gain_fraction * np.asarray(GAIN_MAX), Kd_ratio=kd_ratio)


# ---------------------------------------------------------------- Algorithm 1, data collection
@dataclass
class Record:
    """Transitions ``(s_t, a_t, s_{t+1})`` of one data collection, in time order (SI raw wrench)."""

    obs: np.ndarray  # (n, 12) normalised state s_t (eq. 10)
    obs_next: np.ndarray  # (n, 12) s_{t+1}
    action: np.ndarray  # (n,) motion direction, index into AXES
    behaviour_prob: np.ndarray  # (n,) probability of the action under the collecting policy
    terminal: np.ndarray  # (n,) the episode ended at s_{t+1} (goal, unsafe or step cap)
    success: np.ndarray  # (n,) the episode ended at s_{t+1} at the goal depth
    unsafe: np.ndarray  # (n,) s_{t+1} was beyond the safe threshold
    wrench_next: np.ndarray  # (n, 6) sensor wrench at s_{t+1} [N, N m]
    depth_next: np.ndarray  # (n,) depth of the shallower peg tip at s_{t+1} [mm]
    episode: np.ndarray  # (n,) episode number
    seconds: float  # wall time of the collection [s]

    @property
    def n(self) -> int:
        return int(self.action.size)

    def hit(self, force_n: float) -> np.ndarray:
        """The event 'the pegs hit the holes' at ``s_{t+1}``: measured |F| above ``force_n``."""
        return np.linalg.norm(self.wrench_next[:, :3], axis=1) > force_n

    def episodes(self) -> list[slice]:
        """Index ranges of the episodes (the last one may be unfinished)."""
        ends = np.nonzero(self.terminal)[0] + 1
        starts = np.concatenate([[0], ends])
        stops = np.concatenate([ends, [self.n]])
        return [slice(int(a), int(b)) for a, b in zip(starts, stops) if b > a]


def collect(env: DirectionImpedanceWrapper, policy, steps: int | None, *, seed: int,
            fixed_pose: bool = False, finish_episode: bool = False, episodes: int | None = None) -> Record:
    """Run ``policy`` (six probabilities over ``AXES``, state-independent as eqs. 19, 22, 23)
    for ``steps`` steps, resetting at the goal depth, beyond the safe threshold or at the step
    cap (Algorithm 1, lines 2-13).

    ``seed`` seeds the env at the first reset and the action draws. ``fixed_pose`` starts
    every episode without offset or tilt (Fig. 7's fixed initial pose). ``finish_episode``
    keeps going after ``steps`` until the episode under way ends (held-out records, so that
    every true return is complete). With ``episodes`` given instead of ``steps``, it runs
    that many whole episodes.
    """
    if (steps is None) == (episodes is None):
        raise ParameterError("give exactly one of steps and episodes")
    p = np.asarray(policy, dtype=float)
    if p.shape != (len(AXES),) or abs(p.sum() - 1.0) > 1e-9 or np.any(p < 0):
        raise ParameterError(f"policy must be {len(AXES)} probabilities over {AXES}, got {policy!r}")
    rng = np.random.default_rng([seed, 7])
    options = {"offset_mm": (0.0, 0.0), "tilt_deg": (0.0, 0.0)} if fixed_pose else None
    t0 = time.perf_counter()
    obs, _ = env.reset(seed=seed, options=options)
    rows: dict[str, list] = {k: [] for k in ("obs", "obs_next", "action", "behaviour_prob", "terminal",
                                              "success", "unsafe", "wrench_next", "depth_next", "episode")}
    episode, t = 0, 0
    def more() -> bool:
        if episodes is not None:
            return episode < episodes
        return t < steps or (finish_episode and bool(rows["terminal"]) and not rows["terminal"][-1])

    while more():
        a = int(rng.choice(len(AXES), p=p))
        obs_next, _, term, trunc, info = env.step(a)
        done = bool(term or trunc)
        for k, v in (("obs", obs), ("obs_next", obs_next), ("action", a), ("behaviour_prob", p[a]),
                     ("terminal", done), ("success", info["success"]), ("unsafe", info["unsafe"]),
                     ("wrench_next", info["wrench"]), ("depth_next", info["depth_mm"]), ("episode", episode)):
            rows[k].append(v)
        t += 1
        if done:
            episode += 1
            obs, _ = env.reset(options=options)
        else:
            obs = obs_next
    arrays = {k: np.asarray(v) for k, v in rows.items()}
    return Record(**arrays, seconds=time.perf_counter() - t0)


# ---------------------------------------------------------------- the questions (eqs. 5, 20, 21)
def questions(rec: Record, *, hit_force_n: float, gammas, force_gamma: float) -> dict[str, dict]:
    """Cumulants ``C_{t+1}`` and continuations ``gamma_{t+1}`` of every GVF, per transition.

    - ``hit/<ch>`` (Fig. 8, eq. 20): ``gamma = 0`` while the pegs hit the holes, 1 otherwise;
      ``C = (1 - gamma) F^ch`` (normalised force): the force at the next hit.
    - ``time/<gamma>`` (Fig. 9, eq. 21): ``C = 1`` while the pegs hit the holes, else 0, at a
      constant ``gamma``: a discounted count of hit steps, at most ``1 / (1 - gamma)``.
    - ``force/<ch>`` (Fig. 10): ``C = (1 - force_gamma) F^ch`` at a constant ``force_gamma``:
      the force averaged over the next ``1 / (1 - force_gamma)`` steps.

    Every episode end is a termination (``gamma = 0`` there, no cumulant beyond it): the
    questions are about the episode under way. Returns ``{name: {"c": (n,), "g": (n,)}}``.
    """
    hit = rec.hit(hit_force_n)
    f = rec.obs_next[:, 6:12].astype(float)
    end = rec.terminal
    out = {}
    g_event = np.where(hit, 0.0, 1.0)  # eq. 20's gamma: 0 when the pegs hit the holes
    for i, ch in enumerate(CHANNELS):
        out[f"hit/{ch}"] = {"c": scaled_cumulant(f[:, i], g_event), "g": np.where(end, 0.0, g_event)}
    for g in gammas:
        out[f"time/{g:g}"] = {"c": hit.astype(float), "g": np.where(end, 0.0, g)}
    for i, ch in enumerate(CHANNELS):
        out[f"force/{ch}"] = {"c": (1.0 - force_gamma) * f[:, i], "g": np.where(end, 0.0, force_gamma)}
    return out


def make_coder(*, n_tilings: int, tile_bins: int, memory_size: int) -> TileCoder:
    """Tile coding of the 12-D normalised state, one group per dimension: ``n_tilings`` 1-D
    tilings of ``tile_bins`` tiles over [-1, 1], each dimension in its own block of
    ``memory_size`` entries (hashed only if its tiles do not fit)."""
    return TileCoder.per_dimension([-1.0] * 12, [1.0] * 12, tile_bins, n_tilings,
                                   memory_size=memory_size, out_of_range="clip")


def make_horde(coder: TileCoder, names: list[str], data: dict[str, dict], *, target=None,
               alpha0: float, lam: float, suffix: str = "") -> Horde:
    """One GVF per question name; its cumulant and continuation callables read the arrays of
    ``data`` at the transition index ``t`` passed as ``obs``. ``target`` is the target policy
    (None = on-policy)."""
    gvfs = []
    for name in names:
        c, g = data[name]["c"], data[name]["g"]
        gvfs.append(GVF(coder.n_features, name=name + suffix, alpha=alpha0 / coder.n_active, lam=lam,
                        target=target,
                        cumulant=lambda t, a, t2, c=c: float(c[t]),
                        gamma=lambda t, a, t2, g=g: float(g[t])))
    return Horde(gvfs)


def learn_horde(horde: Horde, rec: Record, features: np.ndarray, features_next: np.ndarray,
                passes: int = 1) -> np.ndarray:
    """TD(λ) (eqs. 7-8) for every GVF of the horde over the record in time order (Algorithm 1,
    lines 14-22); returns the TD errors ``(passes * n, len(horde))``. The traces start afresh
    at each pass."""
    deltas = []
    for _ in range(passes):
        horde.start_episode()
        for t in range(rec.n):
            deltas.append(horde.update(features[t], features_next[t], obs=t, action=int(rec.action[t]),
                                       behaviour_prob=float(rec.behaviour_prob[t])))
    return np.asarray(deltas)


def returns_of(data: dict[str, dict], names: list[str]) -> np.ndarray:
    """True returns ``G_t`` (eq. 5, by :func:`~peginhole.learn.gvf.true_returns`) of each
    question along a record, shape ``(n, len(names))``."""
    return np.stack([true_returns(data[n]["c"], data[n]["g"]) for n in names], axis=1)


def rmse(pred: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Root-mean-square error over the rows, per column."""
    return np.sqrt(np.mean((np.asarray(pred) - np.asarray(truth)) ** 2, axis=0))


def ft_spread(rec: Record) -> float:
    """Across-episode spread of the F/T signals: the standard deviation over episodes of the
    normalised wrench at equal step index (where at least two episodes have that step),
    averaged over steps and the six channels (Fig. 7's measure)."""
    eps = [rec.obs_next[s, 6:12] for s in rec.episodes()]
    longest = max(len(e) for e in eps)
    stds = []
    for k in range(longest):
        vals = np.array([e[k] for e in eps if len(e) > k])
        if len(vals) >= 2:
            stds.append(vals.std(axis=0, ddof=1).mean())
    return float(np.mean(stds)) if stds else float("nan")


def episode_summary(rec: Record) -> dict[str, float]:
    """Episodes, their mean length, and the fractions that ended at the goal or unsafe."""
    eps = rec.episodes()
    finished = [s for s in eps if rec.terminal[s.stop - 1]]
    return {"episodes": len(finished),
            "mean_length": float(np.mean([s.stop - s.start for s in finished])) if finished else float("nan"),
            "success": float(np.mean([rec.success[s.stop - 1] for s in finished])) if finished else float("nan"),
            "unsafe": float(np.mean([rec.unsafe[s.stop - 1] for s in finished])) if finished else float("nan"),
            "steps_per_s": rec.n / rec.seconds if rec.seconds > 0 else float("nan")}


# ---------------------------------------------------------------- one seed
def collect_seed(seed: int, env_kwargs: dict[str, Any], *, train_steps: int, test_steps: int, fig7_episodes: int,
                 chamfers_mm) -> dict[str, Any]:
    """Every record of one seed (each action stream and env from its own seed).

    ``train``: the behaviour policy's training record (``train_steps``); ``tests``: held-out
    records of ``test_steps`` under mu, pi1 and pi2, each completed to the end of its last
    episode; ``fixed``: a behaviour record of ``train_steps`` from the fixed initial pose (no
    offset, no tilt), Fig. 7's counterpart of ``train``; ``fig7``: shorter records of
    ``fig7_episodes`` episodes with a fixed and a random initial pose at each other chamfer
    size, and with the other initial-pose noise setting at the main chamfer, keyed ``"<chamfer mm>/<fixed|random|code|paper>"``.
    """
    seed_everything(seed)
    env = make_env(**env_kwargs)
    try:
        train = collect(env, BEHAVIOUR_POLICY, train_steps, seed=seed * 100 + 1)
        tests = {k: collect(env, p, test_steps, seed=seed * 100 + 2 + i, finish_episode=True)
                 for i, (k, p) in enumerate(POLICIES.items())}
        fixed = collect(env, BEHAVIOUR_POLICY, train_steps, seed=seed * 100 + 5, fixed_pose=True)
    finally:
        env.close()
    fig7 = {}
    for j, ch in enumerate(chamfers_mm):
        if ch == env_kwargs["chamfer_mm"]:
            continue  # the main chamfer's comparison is train against fixed
        for pose_name, is_fixed in (("fixed", True), ("random", False)):
            e = make_env(**{**env_kwargs, "chamfer_mm": ch})
            try:
                fig7[f"{ch:g}/{pose_name}"] = collect(e, BEHAVIOUR_POLICY, None, episodes=fig7_episodes,
                                                      seed=seed * 100 + 10 + 2 * j + is_fixed, fixed_pose=is_fixed)
            finally:
                e.close()
    other = "code" if env_kwargs.get("init_pose", "paper") == "paper" else "paper"
    e = make_env(**{**env_kwargs, "init_pose": other})
    try:
        fig7[f"{env_kwargs['chamfer_mm']:g}/{other}"] = collect(e, BEHAVIOUR_POLICY, None, episodes=fig7_episodes,
                                                               seed=seed * 100 + 30)
    finally:
        e.close()
    return {"seed": seed, "train": train, "tests": tests, "fixed": fixed, "fig7": fig7}


def fig7_measures(records: dict[str, Any]) -> dict[str, Any]:
    """Fig. 7 of one seed: the F/T spread of the training record (random initial pose) and of
    its fixed-pose counterpart (``main``), and of each shorter record; the episodes' normalised
    wrench traces, and the records' episode summaries."""
    fig7 = records["fig7"]
    return {"main": {"random": ft_spread(records["train"]), "fixed": ft_spread(records["fixed"])},
            "main_traces": {"random": [records["train"].obs_next[s, 6:12] for s in records["train"].episodes()],
                            "fixed": [records["fixed"].obs_next[s, 6:12] for s in records["fixed"].episodes()]},
            "main_summary": {"random": episode_summary(records["train"]), "fixed": episode_summary(records["fixed"])},
            "spread": {k: ft_spread(r) for k, r in fig7.items()},
            "traces": {k: [r.obs_next[s, 6:12] for s in r.episodes()] for k, r in fig7.items()},
            "summary": {k: episode_summary(r) for k, r in fig7.items()}}


def learn_and_evaluate(records: dict[str, Any], learn_kwargs: dict[str, Any], *, eval_steps: int) -> dict[str, Any]:
    """Algorithm 1's learning on one seed's training record, then every error part 1
    reports, measured on the last ``eval_steps`` steps of each held-out record against its
    true returns (eq. 5).

    On-policy GVFs (mu): ``hit/<ch>`` (Fig. 8), ``time/<gamma>`` (Fig. 9), ``force/<ch>`` (the
    mu version of Fig. 10's question) and ``unit/0.96`` (a constant unit cumulant at
    gamma = 0.96, never terminated: its answer is 25 everywhere, a positive control of the
    learner and the features). Off-policy GVFs: ``force/<ch>`` under pi1 and pi2 (Fig. 10).
    """
    lk = dict(learn_kwargs)
    gammas, force_gamma, hit_n = lk.pop("gammas"), lk.pop("force_gamma"), lk.pop("hit_force_n")
    passes, alpha0, lam = lk.pop("passes"), lk.pop("alpha0"), lk.pop("lam")
    coder = make_coder(**lk)
    train, tests = records["train"], records["tests"]
    qkw = dict(hit_force_n=hit_n, gammas=gammas, force_gamma=force_gamma)

    def with_unit(q: dict[str, dict], n: int) -> dict[str, dict]:
        q["unit/0.96"] = {"c": np.ones(n), "g": np.full(n, 0.96)}
        return q

    data = with_unit(questions(train, **qkw), train.n)
    x, x_next = coder.indices(train.obs), coder.indices(train.obs_next)
    hit_names = [f"hit/{c}" for c in CHANNELS]
    time_names = [f"time/{g:g}" for g in gammas]
    force_names = [f"force/{c}" for c in CHANNELS]
    on = make_horde(coder, hit_names + time_names + force_names + ["unit/0.96"], data, alpha0=alpha0, lam=lam)
    off = {k: make_horde(coder, force_names, data, target=POLICIES[k], alpha0=alpha0, lam=lam, suffix=f"@{k}")
           for k in ("pi1", "pi2")}
    t0 = time.perf_counter()
    td_on = learn_horde(on, train, x, x_next, passes)
    td_off = {k: learn_horde(h, train, x, x_next, passes) for k, h in off.items()}
    out: dict[str, Any] = {"seed": records["seed"], "learn_seconds": time.perf_counter() - t0,
                           "train_summary": episode_summary(train),
                           "test_summary": {k: episode_summary(r) for k, r in tests.items()},
                           "max_abs_w": {"on": float(np.abs(on.weights).max()),
                                         **{k: float(np.abs(h.weights).max()) for k, h in off.items()}},
                           "td_rms": {"on": float(np.sqrt(np.mean(td_on[-200:] ** 2))),
                                      **{k: float(np.sqrt(np.mean(v[-200:] ** 2))) for k, v in td_off.items()}}}
    curves = {}
    mu_rec = tests["mu"]
    qmu = with_unit(questions(mu_rec, **qkw), mu_rec.n)
    xs_mu = coder.indices(mu_rec.obs)
    pred_mu = on.predict(xs_mu)  # (n, n_questions) in the horde's order
    names_on = list(on.names)
    truth_mu = returns_of(qmu, names_on[:-1])
    truth_mu = np.column_stack([truth_mu, np.full(mu_rec.n, 1.0 / (1.0 - 0.96))])  # unit/0.96: 25 everywhere
    w = slice(mu_rec.n - eval_steps, mu_rec.n)
    err, err_all = rmse(pred_mu[w], truth_mu[w]), rmse(pred_mu, truth_mu)
    idx = {n: i for i, n in enumerate(names_on)}
    out["fig8_rmse"] = np.array([err[idx[n]] for n in hit_names])
    out["fig8_rmse_all"] = np.array([err_all[idx[n]] for n in hit_names])
    out["fig9_rmse"] = np.array([err[idx[n]] for n in time_names])
    out["fig9_nrmse"] = out["fig9_rmse"] * (1.0 - np.asarray(gammas))
    out["fig9_rmse_all"] = np.array([err_all[idx[n]] for n in time_names])
    out["fig9_true_std"] = np.array([truth_mu[w, idx[n]].std() for n in time_names])
    out["force_mu_rmse"] = np.array([err[idx[n]] for n in force_names])
    out["unit_mean"] = float(pred_mu[:, idx["unit/0.96"]].mean())
    out["unit_rmse"] = float(err_all[idx["unit/0.96"]])
    curves["mu"] = {"pred": pred_mu[w], "true": truth_mu[w], "names": names_on,
                    "hit": mu_rec.hit(hit_n)[w], "depth": mu_rec.depth_next[w]}
    for k in ("pi1", "pi2"):
        rec = tests[k]
        q = questions(rec, **qkw)
        xs = coder.indices(rec.obs)
        pred = off[k].predict(xs)
        truth = returns_of(q, force_names)
        wk = slice(rec.n - eval_steps, rec.n)
        out[f"fig10_rmse_{k}"] = rmse(pred[wk], truth[wk])
        # the on-policy (mu) GVFs of the same question on the same states: what ignoring the target costs
        out[f"fig10_rmse_{k}_mu_gvf"] = rmse(on.predict(xs)[wk][:, [idx[n] for n in force_names]], truth[wk])
        curves[k] = {"pred": pred[wk], "true": truth[wk], "names": force_names}
    out["curves"] = curves
    return out


def evaluate_seed(seed: int, records: dict[int, dict[str, Any]], learn_kwargs: dict[str, Any], *,
                  eval_steps: int) -> dict[str, Any]:
    """:func:`learn_and_evaluate` on ``records[seed]`` (for ``Run.map_seeds``)."""
    return learn_and_evaluate(records[seed], learn_kwargs, eval_steps=eval_steps)


def prediction_gains(horde: Horde, coder: TileCoder, names: list[str], fls) -> Any:
    """``obs -> K_p``: the FLDVTSP gain schedule of Algorithm 2, line 7, ``K_p = FLS(s_t, ϖ)``.

    The six GVFs ``names`` of ``horde`` (order Fx, Fy, Fz, Mx, My, Mz; answers on the
    normalised force scale, e.g. the ``force/<ch>`` questions) predict the wrench at ``obs``;
    the predictions, clipped to [-1, 1], go through the fuzzy gain map ``fls``
    (:class:`~peginhole.learn.fls_gains.FuzzyGainMap`). Pass the result as ``Kp`` of
    :class:`~peginhole.envs.dual_peg.DirectionImpedanceWrapper`.
    """
    cols = [horde.names.index(n) for n in names]
    if len(cols) != 6:
        raise ParameterError(f"names must list six GVFs of the horde (Fx..Mz), got {names!r}")

    def gains(obs: np.ndarray) -> np.ndarray:
        pred = horde.predict(coder.indices(np.asarray(obs, dtype=float)))[..., cols]
        return fls(np.clip(pred, -1.0, 1.0))

    return gains


# ================================================================ part 2: Algorithm 2, Figs. 11-18
AGENTS = ("FLDVTSP-DQN", "DQN", "FLDVTSP-DDPG", "DDPG")
"""the four agents of Figs. 11-18"""

# ---------------------------------------------------------------- Algorithm 2, line 1: the learned predictions
FORCE_NAMES = [f"force/{c}" for c in CHANNELS]


def force_predictor(records: dict[str, Any], learn_kwargs: dict[str, Any]) -> np.ndarray:
    """ϖ of Algorithm 2: the six GVFs of part 1's force question (``C = (1 − γ) F``, the wrench
    averaged over the next ``1 / (1 − γ)`` steps under the behaviour policy), learned by TD(λ)
    from one seed's training record; returns their weights ``(6, n_features)``."""
    lk = dict(learn_kwargs)
    coder = make_coder(n_tilings=lk["n_tilings"], tile_bins=lk["tile_bins"], memory_size=lk["memory_size"])
    train = records["train"]
    data = questions(train, hit_force_n=lk["hit_force_n"], gammas=lk["gammas"], force_gamma=lk["force_gamma"])
    horde = make_horde(coder, FORCE_NAMES, data, alpha0=lk["alpha0"], lam=lk["lam"])
    learn_horde(horde, train, coder.indices(train.obs), coder.indices(train.obs_next), lk["passes"])
    return horde.weights


def coder_of(learn_kwargs: dict[str, Any]):
    return make_coder(n_tilings=learn_kwargs["n_tilings"], tile_bins=learn_kwargs["tile_bins"],
                            memory_size=learn_kwargs["memory_size"])


# ---------------------------------------------------------------- the agents' envs
class EpisodeLog(gym.Wrapper):
    """Keeps, per episode, the reward (eq. 11), the steps, success, unsafe, the depth, the
    executed commands and the wrench of every step (the measurements of Figs. 11-18)."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.episodes: list[dict[str, Any]] = []
        self._cur: dict[str, Any] | None = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._cur = {"reward": 0.0, "depth": [info["depth_mm"]], "command": [], "wrench": [], "success": False,
                     "unsafe": False, "steps": 0}
        return obs, info

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        c = self._cur
        c["reward"] += float(r)
        c["steps"] += 1
        c["depth"].append(info["depth_mm"])
        c["command"].append(np.asarray(info["command"], dtype=float))
        c["wrench"].append(np.asarray(info["wrench"], dtype=float))
        if term or trunc:
            c["success"], c["unsafe"] = bool(info["success"]), bool(info["unsafe"])
            self.episodes.append({k: (np.asarray(v) if isinstance(v, list) else v) for k, v in c.items()})
        return obs, r, term, trunc, info


def make_agent_env(agent: str, *, env_kwargs: dict[str, Any], max_steps: int, gains=None, kd_ratio: float = 0.3,
                   residual_b: float = 0.2, residual_mode: str = "clip", z_in_every_action: bool = True,
                   cart_step_mm: float = 0.5, cart_step_deg: float = 0.25, scene: str | None = None) -> EpisodeLog:
    """One agent's env: the dual peg-in-hole task (``env_kwargs`` as part 1's
    :meth:`Config.env_kwargs`) in the agent's action space, wrapped in :class:`EpisodeLog`.
    ``gains`` (obs -> K_p, or a fixed 6-vector) is needed by the FLDVTSP agents."""
    if agent not in AGENTS:
        raise ParameterError(f"agent = {agent!r} is not allowed: choose from {list(AGENTS)}")
    kw = dict(env_kwargs)
    fd = kw.pop("target_force_n")
    kd_ratio = kw.pop("kd_ratio", kd_ratio)
    kw.pop("gain_fraction", None)
    if scene is not None:
        kw["scene"] = scene
    task = DualPegTask(make_dual_peg_env(max_steps=max_steps, **kw), target_force=(0.0, 0.0, -fd, 0.0, 0.0, 0.0))
    if agent.startswith("FLDVTSP") and gains is None:
        raise ParameterError(f"{agent} needs gains (obs -> K_p)")
    if agent == "FLDVTSP-DQN":
        env = ImpedanceDirectionWrapper(task, gains, Kd_ratio=kd_ratio, z_in_every_action=z_in_every_action)
    elif agent == "FLDVTSP-DDPG":
        env = ImpedanceResidualWrapper(task, gains, Kd_ratio=kd_ratio, b=residual_b, mode=residual_mode)
    elif agent == "DQN":
        env = CartesianDiscreteWrapper(task, step_mm=cart_step_mm, step_deg=cart_step_deg)
    else:
        env = CartesianBoxWrapper(task, step_mm=cart_step_mm, step_deg=cart_step_deg)
    return EpisodeLog(env)


def _summ(episodes: list[dict[str, Any]], max_steps: int, keep_traces: bool) -> dict[str, Any]:
    out = {"reward": np.array([e["reward"] for e in episodes]),
           "steps": np.array([e["steps"] if e["success"] else max_steps for e in episodes], dtype=float),
           "length": np.array([e["steps"] for e in episodes]),
           "success": np.array([e["success"] for e in episodes]),
           "unsafe": np.array([e["unsafe"] for e in episodes]),
           "final_depth": np.array([e["depth"][-1] for e in episodes]),
           "peak_force": np.array([np.abs(e["wrench"][:, :3]).max() if e["steps"] else 0.0 for e in episodes]),
           "peak_moment": np.array([np.abs(e["wrench"][:, 3:]).max() if e["steps"] else 0.0 for e in episodes]),
           "peak_force_norm": np.array([np.linalg.norm(e["wrench"][:, :3], axis=1).max() if e["steps"] else 0.0
                                        for e in episodes])}
    # depth against the step index, a finished episode held at its last depth (Figs. 12a, 16a)
    depth = np.full((len(episodes), max_steps + 1), np.nan)
    for i, e in enumerate(episodes):
        d = e["depth"][: max_steps + 1]
        depth[i, : d.size] = d
        depth[i, d.size:] = d[-1]
    out["depth"] = depth
    out["mean_depth"] = depth[:, 1:].mean(axis=1)
    if keep_traces:
        out["wrench"] = [e["wrench"] for e in episodes]
    return out


def rollouts(model, env: EpisodeLog, runs: int, *, seed: int, keep_traces: bool = False) -> dict[str, Any]:
    """``runs`` episodes of ``model``'s deterministic policy (``model=None``: the action
    ``env.fixed_action``) from initial poses drawn by the env seeded with ``seed``."""
    env.episodes.clear()
    obs, _ = env.reset(seed=seed)
    for i in range(runs):
        if i:
            obs, _ = env.reset()
        while True:
            if model is None:
                a = env.fixed_action
            else:
                a, _ = model.predict(obs, deterministic=True)
                a = int(a) if isinstance(env.action_space, gym.spaces.Discrete) else a
            obs, _, term, trunc, _ = env.step(a)
            if term or trunc:
                break
    return _summ(list(env.episodes), env.get_wrapper_attr("max_steps"), keep_traces)


def _gains(weights, learn_kwargs, defuzzification, fls_gain_scale=1.0):
    if weights is None:
        return None
    fls = FuzzyGainMap(defuzzification, gain_max=fls_gain_scale * np.asarray(GAIN_MAX))
    return PredictionGains(weights, coder_of(learn_kwargs), fls)


def train_and_evaluate(agent: str, seed: int, *, weights: np.ndarray | None, learn_kwargs: dict[str, Any],
                       env_kwargs: dict[str, Any], train_episodes: int, eval_runs: int, max_steps: int,
                       defuzzification: str = "weighted_average", fls_gain_scale: float = 1.0,
                       residual_b: float = 0.2, residual_mode: str = "clip", z_in_every_action: bool = True, cart_step_mm: float = 0.5,
                       cart_step_deg: float = 0.25, command_sample: int = 600, fig19_runs: int = 0) -> dict[str, Any]:
    """Algorithm 2 for one agent and seed: ``train_episodes`` episodes of SB3 DQN or DDPG in
    the agent's action space (the GVF weights fixed), then ``eval_runs`` deterministic runs
    at the training fit and ``eval_runs`` at the tight fit (29.98 mm).

    Returns the training curves (reward and assembly time per episode, failures at the cap),
    a sample of the executed commands (for the action-space picture), the explored commands'
    spread, and both evaluations' measures (:func:`rollouts`). With ``fig19_runs > 0`` the
    evaluation at the training fit runs ``max(eval_runs, fig19_runs)`` times from the same
    initial poses and ``"fig19"`` holds its first ``fig19_runs`` runs (``"eval"`` its first
    ``eval_runs``: the same runs as without it)."""
    seed_everything(seed)
    gains = _gains(weights, learn_kwargs, defuzzification, fls_gain_scale)
    common = dict(env_kwargs=env_kwargs, max_steps=max_steps, gains=gains, residual_b=residual_b,
                  residual_mode=residual_mode, z_in_every_action=z_in_every_action,
                  cart_step_mm=cart_step_mm, cart_step_deg=cart_step_deg)
    env = make_agent_env(agent, **common)
    t0 = time.perf_counter()
    if agent.endswith("DQN"):
        model = build_dqn(env, seed=seed, total_steps=train_episodes * max_steps)
        train_kw = dict()
    else:
        model = build_ddpg(env, seed=seed)
        train_kw = dict(noise_decay=DDPG_HYPER.noise_decay)
    sb3_agents.train_episodes(model, train_episodes, max_steps, **train_kw)
    train_seconds = time.perf_counter() - t0
    train_log = list(env.episodes)
    train = _summ(train_log, max_steps, keep_traces=False)
    cmds = np.concatenate([e["command"] for e in train_log if e["steps"]]) if train_log else np.zeros((0, 6))
    train_steps = int(sum(e["steps"] for e in train_log))
    t1 = time.perf_counter()
    ev = rollouts(model, env, max(eval_runs, fig19_runs), seed=10_000 + seed, keep_traces=True)
    fig19 = first_runs(ev, fig19_runs) if fig19_runs else None
    ev = first_runs(ev, eval_runs)
    env.close()
    tight_env = make_agent_env(agent, scene="tight", **common)
    tight = rollouts(model, tight_env, eval_runs, seed=20_000 + seed)
    tight_env.close()
    eval_seconds = time.perf_counter() - t1
    rng = np.random.default_rng([seed, 11])
    pick = rng.choice(len(cmds), size=min(command_sample, len(cmds)), replace=False) if len(cmds) else []
    return {"agent": agent, "seed": seed, "train": train, "eval": ev, "tight": tight,
            "commands": cmds[np.sort(pick)] if len(cmds) else cmds,
            "command_spread": command_spread(cmds, cart_step_mm, cart_step_deg),
            "train_steps": train_steps, "train_seconds": train_seconds, "eval_seconds": eval_seconds,
            "eval_steps": int(ev["length"].sum() + tight["length"].sum()), "fig19": fig19}


def first_runs(summary: dict[str, Any], n: int) -> dict[str, Any]:
    """The first ``n`` runs of a :func:`rollouts` summary (every per-run entry cut to ``n``)."""
    return {k: v[:n] for k, v in summary.items()}


def command_spread(cmds: np.ndarray, step_mm: float, step_deg: float) -> float:
    """Spread of the explored action space: the square root of the trace of the covariance of
    the executed commands ``u`` [mm, deg], each axis divided by the typical agents' step bound
    (so translations and rotations count alike), over all training steps."""
    cmds = np.asarray(cmds, dtype=float)
    if len(cmds) < 2:
        return float("nan")
    z = cmds / np.array([step_mm] * 3 + [step_deg] * 3)
    return float(np.sqrt(np.trace(np.cov(z, rowvar=False))))


def evaluate_fixed(agent: str, seed: int, *, action, weights: np.ndarray | None, learn_kwargs: dict[str, Any],
                   env_kwargs: dict[str, Any], eval_runs: int, max_steps: int,
                   defuzzification: str = "weighted_average", fls_gain_scale: float = 1.0, residual_b: float = 0.2,
                   residual_mode: str = "clip", fixed_gains=None) -> dict[str, Any]:
    """A fixed action in an FLDVTSP action space for ``eval_runs`` runs at each fit: e.g. the
    DDPG action ``a = 0`` (the expert command alone, ``u = u^e``) or the DQN action z. The
    gains are the FLS map of the predictions, or ``fixed_gains`` (a 6-vector) instead."""
    seed_everything(seed)
    gains = np.asarray(fixed_gains, float) if fixed_gains is not None else _gains(weights, learn_kwargs, defuzzification,
                                                                                      fls_gain_scale)
    out = {}
    for key, scene, s in (("eval", None, 10_000 + seed), ("tight", "tight", 20_000 + seed)):
        env = make_agent_env(agent, env_kwargs=env_kwargs, max_steps=max_steps, gains=gains, residual_b=residual_b,
                             residual_mode=residual_mode, scene=scene)
        env.fixed_action = action
        out[key] = rollouts(None, env, eval_runs, seed=s)
        env.close()
    return out


def embed_commands(samples: dict[str, np.ndarray], step_mm: float, step_deg: float, *, seed: int = 0,
                   perplexity: float = 30.0) -> dict[str, np.ndarray]:
    """Figs. 12(b), 16(b): one 2-D t-SNE embedding (scikit-learn) of the executed commands of
    several agents together (each axis divided by the typical agents' step bound, as in
    :func:`command_spread`), split back per agent. ``seed`` fixes t-SNE's initialisation."""
    from sklearn.manifold import TSNE

    names = [k for k, v in samples.items() if len(v)]
    if not names:
        return {k: np.zeros((0, 2)) for k in samples}
    scale = np.array([step_mm] * 3 + [step_deg] * 3)
    x = np.concatenate([samples[k] / scale for k in names])
    perp = float(min(perplexity, max(2.0, (len(x) - 1) / 3.0)))
    y = TSNE(n_components=2, perplexity=perp, init="pca", random_state=seed).fit_transform(x)
    out, i = {}, 0
    for k in samples:
        n = len(samples[k]) if k in names else 0
        out[k] = y[i:i + n]
        i += n
    return out


def assembly_frames(agent: str, *, action, gains, env_kwargs: dict[str, Any], max_steps: int, seed: int,
                    every: int = 2, width: int = 240, height: int = 180) -> tuple[list[np.ndarray], dict[str, Any]]:
    """RGB frames (pybullet's TinyRenderer) of one dual-peg episode under a fixed action in an
    impedance action space (e.g. FLDVTSP-DDPG's ``a = 0``, the expert command alone), one frame
    every ``every`` steps; returns the frames and the episode's measures."""
    env = make_agent_env(agent, env_kwargs=env_kwargs, max_steps=max_steps, gains=gains)
    try:
        env.reset(seed=seed)
        sim = env.unwrapped.sim
        frames = [sim.render(width, height)]
        k = 0
        while True:
            _, _, term, trunc, _ = env.step(action)
            k += 1
            if k % every == 0 or term or trunc:
                frames.append(sim.render(width, height))
            if term or trunc:
                break
        ep = env.episodes[-1]
        return frames, {"steps": ep["steps"], "success": ep["success"], "final_depth": float(ep["depth"][-1])}
    finally:
        env.close()


# ================================================================ part 3: model-based baselines, Fig. 19
METHODS = ("Dyna-DDPG", "BE-DDPG", "GPS")
"""the model-based baselines of Fig. 19 (section IV-C.3), beside part 2's FLDVTSP-DDPG and DDPG"""


def record_episodes(rec: Record) -> list[Episode]:
    """A part 1 record as dynamics-model episodes: state ``s_t`` (eq. 10, normalised), action the
    one-hot motion direction, reward 0 (the records keep no reward). The record's last, unfinished
    episode is kept as far as it goes."""
    eps = []
    for sl in rec.episodes():
        states = np.vstack([rec.obs[sl], rec.obs_next[sl.stop - 1:sl.stop]]).astype(float)
        actions = np.eye(len(AXES))[rec.action[sl]]
        eps.append(Episode(states, actions, np.zeros(len(actions))))
    return eps


def model_force_returns(model: DynamicsModel, rec: Record, gamma: float, *, horizon: int = 50) -> np.ndarray:
    """The force question of Fig. 10 (``C = (1 − γ) F``, terminated at the episode end) answered by
    open-loop rollouts of a one-step ``model``: from every recorded state ``s_t``, the model steps
    along the recorded actions to the end of the episode (at most ``horizon`` steps, each predicted
    state clipped to [-1, 1]) and its predicted normalised wrench entries are summed as the return.
    Returns ``(n, 6)``, comparable with the GVF's predictions and the true returns on ``rec``."""
    check_number("horizon", horizon, integer=True)
    check_range("horizon", horizon, 1)
    out = np.zeros((rec.n, 6))
    for sl, ep in zip(rec.episodes(), record_episodes(rec)):
        T = len(ep.actions)
        x = ep.states[:T].copy()
        k0 = np.arange(T)
        G = np.zeros((T, 6))
        for j in range(min(horizon, T)):
            live = k0 + j < T
            k = k0[live] + j
            x[live] = np.clip(model.predict(x[live], ep.actions[k], k), -1.0, 1.0)
            G[live] += (1.0 - gamma) * gamma ** j * x[live, 6:12]
        out[sl] = G
    return out


def model_drift_of(records: dict[str, Any], learn_kwargs: dict[str, Any], *, eval_steps: int, horizons=(1, 5, 10),
                   kinds=("linear", "mlp", "tvlg"), seed: int = 0) -> dict[str, Any]:
    """Section IV-C.3's one-step statistical models on part 1's data of one seed: each model kind is
    fitted on the training record's transitions (the data the GVFs learn from) and measured on the
    held-out behaviour record: the RMS state error after each open-loop horizon
    (:func:`~peginhole.learn.dynamics.prediction_error`) and the RMS error of the force
    question of Fig. 10 (``force/<ch>``, :func:`model_force_returns`) on the last ``eval_steps``
    steps, per channel, the same window as the GVF's ``force_mu_rmse``."""
    train_eps, test_eps = record_episodes(records["train"]), record_episodes(records["tests"]["mu"])
    mu_rec = records["tests"]["mu"]
    s, a, s2, t = transitions(train_eps)
    force_gamma = learn_kwargs["force_gamma"]
    q = questions(mu_rec, hit_force_n=learn_kwargs["hit_force_n"], gammas=learn_kwargs["gammas"],
                  force_gamma=force_gamma)
    truth = returns_of(q, FORCE_NAMES)
    w = slice(mu_rec.n - eval_steps, mu_rec.n)
    out: dict[str, Any] = {"seed": records["seed"], "state_rms": {}, "force_rmse": {}}
    for kind in kinds:
        m = seeded_model(kind, seed).fit(s, a, s2, t)
        out["state_rms"][kind] = prediction_error(m, test_eps, horizons)
        out["force_rmse"][kind] = rmse(model_force_returns(m, mu_rec, force_gamma)[w], truth[w])
    return out


class PolicyPredictor:
    """An ``obs -> action`` callable with SB3's ``predict(obs, deterministic)`` (for :func:`rollouts`)."""

    def __init__(self, policy, low, high):
        self.policy, self.low, self.high = policy, np.asarray(low), np.asarray(high)

    def predict(self, obs, deterministic: bool = True):
        a = np.clip(self.policy(np.asarray(obs, dtype=float)), self.low, self.high)
        return a.astype(np.float32), None


def gps_cost(task: DualPegTask, *, action_weight: float = 0.1, force_weight: float = 0.1) -> QuadraticCost:
    """GPS's cost on the normalised state of eq. (10), the task's goal as a quadratic (the paper
    gives none): unit weights on the six pose entries towards the goal pose (centred, untilted, the
    peg tips at the goal depth), ``force_weight`` on the six wrench entries towards the target force
    of eq. (12) (the force the expert regulates), ``action_weight`` on the scaled action."""
    check_range("action_weight", action_weight, 1e-9)
    check_range("force_weight", force_weight, 0.0)
    inner = task.unwrapped
    raw = np.concatenate([[0.0, 0.0, -inner.goal_depth, 0.0, 0.0, 0.0], -task.target_force])
    target = task.normalise(raw)
    q = np.array([1.0] * 6 + [force_weight] * 6)
    return QuadraticCost(np.diag(q), action_weight * np.eye(6), target)


def train_model_based(method: str, seed: int, *, env_kwargs: dict[str, Any], train_episodes: int, fig19_runs: int,
                      max_steps: int, cart_step_mm: float = 0.5, cart_step_deg: float = 0.25, model: str = "tvlg",
                      warmup_episodes: int = 30, gps_samples: int = 5, gps_kl_step: float = 0.5, gps_action_weight: float = 0.1) -> dict[str, Any]:
    """One model-based baseline of Fig. 19 for one seed, in typical DDPG's action space and task
    (the paper: "trained with the same settings as typical DDPG"), then ``fig19_runs``
    deterministic runs from the initial poses of part 2's evaluation (env seed ``10_000 + seed``).

    - ``"Dyna-DDPG"`` / ``"BE-DDPG"``: part 2's DDPG (Table III, the same noise decay) for
      ``train_episodes`` episodes, with imagined transitions from the fitted ``model``
      (:class:`~peginhole.learn.dyna.ImaginedTransitions`, the authors' code's numbers: after
      ``warmup_episodes``, Dyna adds 5 rollouts of 50 steps and 60 extra updates per episode, BE 5
      branches per real step). An imagined step's reward and end are eq. (11) and the task's
      termination read off the predicted state (:class:`~peginhole.envs.dual_peg.StateReward`), so
      only the dynamics is learned.
    - ``"GPS"``: :func:`~peginhole.learn.gps.guided_policy_search` with ``gps_samples`` episodes of
      ``max_steps`` per iteration for ``train_episodes // gps_samples`` iterations (the same real
      episodes) on the cost :func:`gps_cost`; the distilled MLP is evaluated.

    Returns the training episodes' and the evaluation's measures (as :func:`train_and_evaluate`),
    the imagination counts or GPS's per-iteration history, and the wall times.
    """
    if method not in METHODS:
        raise ParameterError(f"method = {method!r} is not allowed: choose from {list(METHODS)}")
    if model not in MODELS:  # before any env is built
        raise ParameterError(f"model = {model!r} is not allowed: choose from {list(MODELS)}")
    check_number("fig19_runs", fig19_runs, integer=True)
    check_range("fig19_runs", fig19_runs, 1)
    seed_everything(seed)
    common = dict(env_kwargs=env_kwargs, max_steps=max_steps, cart_step_mm=cart_step_mm, cart_step_deg=cart_step_deg)
    env = make_agent_env("DDPG", **common)
    t0 = time.perf_counter()
    extra: dict[str, Any] = {}
    if method == "GPS":
        if train_episodes < gps_samples:
            raise ParameterError(f"train_episodes = {train_episodes!r} must be >= gps_samples = {gps_samples!r}")
        settings = GPSSettings(iterations=train_episodes // gps_samples, n_samples=gps_samples, horizon=max_steps,
                               kl_step=gps_kl_step)
        cost = gps_cost(_task_of(env), action_weight=gps_action_weight)
        res = guided_policy_search(env, cost, settings, np.random.default_rng([seed, 19]), policy_seed=seed)
        agent = PolicyPredictor(res.policy, env.action_space.low, env.action_space.high)
        extra["history"] = res.history
    else:
        from peginhole.learn.dyna import FlaggedReplayBuffer, ImaginationSettings, ImaginedTransitions

        agent = build_ddpg(env, seed=seed, replay_buffer_class=FlaggedReplayBuffer)
        scheme = "dyna" if method == "Dyna-DDPG" else "branch"
        settings = ImaginationSettings(scheme=scheme, warmup_episodes=warmup_episodes,
                                       extra_updates=60 if scheme == "dyna" else 0)
        dyn = seeded_model(model, seed)
        task_reward = _task_of(env).state_reward()  # eq. 11 and the episode end on the predicted state
        cb = ImaginedTransitions(dyn, settings, seed=seed, reward_fn=task_reward.reward, done_fn=task_reward.done)
        sb3_agents.train_episodes(agent, train_episodes, max_steps, callbacks=[cb], noise_decay=DDPG_HYPER.noise_decay)
        extra["imagination"] = cb.summary()
    train_seconds = time.perf_counter() - t0
    train_log = list(env.episodes)
    t1 = time.perf_counter()
    ev = rollouts(agent, env, fig19_runs, seed=10_000 + seed)
    env.close()
    return {"method": method, "seed": seed, "train": _summ(train_log, max_steps, keep_traces=False),
            "fig19": ev, "train_steps": int(sum(e["steps"] for e in train_log)), "train_seconds": train_seconds,
            "eval_seconds": time.perf_counter() - t1, **extra}


def _task_of(env: gym.Env) -> DualPegTask:
    e = env
    while not isinstance(e, DualPegTask):
        e = e.env
    return e
