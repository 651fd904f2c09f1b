"""Physical invariants of the planar series-elastic arm (peginhole.sim.planar)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.sim import planar

ABOVE_CENTRE = (0.0, 0.06, 0.0)  # [m, m, rad] peg bottom 60 mm above the hole mouth


def straight_down(sim: planar.PlanarArmSim, seconds: float, push: float = 3.0) -> np.ndarray:
    """A hand-written policy: centre in x, push down with ``push`` N, keep the peg upright.
    Returns the peg bottom's pose every 10 ms."""
    out = []
    for _ in range(int(round(seconds / 0.01))):
        theta, _ = sim.measure()
        pose = planar.peg_pose(theta)
        w = np.stack([-50.0 * pose[:, 0], np.full(sim.n, -push), -0.5 * pose[:, 2]], axis=1)
        sim.set_torque(np.einsum("nij,ni->nj", planar.jacobian(theta), w))
        sim.step(10)
        out.append(sim.peg_pose())
    return np.stack(out, axis=1)


def test_kinematics_round_trip_and_jacobian():
    poses = np.array([[0.0, 0.06, 0.0], [0.05, -0.02, 0.3], [-0.07, 0.11, -0.4]])
    theta = planar.inverse_kinematics(poses)
    np.testing.assert_allclose(planar.peg_pose(theta), poses, atol=1e-12)
    J = planar.jacobian(theta)
    h = 1e-6
    for j in range(3):
        d = np.zeros(3)
        d[j] = h
        fd = (planar.peg_pose(theta + d) - planar.peg_pose(theta - d)) / (2 * h)
        np.testing.assert_allclose(J[:, :, j], fd, atol=1e-8)


def test_spring_torque_is_the_constraint_torque():
    sim = planar.PlanarArmSim(1, stiffness_scale=2.0)
    sim.reset(np.array([ABOVE_CENTRE]))
    sim.set_torque(np.array([[0.8, -0.4, 0.05]]))
    sim.step(37)  # deflect the springs
    sim.step(1)
    # pymunk integrates positions first, then applies the spring impulse k (rotor - link) dt
    # at the new positions: compare with the deflection at the end of the step
    _, phi = sim.joint_state()
    assert np.all(np.abs(phi) > 1e-4)
    applied = np.array([s.impulse for s in sim.springs]) / sim.dt
    np.testing.assert_allclose(applied, -sim.spring_torque(phi)[0], rtol=1e-9)
    np.testing.assert_allclose(sim.spring_torque(phi)[0], 2.0 * np.array(planar.STIFFNESS) * phi[0])


def test_rest_without_torque_does_not_drift():
    sim = planar.PlanarArmSim(2)
    sim.reset(np.array([ABOVE_CENTRE, (0.03, 0.09, 0.2)]))
    theta0, _ = sim.joint_state()
    sim.step(10_000)  # 10 s
    theta, phi = sim.joint_state()
    np.testing.assert_allclose(theta, theta0, atol=1e-9)
    np.testing.assert_allclose(phi, 0.0, atol=1e-9)
    assert np.all(sim.energy() < 1e-12)


def test_straight_down_policy_inserts_at_original_stiffness():
    sim = planar.PlanarArmSim(1)
    sim.reset(np.array([ABOVE_CENTRE]))
    traj = straight_down(sim, 1.5)
    assert sim.success()[0]
    assert abs(traj[0, -1, 0]) < planar.HOLE_WIDTH / 2
    # the floor is rigid: the peg never goes through it (pymunk allows a small overlap)
    assert traj[0, :, 1].min() > -planar.HOLE_DEPTH - 0.002


def test_peg_wider_than_hole_never_reaches_the_bottom():
    sim = planar.PlanarArmSim(1, peg_width=0.060)
    sim.reset(np.array([ABOVE_CENTRE]))
    traj = straight_down(sim, 1.5, push=8.0)
    assert not sim.success()[0]
    # tilted, it can dip a corner into the mouth, but its bottom never gets halfway down
    assert traj[0, :, 1].min() > -planar.HOLE_DEPTH / 2


def test_stiff_arm_is_stable_with_random_torques():
    """100x springs at 1 kHz for 2 s: random torques for 1 s, then none for 1 s.
    Nothing explodes, and without input the energy never grows (dampers only remove it)."""
    rng = np.random.default_rng(3)
    sim = planar.PlanarArmSim(3, stiffness_scale=100.0, rng=rng)
    sim.reset(np.array([ABOVE_CENTRE, (0.03, 0.08, 0.1), (-0.04, 0.05, -0.1)]))
    scale = np.array([1.0, 1.0, 0.05])  # [Nm]
    energy = []
    for k in range(200):
        tau = rng.normal(size=(3, 3)) * scale if k < 100 else np.zeros((3, 3))
        sim.set_torque(tau)
        sim.step(10)
        energy.append(sim.energy())
    energy = np.array(energy)
    theta, phi = sim.joint_state()
    assert np.all(np.isfinite(theta)) and np.all(np.isfinite(phi))
    assert np.all(energy < 5.0)  # [J] the random input can only inject so much
    free = energy[100:]
    assert np.all(np.diff(free, axis=0) <= 1e-3 * free[:-1] + 1e-9)


def test_halving_the_step_changes_the_trajectory_little():
    """Same torque sequence (held 10 ms) at dt = 1 ms and 0.5 ms, free space then contact:
    the peg bottom paths differ by less than 1 mm over 1 s."""
    rng = np.random.default_rng(5)
    taus = rng.normal(size=(100, 1, 3)) * np.array([0.5, 0.5, 0.02]) + np.array([0.0, -0.6, 0.0])
    paths = []
    for dt in (1e-3, 5e-4):
        sim = planar.PlanarArmSim(1, dt=dt)
        sim.reset(np.array([ABOVE_CENTRE]))
        path = []
        for tau in taus:
            sim.set_torque(tau)
            sim.step(int(round(0.01 / dt)))
            path.append(sim.peg_pose()[0])
        paths.append(np.array(path))
    err = np.abs(paths[0][:, :2] - paths[1][:, :2]).max()
    assert err < 1e-3, f"dt-halving changes the peg path by {err * 1000:.3f} mm"


def test_encoder_noise_is_clipped_at_two_sigma():
    rng = np.random.default_rng(0)
    sim = planar.PlanarArmSim(4, noise_sigma=[0.0, 0.01, 0.02, 0.04], rng=rng)
    sim.reset(np.tile(ABOVE_CENTRE, (4, 1)))
    theta, phi = sim.joint_state()
    errs = []
    for _ in range(2000):
        tm, pm = sim.measure()
        errs.append(np.concatenate([tm - theta, pm - phi], axis=1))
    errs = np.array(errs)  # (samples, arms, 6)
    sig = np.array([0.0, 0.01, 0.02, 0.04])
    assert np.all(np.abs(errs) <= 2 * sig[None, :, None] + 1e-15)
    np.testing.assert_array_equal(errs[:, 0], 0.0)
    # the bound is reached: a normal clipped at 2 sigma puts ~4.6% of draws on the clip
    assert np.all(np.abs(errs[:, 1:]).max(axis=(0, 2)) >= 2 * sig[1:] - 1e-12)


def test_same_seed_same_trajectory():
    def run(seed):
        sim = planar.PlanarArmSim(2, noise_sigma=0.01, rng=np.random.default_rng(seed))
        sim.reset(np.array([ABOVE_CENTRE, (0.04, 0.05, 0.0)]))
        return straight_down(sim, 0.5)
    np.testing.assert_array_equal(run(1), run(1))
    assert not np.array_equal(run(1), run(2))


def test_gravity_deflection_scales_with_compliance():
    d1 = planar.gravity_tip_deflection(1.0)
    assert d1 > 0.05  # Table I's springs sag by centimetres, not millimetres
    assert math.isclose(planar.gravity_tip_deflection(4.0), d1 / 4, rel_tol=1e-12)


@pytest.mark.parametrize("kwargs, name", [
    ({"stiffness_scale": -1.0}, "stiffness_scale"),
    ({"noise_sigma": -0.01}, "noise_sigma"),
    ({"peg_width": 0.0}, "peg_width"),
    ({"dt": 0.05}, "dt"),
    ({"n_arms": 0}, "n_arms"),
])
def test_bad_parameters_name_themselves(kwargs, name):
    n = kwargs.pop("n_arms", 1)
    with pytest.raises(ParameterError, match=name):
        planar.PlanarArmSim(n, **kwargs)


def test_bad_shapes_and_unreachable_poses_are_reported():
    sim = planar.PlanarArmSim(2)
    with pytest.raises(ParameterError, match="poses"):
        sim.reset(np.zeros((3, 3)))
    with pytest.raises(ParameterError, match="reach"):
        sim.reset(np.array([ABOVE_CENTRE, (2.0, 0.0, 0.0)]))
    sim.reset(np.tile(ABOVE_CENTRE, (2, 1)))
    with pytest.raises(ParameterError, match="tau"):
        sim.set_torque(np.zeros(3))
