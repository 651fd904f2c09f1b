"""The variable-impedance wrapper over Insert-v0 (paper 000, eq. 1): contract, determinism,
the force loop's behaviour against the plate, and its one-line errors."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import peginhole  # noqa: F401  (registers the envs)
from peginhole.config import ParameterError
from peginhole.envs.impedance import VariableImpedanceWrapper, paper_gains_to_si

BASE = (500.0, 500.0, 500.0, 75.0, 75.0, 75.0)  # paper 000's constant impedance (6th = 75)
TRANS_ACTIONS = (400.0, 500.0, 2000.0 / 3.0)  # notebook 02's x/y/z damping action set [N s/m]
FORCE_TARGET = 15.0  # [N]
# stated bound: pressing from contact, the force loop's peak stays below 40 N (25 N above the
# 15 N target; the 8 ms loop against the stiff servo keeps a period-2 ripple of about +-10 N)
PEAK_BOUND = 40.0  # [N]
MEAN_TOL = 2.0  # [N] mean force over the last 30 periods within this of the target


def _make(**kw):
    inner_kw = {"max_steps": 400, "hole_depth_mm": 10.0, "goal_depth_mm": 6.0}
    inner_kw.update(kw.pop("inner", {}))
    inner = gym.make("peginhole/Insert-v0", **inner_kw)
    return VariableImpedanceWrapper(inner, **{"max_steps": 12, "hold_steps": 2, **kw})


@pytest.fixture(scope="module")
def env():
    e = _make()
    yield e
    e.close()


def test_paper_gains_to_si_scales_rotations_by_lever_squared():
    b = paper_gains_to_si(BASE, lever=0.1)
    np.testing.assert_allclose(b, [500, 500, 500, 0.75, 0.75, 0.75])
    np.testing.assert_allclose(paper_gains_to_si(2.0, lever=0.5), [2, 2, 2, 0.5, 0.5, 0.5])
    with pytest.raises(ParameterError, match="lever"):
        paper_gains_to_si(BASE, lever=0.0)


def test_check_env(env):
    check_env(env, skip_render_check=True)


def _rollout(env, seed, n=8):
    obs, info = env.reset(seed=seed, options={"tilt_deg": (2.0, 0.0)})
    rng = np.random.default_rng(3)
    out = [obs, info["wrench_tcp"]]
    for _ in range(n):
        a = rng.uniform(env.action_space.low, env.action_space.high).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        out += [obs, info["wrench_tcp"], info["twist"], [r, term, trunc, info["step_mm"]]]
        if term or trunc:
            break
    return np.concatenate([np.ravel(np.asarray(x, float)) for x in out])


def test_same_seed_twice_gives_identical_rollouts(env):
    a, b = _rollout(env, 4), _rollout(env, 4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, _rollout(env, 5))  # the sensor noise follows the seed


def test_free_motion_follows_eq1_velocity():
    """Out of contact the wrench is ~0, so eq. (1) commands V_z = -F_target / B_z (downwards);
    once the servo has caught up, the measured twist is that velocity."""
    e = _make(inner={"init_height_mm": 5.0}, max_steps=10, hold_steps=1)
    try:
        e.reset(seed=0, options={"offset_mm": (0.0, 0.0), "tilt_deg": (0.0, 0.0)})
        b = paper_gains_to_si(BASE)
        b[2] = 1000.0
        for _ in range(8):
            _, _, _, _, info = e.step(b.astype(np.float32))
        np.testing.assert_allclose(info["damping"], b, rtol=1e-6)
        v_expected = -FORCE_TARGET / 1000.0  # [m/s]
        assert info["twist"][2] == pytest.approx(v_expected, rel=0.1)
        assert np.all(np.abs(info["twist"][:2]) < 0.1 * abs(v_expected))
        assert info["step_mm"] == pytest.approx(-v_expected * e.dt * 1e3, rel=0.15)
        assert info["peak_force_n"] < 1.0  # still in free air
    finally:
        e.close()


def _press(bz, *, periods=60):
    """Press on the flat plate (12 mm beside the hole), starting in contact; Fz per period."""
    e = _make(inner={"init_height_mm": 0.0}, max_steps=periods, hold_steps=1)
    try:
        e.reset(seed=0, options={"offset_mm": (12.0, 0.0), "tilt_deg": (0.0, 0.0)})
        b = paper_gains_to_si(BASE)
        b[2] = bz
        fz = []
        for _ in range(periods):
            _, _, term, trunc, info = e.step(b.astype(np.float32))
            fz.append(info["wrench_tcp"][2])
            if term or trunc:
                break
        return np.array(fz), info
    finally:
        e.close()


@pytest.mark.parametrize("bz", TRANS_ACTIONS)
def test_force_loop_reaches_setpoint_within_bound_for_action_set(bz):
    fz, info = _press(bz)
    assert fz.size == 60 and not info["unsafe"]
    assert abs(fz[-30:].mean() - FORCE_TARGET) < MEAN_TOL
    assert fz.max() < PEAK_BOUND
    assert info["depth_mm"] < 0.05  # pressing on the plate, not sinking into it


@pytest.mark.parametrize("bz", (250.0, 1000.0 / 3.0))
def test_force_loop_below_stability_bound_overshoots(bz):
    """Below the action set the 8 ms loop against the stiff arm's servo has a gain above the
    stable range: the same press overshoots far beyond the bound and breaks the 80 N safety
    bound within a few periods. 1000/3 N s/m is the lowest factor of the paper's ratio (2/3 of
    the baseline 500, notebook 02's low-damping arm): pressing on the flat plate it is unstable,
    which is why the action set stops at 0.8x (inside the hole, with the contact on the chamfer
    and the walls, notebook 02's sweep inserts at 2/3 x)."""
    fz, info = _press(bz)
    assert fz.max() > PEAK_BOUND * 1.5
    assert info["unsafe"] and fz.size < 20


def test_stiffness_actions_extend_the_space():
    e = _make(stiffness_range=(0.0, 1000.0))
    try:
        assert e.action_space.shape == (12,)
        e.reset(seed=0)
        a = np.concatenate([paper_gains_to_si(BASE), np.full(6, 10.0)]).astype(np.float32)
        _, _, _, _, info = e.step(a)
        np.testing.assert_allclose(info["stiffness"], 10.0)
    finally:
        e.close()


def test_truncates_after_max_steps():
    e = _make(max_steps=3, inner={"init_height_mm": 5.0})
    try:
        e.reset(seed=0)
        b = np.full(6, 1e4, np.float32)  # very stiff: barely moves, never reaches the goal
        flags = [e.step(np.minimum(b, e.action_space.high))[2:4] for _ in range(3)]
        assert flags[-1] == (False, True) and flags[0] == (False, False)
    finally:
        e.close()


def test_errors_are_one_line_parameter_errors(env):
    env.reset(seed=0)
    with pytest.raises(ParameterError, match="shape"):
        env.step(np.zeros(5, np.float32))
    with pytest.raises(ParameterError, match="finite"):
        env.step(np.full(6, np.nan, np.float32))
    with pytest.raises(ParameterError, match="Insert-v0"):
        VariableImpedanceWrapper(gym.make("CartPole-v1"))
    inner = gym.make("peginhole/Insert-v0", hole_depth_mm=10.0)
    try:
        with pytest.raises(ParameterError, match="hold_steps"):
            VariableImpedanceWrapper(inner, hold_steps=0)
        with pytest.raises(ParameterError, match="damping_range"):
            VariableImpedanceWrapper(inner, damping_range=(10.0, 5.0))
        with pytest.raises(ParameterError, match="target_wrench"):
            VariableImpedanceWrapper(inner, target_wrench=(0, 0, 15))
    finally:
        inner.close()


def test_continue_episode_keeps_the_simulator_state():
    """After another phase on the same env, an episode starts where the peg is (no reset)."""
    e = _make(inner={"init_height_mm": 1.0}, max_steps=5, hold_steps=2)
    try:
        e.reset(seed=0, options={"offset_mm": (0.0, 0.0), "tilt_deg": (0.0, 0.0)})
        for _ in range(5):
            _, _, _, _, info = e.step(paper_gains_to_si(BASE).astype(np.float32))
        depth = info["depth_mm"]
        assert depth > 1.0  # the peg went into the hole
        _, info2 = e.continue_episode()
        assert info2["steps"] == 0 and info2["depth_start_mm"] == pytest.approx(depth, abs=0.2)
        np.testing.assert_array_equal(e.controller.v, 0.0)
        _, _, term, trunc, info3 = e.step(paper_gains_to_si(BASE).astype(np.float32))
        assert info3["steps"] == 1 and not trunc and info3["depth_mm"] > depth
    finally:
        e.close()
