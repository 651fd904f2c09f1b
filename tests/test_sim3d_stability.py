"""Random-action stability of Insert-v0: no NaN, nothing leaves the workspace, no explosion."""


import numpy as np
import pytest

from peginhole.envs.insert import WORKSPACE_UP, WORKSPACE_XY, InsertEnv
from peginhole.sim.geometry import TOP_TRAVEL


def _random_run(physics_steps: int, seed: int = 0) -> dict:
    env = InsertEnv(ft_noise=True, clearance_mm=0.04, hole_depth_mm=10.0, max_steps=10**6,
                    terminate_on_unsafe=False, init_offset_mm=1.0, init_tilt_deg=1.0)
    rng = np.random.default_rng(seed)
    n = physics_steps // env.substeps
    try:
        env.reset(seed=seed)
        hole = env._hole
        worst = {"force": 0.0, "lateral": 0.0, "up": -1.0, "depth": -1.0, "pen": 0.0, "top_pen": 0.0, "top_sink": 0.0}
        r_hole = (env.geometry.hole_radius + env.geometry.chamfer_width) * 1e3
        for k in range(n):
            obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
            w, p = info["true_wrench"], info["tcp_pos_m"]
            assert np.all(np.isfinite(obs)) and np.all(np.isfinite(w)) and np.all(np.isfinite(p)), k
            assert np.all(np.isfinite(env.sim.joint_positions())), k
            worst["force"] = max(worst["force"], float(np.abs(w[:3]).max()))
            worst["lateral"] = max(worst["lateral"], float(np.abs(p[:2] - hole[:2]).max()))
            worst["up"] = max(worst["up"], float(p[2] - hole[2]))
            worst["depth"] = max(worst["depth"], info["depth_mm"])
            worst["pen"] = max(worst["pen"], info["max_penetration_mm"])
            worst["top_pen"] = max(worst["top_pen"], info["max_top_penetration_mm"])
            if np.hypot(*info["offset_mm"]) > r_hole + 1.0:  # clear of the hole: must sit on the top
                worst["top_sink"] = max(worst["top_sink"], info["depth_mm"])
        return worst
    finally:
        env.close()


def _check(worst: dict) -> None:
    assert worst["lateral"] < WORKSPACE_XY + 0.003  # commanded box + arm compliance + tilt
    assert worst["up"] < WORKSPACE_UP + 0.003
    assert worst["depth"] < 10.0 + 0.05  # never through the hole's floor [mm]
    # the compliant top gives way (µm under a flat face; a tilted corner or an edge on a few
    # contact points takes it to its stop), and below it the plate is rigid: never deeper
    # than its travel plus the rigid bound [mm]
    assert worst["top_pen"] < TOP_TRAVEL * 1e3 + 0.05
    assert worst["top_sink"] < TOP_TRAVEL * 1e3 + 0.05
    assert worst["pen"] < 0.05  # no tunnelling into the rigid parts [mm]
    assert worst["force"] < 2000.0  # bounded by the joint torque limits: no explosion [N]


def test_random_actions_short():
    _check(_random_run(16_000))


@pytest.mark.slow
def test_random_actions_1e5_physics_steps():
    _check(_random_run(100_000, seed=1))
