"""``peginhole/Insert-v0``: a position-controlled Panda inserting one or two pegs (pybullet)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from peginhole.config import ParameterError, check_number, check_range, fixed_vector
from peginhole.control.force_loop import APPROACH_HEIGHT, MM
from peginhole.control.measurement import MeasurementErrors
from peginhole.sim import arm3d
from peginhole.sim.arm3d import InsertionSim, SimSpec
from peginhole.sim.rotations import cross, matrix_to_rotvec, rotvec_to_matrix
from peginhole.sim.ft_sensor import FTSensorSpec
from peginhole.sim.geometry import PegHoleGeometry

R_DOWN = np.diag([1.0, -1.0, -1.0])  # tool axis pointing down, tool x along base x
POS_SCALE = 0.05  # [m] observation scale of the TCP position
ROT_SCALE = 0.1  # [rad] observation scale of the tool orientation error
WORKSPACE_XY = 0.035  # [m] commanded TCP kept within this distance of the hole axis (per axis)
WORKSPACE_UP = 0.05  # [m] commanded TCP kept at most this high above the plate top
WORKSPACE_TILT = math.radians(15.0)  # [rad] commanded tilt kept below this


class InsertEnv(gym.Env):
    """
    ## Description
    A 7-DOF Franka Panda (pybullet, fixed base) holds a tool with one round peg, or two pegs
    with axes 200.0 mm apart (paper 001), above a plate with blind round hole(s). The arm is
    position-controlled as an industrial robot: the agent sends Cartesian pose increments of
    the tool, which go through inverse kinematics to a stiff joint position servo
    (:mod:`peginhole.sim.arm3d`). A wrist force/torque sensor between flange and tool reads
    the contact wrench (tool weight compensated, tared at reset, seeded noise/bias/low-pass
    model of an ATI Mini45-class sensor, switchable with ``ft_noise``). The clearance is
    diametral (hole diameter − peg diameter) and is modelled down to 0.02 mm: the wall
    penetration stays far below the clearance (see ``docs/sim3d.md``, clearance audit).
    Friction is aluminium on aluminium, μ = 0.5 (``friction``).

    The papers' own action spaces (impedance parameters, variable damping, discrete
    directions) are wrappers over this env.

    ## Action Space
    ``Box(-1, 1, (6,), float32)``: a pose increment of the tool centre point (TCP, the tip
    centre of the peg, or the midpoint of the two tips) in the robot base frame, scaled by
    the limits: ``[dx, dy, dz] * max_translation_mm`` [mm] and a rotation vector
    ``[rx, ry, rz] * max_rotation_deg`` [deg] about the TCP. Inputs beyond ±1 are clipped.
    The commanded pose is kept inside a workspace box (±35 mm laterally around the hole
    axis, at most 50 mm above the plate, tilt ≤ 15°). The increment is executed by the arm's
    position loop over the ``control_dt / physics_dt`` physics substeps of one control step (joint
    targets interpolated linearly). :meth:`step_pose` takes the same increment in SI (m, rad).

    ## Observation Space
    ``Box(-1, 1, (12,), float32)``, every entry clipped to [-1, 1]:

    | idx | observation | scale |
    |-----|-------------|-------|
    | 0-2 | measured TCP position minus the (mid-)hole's top centre, base frame | / 50 mm |
    | 3-5 | rotation vector of R_tool · R_down^T (tilt from vertical, yaw) | / 0.1 rad |
    | 6-8 | sensor force, base frame (force of the environment on the tool) | / force_limit_n |
    | 9-11 | sensor moment about the sensor origin, base frame | / torque_limit_nm |

    The unscaled values are in ``info``.

    ## Rewards
    Paper 001's eq. (11), as a default that wrappers may replace: −0.1 per step, −1 on a step
    whose wrench exceeds the safe threshold, and 1 − k/max_steps added on success at step k.

    ## Starting State
    The TCP starts ``init_height_mm`` above the plate (plus what a tilt needs to stay clear),
    over the hole with a lateral offset drawn uniformly in ``[-init_offset_mm, init_offset_mm]``
    per axis and a tilt about x and y drawn uniformly in ``[-init_tilt_deg, init_tilt_deg]``.
    ``reset(options={"offset_mm": (x, y), "tilt_deg": (a, b)})`` sets them exactly instead.
    The sensor is tared at reset, unless ``options["sensor_offset"]`` (6, [N, N m]) gives the
    offset it reads with instead (what a tare earlier in a collection and the drift since have
    left, :class:`peginhole.control.measurement.MeasurementErrors`).

    ## Episode End
    Terminates on success (``depth_mm >= goal_depth_mm`` for the shallower peg) and, if
    ``terminate_on_unsafe``, on an unsafe step (|F| component > force_limit_n or |M|
    component > torque_limit_nm). Truncates after ``max_steps`` steps.

    ``info`` carries: ``depth_mm`` (insertion depth of the peg tip(s) below the plate top; for
    two pegs the shallower), ``wrench`` (6, [N, N, N, Nm, Nm, Nm], base frame, as the sensor
    reads it), ``success``, ``unsafe``, ``max_penetration_mm`` (deepest penetration of a peg
    into the rigid parts of the plate seen this episode: walls, chamfers below the top layer,
    floor; sampled every physics step), ``max_top_penetration_mm`` (the same for the plate's
    compliant top layer, which gives way by design), ``wrench_tcp`` (the sensor's
    reading with its moment moved to the TCP, as a controller's tool-frame transform does),
    ``true_wrench`` (noise-free, at the sensor origin),
    ``tcp_pos_m``, ``tilt_rad`` (3), ``offset_mm`` (lateral offset of the peg from its hole),
    ``ik_residual``.

    ## Arguments
    ``gymnasium.make("peginhole/Insert-v0", pegs=1, clearance_mm=1.0, peg_diameter_mm=30.0,
    chamfer_mm=1.0, chamfer_angle_deg=45.0, hole_depth_mm=40.0, goal_depth_mm=None,
    init_offset_mm=0.0, init_tilt_deg=0.0, init_height_mm=1.0, ft_noise=True, max_steps=200,
    control_dt=0.008, max_translation_mm=1.0, max_rotation_deg=0.5, force_limit_n=80.0,
    torque_limit_nm=5.0, terminate_on_unsafe=True, friction=0.5, allow_interference=False,
    render_mode=None, sensor=None, sim_spec=None, hole_facets=48, physics_dt=0.001)``;
    ``physics_dt`` [s] is the physics step (``control_dt`` must be a whole multiple of it; the
    default and its evidence are in ``docs/sim3d.md``). ``sensor`` takes an
    :class:`~peginhole.sim.ft_sensor.FTSensorSpec`, ``sim_spec`` a
    :class:`~peginhole.sim.arm3d.SimSpec` (physics step, solver cap, servo, friction). A negative ``clearance_mm`` (peg larger than the hole) raises unless
    ``allow_interference=True``. ``goal_depth_mm=None`` means ``hole_depth_mm − 2``.
    ``control_dt`` defaults to paper 000's T_c = 8 ms (125 Hz).

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, pegs: int = 1, clearance_mm: float = 1.0, peg_diameter_mm: float = 30.0,
                 chamfer_mm: float = 1.0, chamfer_angle_deg: float = 45.0, hole_depth_mm: float = 40.0,
                 goal_depth_mm: float | None = None, init_offset_mm: float = 0.0, init_tilt_deg: float = 0.0,
                 init_height_mm: float = 1.0, ft_noise: bool = True, max_steps: int = 200,
                 control_dt: float = 0.008, max_translation_mm: float = 1.0, max_rotation_deg: float = 0.5,
                 force_limit_n: float = 80.0, torque_limit_nm: float = 5.0, terminate_on_unsafe: bool = True,
                 friction: float = arm3d.FRICTION_AL_AL, allow_interference: bool = False,
                 render_mode: str | None = None, sensor: FTSensorSpec | None = None,
                 sim_spec: SimSpec | None = None, hole_facets: int = 48,
                 physics_dt: float = arm3d.PHYSICS_DT):
        if render_mode not in (None, "rgb_array"):
            raise ParameterError(f"render_mode = {render_mode!r} is not allowed: choose None or 'rgb_array'")
        # the geometry checks these ranges; check_range below checks its own arguments' numbers
        for name, value in (("chamfer_mm", chamfer_mm), ("chamfer_angle_deg", chamfer_angle_deg),
                            ("control_dt", control_dt)):
            check_number(name, value)
        if goal_depth_mm is not None:
            check_number("goal_depth_mm", goal_depth_mm)
        for name, value in (("pegs", pegs), ("hole_facets", hole_facets)):
            check_number(name, value, integer=True)
        check_range("friction", friction, 0.0, 2.0)
        check_range("clearance_mm", clearance_mm, None, 5.0)  # negative: an interference fit
        check_range("peg_diameter_mm", peg_diameter_mm, 2.0, 80.0)
        check_range("hole_depth_mm", hole_depth_mm, 2.0, 100.0)
        if not isinstance(max_steps, (int, np.integer)) or isinstance(max_steps, bool) or max_steps < 1:
            raise ParameterError(f"max_steps = {max_steps!r} must be an integer >= 1")
        check_range("init_offset_mm", init_offset_mm, 0.0, WORKSPACE_XY * 1e3)
        check_range("init_tilt_deg", init_tilt_deg, 0.0, 10.0)
        check_range("init_height_mm", init_height_mm, 0.0, 30.0)
        check_range("max_translation_mm", max_translation_mm, 1e-4, 5.0)
        check_range("max_rotation_deg", max_rotation_deg, 1e-4, 5.0)
        check_range("force_limit_n", force_limit_n, 1e-3, None)
        check_range("torque_limit_nm", torque_limit_nm, 1e-4, None)
        check_range("physics_dt", physics_dt, 1e-4, 5e-3)
        spec = sim_spec or SimSpec(friction=friction, physics_dt=float(physics_dt))
        if sim_spec is not None and friction != arm3d.FRICTION_AL_AL:
            raise ParameterError("pass friction inside sim_spec when sim_spec is given")
        if sim_spec is not None and physics_dt != arm3d.PHYSICS_DT:
            raise ParameterError("pass physics_dt inside sim_spec when sim_spec is given")
        substeps = control_dt / spec.physics_dt
        if not (0.001 <= control_dt <= 0.1) or abs(substeps - round(substeps)) > 1e-9:
            raise ParameterError(f"control_dt = {control_dt!r} must be a multiple of physics_dt = "
                                 f"{spec.physics_dt} s in [0.001, 0.1] s")
        self.geometry = PegHoleGeometry(
            pegs=pegs, peg_diameter=peg_diameter_mm * 1e-3, clearance=clearance_mm * 1e-3,
            chamfer_width=chamfer_mm * 1e-3, chamfer_angle_deg=chamfer_angle_deg,
            hole_depth=hole_depth_mm * 1e-3, peg_length=max(0.06, hole_depth_mm * 1e-3 + 0.02),
            allow_interference=allow_interference, n_facets=hole_facets)
        self.goal_depth = (hole_depth_mm - 2.0 if goal_depth_mm is None else goal_depth_mm) * 1e-3
        check_range("goal_depth_mm", self.goal_depth * 1e3, 0.1, hole_depth_mm)
        self.init_offset = init_offset_mm * 1e-3
        self.init_tilt = math.radians(init_tilt_deg)
        self.init_height = init_height_mm * 1e-3
        self.max_steps = int(max_steps)
        self.substeps = int(round(substeps))
        self.max_translation = max_translation_mm * 1e-3
        self.max_rotation = math.radians(max_rotation_deg)
        self.force_limit = float(force_limit_n)
        self.torque_limit = float(torque_limit_nm)
        self.terminate_on_unsafe = bool(terminate_on_unsafe)
        self.render_mode = render_mode
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.observation_space = spaces.Box(-1.0, 1.0, (12,), np.float32)
        self.np_random, _ = gym.utils.seeding.np_random(None)
        self.sim = InsertionSim(self.geometry, self.np_random, ft_noise=bool(ft_noise),
                                sensor=sensor or FTSensorSpec(), spec=spec)
        self._hole = self.sim.hole_centres().mean(axis=0)
        self._wrench_scale = np.array([self.force_limit] * 3 + [self.torque_limit] * 3)
        self._steps = 0

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        if "offset_mm" in options:
            off = np.asarray(options["offset_mm"], float) * 1e-3
        else:
            off = self.np_random.uniform(-self.init_offset, self.init_offset, 2) if self.init_offset else np.zeros(2)
        if "tilt_deg" in options:
            tilt = np.radians(np.asarray(options["tilt_deg"], float))
        else:
            tilt = self.np_random.uniform(-self.init_tilt, self.init_tilt, 2) if self.init_tilt else np.zeros(2)
        if off.shape != (2,) or tilt.shape != (2,):
            raise ParameterError("options offset_mm and tilt_deg must be pairs (x, y)")
        sensor_offset = options.get("sensor_offset")
        if sensor_offset is not None:
            sensor_offset = fixed_vector(sensor_offset, "options sensor_offset", 6, "Fx, Fy, Fz, Mx, My, Mz [N, N m]")
        if np.any(np.abs(off) > WORKSPACE_XY) or np.any(np.abs(tilt) > math.radians(10.0)):
            raise ParameterError(f"reset options out of range: |offset_mm| <= {WORKSPACE_XY * 1e3:g}, |tilt_deg| <= 10")
        rot = rotvec_to_matrix([tilt[0], tilt[1], 0.0]) @ R_DOWN
        # lift so that the lowest point of a tilted tool stays clear of the plate
        reach = self.geometry.peg_radius + float(np.max(np.abs(self.geometry.peg_offsets[:, 0])))
        lift = reach * math.sin(float(np.linalg.norm(tilt)))
        pos = self._hole + np.array([off[0], off[1], self.init_height + lift])
        self.sim.sensor.rng = self.np_random
        self.sim.reset(pos, rot, sensor_offset=sensor_offset)
        self._steps = 0
        self._ik_residual = 0.0
        return self._obs(), self._info(unsafe=False, success=False)

    def step(self, action):
        a = np.clip(fixed_vector(action, "action", 6, "x, y, z, rx, ry, rz"), -1.0, 1.0)
        delta = np.concatenate([a[:3] * self.max_translation, a[3:] * self.max_rotation])
        return self.step_pose(delta)

    def step_pose(self, delta):
        """One control step with a pose increment in SI (m, m, m, rad, rad, rad), clipped to the
        action limits; returns the usual ``(obs, reward, terminated, truncated, info)``."""
        d = fixed_vector(delta, "delta", 6, "x, y, z, rx, ry, rz [m, rad]")
        d[:3] = np.clip(d[:3], -self.max_translation, self.max_translation)
        d[3:] = np.clip(d[3:], -self.max_rotation, self.max_rotation)
        d = self._clamp_to_workspace(d)
        self._ik_residual = self.sim.apply_increment(d, self.substeps)
        self._steps += 1
        w = self.sim.wrench
        unsafe = bool(np.any(np.abs(w[:3]) > self.force_limit) or np.any(np.abs(w[3:]) > self.torque_limit))
        success = self.sim.depth() >= self.goal_depth
        reward = -1.0 if unsafe else -0.1
        if success:
            reward += 1.0 - self._steps / self.max_steps
        terminated = bool(success or (unsafe and self.terminate_on_unsafe))
        truncated = bool(self._steps >= self.max_steps and not terminated)
        return self._obs(), float(reward), terminated, truncated, self._info(unsafe=unsafe, success=success)

    def render(self):
        if self.render_mode == "rgb_array":
            return self.sim.render()
        return None

    def close(self):
        if getattr(self, "sim", None) is not None:
            self.sim.close()
            self.sim = None

    # ------------------------------------------------------------------ helpers
    def _clamp_to_workspace(self, d: np.ndarray) -> np.ndarray:
        pos = self.sim.pos_cmd + d[:3]
        lo = self._hole + np.array([-WORKSPACE_XY, -WORKSPACE_XY, -self.geometry.hole_depth - 0.005])
        hi = self._hole + np.array([WORKSPACE_XY, WORKSPACE_XY, WORKSPACE_UP])
        d[:3] = np.clip(pos, lo, hi) - self.sim.pos_cmd
        rot = rotvec_to_matrix(d[3:]) @ self.sim.rot_cmd
        tilt = matrix_to_rotvec(rot @ R_DOWN.T)
        if math.hypot(tilt[0], tilt[1]) > WORKSPACE_TILT:
            d[3:] = 0.0
        return d

    def _pose(self):
        pos, R = self.sim.tcp_pose()
        return pos, R, matrix_to_rotvec(R @ R_DOWN.T)

    def _obs(self) -> np.ndarray:
        pos, _, rv = self._pose()
        obs = np.concatenate([(pos - self._hole) / POS_SCALE, rv / ROT_SCALE, self.sim.wrench / self._wrench_scale])
        return np.clip(obs, -1.0, 1.0).astype(np.float32)

    def _info(self, *, unsafe: bool, success: bool) -> dict[str, Any]:
        pos, R, rv = self._pose()
        tips = self.sim.peg_tips(pos, R)
        holes = self.sim.hole_centres()
        k = int(np.argmax(tips[:, 2]))  # the shallower peg
        w = self.sim.wrench
        r = pos - self.sim.sensor_origin()  # sensor origin → TCP
        w_tcp = np.concatenate([w[:3], w[3:] - cross(r, w[:3])])
        return {
            "depth_mm": float((arm3d.PLATE_TOP_Z - tips[k, 2]) * 1e3),
            "wrench": self.sim.wrench.copy(),
            "wrench_tcp": w_tcp,
            "true_wrench": self.sim.true_wrench.copy(),
            "success": bool(success),
            "unsafe": bool(unsafe),
            "max_penetration_mm": float(self.sim.max_penetration * 1e3),
            "max_top_penetration_mm": float(self.sim.max_top_penetration * 1e3),
            "tcp_pos_m": pos.copy(),
            "tilt_rad": rv.copy(),
            "offset_mm": ((tips[k, :2] - holes[k, :2]) * 1e3).copy(),
            "ik_residual": float(self._ik_residual),
            "steps": self._steps,
        }


def search_env(*, clearance_mm: float = 1.0, peg_diameter_mm: float = 30.0,
               sensor: FTSensorSpec | None = MeasurementErrors().sensor_spec(), render: bool = False,
               sim_spec: SimSpec | None = None) -> InsertEnv:
    """The scene of paper 000's searching phase: one peg, the paper's 1 mm clearance, a 40 mm
    hole, the tip reset :data:`~peginhole.control.force_loop.APPROACH_HEIGHT` above the plate.

    ``sensor`` holds the F/T sensor's figures, by default those of the measurement-error model
    at 1x (:meth:`MeasurementErrors.sensor_spec`); ``None`` is the ideal sensor. The episode
    cap and the unsafe-force termination are not used (the force loop keeps its own cap).
    ``sim_spec`` replaces the simulator's default settings, e.g. a rigid plate top. Keyword
    arguments only, so a ``functools.partial`` of it is the env factory a collection takes
    (:func:`peginhole.control.collection.collect_dataset`).
    """
    return InsertEnv(clearance_mm=clearance_mm, peg_diameter_mm=peg_diameter_mm, ft_noise=sensor is not None,
                     sensor=sensor, init_height_mm=APPROACH_HEIGHT / MM, terminate_on_unsafe=False,
                     max_steps=10**9, render_mode="rgb_array" if render else None, sim_spec=sim_spec)
