"""The Gymnasium env peginhole/PlanarCompliant-v0."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import peginhole  # noqa: F401  (registers the envs)
from peginhole.config import ParameterError
from peginhole.envs.planar import PlanarCompliantEnv


def test_passes_the_gymnasium_env_checker():
    env = gym.make("peginhole/PlanarCompliant-v0", noise_sigma=0.01, duration=0.2)
    check_env(env.unwrapped, skip_render_check=True)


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
        _, reward, term, trunc, info = env.step(np.array([-50 * pose[0], -3.0, -0.5 * pose[2]]))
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


def test_render_gives_an_image():
    env = PlanarCompliantEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.min() < 100  # something is drawn on the white background


@pytest.mark.parametrize("kwargs, name", [
    ({"stiffness_scale": 0.0}, "stiffness_scale"),
    ({"noise_sigma": -1.0}, "noise_sigma"),
    ({"control_period": 0.015}, "control_period"),
    ({"render_mode": "human"}, "render_mode"),
])
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        PlanarCompliantEnv(**kwargs)
