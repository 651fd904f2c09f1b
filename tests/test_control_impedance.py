"""Eq. (1) of paper 000 as discretised by the authors; no simulator involved."""

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control.impedance import AdmittanceController, admittance_velocity


def test_discretisation_matches_authors_formula():
    M, B, dt = np.full(6, 0.008), np.array([160, 160, 800, 16, 16, 16.0]), 0.008
    e, v_prev = np.array([1.0, -2.0, 3.0, 0.1, -0.2, 0.3]), np.array([0.01, 0, -0.01, 0, 0.02, 0])
    expected = np.linalg.inv(np.diag(M) + np.diag(B) * dt) @ (dt * e + np.diag(M) @ v_prev)
    np.testing.assert_allclose(admittance_velocity(e, v_prev, M, B, dt), expected, rtol=1e-12)


def test_constant_force_error_gives_velocity_e_over_B_with_time_constant_M_over_B():
    M, B, dt = 2.0, 100.0, 0.001  # tau = M/B = 20 ms
    ctl = AdmittanceController(M, B, dt)
    e = np.array([0, 0, 5.0, 0, 0, 0])
    vs = []
    for _ in range(200):
        ctl.step(e, np.zeros(6))
        vs.append(ctl.v[2])
    assert vs[-1] == pytest.approx(5.0 / 100.0, rel=1e-4)  # steady state of M v' + B v = e
    # after one time constant the backward-Euler response is at ~1 - 1/e of the way
    k = int(round(0.02 / dt))
    assert 0.60 < vs[k - 1] / vs[-1] < 0.66
    assert np.all(np.diff(vs) > 0)  # first order: monotone, no overshoot


def test_pose_increment_is_velocity_times_period_and_sign_follows_error():
    ctl = AdmittanceController(0.008, 800.0, 0.008)
    # no contact yet: measured 0 N, target 15 N (plate pushing up) -> move down (negative z)
    dx = ctl.step(np.zeros(6), [0, 0, 15.0, 0, 0, 0])
    assert dx[2] < 0 and np.all(dx[[0, 1, 3, 4, 5]] == 0)
    assert dx[2] == pytest.approx(ctl.v[2] * 0.008)


def test_stiffness_term_settles_at_e_over_K():
    ctl = AdmittanceController(0.01, 50.0, 0.002, K=1000.0)
    for _ in range(5000):
        ctl.step([2.0, 0, 0, 0, 0, 0], np.zeros(6))
    assert ctl.x[0] == pytest.approx(2.0 / 1000.0, rel=1e-6)


def test_closed_loop_on_a_spring_converges_to_setpoint():
    """Against an environment of stiffness k (F = k * penetration) the loop settles on F_d."""
    k, dt = 1.25e5, 0.008  # the simulated arm's measured z stiffness, paper 000's T_c
    ctl = AdmittanceController(0.008, 1000.0, dt)
    x = 0.0
    for _ in range(300):
        F = max(0.0, -k * x)
        x += ctl.step([0, 0, F, 0, 0, 0], [0, 0, 10.0, 0, 0, 0])[2]
    assert max(0.0, -k * x) == pytest.approx(10.0, rel=1e-6)


def test_dead_band_and_clip_and_variable_damping():
    ctl = AdmittanceController(0.008, 100.0, 0.008, dead_band=0.5, max_step=1e-4)
    assert np.all(ctl.step([0.3, 0, 0, 0, 0, 0], np.zeros(6)) == 0)
    dx = ctl.step([1e6, 0, 0, 0, 0, 0], np.zeros(6))
    assert dx[0] == pytest.approx(1e-4)
    ctl.reset()
    ctl.set_damping([50, 50, 50, 5, 5, 5])
    fast = ctl.step([1, 0, 0, 0, 0, 0], np.zeros(6))[0]
    ctl.reset()
    ctl.set_damping(100.0)
    assert fast > ctl.step([1, 0, 0, 0, 0, 0], np.zeros(6))[0]


@pytest.mark.parametrize("kw, name", [({"M": 0.0}, "M"), ({"B": -1.0}, "B"), ({"K": -1.0}, "K"),
                                      ({"B": [1, 2, 3]}, None), ({"dt": 0.0}, "dt")])
def test_bad_parameters_raise_one_line_errors(kw, name):
    args = {"M": 0.008, "B": 100.0, "dt": 0.008}
    args.update(kw)
    dt = args.pop("dt")
    with pytest.raises((ParameterError, ValueError)) as err:
        AdmittanceController(args.pop("M"), args.pop("B"), dt, **args)
    assert "\n" not in str(err.value)
    if name:
        assert name in str(err.value)


def test_force_error_pd_is_eq_12_of_paper_001():
    from peginhole.control.impedance import force_error_pd

    Kp = np.array([0.015, 0.015, 0.02, 0.015, 0.015, 0.015])  # [mm/N, deg/(N m)] Table I maxima
    Kd = 0.3 * Kp
    e_prev = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])  # free space: F = 0, F_d = -50 N
    e = np.array([2.0, -1.0, -10.0, 0.1, 0.0, -0.2])
    u = force_error_pd(e, e_prev, Kp, Kd)
    # z: 0.02 * -10 + 0.006 * (-10 + 50) = -0.2 + 0.24
    assert u[2] == pytest.approx(0.04)
    assert u[0] == pytest.approx(0.015 * 2.0 + 0.0045 * 2.0)
    np.testing.assert_allclose(u, Kp * e + Kd * (e - e_prev))
    # no derivative term on a steady error: u = K_p e, and a zero error commands nothing
    np.testing.assert_allclose(force_error_pd(e, e, Kp, Kd), Kp * e)
    assert np.all(force_error_pd(np.zeros(6), np.zeros(6), Kp, Kd) == 0.0)
    with pytest.raises(ParameterError, match="Kp and Kd must be >= 0"):
        force_error_pd(e, e, -Kp, Kd)
    with pytest.raises(ParameterError, match="error must have 6 entries"):
        force_error_pd(np.zeros(5), e, Kp, Kd)
