"""The planar peg-in-hole task of paper 002 (Section IV-B) on the series-elastic arm of
:mod:`peginhole.sim.planar`: its control period grid, the cost ``g(x, u)``, the start
distribution, and the settings the paper leaves open.

The Gymnasium env (:class:`peginhole.envs.planar.PlanarCompliantEnv`) and the batched learner
(:mod:`peginhole.control.insertion_pg`) both take the task from here. :class:`Settings` also
carries the bound on the policy's output ``w`` and where ``w`` acts; the learner's own settings
(perturbation, step, rollouts per trial) are :class:`peginhole.control.insertion_pg.Learner`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError
from peginhole.sim import planar

BASE_PERIOD = 0.01  # [s] finest control period (paper: 0.01 s); others are multiples of it
CONTACT_MODELS = ("penalty", "impulse")
"""``penalty``: the paper's virtual spring with RK4 (:mod:`peginhole.sim.planar_penalty`);
``impulse``: pymunk's impulse contact, restitution 0.5 (:mod:`peginhole.sim.planar`)"""


@dataclass(frozen=True)
class Settings:
    """Task settings the paper leaves open (all stated in notebook 04)."""

    duration: float = 2.0
    """trial length [s] (paper: 2 s)"""
    start: tuple[float, float, float] = (0.0, 0.06, 0.0)
    """estimated start (x [m], y [m], theta [rad]) of the peg bottom relative to the hole mouth"""
    start_deviation: tuple[float, float, float] = (0.04, 0.01, math.radians(5))
    """half-widths of the uniform random deviation from the estimated start"""
    w_max: tuple[float, float, float] = (5.0, 5.0, 0.1)
    """bound on |w_x| [N], |w_y| [N], |w_theta| [Nm]: w is clipped after each update (actuator limit)"""
    c1: float = 100.0
    """C1, weight of the squared position error [1/m^2]"""
    c2: float = 0.1
    """C2, weight of the spring-torque term [1/Nm]"""
    tilt_scale: float = 0.0
    """[m/rad] weight of the peg tilt in the pose error |x - x_D| (0: position only, the paper's
    "position error"; 0.001 * 180 / pi would weigh 1 mm like 1 degree)"""
    gamma: float = 3.0
    """Gamma, threshold of |k1 phi1| + |k2 phi2| + |k3 phi3| above which force is penalised [Nm]"""
    force_offset: float = 0.0
    """[m] where along the peg w acts, from the link-3 tip (0: the manipulator's end effector,
    which holds the peg; PEG_LENGTH: the peg bottom)"""
    contact: str = "impulse"
    """contact model between peg and hole: one of :data:`CONTACT_MODELS`"""
    contact_stiffness: float = 1.0e5
    """[N/m] the virtual spring of the penalty contact (paper: unstated)"""
    physics_dt: float = planar.DT
    """[s] the simulator's step (paper: 1 kHz, RK4 for the penalty contact)"""
    peg_width: float = planar.PEG_WIDTH
    """[m]"""
    hole_width: float = planar.HOLE_WIDTH
    """[m]"""

    def __post_init__(self):
        if self.contact not in CONTACT_MODELS:
            raise ParameterError(f"contact = {self.contact!r}: choose one of {CONTACT_MODELS}")

    @property
    def target(self) -> np.ndarray:
        """x_D: the hole-bottom centre relative to the mouth [m]."""
        return np.array([0.0, -planar.HOLE_DEPTH])


def stage_cost(pose: np.ndarray, spring_torque: np.ndarray, settings: Settings) -> np.ndarray:
    """Paper 002's cost g(x, u) (Section IV-B) per arm:
    ``C1 |x - x_D|^2``, plus ``C2 sum_i |k_i phi_i|`` when that sum reaches ``Gamma``.

    ``x`` is the sensed peg pose ``(x, y, theta)`` (n, 3) and ``x_D`` the hole bottom; the
    tilt enters as ``tilt_scale * theta`` (default 0: position only). ``spring_torque``
    (n, 3) is the sensed ``k phi``.
    """
    err = np.concatenate([pose[:, :2] - settings.target, settings.tilt_scale * pose[:, 2:3]], axis=1)
    force = np.abs(spring_torque).sum(axis=1)
    return settings.c1 * (err**2).sum(axis=1) + np.where(force >= settings.gamma,
                                                         settings.c2 * force, 0.0)


def sample_starts(rng: np.random.Generator, n: int, settings: Settings) -> np.ndarray:
    """``n`` start poses, uniformly deviated from the estimated start (Algorithm 1, line 2)."""
    dev = np.asarray(settings.start_deviation)
    return np.asarray(settings.start) + rng.uniform(-1.0, 1.0, size=(n, 3)) * dev
