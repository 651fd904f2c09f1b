"""The penalty ("virtual spring") contact of paper 002 on the planar series-elastic arm,
integrated with RK4 (peginhole.sim.planar_penalty): energy, step convergence, no
pass-through, the compiled kernel against the numpy equations, and stiffness mattering."""

from __future__ import annotations

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control import insertion_pg as L
from peginhole.experiments import passive_compliance as pc
from peginhole.sim import planar, planar_task
from peginhole.sim.planar_penalty import PenaltyArmSim, native_kernel

LARGEST_PUSH = 5.0  # [N] the bound w_max on |w_x| and |w_y| of the learner


def _moving_down(sim: PenaltyArmSim, pose, speed: float) -> None:
    """Put every arm at ``pose``, springs undeflected, the peg moving straight down at ``speed``."""
    n = sim.n
    sim.reset(np.tile(pose, (n, 1)))
    theta, _ = sim.joint_state()
    dtheta = np.linalg.solve(planar.jacobian(theta), np.tile([0.0, -speed, 0.0], (n, 1))[..., None])[..., 0]
    a, da = np.cumsum(theta, 1), np.cumsum(dtheta, 1)
    sim.set_state(a, a, da, da)


def _push(sim, w, seconds: float, record_delta: bool = False):
    """Hold the end-effector wrench ``w`` (re-mapped by J^T every 10 ms); returns the peg
    poses every 1 ms and, for the penalty arm, the largest penetration of any contact point."""
    poses, deepest = [], 0.0
    every = int(round(0.01 / sim.dt))
    for k in range(int(round(seconds / sim.dt))):
        if k % every == 0:
            theta, _ = sim.joint_state()
            wk = w(planar.peg_pose(theta)) if callable(w) else w
            sim.set_torque(np.einsum("nij,ni->nj", planar.jacobian(theta, peg_length=0.0), wk))
        sim.step(1)
        poses.append(sim.peg_pose())
        if record_delta:
            th, _ = sim.joint_state()
            _, _, delta = sim.contact(np.cumsum(th, 1), sim._x[:, 6:9])
            deepest = max(deepest, float(delta.max()))
    return np.stack(poses, 1), deepest


def test_energy_is_conserved_over_a_bounce_without_damping():
    sim = PenaltyArmSim(1, contact_damping=0.0, joint_damping=(0.0, 0.0, 0.0))
    _moving_down(sim, (0.05, 0.002, 0.0), speed=0.3)  # peg over the right surface, 2 mm above it
    e0 = sim.energy()[0]
    energies, touched = [], False
    for _ in range(300):
        sim.step(1)
        energies.append(sim.energy()[0])
        touched |= sim.contact_force()[0] > 0
    assert touched and sim.peak_force[0] > 1.0, "the peg never hit the surface"
    assert sim.peg_pose()[0, 1] > 0.0, "the peg did not bounce off"
    # RK4 at 1 kHz: the energy error stays below 0.5% of the energy through the impact
    assert np.max(np.abs(np.array(energies) - e0)) < 5e-3 * e0


def test_halving_the_step_changes_a_contact_trajectory_little():
    def w(pose):  # centre in x, push down with the largest push, keep upright
        return np.stack([-50.0 * pose[:, 0], np.full(len(pose), -LARGEST_PUSH), -0.5 * pose[:, 2]], 1)

    out = []
    for dt in (1e-3, 5e-4):
        sim = PenaltyArmSim(1, dt=dt, stiffness_scale=8.0)
        sim.reset(np.array([[0.03, 0.01, 0.05]]))  # lands on the right edge, then slides in
        poses, _ = _push(sim, w, 0.6)
        out.append(poses[0, (1 if dt < 1e-3 else 0)::(2 if dt < 1e-3 else 1)])
    assert out[0][:, 1].min() < -planar.HOLE_DEPTH + planar.SUCCESS_TOLERANCE, "the peg did not get in"
    # with impacts on the edge and the floor: peg-bottom paths within 0.3 mm, tilt within 0.005 rad
    assert np.abs(out[0][:, :2] - out[1][:, :2]).max() < 3e-4
    assert np.abs(out[0][:, 2] - out[1][:, 2]).max() < 5e-3


@pytest.mark.parametrize("start, w", [
    ((0.0, -0.015, 0.0), (LARGEST_PUSH, -LARGEST_PUSH, 0.0)),   # into the right wall
    ((0.0, -0.015, 0.0), (-LARGEST_PUSH, -LARGEST_PUSH, 0.0)),  # into the left wall
    ((0.06, 0.005, 0.0), (0.0, -LARGEST_PUSH, 0.0)),            # onto the surface
    ((0.025, 0.005, 0.0), (0.0, -LARGEST_PUSH, 0.0)),           # onto the hole edge
])
def test_the_peg_cannot_pass_through_a_wall_at_the_largest_push(start, w):
    sim = PenaltyArmSim(2, stiffness_scale=np.array([1.0, 100.0]))
    sim.reset(np.tile(start, (2, 1)))
    poses, deepest = _push(sim, np.tile(w, (2, 1)), 1.0, record_delta=True)
    # no corner of the peg, and no corner of the hole inside the peg, ever deeper than 1 mm
    assert deepest < 1e-3, f"penetration {deepest * 1000:.2f} mm"
    assert poses[:, :, 1].min() > -planar.HOLE_DEPTH - 1e-3


def test_compiled_kernel_matches_the_numpy_equations():
    if native_kernel() is None:
        pytest.skip("no C compiler: the numpy path is the only one")
    rng = np.random.default_rng(3)
    starts = np.column_stack([rng.uniform(-0.04, 0.04, 6), rng.uniform(0.0, 0.01, 6), rng.uniform(-0.1, 0.1, 6)])
    sims = [PenaltyArmSim(6, stiffness_scale=[1, 2, 4, 8, 100, 1.0], native=n) for n in (False, True)]
    w = np.tile([1.0, -LARGEST_PUSH, 0.02], (6, 1))
    for s in sims:
        s.reset(starts)
        _push(s, w, 0.3)
    assert sims[0].peak_force.max() > 1.0
    np.testing.assert_allclose(sims[1]._x, sims[0]._x, atol=1e-9)
    np.testing.assert_allclose(sims[1].peak_force, sims[0].peak_force, rtol=1e-9)


def test_free_motion_matches_the_pymunk_arm():
    """Away from contact the two contact models share one arm: the same torques move the
    peg within 1.5 mm in 0.3 s (pymunk's semi-implicit Euler against RK4)."""
    start = np.array([[0.0, 0.06, 0.0], [0.02, 0.05, 0.1]])
    tau = np.array([[0.8, -0.4, 0.05], [-0.3, 0.2, -0.02]])
    a, b = planar.PlanarArmSim(2), PenaltyArmSim(2)
    for s in (a, b):
        s.reset(start)
        s.set_torque(tau)
        s.step(300)
    assert np.abs(a.peg_pose()[:, :2] - b.peg_pose()[:, :2]).max() < 1.5e-3
    np.testing.assert_allclose(a.joint_state()[1], b.joint_state()[1], atol=5e-5)


def test_stiffness_changes_the_push_against_the_hole_edge():
    st = planar_task.Settings(contact="penalty")
    soft, stiff = (pc.edge_push(s, st, LARGEST_PUSH) for s in (1.0, 8.0))
    assert soft["peak_force"] > 0 and stiff["peak_force"] > 0
    # the impact differs: another peak contact force and rebound, and the stiff arm's
    # springs feel (and the cost charges) a much larger peak torque
    assert abs(stiff["peak_force"] / soft["peak_force"] - 1) > 0.1
    assert abs(stiff["rebound"] - soft["rebound"]) > 2e-4
    assert stiff["peak_spring"] > 1.5 * soft["peak_spring"]


def test_same_seed_same_learning_curve_with_penalty_contact():
    st = planar_task.Settings(contact="penalty", duration=0.3)
    conds = [L.Condition(1.0), L.Condition(4.0, noise_sigma=0.01, nominal_noise=False)]
    a, b = (L.train(conds, st, 3, np.random.default_rng(7)) for _ in range(2))
    assert np.array_equal(a.curves, b.curves) and np.array_equal(a.W, b.W)


def test_sum_and_time_integral_agree_at_the_base_period_and_differ_at_10_hz():
    st = planar_task.Settings(contact="penalty", duration=0.3)
    curves = {(p, c): L.train([L.Condition(2.0, cost=c, control_period=p)], st, 2, np.random.default_rng(1)).curves[0]
              for p in (0.01, 0.1) for c in ("time", "sum")}
    np.testing.assert_array_equal(curves[0.01, "time"], curves[0.01, "sum"])
    np.testing.assert_allclose(curves[0.1, "sum"][0], curves[0.1, "time"][0] / 10)  # first trial: same w = 0


@pytest.mark.parametrize("make, name", [
    (lambda: PenaltyArmSim(1, contact_stiffness=-1.0), "contact_stiffness"),
    (lambda: PenaltyArmSim(1, contact_damping=float("nan")), "contact_damping"),
    (lambda: PenaltyArmSim(1, joint_damping=(1.0, 1.0)), "joint_damping"),
    (lambda: PenaltyArmSim(1, dt=0.01), "dt"),
    (lambda: L.make_arm("soft", 1), "contact"),
    (lambda: planar_task.Settings(contact="rigid"), "contact"),
    (lambda: L.Condition(1.0, cost="mean"), "cost"),
    (lambda: L.Learner.coupled(alpha=0.0), "alpha"),
    (lambda: L.Learner(step=(0.1, 0.1, -1.0)), "step"),
    (lambda: L.Learner(rollouts=3, antithetic=True), "rollouts"),
    (lambda: L.Learner(half_life=float("inf")), "half_life"),
    (lambda: L.Condition(1.0, start_dx=float("nan")), "start_dx"),
    (lambda: pc.Config.create(contact_models=["soft"]), "contact_models"),
    (lambda: pc.Config.create(contact_models=["impulse", "impulse"]), "contact_models"),
    (lambda: pc.Config.create(contact_stiffness=-1.0), "contact_stiffness"),
    (lambda: pc.Config.create(sensitivity_alpha=[float("nan")]), "sensitivity_alpha"),
])
def test_bad_input_names_the_parameter(make, name):
    with pytest.raises(ParameterError, match=name):
        make()


def test_without_a_c_compiler_the_numpy_path_runs_and_says_so(monkeypatch):
    import peginhole.sim.planar_penalty as pp

    monkeypatch.setattr(pp, "_native_lib", None)  # rebuilt lazily below; restored by monkeypatch
    monkeypatch.setattr(pp.shutil, "which", lambda name: None)
    with pytest.warns(RuntimeWarning, match="no C compiler.*not bit-identical"):
        assert pp.native_kernel() is None
