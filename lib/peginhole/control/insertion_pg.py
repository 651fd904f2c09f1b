"""Learning planar peg-in-hole on the series-elastic arm: the tile-grid policy
``tau = J^T w(x, y, theta)`` and Algorithm 1 of paper 002 (Section IV-B), batched over
learning conditions (stiffness, encoder noise, control period) so that all conditions of one
seed share one pymunk space and step in lock-step.

The task (cost ``g(x, u)``, start distribution, settings) is :mod:`peginhole.sim.planar_task`;
the update rule is :mod:`peginhole.learn.policy_gradient` and the grid
:mod:`peginhole.learn.interp_grid`. This module drives the simulator with them, hence its place
above both ``sim`` and ``learn``.

Arms are laid out as ``[condition 0 nominal, condition 0 perturbed, condition 1 nominal,
...]`` during training; the nominal arm gives ``E(w)``, the perturbed arm ``E(w + Z)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError
from peginhole.learn.interp_grid import InterpGrid
from peginhole.learn.policy_gradient import (accumulate_eligibility, antithetic_partners, decayed_step,
                                             gradient_estimate)
from peginhole.sim import planar
from peginhole.sim.planar_penalty import PenaltyArmSim
from peginhole.sim.planar_task import BASE_PERIOD, CONTACT_MODELS, Settings, sample_starts, stage_cost


def paper_grid() -> InterpGrid:
    """The tile grid of Section IV-B / Fig. 4: 11 points each over x in [-75, 75] mm,
    y in [-30, 120] mm and theta in [-30, 30] deg, relative to the hole mouth (SI units)."""
    return InterpGrid(lows=(-0.075, -0.030, -math.radians(30)),
                      highs=(0.075, 0.120, math.radians(30)), n_points=(11, 11, 11))


HAND_GAINS = (50.0, 3.0, 0.5)
"""(k_x [N/m], F [N], k_theta [Nm/rad]) of :func:`hand_policy`"""


def hand_policy(grid: InterpGrid | None = None, gains=HAND_GAINS, w_max=None) -> np.ndarray:
    """A control policy, not in the paper: ``w = (-k_x x, -F, -k_theta theta)`` (centre in x,
    push down, keep upright) on the grid's nodes, ``(n_nodes, 3)``. Linear in the pose, so the
    grid's multilinear interpolation reproduces it exactly inside the box; with ``w_max`` the
    node values are clipped to it as the learner's are (``|k_theta theta| > 0.1 Nm`` at
    ``|theta| >= 12 deg`` with the default gains)."""
    pts = (grid or paper_grid()).node_points()
    kx, force, kt = gains
    W = np.stack([-kx * pts[:, 0], np.full(len(pts), -float(force)), -kt * pts[:, 2]], axis=1)
    return W if w_max is None else np.clip(W, -np.asarray(w_max, dtype=float), np.asarray(w_max, dtype=float))


COST_MODES = ("time", "sum")
"""How E adds up the stage costs: ``time``, the time integral ``sum_n g dt_c``; ``sum``, the
paper's ``sum_n g`` times the constant :data:`BASE_PERIOD` (so that both agree at 0.01 s
control and the learning rate means the same; they differ by ``dt_c / BASE_PERIOD``)."""


@dataclass(frozen=True)
class Learner:
    """The open settings of Algorithm 1: the perturbation, the step and how many perturbed
    rollouts feed one update (:mod:`peginhole.learn.policy_gradient`). The paper gives none of
    the numbers; it runs one perturbed rollout per trial with a constant step."""

    sigma: tuple[float, float, float] = (0.2, 0.2, 0.002)
    """std of the perturbation Z on (w_x [N], w_y [N], w_theta [Nm])"""
    step: tuple[float, float, float] = (0.024, 0.024, 2.4e-6)
    """eta per component, (N^2, N^2, Nm^2) per unit of cost: Delta w = -eta (E(w+Z) - E(w)) e_N"""
    rollouts: int = 1
    """K, perturbed rollouts per trial from the trial's start (the paper: 1), each against the
    same unperturbed E(w)"""
    antithetic: bool = False
    """the perturbed rollouts come in pairs Z, -Z (K even)"""
    half_life: float = 0.0
    """[trials] the step decays as eta / (1 + t / half_life); 0: constant (the paper)"""

    def __post_init__(self):
        for name in ("sigma", "step"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ParameterError(f"{name} must be three finite values > 0, got {getattr(self, name)!r}")
        antithetic_partners(self.rollouts, self.antithetic)  # validates rollouts
        decayed_step(1.0, 0, self.half_life)  # validates half_life

    @classmethod
    def coupled(cls, sigma=(0.2, 0.2, 0.002), alpha: float = 0.6, **kwargs) -> Learner:
        """The step tied to the noise, ``eta = alpha diag(sigma^2)`` (the notebook's first
        reading of the paper: a change of sigma changes the step with its square)."""
        if not (math.isfinite(alpha) and alpha > 0):
            raise ParameterError(f"alpha must be finite and > 0, got {alpha!r}")
        sig = np.asarray(sigma, dtype=float)
        return cls(sigma=tuple(float(v) for v in sig), step=tuple(float(v) for v in alpha * sig**2), **kwargs)

    @classmethod
    def scaled(cls, scale, noise: float, step: float, **kwargs) -> Learner:
        """Noise and step isotropic in the scaled parameter ``w / scale``: ``sigma = noise
        scale``, ``eta = step scale^2`` (e.g. ``scale = (1, 1, L)``: a torque counted as the
        force ``w_theta / L`` across a lever ``L``)."""
        sc = np.asarray(scale, dtype=float)
        return cls(sigma=tuple(float(v) for v in noise * sc), step=tuple(float(v) for v in step * sc**2), **kwargs)

    @property
    def rollouts_per_trial(self) -> int:
        """rollouts one trial costs: the unperturbed one and K perturbed"""
        return 1 + self.rollouts


@dataclass(frozen=True)
class Condition:
    """One learning condition of the paper's comparisons (Tables II-IV), with optional
    departures from the shared :class:`~peginhole.sim.planar_task.Settings` and
    :class:`Learner` for sensitivity studies (``None`` or the default: the shared one)."""

    stiffness: float = 1.0
    """multiplier of all three springs (Section V-A)"""
    noise_sigma: float = 0.0
    """encoder noise sigma_n [rad] (Section V-B)"""
    control_period: float = 0.01
    """control sampling time [s]: 0.01 or 0.1 (Section V-C)"""
    learner: Learner | None = None
    """the learner of this condition (None: the one passed to :func:`train`)"""
    start_dx: float | None = None
    """[m] half-width of the start deviation in x (None: the shared one)"""
    cost: str = "time"
    """how E adds up g: 'time' (integral, sum g dt_c) or 'sum' (the paper's sum, see COST_MODES)"""
    nominal_noise: bool = True
    """the nominal rollout E(w) sees encoder noise too (False: its encoders are exact)"""

    def __post_init__(self):
        steps = self.control_period / BASE_PERIOD
        if self.control_period <= 0 or abs(steps - round(steps)) > 1e-9:
            raise ParameterError(
                f"control_period = {self.control_period!r} s must be a positive multiple of {BASE_PERIOD} s")
        if self.cost not in COST_MODES:
            raise ParameterError(f"cost = {self.cost!r}: choose one of {COST_MODES}")
        if self.start_dx is not None and not (math.isfinite(self.start_dx) and self.start_dx >= 0):
            raise ParameterError(f"start_dx must be finite and >= 0, got {self.start_dx!r}")


@dataclass
class Rollout:
    """What one batched rollout returns (per arm)."""

    cost: np.ndarray
    """E = sum_n g(x_n, u_n) dt_c over the control steps"""
    success: np.ndarray
    """the peg bottom came within 5 mm of the hole floor (inside the hole) during the trial"""
    eligibility: np.ndarray | None = None
    """(n, n_nodes, 3) e_N of the perturbed arms (zeros for nominal arms)"""
    poses: np.ndarray | None = None
    """(n, T, 3) true peg poses every 0.01 s, if recorded"""
    sensed: np.ndarray | None = None
    """(n, T, 3) sensed peg poses every 0.01 s, if recorded"""
    force: np.ndarray | None = None
    """(n, T, 2) true and sensed sum |k phi| every 0.01 s, if recorded"""
    thetas: np.ndarray | None = None
    """(n, T, 3) true joint angles every 0.01 s, if recorded (for animations)"""
    visits: np.ndarray | None = None
    """(n, n_nodes) summed interpolation weight of each node"""
    steps: np.ndarray | None = None
    """(n, n_nodes) control steps at which each node was one of the 8 interpolating neighbours"""


def rollout(sim, grid: InterpGrid, W: np.ndarray, which: np.ndarray,
            starts: np.ndarray, every: np.ndarray, sigma_z: np.ndarray, settings: Settings,
            rng: np.random.Generator, *, record: bool = False,
            track_visits: bool = False, cost_weight: np.ndarray | None = None,
            noise_row: np.ndarray | None = None, noise_sign: np.ndarray | None = None) -> Rollout:
    """Run every arm of ``sim`` for ``settings.duration`` under the tile policy.

    Args:
        W: ``(G, n_nodes, 3)`` policy grids; arm ``a`` uses ``W[which[a]]``.
        starts: ``(n, 3)`` start poses.
        every: ``(n,)`` control period of each arm in units of :data:`BASE_PERIOD`.
        sigma_z: ``(n, 3)`` perturbation std per arm (zeros: unperturbed).
        rng: draws the perturbations Z (the sim owns the encoder-noise generator).
        record: keep the true and sensed trajectories (for figures and animations).
        track_visits: sum the interpolation weight each grid node receives, and count the
            control steps it takes part in.
        cost_weight: ``(n,)`` weight of each stage cost in E (default ``dt_c``, the time
            integral; :data:`BASE_PERIOD` gives the paper's plain sum, see :data:`COST_MODES`).
        noise_row, noise_sign: ``(n,)`` arm ``a`` runs ``Z_a = noise_sign[a] sigma_z[a]
            N_{noise_row[a]}`` from one standard-normal draw ``N`` per step (default: a row per
            arm, sign +1). Arms sharing a row share their perturbation (common random numbers
            across conditions); an antithetic pair shares a row with opposite signs.
    """
    n = sim.n
    sim.reset(starts)
    sub = int(round(BASE_PERIOD / sim.dt))
    n_base = int(round(settings.duration / BASE_PERIOD))
    perturbed = np.any(sigma_z > 0, axis=1)
    sig = np.where(sigma_z > 0, sigma_z, 1.0)
    row = np.arange(n) if noise_row is None else np.asarray(noise_row)
    sign = np.ones(n) if noise_sign is None else np.asarray(noise_sign, dtype=float)
    n_rows = int(row.max()) + 1
    e = np.zeros((n, grid.n_nodes, 3)) if perturbed.any() else None
    visits = np.zeros((n, grid.n_nodes)) if (record or track_visits) else None
    steps = np.zeros((n, grid.n_nodes)) if (record or track_visits) else None
    cost = np.zeros(n)
    dt_c = every * BASE_PERIOD if cost_weight is None else np.asarray(cost_weight, dtype=float)
    poses, sensed, force, thetas = ([] for _ in range(4)) if record else (None,) * 4
    tau = np.zeros((n, 3))
    reached = np.zeros(n, dtype=bool)
    rows = np.arange(n)[:, None]
    for k in range(n_base):
        theta_m, phi_m = sim.measure()
        if record:
            theta_t, phi_t = sim.joint_state()
            poses.append(planar.peg_pose(theta_t))
            thetas.append(theta_t)
            force.append(np.stack([np.abs(sim.k * phi_t).sum(1), np.abs(sim.k * phi_m).sum(1)], 1))
        due = (k % every) == 0
        # ALGO LOGIC: sensed pose -> interpolated w (+ Z) -> tau = J^T u; cost and eligibility
        pose_m = planar.peg_pose(theta_m)
        if record:
            sensed.append(pose_m)
        z = rng.standard_normal((n_rows, 3))[row] * (sign[:, None] * sigma_z)
        if due.any():
            idx, wts = grid.locate(pose_m)
            w = np.einsum("mc,mck->mk", wts, W[which[:, None], idx])
            u = w + z
            jac = planar.jacobian(theta_m, peg_length=settings.force_offset)
            new_tau = np.einsum("nij,ni->nj", jac, u)
            tau = np.where(due[:, None], new_tau, tau)
            cost += np.where(due, stage_cost(pose_m, sim.k * phi_m, settings) * dt_c, 0.0)
            if e is not None:
                accumulate_eligibility(e, z, sig, idx, wts, mask=due & perturbed)
            if visits is not None:
                np.add.at(visits, (rows, idx), wts * due[:, None])
                np.add.at(steps, (rows, idx), np.broadcast_to(due[:, None], idx.shape).astype(float))
            sim.set_torque(tau)
        sim.step(sub)
        reached |= sim.success()
    out = Rollout(cost=cost, success=reached, eligibility=e, visits=visits, steps=steps)
    if record:
        out.poses, out.sensed, out.force = np.stack(poses, 1), np.stack(sensed, 1), np.stack(force, 1)
        out.thetas = np.stack(thetas, 1)
    return out


@dataclass
class TrainResult:
    """Learning curves and learned grids of a batch of conditions (one seed)."""

    curves: np.ndarray
    """(C, n_trials) E(w) of the unperturbed rollout of each trial"""
    success: np.ndarray
    """(C, n_trials) whether that unperturbed rollout succeeded"""
    W: np.ndarray
    """(C, n_nodes, 3) learned policy grids"""
    visits: np.ndarray
    """(C, n_nodes) summed interpolation weight per node over training (nominal arms)"""
    steps: np.ndarray
    """(C, n_nodes) control steps per node over training (nominal arms; a node counts at
    every step at which it is one of the 8 interpolating neighbours)"""
    snapshots: np.ndarray | None = None
    """(S, C, n_nodes, 3) the grids after the trials ``snapshot_trials`` (if asked for)"""
    snapshot_trials: np.ndarray | None = None
    """(S,) trials after which the snapshots were taken (0: before the first)"""


@dataclass
class Plan:
    """Where each condition's rollouts sit in one batched simulator: condition ``c`` has its
    unperturbed arm at ``nominal[c]`` and its ``K_c`` perturbed arms at ``perturbed[c]``."""

    learners: list[Learner]
    nominal: np.ndarray
    """(C,) arm of each condition's unperturbed rollout"""
    perturbed: list[np.ndarray]
    """per condition the arms of its perturbed rollouts"""
    which: np.ndarray
    """(n,) condition of each arm"""
    every: np.ndarray
    """(n,) control period of each arm in base periods"""
    sigma_z: np.ndarray
    """(n, 3) perturbation std of each arm (zeros for the unperturbed ones)"""
    noise_row: np.ndarray
    """(n,) the row of the per-step standard-normal draw each arm's Z comes from: perturbed
    rollout k of every condition uses the same row (common random numbers across conditions),
    and the two rollouts of an antithetic pair share one"""
    noise_sign: np.ndarray
    """(n,) +1, or -1 for the second rollout of an antithetic pair"""
    start_deviation: np.ndarray
    """(C, 3) half-widths of each condition's start deviation"""
    cost_weight: np.ndarray
    """(n,) stage-cost weight of each arm"""


def plan(conditions: Sequence[Condition], settings: Settings, learner: Learner) -> Plan:
    """The arm layout of :func:`train` for ``conditions`` (each with its own learner or
    ``learner``)."""
    learners = [c.learner or learner for c in conditions]
    sizes = np.array([lr.rollouts_per_trial for lr in learners])
    nominal = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    perturbed = [nominal[c] + 1 + np.arange(lr.rollouts) for c, lr in enumerate(learners)]
    which = np.repeat(np.arange(len(conditions)), sizes)
    every = np.repeat([int(round(c.control_period / BASE_PERIOD)) for c in conditions], sizes)
    sigma_z = np.zeros((int(sizes.sum()), 3))
    noise_row = np.zeros(int(sizes.sum()), dtype=int)
    noise_sign = np.ones(int(sizes.sum()))
    for c, lr in enumerate(learners):
        sigma_z[perturbed[c]] = lr.sigma
        partner = antithetic_partners(lr.rollouts, lr.antithetic)
        own = np.cumsum(partner < 0) - 1  # a fresh row for each rollout that is not a mirror
        noise_row[perturbed[c]] = np.where(partner >= 0, own[np.maximum(partner, 0)], own)
        noise_sign[perturbed[c]] = np.where(partner >= 0, -1.0, 1.0)
    dev = np.tile(np.asarray(settings.start_deviation, dtype=float), (len(conditions), 1))
    for i, c in enumerate(conditions):
        if c.start_dx is not None:
            dev[i, 0] = c.start_dx
    weight = np.repeat([c.control_period if c.cost == "time" else BASE_PERIOD for c in conditions], sizes)
    return Plan(learners, nominal, perturbed, which, every, sigma_z, noise_row, noise_sign, dev, weight)


def train(conditions: Sequence[Condition], settings: Settings, n_trials: int,
          rng: np.random.Generator, learner: Learner | None = None, *, grid: InterpGrid | None = None,
          W0: np.ndarray | None = None, snapshot_every: int = 0) -> TrainResult:
    """Algorithm 1 for every condition at once, on the contact model ``settings.contact``,
    from ``w = W0`` (default 0).

    Each trial draws one start (shared by every rollout of every condition: the conditions'
    learning runs are paired) and one perturbation sequence per perturbed-rollout index (shared
    across conditions), rolls them out and applies ``Delta w = -eta_t (1/K) sum_k (E(w+Z_k) - E(w)) e_k``
    (paper eq. of Section IV-B for K = 1 and a constant step), then clips ``w`` to
    ``settings.w_max``. ``learner`` (default :class:`Learner`) is every condition's that names
    none; ``snapshot_every > 0`` keeps the grids every that many trials.
    """
    if isinstance(n_trials, bool) or not isinstance(n_trials, (int, np.integer)) or n_trials < 1:
        raise ParameterError(f"n_trials must be an integer >= 1, got {n_trials!r}")
    grid = grid or paper_grid()
    C = len(conditions)
    p = plan(conditions, settings, learner or Learner())
    noise = np.array([c.noise_sigma for c in conditions])[p.which]
    exact = np.array([not c.nominal_noise for c in conditions])
    noise[p.nominal[exact]] = 0.0
    # the encoders draw from their own stream, so that the starts and perturbations a condition
    # sees do not depend on how many arms share the batch
    encoders = np.random.default_rng(rng.integers(2**63))
    sim = make_arm(settings.contact, len(p.which), stiffness_scale=np.array([c.stiffness for c in conditions])[p.which],
                   noise_sigma=noise, peg_width=settings.peg_width, hole_width=settings.hole_width, rng=encoders,
                   contact_stiffness=settings.contact_stiffness, dt=settings.physics_dt)
    if W0 is None:
        W = np.zeros((C, grid.n_nodes, 3))
    else:
        W = np.broadcast_to(np.asarray(W0, dtype=float), (C, grid.n_nodes, 3)).copy()
    curves, succ = np.zeros((C, n_trials)), np.zeros((C, n_trials), dtype=bool)
    visits, steps = np.zeros((C, grid.n_nodes)), np.zeros((C, grid.n_nodes))
    snaps, snap_t = ([W.copy()], [0]) if snapshot_every else (None, None)
    for t in range(n_trials):
        W, r = train_trial(sim, grid, W, p, t, settings, rng)
        curves[:, t], succ[:, t] = r.cost[p.nominal], r.success[p.nominal]
        visits += r.visits[p.nominal]
        steps += r.steps[p.nominal]
        if snapshot_every and ((t + 1) % snapshot_every == 0 or t + 1 == n_trials):
            snaps.append(W.copy())
            snap_t.append(t + 1)
    return TrainResult(curves=curves, success=succ, W=W, visits=visits, steps=steps,
                       snapshots=None if snaps is None else np.stack(snaps),
                       snapshot_trials=None if snap_t is None else np.array(snap_t))


def train_trial(sim, grid: InterpGrid, W: np.ndarray, p: Plan, trial: int, settings: Settings,
                rng: np.random.Generator):
    """One trial of Algorithm 1 for ``C`` conditions laid out by ``p`` (:func:`plan`): lines
    2-8. Returns the updated ``W`` and the rollout."""
    # line 2: a start randomly deviated from the estimated start, shared by all rollouts of
    # the trial and by every condition (paired comparisons between conditions)
    u = rng.uniform(-1.0, 1.0, size=(1, 3))
    starts = (np.asarray(settings.start) + u * p.start_deviation)[p.which]
    # lines 3-7: E(w) (no perturbation) and E(w + Z_k), in one batched rollout
    r = rollout(sim, grid, W, p.which, starts, p.every, p.sigma_z, settings, rng, track_visits=True,
                cost_weight=p.cost_weight, noise_row=p.noise_row, noise_sign=p.noise_sign)
    # line 8: Delta w = -eta_t (1/K) sum_k (E(w + Z_k) - E(w)) e_k
    W = W.copy()
    for c, lr in enumerate(p.learners):
        k = p.perturbed[c]
        g = gradient_estimate(r.eligibility[k][None], r.cost[k][None], r.cost[p.nominal[[c]]])[0]
        W[c] -= decayed_step(lr.step, trial, lr.half_life) * g
    return np.clip(W, -np.asarray(settings.w_max), np.asarray(settings.w_max)), r


def evaluate(W: np.ndarray, conditions: Sequence[Condition], settings: Settings, n_tests: int,
             rng: np.random.Generator, *, hole_width: float | None = None,
             peg_width: float | None = None, starts: np.ndarray | None = None,
             record: bool = False, grid: InterpGrid | None = None) -> Rollout:
    """``n_tests`` unperturbed rollouts of each condition's learned grid ``W[c]`` from random
    starts (the same starts for every condition). Returns arms ordered condition-major:
    ``success.reshape(C, n_tests)``."""
    grid = grid or paper_grid()
    C = len(conditions)
    if starts is None:
        starts = sample_starts(rng, n_tests, settings)
    starts = np.asarray(starts, dtype=float).reshape(-1, 3)
    n_tests = starts.shape[0]
    sim = _make_sim(conditions, settings, rng, reps=n_tests,
                    hole_width=hole_width or settings.hole_width, peg_width=peg_width)
    which = np.repeat(np.arange(C), n_tests)
    every = np.repeat([int(round(c.control_period / BASE_PERIOD)) for c in conditions], n_tests)
    return rollout(sim, grid, W, which, np.tile(starts, (C, 1)), every,
                   np.zeros((C * n_tests, 3)), settings, rng, record=record)


def make_arm(contact: str, n_arms: int, *, contact_stiffness: float | None = None, **kwargs):
    """The arm with the chosen contact model: ``penalty`` (the paper's virtual spring, RK4,
    :class:`peginhole.sim.planar_penalty.PenaltyArmSim`) or ``impulse`` (pymunk's impulse
    contact with restitution 0.5, :class:`peginhole.sim.planar.PlanarArmSim`)."""
    if contact == "penalty":
        if contact_stiffness is not None:
            kwargs["contact_stiffness"] = contact_stiffness
        return PenaltyArmSim(n_arms, **kwargs)
    if contact == "impulse":
        return planar.impulse_arms(n_arms, **kwargs)
    raise ParameterError(f"contact = {contact!r}: choose one of {CONTACT_MODELS}")


def _make_sim(conditions, settings, rng, *, reps, hole_width, peg_width=None):
    return make_arm(
        settings.contact, len(conditions) * reps,
        stiffness_scale=np.repeat([c.stiffness for c in conditions], reps),
        noise_sigma=np.repeat([c.noise_sigma for c in conditions], reps),
        peg_width=peg_width or settings.peg_width, hole_width=hole_width, rng=rng,
        contact_stiffness=settings.contact_stiffness, dt=settings.physics_dt)
