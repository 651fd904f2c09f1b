"""The Gymnasium env peginhole/PlanarCompliant-v1."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import peginhole  # noqa: F401  (registers the envs)
from peginhole.config import ParameterError
from peginhole.envs.planar import PlanarCompliantEnv


def test_passes_the_gymnasium_and_sb3_env_checkers_without_a_warning():
    env = gym.make("peginhole/PlanarCompliant-v1", noise_sigma=0.01, duration=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning (e.g. an unnormalised action space) fails the test
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)


def test_v0_is_gone_and_make_names_v1():
    with pytest.raises(gym.error.DeprecatedEnv, match="PlanarCompliant-v1"):
        gym.make("peginhole/PlanarCompliant-v0")


def test_a_normalised_action_is_the_wrench_scaled_by_w_max():
    """a = +-1 commands the bound w_max = (5 N, 5 N, 0.1 Nm): the held joint torques are
    J(theta_sensed)^T (a * w_max), and an action beyond 1 is clipped to it."""
    env = PlanarCompliantEnv()
    env.reset(seed=0)
    theta, _ = env.unwrapped.sim.measure()  # noise-free: the sensed angles are the true ones
    from peginhole.sim import planar
    jac = planar.jacobian(theta[0], peg_length=env.settings.force_offset)
    a = np.array([0.5, -1.0, 0.25])
    env.step(a)
    np.testing.assert_allclose(env.sim.tau[0], jac.T @ (a * np.array([5.0, 5.0, 0.1])), rtol=1e-12)
    env.reset(seed=0)
    env.step(np.array([3.0, -1.0, 0.25]))  # 3 -> 1
    np.testing.assert_allclose(env.sim.tau[0], jac.T @ (np.array([1.0, -1.0, 0.25]) * [5.0, 5.0, 0.1]), rtol=1e-12)


def test_observation_is_the_wrapped_encoder_reading():
    env = PlanarCompliantEnv(noise_sigma=0.02)
    obs, _ = env.reset(seed=3)
    theta, phi = env.unwrapped._obs
    raw = np.concatenate([theta[0], phi[0]])
    assert env.observation_space.contains(obs)
    assert np.all(np.abs(obs) <= np.pi)
    np.testing.assert_allclose(np.cos(obs), np.cos(raw), atol=1e-6)  # the same angles mod 2 pi
    np.testing.assert_allclose(np.sin(obs), np.sin(raw), atol=1e-6)
    for _ in range(50):
        obs, *_ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)


def test_rendering_does_not_load_the_plotting_stack():
    code = ("import sys, gymnasium as gym, peginhole; "
            "env = gym.make('peginhole/PlanarCompliant-v1', render_mode='rgb_array'); env.reset(seed=0); "
            "frame = env.render(); assert frame.shape == (240, 320, 3), frame.shape; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False", out.stdout + out.stderr


def rollout(seed: int, steps: int = 40):
    env = PlanarCompliantEnv(noise_sigma=0.02)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, term, trunc, _ = env.step(env.action_space.sample())
        out.append(np.append(obs, reward))
        if term or trunc:
            break
    return out


def test_same_seed_twice_is_bit_identical():
    a, b = rollout(7), rollout(7)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(rollout(8)[1], a[1])


def test_pushing_down_from_above_the_centre_terminates_with_success():
    env = PlanarCompliantEnv()
    env.reset(seed=0, options={"start": (0.0, 0.06, 0.0)})
    for _ in range(200):
        pose = env.unwrapped._info()["peg_pose"]
        w = np.array([-50 * pose[0], -3.0, -0.5 * pose[2]])  # [N, N, Nm] the hand policy
        _, reward, term, trunc, info = env.step(w / env.w_max)
        assert reward <= 0
        if term or trunc:
            break
    assert term and not trunc


def test_episode_is_truncated_after_duration():
    env = PlanarCompliantEnv(duration=0.1)
    env.reset(seed=0)
    for k in range(10):
        _, _, term, trunc, _ = env.step(np.zeros(3))
    assert trunc and not term and k == 9


PEG_FILL, BLOCK_FILL = (70, 130, 200), (150, 150, 150)  # colours of the peg and the hole's block
SCALE = 320 / 0.36  # [px/m] of the 320 x 240 frame, centred 80 mm left of and 60 mm above the mouth


def _pixel(x, y):
    """(column, row) of a point at (x, y) [m] from the hole mouth's centre."""
    return 160 + (x + 0.08) * SCALE, 120 - (y - 0.06) * SCALE


@pytest.mark.parametrize("start", [(-0.03, 0.06, 0.0), (0.03, 0.06, 0.0), (0.0, 0.02, 0.0)])
def test_render_draws_the_peg_where_it_is_and_the_hole_at_the_mouth(start):
    """Measured: the upright 40 x 40 mm peg fills 1156-1225 px (its outline has another colour)
    centred within 0.6 px of its pose; the block's top is the mouth's row (173.3)."""
    env = PlanarCompliantEnv(render_mode="rgb_array")
    env.reset(seed=0, options={"start": start})
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (240, 320, 3)
    rows, cols = np.nonzero(np.all(frame == PEG_FILL, axis=-1))
    side = 0.04 * SCALE  # the peg's length and width [px]
    assert 0.85 * side**2 < rows.size < side**2
    col, row = _pixel(start[0], start[1] + 0.02)  # the peg's centre, half its length above its bottom
    assert abs(cols.mean() - col) < 1.5 and abs(rows.mean() - row) < 1.5, (cols.mean(), rows.mean(), col, row)
    block = np.all(frame == BLOCK_FILL, axis=-1)
    mouth_row = _pixel(0.0, 0.0)[1]
    assert not block[: int(mouth_row)].any() and block[int(mouth_row) + 1:].any(axis=1).all()
    left, right = _pixel(-0.025, 0.0)[0], _pixel(0.025, 0.0)[0]  # the 50 mm wide hole, open at the mouth
    assert not block[int(mouth_row) + 5, int(left) + 1:int(right)].any()
    assert block[int(mouth_row) + 5, int(left) - 2] and block[int(mouth_row) + 5, int(right) + 2]


@pytest.mark.parametrize("kwargs, name", [
    ({"stiffness_scale": 0.0}, "stiffness_scale"),
    ({"noise_sigma": -1.0}, "noise_sigma"),
    ({"control_period": 0.015}, "control_period"),
    ({"render_mode": "human"}, "render_mode"),
])
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        PlanarCompliantEnv(**kwargs)
