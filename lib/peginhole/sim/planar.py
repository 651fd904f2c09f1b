"""Planar 3-DOF arm with series-elastic (passively compliant) joints, a square peg and a
square hole, simulated with pymunk (paper 002, Section IV-A, Table I, Figs. 1-3).

Each joint is series-elastic (paper Fig. 1): an actuator rotor body, pinned at the joint
and driven by the control torque (its reaction acts on the link carrying the stator), is
connected to its link through a torsional spring (``pymunk.DampedRotarySpring``) and a
viscous damper. The state is the paper's ``x = [theta_1..3, phi_1..3]``: ``theta_i`` is the
link's joint angle relative to the previous link and ``phi_i = link angle - rotor angle`` is
the spring displacement, so the spring torque on link ``i`` is ``-k_i phi_i``. The robot
senses force only through ``k_i phi_i`` (no F/T sensor).

Geometry (metres, base frame, y up): the shoulder is at the origin, the hole mouth centre at
:data:`HOLE_MOUTH`; the peg (a 40 mm square) hangs from the tip of link 3 along the link's
axis. Peg poses are given as ``(x, y, theta)`` of the peg's bottom centre relative to the hole
mouth centre, ``theta`` the peg's tilt from vertical, counter-clockwise positive.

Differences from the paper's MATLAB model (stated in notebook 04):

- pymunk integrates with a semi-implicit Euler step and an iterative impulse solver at 1 kHz
  (paper: 4th-order Runge-Kutta at 1 kHz);
- contact is pymunk's impulse contact without friction, restitution
  :data:`CONTACT_ELASTICITY` (paper: a "virtual spring" of unstated stiffness, which
  :mod:`peginhole.sim.planar_penalty` implements on the same arm with RK4);
- pymunk needs positive masses and moments: the rotors weigh :data:`ROTOR_MASS` (taken off
  the point mass at the same joint, so the mass at each link tip is Table I's), and each
  point mass has a radius of gyration :data:`LINK_GYRATION_RADIUS` about its own centre;
- the joint dampers are applied explicitly as torques ``b_i dphi_i/dt`` each step:
  pymunk's own implicit damper uses the bodies' moments about their centres, which are tiny
  for point masses, and would over-damp.

Many arms can share one space (each arm's peg collides only with the static hole, never
with another arm), which amortises the per-step Python cost: the learner rolls out the
nominal and the perturbed policy, for every condition, in lock-step. Per-step work is two
batched pymunk calls (:mod:`pymunk.batch`) and a few numpy operations, no Python objects.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pymunk
import pymunk.batch as pymunk_batch

from peginhole.config import ParameterError

# ---------------------------------------------------------------- Table I of paper 002
LINK_MASS = (0.5, 0.5, 0.1)  # [kg] point masses at the link tips
LINK_LENGTH = (0.3, 0.3, 0.05)  # [m]
ACTUATOR_INERTIA = (0.1, 0.1, 0.01)  # [kg m^2] rotor inertia of each actuator
STIFFNESS = (50.0, 20.0, 5.0)  # [Nm/rad] torsional spring of each joint (1x)
DAMPING = (1.0, 1.0, 0.2)  # [Nm s/rad] damper in parallel with each spring (Table I: "Nm/rad^2")

# ---------------------------------------------------------------- our choices (not in the paper)
ROTOR_MASS = 0.01  # [kg] mass of each rotor body (pymunk needs one); subtracted from the link mass at that joint
LINK_GYRATION_RADIUS = 0.02  # [m] radius of gyration of each point mass about its centre
PEG_WIDTH = 0.040  # [m] square peg, 40 mm (Section IV-C)
PEG_LENGTH = 0.040  # [m] square peg: as long as it is wide
HOLE_WIDTH = 0.050  # [m] 50 mm hole (Section IV-C)
HOLE_DEPTH = 0.030  # [m] the tile grid reaches 30 mm below the mouth (Section IV-B), so the hole is 30 mm deep
HOLE_MOUTH = (0.40, -0.25)  # [m] hole mouth centre in the base frame (paper: not given)
DT = 1e-3  # [s] physics step (paper: 1 kHz)
SUCCESS_TOLERANCE = 0.005  # [m] success: peg bottom within 5 mm of the hole bottom (Section IV-C)
CONTACT_ELASTICITY = 0.5  # [-] restitution of peg-hole contacts (paper: elastic virtual spring, unstated)
SOLVER_ITERATIONS = 10  # [-] pymunk's iterative constraint solver
COLLISION_SLOP = 1e-4  # [m] allowed contact overlap (pymunk's default 0.1 is meant for pixels)
OVERLAP_CORRECTION = 0.2  # [-] fraction of contact overlap pushed apart per step (pymunk's default is ~0.6% at 1 kHz, which lets a pushed peg sink)

_ENV_CATEGORY = 0b01
_PEG_CATEGORY = 0b10


def check_positive(name: str, value, *, allow_zero: bool = False) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    bad = (arr < 0) if allow_zero else (arr <= 0)
    if not np.all(np.isfinite(arr)) or np.any(bad):
        need = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be finite and {need}, got {value!r}")
    return arr

def check_arm_args(n_arms, stiffness_scale, noise_sigma, peg_width, hole_width, dt) -> tuple:
    """The arguments every batch of planar arms takes, checked (one-line errors naming the
    argument) and shaped: ``(n, stiffness_scale (n,), noise_sigma (n,), peg_width, hole_width, dt)``."""
    if isinstance(n_arms, bool) or not isinstance(n_arms, (int, np.integer)) or n_arms < 1:
        raise ParameterError(f"n_arms must be a positive integer, got {n_arms!r}")
    n = int(n_arms)
    return (n, np.broadcast_to(check_positive("stiffness_scale", stiffness_scale), (n,)).copy(),
            np.broadcast_to(check_positive("noise_sigma", noise_sigma, allow_zero=True), (n,)).copy(),
            float(check_positive("peg_width", peg_width)), float(check_positive("hole_width", hole_width)),
            float(check_positive("dt", dt)))


def check_torque(tau, n: int) -> np.ndarray:
    """Actuator torques of ``n`` arms as a finite ``(n, 3)`` array [Nm] (one-line errors)."""
    tau = np.asarray(tau, dtype=float)
    if tau.shape != (n, 3):
        raise ParameterError(f"tau must have shape ({n}, 3), got {tau.shape}")
    if not np.all(np.isfinite(tau)):
        raise ParameterError("tau must be finite")
    return tau


# ---------------------------------------------------------------- kinematics (vectorised)
def peg_pose(theta: np.ndarray, peg_length: float = PEG_LENGTH) -> np.ndarray:
    """Peg bottom-centre pose ``(x, y, tilt)`` relative to the hole mouth, for joint angles
    ``theta`` of shape ``(..., 3)`` (forward kinematics of the rigid links)."""
    theta = np.asarray(theta, dtype=float)
    a = np.cumsum(theta, axis=-1)
    lengths = np.array([LINK_LENGTH[0], LINK_LENGTH[1], LINK_LENGTH[2] + peg_length])
    x = (lengths * np.cos(a)).sum(-1) - HOLE_MOUTH[0]
    y = (lengths * np.sin(a)).sum(-1) - HOLE_MOUTH[1]
    return np.stack([x, y, a[..., 2] + math.pi / 2], axis=-1)


def jacobian(theta: np.ndarray, peg_length: float = PEG_LENGTH) -> np.ndarray:
    """Jacobian ``d(x, y, tilt)/d theta`` of :func:`peg_pose`, shape ``(..., 3, 3)``."""
    theta = np.asarray(theta, dtype=float)
    a = np.cumsum(theta, axis=-1)
    lengths = np.array([LINK_LENGTH[0], LINK_LENGTH[1], LINK_LENGTH[2] + peg_length])
    dx = -lengths * np.sin(a)  # contribution of link i to d x / d a_i
    dy = lengths * np.cos(a)
    # joint j moves every link i >= j: reverse cumulative sums
    jx = np.flip(np.cumsum(np.flip(dx, -1), -1), -1)
    jy = np.flip(np.cumsum(np.flip(dy, -1), -1), -1)
    return np.stack([jx, jy, np.ones_like(jx)], axis=-2)


def inverse_kinematics(pose: np.ndarray, peg_length: float = PEG_LENGTH) -> np.ndarray:
    """Joint angles (elbow up) that put the peg bottom at ``pose = (x, y, tilt)``, shape ``(..., 3)``."""
    pose = np.asarray(pose, dtype=float)
    a3 = pose[..., 2] - math.pi / 2
    l12 = LINK_LENGTH[2] + peg_length
    wx = pose[..., 0] + HOLE_MOUTH[0] - l12 * np.cos(a3)
    wy = pose[..., 1] + HOLE_MOUTH[1] - l12 * np.sin(a3)
    l1, l2 = LINK_LENGTH[0], LINK_LENGTH[1]
    c2 = (wx**2 + wy**2 - l1**2 - l2**2) / (2 * l1 * l2)
    if np.any(np.abs(c2) > 1):
        raise ParameterError(f"pose {pose.tolist()!r} is out of the arm's reach")
    q2 = -np.arccos(c2)  # elbow up: the arm reaches down to the hole like a human arm to a table
    q1 = np.arctan2(wy, wx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    q3 = a3 - q1 - q2
    return np.stack([q1, q2, q3], axis=-1)


def gravity_tip_deflection(stiffness_scale: float = 1.0, g: float = 9.81) -> float:
    """Tip deflection [m] of the arm stretched horizontally under gravity, by small-angle
    statics (Section III-A: the springs were "selected for ... less than 10mm deflection").

    Joint ``i`` carries the gravity torque of every point mass outboard of it; its spring
    deflects by ``tau_i / k_i`` and tilts everything outboard, moving the tip by
    ``phi_i`` times the joint-to-tip distance.
    """
    k = np.asarray(STIFFNESS) * stiffness_scale
    tips = np.cumsum(LINK_LENGTH)  # [m] distance of each tip (point mass) from the shoulder
    joints = np.concatenate([[0.0], tips[:-1]])
    deflection = 0.0
    for i in range(3):
        tau = sum(LINK_MASS[j] * g * (tips[j] - joints[i]) for j in range(i, 3))
        deflection += tau / k[i] * (tips[-1] - joints[i])
    return float(deflection)


class PlanarArmSim:
    """``n_arms`` independent series-elastic arms in one pymunk space, sharing one hole.

    Args:
        n_arms: number of arms stepped in lock-step.
        stiffness_scale: multiplier of all three springs (scalar or one per arm), e.g. 1, 2,
            3, 4, 8, 100 (paper Section V-A).
        noise_sigma: encoder noise sigma_n [rad] on every theta and phi encoder (scalar or one
            per arm), clipped at 2 sigma_n (Section V-B).
        peg_width: [m] width of the square peg (its length stays :data:`PEG_LENGTH`).
        hole_width: [m] width of the hole.
        dt: [s] physics step.
        rng: the Generator that draws the encoder noise (owned by the caller's seed).
    """

    def __init__(self, n_arms: int = 1, *, stiffness_scale: float | Sequence[float] = 1.0,
                 noise_sigma: float | Sequence[float] = 0.0, peg_width: float = PEG_WIDTH,
                 hole_width: float = HOLE_WIDTH, dt: float = DT,
                 rng: np.random.Generator | None = None):
        self.n, self.stiffness_scale, self.noise_sigma, self.peg_width, self.hole_width, self.dt = \
            check_arm_args(n_arms, stiffness_scale, noise_sigma, peg_width, hole_width, dt)
        if self.dt > 0.01:
            raise ParameterError(f"dt = {dt!r} s is too coarse for the springs: use <= 0.01 s")
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.k = self.stiffness_scale[:, None] * np.asarray(STIFFNESS)  # [Nm/rad] (n, 3)
        self.b = np.broadcast_to(np.asarray(DAMPING), (self.n, 3)).copy()  # [Nm s/rad]
        self.tau = np.zeros((self.n, 3))  # [Nm] held actuator torques
        self.time = 0.0
        self._torque = np.zeros(self.n * 6)  # batched TORQUE field, pymunk's body order
        self._tview = self._torque.reshape(self.n, 3, 2)
        self.space: pymunk.Space | None = None

    # ------------------------------------------------------------- construction
    def reset(self, poses: np.ndarray) -> None:
        """Rebuild the space with every arm at rest, springs undeflected, the peg bottom at
        ``poses[a] = (x, y, tilt)`` relative to the hole mouth (shape ``(n_arms, 3)``).

        The space is rebuilt, not moved, so a rollout never depends on solver warm-start
        state left by an earlier one (bit-identical replays)."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        if poses.shape[0] != self.n:
            raise ParameterError(f"poses must have shape ({self.n}, 3), got {poses.shape}")
        if not np.all(np.isfinite(poses)):
            raise ParameterError("poses must be finite")
        theta = inverse_kinematics(poses)
        space = pymunk.Space()
        space.iterations = SOLVER_ITERATIONS
        space.collision_slop = COLLISION_SLOP
        space.collision_bias = (1.0 - OVERLAP_CORRECTION) ** (1.0 / self.dt)
        self._add_hole(space)
        env_filter = pymunk.ShapeFilter(categories=_PEG_CATEGORY, mask=_ENV_CATEGORY)
        self.springs: list[pymunk.DampedRotarySpring] = []
        self._peg_bodies: list[pymunk.Body] = []
        for a in range(self.n):
            parent, origin, angle = space.static_body, np.zeros(2), 0.0
            for i in range(3):
                angle += theta[a, i]
                tip = origin + LINK_LENGTH[i] * np.array([math.cos(angle), math.sin(angle)])
                # the rotor of joint i+1 sits at this link's tip: keep the tip mass at Table I's
                m_link = LINK_MASS[i] - (ROTOR_MASS if i < 2 else 0.0)
                rotor = pymunk.Body(ROTOR_MASS, ACTUATOR_INERTIA[i])
                rotor.position, rotor.angle = tuple(origin), angle
                link = pymunk.Body(m_link, m_link * LINK_GYRATION_RADIUS**2)
                link.position, link.angle = tuple(tip), angle  # centre of mass at the tip
                spring = pymunk.DampedRotarySpring(rotor, link, 0.0, float(self.k[a, i]), 0.0)
                space.add(rotor, link, spring,
                          pymunk.PivotJoint(parent, rotor, tuple(origin)),
                          pymunk.PivotJoint(parent, link, tuple(origin)))
                self.springs.append(spring)
                parent, origin = link, tip
            w = self.peg_width / 2
            peg = pymunk.Poly(parent, [(0, -w), (PEG_LENGTH, -w), (PEG_LENGTH, w), (0, w)])
            peg.friction, peg.elasticity, peg.filter = 0.0, CONTACT_ELASTICITY, env_filter
            space.add(peg)
            self._peg_bodies.append(parent)
        self.space = space
        self._tbuf = pymunk_batch.Buffer()
        self._tbuf.set_float_buf(self._torque)
        self._buf = pymunk_batch.Buffer()
        self.tau[:] = 0.0
        self.time = 0.0

    def _add_hole(self, space: pymunk.Space) -> None:
        hx, hy = HOLE_MOUTH
        w, d, far = self.hole_width / 2, HOLE_DEPTH, 0.3  # [m]
        blocks = [  # left surface block, right surface block, hole floor
            [(hx - far, hy - d - 0.05), (hx - w, hy - d - 0.05), (hx - w, hy), (hx - far, hy)],
            [(hx + w, hy - d - 0.05), (hx + far, hy - d - 0.05), (hx + far, hy), (hx + w, hy)],
            [(hx - w, hy - d - 0.05), (hx + w, hy - d - 0.05), (hx + w, hy - d), (hx - w, hy - d)],
        ]
        env_filter = pymunk.ShapeFilter(categories=_ENV_CATEGORY, mask=_PEG_CATEGORY)
        for verts in blocks:
            s = pymunk.Poly(space.static_body, verts)
            s.friction, s.elasticity, s.filter = 0.0, CONTACT_ELASTICITY, env_filter
            space.add(s)

    # ------------------------------------------------------------- stepping
    def set_torque(self, tau: np.ndarray) -> None:
        """Actuator torques [Nm], shape ``(n_arms, 3)``, held until the next call."""
        self.tau[:] = check_torque(tau, self.n)

    def step(self, n_steps: int = 1) -> None:
        """Advance ``n_steps`` physics steps with the held torques."""
        if self.space is None:
            raise RuntimeError("call reset() before step()")
        space, tview, tau, b = self.space, self._tview, self.tau, self.b
        buf, tbuf, nb = self._buf, self._tbuf, self.n * 6
        av = pymunk_batch.BodyFields.ANGULAR_VELOCITY
        for _ in range(n_steps):
            buf.clear()
            pymunk_batch.get_space_bodies(space, av, buf)
            w = np.frombuffer(buf.float_buf(), count=nb).reshape(self.n, 3, 2)
            damp = b * (w[:, :, 1] - w[:, :, 0])  # b dphi/dt
            tview[:, :, 0] = tau + damp  # rotor: actuator torque, damper reaction
            tview[:, :, 1] = -damp  # link: damper
            tview[:, :2, 1] -= tau[:, 1:]  # stator of joint i+1 is mounted on link i
            pymunk_batch.set_space_bodies(space, pymunk_batch.BodyFields.TORQUE, tbuf)
            space.step(self.dt)
        self.time += n_steps * self.dt

    # ------------------------------------------------------------- state
    def _fields(self, fields) -> np.ndarray:
        layout = pymunk_batch.get_body_layout(fields)
        self._buf.clear()
        pymunk_batch.get_space_bodies(self.space, fields, self._buf)
        stride = layout.float_stride
        return np.frombuffer(self._buf.float_buf(), count=self.n * 6 * stride).reshape(
            self.n, 3, 2, stride).copy()

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """True ``(theta, phi)`` [rad], each ``(n_arms, 3)``: link joint angles and spring
        displacements (paper's state x)."""
        ang = self._fields(pymunk_batch.BodyFields.ANGLE)[..., 0]
        link = ang[:, :, 1]
        theta = np.diff(link, axis=1, prepend=0.0)
        phi = link - ang[:, :, 0]
        return theta, phi

    def joint_rates(self) -> tuple[np.ndarray, np.ndarray]:
        """True ``(dtheta/dt, dphi/dt)`` [rad/s], each ``(n_arms, 3)``."""
        w = self._fields(pymunk_batch.BodyFields.ANGULAR_VELOCITY)[..., 0]
        return np.diff(w[:, :, 1], axis=1, prepend=0.0), w[:, :, 1] - w[:, :, 0]

    def measure(self) -> tuple[np.ndarray, np.ndarray]:
        """Encoder readings ``(theta, phi)``: true values plus ``xi ~ N(0, sigma_n^2)`` clipped
        at ``2 sigma_n`` on every encoder (Section V-B). Draws from ``self.rng`` every call,
        whatever sigma_n, so the random stream does not depend on the noise level."""
        theta, phi = self.joint_state()
        xi = np.clip(self.rng.standard_normal((self.n, 6)), -2.0, 2.0) * self.noise_sigma[:, None]
        return theta + xi[:, :3], phi + xi[:, 3:]

    def peg_pose(self) -> np.ndarray:
        """True peg bottom pose ``(x, y, tilt)`` relative to the hole mouth, ``(n_arms, 3)``."""
        return peg_pose(self.joint_state()[0])

    def spring_torque(self, phi: np.ndarray | None = None) -> np.ndarray:
        """Spring torques ``k_i phi_i`` [Nm] the robot feels, ``(n_arms, 3)``."""
        if phi is None:
            phi = self.joint_state()[1]
        return self.k * phi

    def contact_force(self) -> np.ndarray:
        """Normal contact force [N] per arm in the last step: the contact impulses on the peg
        divided by the step (an impulse contact has no force between impacts)."""
        out = np.zeros(self.n)
        for a, body in enumerate(self._peg_bodies):
            total = [0.0]

            def add(arb, total=total):
                total[0] += abs(arb.total_impulse)

            body.each_arbiter(add)
            out[a] = total[0] / self.dt
        return out

    def success(self) -> np.ndarray:
        """Per arm: the peg bottom is inside the hole within :data:`SUCCESS_TOLERANCE` of its floor."""
        pose = self.peg_pose()
        inside = np.abs(pose[:, 0]) < self.hole_width / 2
        return inside & (pose[:, 1] <= -HOLE_DEPTH + SUCCESS_TOLERANCE)

    def energy(self) -> np.ndarray:
        """Mechanical energy [J] per arm: kinetic energy of every body plus spring energy."""
        f = self._fields(pymunk_batch.BodyFields.VELOCITY | pymunk_batch.BodyFields.ANGULAR_VELOCITY)
        v2 = f[..., 0] ** 2 + f[..., 1] ** 2
        w2 = f[..., 2] ** 2
        m = np.empty((3, 2))
        inertia = np.empty((3, 2))
        for i in range(3):
            m_link = LINK_MASS[i] - (ROTOR_MASS if i < 2 else 0.0)
            m[i] = (ROTOR_MASS, m_link)
            inertia[i] = (ACTUATOR_INERTIA[i], m_link * LINK_GYRATION_RADIUS**2)
        kinetic = 0.5 * (m * v2 + inertia * w2).sum(axis=(1, 2))
        phi = self.joint_state()[1]
        return kinetic + 0.5 * (self.k * phi**2).sum(axis=1)


SPACE_CHUNK = 48  # [arms] per pymunk space: the broad phase pairs every peg with every other near the hole, so cost grows ~n^2 per space


class ArmChunks:
    """Many :class:`PlanarArmSim` spaces of at most :data:`SPACE_CHUNK` arms behind the
    interface of one (arms keep their order; encoder noise is drawn chunk by chunk from the
    shared generator)."""

    def __init__(self, n_arms: int, *, stiffness_scale=1.0, noise_sigma=0.0, rng=None, **kwargs):
        if isinstance(n_arms, bool) or not isinstance(n_arms, (int, np.integer)) or n_arms < 1:
            raise ParameterError(f"n_arms must be a positive integer, got {n_arms!r}")
        self.n = int(n_arms)
        scale = np.broadcast_to(check_positive("stiffness_scale", stiffness_scale), (self.n,))
        noise = np.broadcast_to(check_positive("noise_sigma", noise_sigma, allow_zero=True), (self.n,))
        rng = rng if rng is not None else np.random.default_rng(0)
        bounds = list(range(0, self.n, SPACE_CHUNK)) + [self.n]
        self._slices = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:])]
        self.sims = [PlanarArmSim(s.stop - s.start, stiffness_scale=scale[s], noise_sigma=noise[s],
                                  rng=rng, **kwargs) for s in self._slices]
        first = self.sims[0]
        self.dt, self.peg_width, self.hole_width = first.dt, first.peg_width, first.hole_width
        self.k = np.concatenate([s.k for s in self.sims])
        self.noise_sigma = np.concatenate([s.noise_sigma for s in self.sims])

    @property
    def rng(self):
        return self.sims[0].rng

    @rng.setter
    def rng(self, value):
        for s in self.sims:
            s.rng = value

    @property
    def time(self) -> float:
        return self.sims[0].time

    def reset(self, poses: np.ndarray) -> None:
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        if poses.shape[0] != self.n:
            raise ParameterError(f"poses must have shape ({self.n}, 3), got {poses.shape}")
        for s, sl in zip(self.sims, self._slices):
            s.reset(poses[sl])

    def set_torque(self, tau: np.ndarray) -> None:
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (self.n, 3):
            raise ParameterError(f"tau must have shape ({self.n}, 3), got {tau.shape}")
        for s, sl in zip(self.sims, self._slices):
            s.set_torque(tau[sl])

    def step(self, n_steps: int = 1) -> None:
        for s in self.sims:
            s.step(n_steps)

    def _cat(self, name: str):
        parts = [getattr(s, name)() for s in self.sims]
        if isinstance(parts[0], tuple):
            return tuple(np.concatenate(p) for p in zip(*parts))
        return np.concatenate(parts)

    def joint_state(self):
        return self._cat("joint_state")

    def joint_rates(self):
        return self._cat("joint_rates")

    def measure(self):
        return self._cat("measure")

    def peg_pose(self) -> np.ndarray:
        return self._cat("peg_pose")

    def success(self) -> np.ndarray:
        return self._cat("success")

    def energy(self) -> np.ndarray:
        return self._cat("energy")

    def spring_torque(self, phi: np.ndarray | None = None) -> np.ndarray:
        if phi is None:
            phi = self.joint_state()[1]
        return self.k * phi


def impulse_arms(n_arms: int, **kwargs):
    """``n_arms`` pymunk arms: one space when they fit in :data:`SPACE_CHUNK`, else chunks."""
    return PlanarArmSim(n_arms, **kwargs) if n_arms <= SPACE_CHUNK else ArmChunks(n_arms, **kwargs)
