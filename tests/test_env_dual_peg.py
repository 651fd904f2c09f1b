"""Paper 001's dual peg-in-hole task: gymnasium's env checker, same-seed determinism, the
normalised state of eq. (10), the reward of eq. (11), the expert command of eq. (12), and a
positive control (the behaviour policy's motion reaches the goal depth safely)."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from peginhole.config import ParameterError
from peginhole.envs.dual_peg import (INIT_POSES, SCENES, TARGET_FORCE, DirectionImpedanceWrapper,
                                     DualPegTask, make_dual_peg_env)
from peginhole.experiments.gvf_fldvtsp import make_env
from peginhole.learn.fls_gains import GAIN_MAX

KP = 0.5 * np.asarray(GAIN_MAX)


def _task(**kw):
    return DualPegTask(make_dual_peg_env(**kw))


def test_scenes_and_initial_pose_settings_are_the_papers_and_the_codes():
    assert SCENES["nominal"] == (29.96, 30.00) and SCENES["tight"] == (29.98, 30.00)
    assert INIT_POSES == {"paper": (0.03, 0.5), "code": (0.3, 0.0)}
    env = make_dual_peg_env(scene="tight")
    g = env.geometry
    assert g.pegs == 2 and g.clearance == pytest.approx(0.02e-3) and g.peg_diameter == pytest.approx(29.98e-3)
    env.close()


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped version")
@pytest.mark.parametrize("wrapped", [False, True])
def test_env_checker_passes(wrapped):
    env = _task()
    if wrapped:
        env = DirectionImpedanceWrapper(env, KP)
    check_env(env, skip_render_check=True)
    env.close()


def _rollout(seed, steps=25):
    env = make_env()
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(int(rng.choice(6, p=[0.1, 0.1, 0.5, 0.1, 0.1, 0.1])))
        out.append(obs)
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    return np.array(out)


def test_same_seed_gives_bit_identical_rollouts():
    a, b, c = _rollout(3), _rollout(3), _rollout(4)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_state_is_eq_10_normalised_by_the_stated_ranges():
    env = _task(init_pose="code")
    obs, info = env.reset(seed=1)
    lo, hi = env.state_range
    raw = info["state_raw"]
    np.testing.assert_allclose(obs, np.clip(2 * (raw - lo) / (hi - lo) - 1, -1, 1), atol=1e-6)
    assert hi[6] == 80.0 and hi[9] == 5.0 and hi[0] == pytest.approx(1e-3)  # safe threshold, 1 mm
    # the initial lateral offset (code noise: +-0.3 mm) lands within +-0.3 of the lateral range
    assert np.all(np.abs(obs[:2]) <= 0.31)
    assert obs[2] > 0.5  # above the plate
    env.close()


def test_expert_command_in_free_space_pushes_down_and_the_reward_is_eq_11():
    env = _task()
    env.reset(seed=0, options={"offset_mm": (0.0, 0.0), "tilt_deg": (0.0, 0.0)})
    e = env.force_error()
    assert e[2] == pytest.approx(TARGET_FORCE[2], abs=1.0)  # no contact: e = F_d
    u = env.expert_command(KP, 0.3 * KP)
    assert u[2] == pytest.approx(KP[2] * e[2], abs=1e-9)  # e_dot = 0 at reset
    assert u[2] < -0.4  # about 0.5 mm down per step
    sim = env.unwrapped.sim
    z0, zc0 = sim.tcp_pose()[0][2], sim.pos_cmd[2]
    obs, r, term, trunc, info = env.step_command([0.0, 0.0, -0.5, 0.0, 0.0, 0.0])
    assert r == pytest.approx(-0.1) and not (term or trunc)
    assert zc0 - sim.pos_cmd[2] == pytest.approx(0.5e-3, abs=1e-9)  # the commanded increment
    for _ in range(10):  # the servo follows within a few control steps
        env.step_command(np.zeros(6))
    assert z0 - sim.tcp_pose()[0][2] == pytest.approx(0.5e-3, abs=0.05e-3)
    env.close()


def test_behaviour_motion_reaches_the_goal_depth_safely_from_the_fixed_pose():
    """Positive control of the task: one direction a step with eq. (12)'s magnitude at the
    mid gains inserts both pegs 6 mm within the 200-step cap, never above [80 N, 5 N m]."""
    env = make_env()
    env.reset(seed=0, options={"offset_mm": (0.0, 0.0), "tilt_deg": (0.0, 0.0)})
    rng = np.random.default_rng(0)
    peak = np.zeros(6)
    for k in range(200):
        _, r, term, trunc, info = env.step(int(rng.choice(6, p=[0.1, 0.1, 0.5, 0.1, 0.1, 0.1])))
        peak = np.maximum(peak, np.abs(info["wrench"]))
        if term or trunc:
            break
    assert info["success"] and not info["unsafe"] and r > 0
    assert info["depth_mm"] >= 6.0
    assert peak[:3].max() < 80.0 and peak[3:].max() < 5.0
    assert info["max_penetration_mm"] < 0.02  # below the 0.04 mm clearance
    env.close()


def test_bad_input_raises_one_line_errors():
    with pytest.raises(ParameterError, match="scene = 'loose'"):
        make_dual_peg_env(scene="loose")
    with pytest.raises(ParameterError, match="init_pose = 'x'"):
        make_dual_peg_env(init_pose="x")
    with pytest.raises(ParameterError, match="goal_depth_mm"):
        make_dual_peg_env(goal_depth_mm=20.0, hole_depth_mm=12.0)
    env = make_env()
    env.reset(seed=0)
    with pytest.raises(ParameterError, match="action = 6"):
        env.step(6)
    with pytest.raises(ParameterError, match="must be an integer"):
        env.step(1.0)
    env.step(np.array([2]))  # a one-element integer array, as vectorised agents pass it
    with pytest.raises(ParameterError, match="command u"):
        env.env.step_command([0.0] * 5)
    with pytest.raises(ParameterError, match="Kp must be 6"):
        DirectionImpedanceWrapper(env.env, [0.1] * 5)
    env.close()
