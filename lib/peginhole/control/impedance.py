"""Position-based impedance (admittance) control, eq. (1) of paper 000 (Zou et al.).

Eq. (1), per Cartesian direction i (three forces, three moments):

    F_d − F = M_d (V̇_d − V̇) + B_d (V_d − V)            [+ K_d (X_d − X), optional]

With a zero desired velocity (V_d = V̇_d = 0) this is M_d V̇ + B_d V (+ K_d X) = F − F_d:
the force error drives a commanded velocity of the outer loop, which the position-controlled
arm integrates. We discretise it at the control period T_c as the authors' public code does
(``impedance_controller.py`` of ``pengzou1/RL_PEG_IN_HOLE``, see papers/NOTES.md):

    v_k = (M + B T_c)⁻¹ (T_c e_k + M v_{k−1}),   e_k = F_measured − F_target,

implicit (backward Euler) in the damping, hence stable for any M, B > 0. With the optional
stiffness, e_k becomes e_k − K x_{k−1} where x is the displacement accumulated from the
reference pose. The output is the pose increment v_k T_c (m, m, m, rad, rad, rad) that a
position-controlled arm executes in one control period.

Units: M [kg] (translations) / [kg m²] (rotations); B [N s/m] / [N m s/rad];
K [N/m] / [N m/rad]; wrenches [N, N, N, Nm, Nm, Nm]. The class holds no simulator.
"""

from __future__ import annotations

import numpy as np

from peginhole.config import ParameterError


def _six(name: str, value, *, allow_zero: bool) -> np.ndarray:
    a = np.broadcast_to(np.asarray(value, dtype=float), (6,)).copy()
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    if np.any(a < 0) or (not allow_zero and np.any(a == 0)):
        raise ParameterError(f"{name} must be {'>= 0' if allow_zero else '> 0'} in all six directions, got {value!r}")
    return a


def admittance_velocity(error: np.ndarray, v_prev: np.ndarray, M: np.ndarray, B: np.ndarray,
                        dt: float) -> np.ndarray:
    """One step of the discretised eq. (1): v = (M + B dt)⁻¹ (dt e + M v_prev), elementwise."""
    return (dt * error + M * v_prev) / (M + B * dt)


class AdmittanceController:
    """Six-direction position-based impedance controller, eq. (1) of paper 000.

    Args:
        M: virtual inertia per direction (scalar or 6), > 0.
        B: virtual damping per direction, > 0; may be changed between steps (variable
            impedance: fuzzy Q-learning of paper 000 sets it each step via :meth:`set_damping`).
        dt: control period T_c [s].
        K: optional virtual stiffness per direction, >= 0 (0 = pure damper, the paper's form).
        dead_band: optional |e| below which the force error is zeroed (6), as in the authors'
            code; 0 disables.
        max_step: optional clip of the pose increment per direction (6); None = no clip.
    """

    def __init__(self, M, B, dt: float, *, K=0.0, dead_band=0.0, max_step=None):
        if not (isinstance(dt, (int, float)) and dt > 0):
            raise ParameterError(f"dt = {dt!r} must be > 0 s")
        self.dt = float(dt)
        self.M = _six("M", M, allow_zero=False)
        self.B = _six("B", B, allow_zero=False)
        self.K = _six("K", K, allow_zero=True)
        self.dead_band = _six("dead_band", dead_band, allow_zero=True)
        self.max_step = None if max_step is None else _six("max_step", max_step, allow_zero=False)
        self.reset()

    def reset(self) -> None:
        """Zero the commanded velocity and the displacement from the reference."""
        self.v = np.zeros(6)
        self.x = np.zeros(6)

    def set_damping(self, B) -> None:
        self.B = _six("B", B, allow_zero=False)

    def step(self, wrench, target) -> np.ndarray:
        """Pose increment (6; m and rad, base frame) for one control period.

        Args:
            wrench: measured external wrench F (6).
            target: desired wrench F_d (6).
        """
        e = np.asarray(wrench, float) - np.asarray(target, float)
        e = np.where(np.abs(e) < self.dead_band, 0.0, e)
        e = e - self.K * self.x
        self.v = admittance_velocity(e, self.v, self.M, self.B, self.dt)
        dx = self.v * self.dt
        if self.max_step is not None:
            dx = np.clip(dx, -self.max_step, self.max_step)
            self.v = dx / self.dt
        self.x = self.x + dx
        return dx


def force_error_pd(error, error_prev, Kp, Kd) -> np.ndarray:
    """The expert command of paper 001 (Hou et al.), eq. (12): ``u = K_p∘e + K_d∘ė``.

    A proportional-derivative law on the force error ``e = F_d − F`` that returns a pose
    increment per control step (the position-controlled arm executes it in one step). The
    derivative is the difference per control step, ``ė_t = e_t − e_{t−1}`` (the paper has no
    fixed control period: one move per step). Units are the caller's: with ``e`` in [N, N m]
    and ``K_p`` in [mm/N, deg/(N m)] (paper 001's Table I) ``u`` is in [mm, deg]; ``K_d`` has
    the same unit as ``K_p`` (per step). Elementwise over the six axes; batches broadcast.
    """
    e = np.asarray(error, dtype=float)
    e_prev = np.asarray(error_prev, dtype=float)
    kp = np.asarray(Kp, dtype=float)
    kd = np.asarray(Kd, dtype=float)
    for name, a in (("error", e), ("error_prev", e_prev), ("Kp", kp), ("Kd", kd)):
        if a.shape[-1:] != (6,) and a.ndim != 0:
            raise ParameterError(f"{name} must have 6 entries on its last axis, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ParameterError(f"{name} must be finite")
    if np.any(kp < 0) or np.any(kd < 0):
        raise ParameterError("Kp and Kd must be >= 0 in all six directions")
    return kp * e + kd * (e - e_prev)
