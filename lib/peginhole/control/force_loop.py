"""The force loop of paper 000 (Section III-A-1) on ``peginhole/Insert-v0``.

:class:`ForceLoop` is the hybrid force/position controller driving an ``InsertEnv``: force
along z to ``force_target`` by eq. (1) (:class:`peginhole.control.impedance.AdmittanceController`
inside :class:`peginhole.control.hybrid.HybridForcePositionController`), x/y by position,
attitude held; a position step only once the force has been inside its band for
``steady_steps`` periods. :class:`PressSettings` holds its settings; the scene of the
searching phase is :func:`peginhole.envs.insert.search_env`, built by the caller.

Units: SI (m, N, N m, s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError
from peginhole.control.hybrid import HybridForcePositionController
from peginhole.control.impedance import AdmittanceController
from peginhole.sim.rotations import matrix_to_rotvec, rotvec_to_matrix

MM = 1e-3  # [m/mm]
M_VIRTUAL = 0.008  # [kg] eq. (1) virtual inertia, paper 000 Section IV ("set as 0.008")
SELECT_Z = (0, 0, 1, 0, 0, 0)  # selection matrix S: force along the hole normal only
APPROACH_HEIGHT = 0.05 * MM  # [m] reset height of the peg tip above the plate before a press
CONTROL_DT = 0.008  # [s] the env's default control period (paper 000's T_c = 8 ms)


@dataclass(frozen=True)
class PressSettings:
    """The force loop of Section III-A-1 (SI units)."""

    force_target: float = 5.0  # [N] Fz the plate should push back with
    force_band: float = 0.5  # [N] settled band around the target
    steady_steps: int = 3  # [-] settled periods before a sample / a move
    damping_z: float = 800.0  # [N s/m] B_d along z
    settle_max_steps: int = 40  # [-] cap per settle (control periods)

    def __post_init__(self):
        for name in ("force_target", "force_band", "damping_z"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(f"{name} = {v!r} must be a finite number > 0")
        for name in ("steady_steps", "settle_max_steps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ParameterError(f"{name} = {v!r} must be an integer >= 1")


class ForceLoop:
    """The hybrid force/position controller of paper 000 (Sec. III-A-1) on an ``InsertEnv``.

    Force along z by eq. (1) (``AdmittanceController`` with ``M_d = 0.008``, ``B_d = damping_z``,
    at the env's control period), position in x, y (queued steps executed only after the force
    has been settled for ``steady_steps`` periods), attitude held. The wrench fed back is the
    sensor's (``info["wrench"]``, base frame, at the sensor origin): only its z force is used.

    Args:
        env: a ``peginhole.envs.insert.InsertEnv`` (unwrapped), e.g. from
            :func:`peginhole.envs.insert.search_env`.
        press: :class:`PressSettings`.
    """

    def __init__(self, env, press: PressSettings = PressSettings()):
        self.env = env
        self.press = press
        dt = env.substeps * env.sim.spec.physics_dt
        B = np.array([1.0, 1.0, press.damping_z, 1.0, 1.0, 1.0])  # only z is used (S)
        self.ctl = HybridForcePositionController(
            SELECT_Z, AdmittanceController(M_VIRTUAL, B, dt), force_tolerance=press.force_band,
            steady_steps=press.steady_steps)
        self.target = np.array([0.0, 0.0, press.force_target, 0.0, 0.0, 0.0])
        self.info: dict | None = None
        self.tilt = np.zeros(3)  # [rad] the tool's commanded tilt (rotation vector, base frame)
        self.fz_trace: list[float] = []
        self.moves: list[int] = []  # indices into fz_trace where a position step executed
        self.frames: list[np.ndarray] | None = None

    def touch_down(self, offset: np.ndarray, *, seed: int, tilt=(0.0, 0.0),
                   sensor_offset: np.ndarray | None = None) -> dict:
        """Reset the arm with the peg tip ``APPROACH_HEIGHT`` above the plate at ``offset`` [m]
        from the hole centre, the tool tilted by ``tilt`` [rad] about base x and y, then press
        until the force has settled (or the peg fell).

        The sensor is tared at the reset, or, with ``sensor_offset`` (6,) [N, N m], reads with
        that offset instead (a collection's one tare, see the env's ``reset``)."""
        off = np.asarray(offset, dtype=float)
        self.tilt = np.array([float(tilt[0]), float(tilt[1]), 0.0])
        options = {"offset_mm": tuple(off / MM), "tilt_deg": tuple(np.degrees(self.tilt[:2]))}
        if sensor_offset is not None:
            options["sensor_offset"] = np.asarray(sensor_offset, float)
        _, self.info = self.env.reset(seed=int(seed), options=options)
        self.ctl.reset()
        self.fz_trace, self.moves = [], []
        self.settle()
        self._frame()
        return self.info

    def _period(self) -> bool:
        dx, moved = self.ctl.step(self.info["wrench"], self.target)
        _, _, _, _, self.info = self.env.step_pose(dx)
        self.fz_trace.append(float(self.info["wrench"][2]))
        if moved:
            self.moves.append(len(self.fz_trace) - 1)
        return moved

    def settle(self, *, stop_depth: float | None = None) -> int:
        """Run control periods until the force has been settled ``steady_steps`` times in a row
        (and no move is pending), or the peg is ``stop_depth`` [m] into the hole, or the cap.
        Returns the periods run."""
        cap = self.press.settle_max_steps
        for k in range(1, cap + 1):
            self._period()
            if not self.ctl.busy and self.ctl.steady_count >= self.press.steady_steps:
                return k
            if stop_depth is not None and self.info["depth_mm"] * MM > stop_depth:
                return k
        return cap

    @property
    def settled(self) -> bool:
        return (not self.ctl.busy) and self.ctl.steady_count >= self.press.steady_steps

    def move(self, dxy, *, stop_depth: float | None = None) -> int:
        """Queue an xy step [m]; it executes once the force is steady; then settle again."""
        step = np.zeros(6)
        step[:2] = np.asarray(dxy, dtype=float)
        self.ctl.command(step)
        n = 0
        while self.ctl.busy and n < self.press.settle_max_steps:
            self._period()
            n += 1
        if self.ctl.busy:  # the force never settled: the paper's rule forbids the move
            self.ctl.command(np.zeros(6))
        n += self.settle(stop_depth=stop_depth)
        self._frame()
        return n

    def peck(self, dxy, *, lift: float, stop_depth: float | None = None, tilt=None) -> int:
        """Lift the peg ``lift`` [m] off the plate, step ``dxy`` [m] in free space, press again.

        One period each for the lift and the step (pure position increments; with ``tilt``
        [rad] about base x and y the lift also turns the tool to that tilt, the arm's pose
        error at the next press), then the force loop approaches and settles as in
        :meth:`touch_down`. The reading after a move is then taken in the same contact state as
        the collection's (a fresh press), not with the sliding friction a move in contact
        leaves behind. Returns the periods run.
        """
        self.ctl.reset()
        turn = np.zeros(3)
        if tilt is not None:
            new = np.array([float(tilt[0]), float(tilt[1]), 0.0])
            # the tool's attitude is rotvec(tilt) R_down: the turn between two tilts is R_new R_old^T
            turn = matrix_to_rotvec(rotvec_to_matrix(new) @ rotvec_to_matrix(self.tilt).T)
            self.tilt = new
        for delta in ((0.0, 0.0, float(lift), *turn), (float(dxy[0]), float(dxy[1]), 0.0, 0.0, 0.0, 0.0)):
            _, _, _, _, self.info = self.env.step_pose(np.array(delta))
            self.fz_trace.append(float(self.info["wrench"][2]))
        self.moves.append(len(self.fz_trace) - 1)
        n = 2 + self.settle(stop_depth=stop_depth)
        self._frame()
        return n

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` [s] of real time pass that the simulation does not step through (the
        robot's own time for a move): the sensor's offset drifts on."""
        self.env.sim.sensor.idle(float(seconds))

    def _frame(self) -> None:
        if self.frames is not None:
            self.frames.append(self.env.sim.render())

    # readings
    @property
    def wrench(self) -> np.ndarray:
        return np.asarray(self.info["wrench"], dtype=float).copy()

    @property
    def tip_z(self) -> float:
        """Peg tip height above the plate top [m] (negative inside the hole)."""
        return -self.info["depth_mm"] * MM

    @property
    def offset(self) -> np.ndarray:
        """Measured lateral offset of the peg tip from the hole centre [m]."""
        return np.asarray(self.info["offset_mm"], dtype=float) * MM
