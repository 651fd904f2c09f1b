"""Gymnasium environment: planar peg-in-hole with a passively compliant 3-DOF arm (paper 002)."""

from __future__ import annotations


import gymnasium as gym
import numpy as np
from gymnasium import spaces

from peginhole.config import ParameterError, check_range, fixed_vector
from peginhole.sim import planar
from peginhole.sim.planar_render import render_arm
from peginhole.sim.planar_task import BASE_PERIOD, Settings, sample_starts, stage_cost


class PlanarCompliantEnv(gym.Env):
    """
    ## Description

    A planar 3-DOF arm with series-elastic joints (an actuator rotor, a torsional spring and
    a damper per joint; Table I of "Compliant Manipulation for Peg-in-Hole: is Passive
    Compliance a Key to Learn Contact Motion?") holds a 40 mm square peg above a 50 mm square
    hole, without gravity or friction, simulated with pymunk at 1 kHz
    (:class:`peginhole.sim.planar.PlanarArmSim`). The agent commands a Cartesian wrench at
    the end effector (the tip of link 3, which holds the peg), mapped to actuator torques by
    ``tau = J(theta)^T w`` with the Jacobian at the sensed joint angles, as the paper's policy
    does.

    ## Action Space

    ``Box(-1, 1, (3,), float32)``: the wrench as a fraction of its bound,
    ``w = a * w_max`` with ``w_max = (5 N, 5 N, 0.1 Nm)`` for ``(w_x, w_y, w_theta)`` (the bound
    notebook 04's learner clips its policy to), held for one control period (0.01 s by
    default). Actions outside [-1, 1] are clipped.

    ## Observation Space

    ``Box(-pi, pi, (6,), float32)``: the encoder readings ``[theta_1, theta_2, theta_3,
    phi_1, phi_2, phi_3]`` [rad] (joint angles, spring displacements) as an absolute encoder
    reports them, wrapped to [-pi, pi), with encoder noise ``N(0, sigma_n^2)`` clipped at
    ``2 sigma_n`` when ``noise_sigma > 0``.

    ## Rewards

    ``-g(x) * dt_c`` per step, the paper's cost (Section IV-B) from the sensed state:
    ``C1 |p - p_D|^2`` with the peg bottom ``p`` and the hole-bottom centre ``p_D``, plus
    ``C2 sum_i |k_i phi_i|`` when that sum exceeds ``Gamma``.

    ## Starting State

    At rest, springs undeflected, the peg bottom at the estimated start (60 mm above the
    hole mouth, upright) plus a uniform deviation of +-40 mm in x, +-10 mm in y and +-5 deg.

    ## Episode End

    Terminated when the peg bottom is inside the hole within 5 mm of its floor (success);
    truncated after ``duration`` seconds (2 s, the paper's trial length).

    ## Arguments

    ``gymnasium.make("peginhole/PlanarCompliant-v1", stiffness_scale=1.0, noise_sigma=0.0,
    control_period=0.01, peg_width=0.04, hole_width=0.05, duration=2.0, render_mode=None)``

    ## Version History

    * v1: actions normalised to [-1, 1] (scaled inside to the same forces and torque, the
      bound ``w_max``), observations wrapped to [-pi, pi) with that bounded Box (v0's action
      space was ``Box([-5, -5, -0.1], [5, 5, 0.1])`` and its observation space unbounded;
      dynamics, reward, start and episode end are unchanged).
    * v0: initial version (no longer registered: ``gymnasium.make`` names v1 instead).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, stiffness_scale: float = 1.0, noise_sigma: float = 0.0,
                 control_period: float = 0.01, peg_width: float = planar.PEG_WIDTH,
                 hole_width: float = planar.HOLE_WIDTH, duration: float = 2.0,
                 render_mode: str | None = None):
        check_range("stiffness_scale", stiffness_scale, 1e-3, 1e4)
        check_range("noise_sigma", noise_sigma, 0.0, 0.5)
        check_range("duration", duration, BASE_PERIOD, 60.0)
        check_range("control_period", control_period, BASE_PERIOD, duration)
        check_range("peg_width", peg_width, 0.005, 0.2)
        check_range("hole_width", hole_width, peg_width, 0.25)
        steps = control_period / BASE_PERIOD
        if control_period <= 0 or abs(steps - round(steps)) > 1e-9:
            raise ParameterError(
                f"control_period = {control_period!r} s must be a positive multiple of {BASE_PERIOD} s")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ParameterError(f"render_mode = {render_mode!r}: choose None or 'rgb_array'")
        self.settings = Settings(duration=duration, peg_width=peg_width, hole_width=hole_width)
        self.control_period = float(control_period)
        self.render_mode = render_mode
        self.sim = planar.PlanarArmSim(1, stiffness_scale=stiffness_scale, noise_sigma=noise_sigma,
                                       peg_width=peg_width, hole_width=hole_width)
        self.w_max = np.asarray(self.settings.w_max, dtype=float)  # [N, N, Nm] the wrench at a = +-1
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.pi, np.pi, shape=(6,), dtype=np.float32)
        self._substeps = int(round(self.control_period / self.sim.dt))
        self._max_steps = int(round(duration / self.control_period))
        self._obs: tuple[np.ndarray, np.ndarray] | None = None

    def _observe(self) -> np.ndarray:
        self._obs = self.sim.measure()
        reading = np.concatenate([self._obs[0][0], self._obs[1][0]])
        wrapped = (reading + np.pi) % (2 * np.pi) - np.pi  # an absolute encoder's angle
        return np.clip(wrapped.astype(np.float32), self.observation_space.low, self.observation_space.high)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.sim.rng = self.np_random  # encoder noise comes from the env's generator
        start = sample_starts(self.np_random, 1, self.settings)
        if options and "start" in options:
            start = np.asarray(options["start"], dtype=float).reshape(1, 3)
        self.sim.reset(start)
        self._steps = 0
        return self._observe(), self._info()

    def step(self, action):
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        a = np.clip(fixed_vector(action, "action", 3, "w_x, w_y, w_theta as fractions of w_max"), -1.0, 1.0)
        w = a * self.w_max
        theta_m, phi_m = self._obs
        jac = planar.jacobian(theta_m[0], peg_length=self.settings.force_offset)
        self.sim.set_torque(np.einsum("ij,i->j", jac, w)[None])
        self.sim.step(self._substeps)
        self._steps += 1
        obs = self._observe()
        theta_m, phi_m = self._obs
        cost = stage_cost(planar.peg_pose(theta_m), self.sim.k * phi_m, self.settings)[0]
        terminated = bool(self.sim.success()[0])
        truncated = (not terminated) and self._steps >= self._max_steps
        return obs, float(-cost * self.control_period), terminated, truncated, self._info()

    def _info(self) -> dict:
        pose = self.sim.peg_pose()[0]
        return {"peg_pose": pose, "time": self.sim.time}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        theta, _ = self.sim.joint_state()
        return render_arm(theta[0], peg_width=self.sim.peg_width, hole_width=self.sim.hole_width)


__all__ = ["PlanarCompliantEnv"]
