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
from peginhole.learn.policy_gradient import accumulate_eligibility, perturbation_update
from peginhole.sim import planar
from peginhole.sim.planar_task import BASE_PERIOD, Settings, sample_starts, stage_cost


def paper_grid() -> InterpGrid:
    """The tile grid of Section IV-B / Fig. 4: 11 points each over x in [-75, 75] mm,
    y in [-30, 120] mm and theta in [-30, 30] deg, relative to the hole mouth (SI units)."""
    return InterpGrid(lows=(-0.075, -0.030, -math.radians(30)),
                      highs=(0.075, 0.120, math.radians(30)), n_points=(11, 11, 11))


@dataclass(frozen=True)
class Condition:
    """One learning condition of the paper's comparisons (Tables II-IV)."""

    stiffness: float = 1.0
    """multiplier of all three springs (Section V-A)"""
    noise_sigma: float = 0.0
    """encoder noise sigma_n [rad] (Section V-B)"""
    control_period: float = 0.01
    """control sampling time [s]: 0.01 or 0.1 (Section V-C)"""

    def __post_init__(self):
        steps = self.control_period / BASE_PERIOD
        if self.control_period <= 0 or abs(steps - round(steps)) > 1e-9:
            raise ParameterError(
                f"control_period = {self.control_period!r} s must be a positive multiple of {BASE_PERIOD} s")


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


def rollout(sim: planar.PlanarArmSim, grid: InterpGrid, W: np.ndarray, which: np.ndarray,
            starts: np.ndarray, every: np.ndarray, sigma_z: np.ndarray, settings: Settings,
            rng: np.random.Generator, *, record: bool = False,
            track_visits: bool = False) -> Rollout:
    """Run every arm of ``sim`` for ``settings.duration`` under the tile policy.

    Args:
        W: ``(G, n_nodes, 3)`` policy grids; arm ``a`` uses ``W[which[a]]``.
        starts: ``(n, 3)`` start poses.
        every: ``(n,)`` control period of each arm in units of :data:`BASE_PERIOD`.
        sigma_z: ``(n, 3)`` perturbation std per arm (zeros: unperturbed).
        rng: draws the perturbations Z (the sim owns the encoder-noise generator).
        record: keep the true and sensed trajectories (for figures and animations).
        track_visits: sum the interpolation weight each grid node receives.
    """
    n = sim.n
    sim.reset(starts)
    sub = int(round(BASE_PERIOD / sim.dt))
    n_base = int(round(settings.duration / BASE_PERIOD))
    perturbed = np.any(sigma_z > 0, axis=1)
    sig = np.where(sigma_z > 0, sigma_z, 1.0)
    e = np.zeros((n, grid.n_nodes, 3)) if perturbed.any() else None
    visits = np.zeros((n, grid.n_nodes)) if (record or track_visits) else None
    cost = np.zeros(n)
    dt_c = every * BASE_PERIOD
    poses, sensed, force, thetas = ([] for _ in range(4)) if record else (None,) * 4
    tau = np.zeros((n, 3))
    reached = np.zeros(n, dtype=bool)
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
        z = rng.standard_normal((n, 3)) * sigma_z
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
                np.add.at(visits, (np.arange(n)[:, None], idx), wts * due[:, None])
            sim.set_torque(tau)
        sim.step(sub)
        reached |= sim.success()
    out = Rollout(cost=cost, success=reached, eligibility=e, visits=visits)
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


def train(conditions: Sequence[Condition], settings: Settings, n_trials: int,
          rng: np.random.Generator, grid: InterpGrid | None = None) -> TrainResult:
    """Algorithm 1 for every condition at once, from ``w = 0``.

    Each trial draws one start per condition (shared by its nominal and perturbed arm),
    rolls both out and applies ``Delta w = -eta (E(w+Z) - E(w)) e_N``.
    """
    if n_trials < 1:
        raise ParameterError(f"n_trials must be >= 1, got {n_trials!r}")
    grid = grid or paper_grid()
    C = len(conditions)
    sim = _make_sim(conditions, settings, rng, reps=2, hole_width=settings.hole_width)
    which = np.repeat(np.arange(C), 2)
    every = np.repeat([int(round(c.control_period / BASE_PERIOD)) for c in conditions], 2)
    sigma_z = np.tile(np.stack([np.zeros(3), np.asarray(settings.sigma_z)]), (C, 1))
    W = np.zeros((C, grid.n_nodes, 3))
    curves, succ = np.zeros((C, n_trials)), np.zeros((C, n_trials), dtype=bool)
    visits = np.zeros((C, grid.n_nodes))
    for t in range(n_trials):
        starts = np.repeat(sample_starts(rng, C, settings), 2, axis=0)
        r = rollout(sim, grid, W, which, starts, every, sigma_z, settings, rng, track_visits=True)
        e_nom, e_pert = r.cost[0::2], r.cost[1::2]
        W = perturbation_update(W, r.eligibility[1::2], e_pert, e_nom, settings.eta)
        W = np.clip(W, -np.asarray(settings.w_max), np.asarray(settings.w_max))
        curves[:, t], succ[:, t] = e_nom, r.success[0::2]
        visits += r.visits[0::2]
    return TrainResult(curves=curves, success=succ, W=W, visits=visits)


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


def _make_sim(conditions, settings, rng, *, reps, hole_width, peg_width=None):
    return planar.PlanarArmSim(
        len(conditions) * reps,
        stiffness_scale=np.repeat([c.stiffness for c in conditions], reps),
        noise_sigma=np.repeat([c.noise_sigma for c in conditions], reps),
        peg_width=peg_width or settings.peg_width, hole_width=hole_width, rng=rng)
