"""A position-controlled Franka Panda inserting one or two pegs, with a wrist F/T sensor.

The robot is driven as an industrial arm is: a Cartesian pose target for the tool centre
point (TCP) → inverse kinematics (damped least squares on the URDF chain, in numpy) → a
stiff joint position servo (pybullet ``POSITION_CONTROL`` motors at the URDF's effort
limits). The F/T sensor is pybullet's joint force/torque sensor on a fixed joint between the
flange (``panda_link8``) and the tool; its reading is expressed in the robot base frame at
the sensor origin, the tool's weight is compensated from its known mass and centre of mass
(as the authors of paper 000 do), and a seeded noise/bias/low-pass model
(:mod:`peginhole.sim.ft_sensor`) sits on top.

Only the peg(s) and the plate carry collision shapes: the arm's links cannot reach the
plate in this task, and dropping their meshes keeps the broadphase empty.

All public methods take and return SI units; :mod:`peginhole.sim.units` converts at the
boundary to the engine (one engine length unit = 0.1 m).
"""

from __future__ import annotations

import functools
import math
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from peginhole.config import ParameterError
from peginhole.sim import geometry as geo
from peginhole.sim import units
from peginhole.sim.bullet import connect_direct, pb, pybullet_data
from peginhole.sim.ft_sensor import FTSensorModel, FTSensorSpec
from peginhole.sim.rotations import cross, matrix_to_rotvec, rotvec_to_matrix, rpy_matrix

PANDA_URDF = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
HOLE_XY = (0.55, 0.0)  # [m] centre of the (mid-)hole in the robot base frame
PLATE_TOP_Z = 0.10  # [m] height of the plate's top surface above the robot base
SENSOR_THICKNESS = 0.030  # [m] flange to the sensor's tool side (Mini45 15.7 mm + adapters)
HOLDER_THICKNESS = 0.010  # [m] tool plate between sensor and peg(s)
SENSOR_TOOL_MASS = 0.05  # [kg] tool-side half of the sensor
FRICTION_AL_AL = 0.5  # [-] Coulomb friction, aluminium on aluminium (see docs/sim3d.md)
TOP_STIFFNESS = 2e4  # [N/m] per contact point, the plate's compliant top layer (docs/sim3d.md)
TOP_DAMPING = 150.0  # [N s/m] per contact point: about critical for the tool (6 kg along z) on ~23 points
PHYSICS_DT = 1e-3  # [s] default physics step (evidence for the choice in docs/sim3d.md)
HOME_Q = (0.0, 0.15, 0.0, -2.25, 0.0, 2.4, 0.0)  # [rad] posture near the hole
N_ARM = 7


@dataclass(frozen=True)
class SimSpec:
    """Numerical and servo settings of the simulator (SI)."""

    physics_dt: float = PHYSICS_DT  # [s] physics step (docs/sim3d.md: physics step)
    solver_iterations: int = 500  # cap; the solver stops early at its residual threshold (about
    # 100 iterations per step deep in a tight hole). A wedged oversized peg needs the cap: at
    # 300 a compliant 40 N push forced one 0.15 mm into the wall, at 500 it held (docs/sim3d.md)
    friction: float = FRICTION_AL_AL  # [-]
    servo_bandwidth: float = 150.0  # [rad/s] joint servo natural frequency (about 24 Hz)
    servo_damping: float = 1.0  # [-] joint servo damping ratio
    tool_mass_extra: float = 0.0  # [kg] added at the holder, e.g. to mimic paper 000's 11.14 N tool
    max_following_error: float = 0.002  # [m] commanded TCP kept this close to the measured one
    max_following_rotation: float = 0.02  # [rad] same for orientation
    top_stiffness: float | None = TOP_STIFFNESS  # [N/m] per contact point of the plate's top layer
    # (its face and the chamfers' top edges); None: rigid like the walls (docs/sim3d.md)
    top_damping: float = TOP_DAMPING  # [N s/m] per contact point of the top layer

    def __post_init__(self) -> None:
        if not 1e-4 <= self.physics_dt <= 5e-3:
            raise ParameterError(f"physics_dt = {self.physics_dt!r} is out of range: allowed [1e-4, 5e-3] s")
        if not 5 <= self.solver_iterations <= 2000:
            raise ParameterError(f"solver_iterations = {self.solver_iterations!r} is out of range: allowed [5, 2000]")
        if not 0.0 <= self.friction <= 2.0:
            raise ParameterError(f"friction = {self.friction!r} is out of range: allowed [0, 2]")
        if not 10.0 <= self.servo_bandwidth * 1.0 <= 0.5 / self.physics_dt:
            raise ParameterError(f"servo_bandwidth = {self.servo_bandwidth!r} is out of range: allowed "
                                 f"[10, {0.5 / self.physics_dt:g}] rad/s (explicit stability at this step)")
        if not 0.3 <= self.servo_damping <= 3.0:
            raise ParameterError(f"servo_damping = {self.servo_damping!r} is out of range: allowed [0.3, 3]")
        if self.top_stiffness is not None and not 1e2 <= self.top_stiffness <= 1e8:
            raise ParameterError(f"top_stiffness = {self.top_stiffness!r} is out of range: allowed [1e2, 1e8] N/m "
                                 "or None (rigid)")
        if not 0.0 <= self.top_damping <= 1e5:
            raise ParameterError(f"top_damping = {self.top_damping!r} is out of range: allowed [0, 1e5] N s/m")
        if not 0.0 <= self.tool_mass_extra <= 5.0:
            raise ParameterError(f"tool_mass_extra = {self.tool_mass_extra!r} is out of range: allowed [0, 5] kg")


# ---------------------------------------------------------------------------- kinematics

class PandaKinematics:
    """Forward kinematics, Jacobian and IK of the Panda + tool chain, from the URDF (SI)."""

    def __init__(self, tcp_offset: float):
        root = ET.parse(PANDA_URDF).getroot()
        joints = {j.get("name"): j for j in root.findall("joint")}
        self.origins = []
        lo, hi = [], []
        for i in range(1, 8):
            j = joints[f"panda_joint{i}"]
            o = j.find("origin")
            xyz = [float(v) for v in o.get("xyz").split()]
            rpy = [float(v) for v in o.get("rpy").split()]
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = rpy_matrix(*rpy), xyz
            self.origins.append(T)
            lim = j.find("limit")
            lo.append(float(lim.get("lower")))
            hi.append(float(lim.get("upper")))
        self.lower, self.upper = np.array(lo), np.array(hi)
        self.flange = np.eye(4)
        self.flange[2, 3] = 0.107  # panda_joint8 (fixed)
        self.tcp = np.eye(4)
        self.tcp[2, 3] = tcp_offset

    def forward(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """TCP position, rotation, and the joint axes/origins (world) for the Jacobian."""
        T = np.eye(4)
        axes, pts = np.empty((N_ARM, 3)), np.empty((N_ARM, 3))
        for i in range(N_ARM):
            T = T @ self.origins[i]
            axes[i], pts[i] = T[:3, 2], T[:3, 3]
            c, s = math.cos(q[i]), math.sin(q[i])
            Rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
            T = T @ Rz
        T = T @ self.flange @ self.tcp
        return T[:3, 3].copy(), T[:3, :3].copy(), axes, pts

    def jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p, R, axes, pts = self.forward(q)
        J = np.empty((6, N_ARM))
        r = p - pts  # axis x lever for all joints at once (np.cross costs ~5x more here)
        J[0] = axes[:, 1] * r[:, 2] - axes[:, 2] * r[:, 1]
        J[1] = axes[:, 2] * r[:, 0] - axes[:, 0] * r[:, 2]
        J[2] = axes[:, 0] * r[:, 1] - axes[:, 1] * r[:, 0]
        J[3:] = axes.T
        return p, R, J

    def inverse(self, pos: np.ndarray, rot: np.ndarray, q0: np.ndarray, *, q_rest: np.ndarray,
                tol: float = 1e-10, iters: int = 30) -> tuple[np.ndarray, float]:
        """Damped least-squares IK from ``q0`` with a null-space pull toward ``q_rest``.

        Returns ``(q, residual)`` with the residual ‖[Δp (m), Δθ (rad)]‖.
        """
        q = np.array(q0, float)
        lam2 = 1e-6
        err = np.inf
        for _ in range(iters):
            p, R, J = self.jacobian(q)
            e = np.concatenate([pos - p, matrix_to_rotvec(rot @ R.T)])
            err = float(np.linalg.norm(e))
            if err < tol:
                break
            JJt = J @ J.T + lam2 * np.eye(6)
            Jpinv = J.T @ np.linalg.inv(JJt)
            dq = Jpinv @ e
            if err > 1e-6:  # posture pull only while far; the damped projector is inexact
                dq += (np.eye(N_ARM) - Jpinv @ J) @ (0.1 * (q_rest - q))
            q = np.clip(q + dq, self.lower, self.upper)
        return q, err


# ---------------------------------------------------------------------------- URDF assembly

def _lump(parts) -> tuple[float, float, np.ndarray]:
    """Mass, COM height and principal inertia of coaxial parts (mass, z, Ixx, Iyy, Izz)."""
    M = sum(p[0] for p in parts)
    zc = sum(p[0] * p[1] for p in parts) / M
    I = np.zeros(3)
    for m, z, ixx, iyy, izz in parts:
        I += [ixx + m * (z - zc) ** 2, iyy + m * (z - zc) ** 2, izz]
    return M, zc, I


def _tool_parts(g: geo.PegHoleGeometry, extra: float) -> tuple[list, tuple]:
    """Parts of the tool body (sensor's tool side, holder, extra mass) and one peg."""
    rho = geo.ALUMINIUM_DENSITY
    z0 = SENSOR_THICKNESS
    body = [(SENSOR_TOOL_MASS, 0.5 * z0, 1e-5, 1e-5, 1e-5)]
    if g.pegs == 1:
        hr = 0.5 * g.peg_diameter + 0.01
        m = rho * math.pi * hr ** 2 * HOLDER_THICKNESS
        body.append((m, z0 + 0.5 * HOLDER_THICKNESS, m * hr ** 2 / 4, m * hr ** 2 / 4, m * hr ** 2 / 2))
    else:
        lx, ly = geo.DUAL_PEG_SPACING + g.peg_diameter + 0.02, g.peg_diameter + 0.02
        m = rho * lx * ly * HOLDER_THICKNESS
        body.append((m, z0 + 0.5 * HOLDER_THICKNESS, m * ly ** 2 / 12, m * lx ** 2 / 12, m * (lx ** 2 + ly ** 2) / 12))
    if extra > 0:
        body.append((extra, z0 + 0.5 * HOLDER_THICKNESS, 1e-4, 1e-4, 1e-4))
    r, L = g.peg_radius, g.peg_length
    m = rho * math.pi * r ** 2 * L
    ixx = m * (3 * r ** 2 + L ** 2) / 12
    peg = (m, ixx, ixx, m * r ** 2 / 2)
    return body, peg


def robot_urdf(g: geo.PegHoleGeometry, peg_obj: Path, extra_mass: float) -> tuple[str, dict]:
    """URDF text of Panda links 0-8 (visuals only) + sensor joint + tool + TCP frame + peg links.

    Each peg is its own link, fixed to the tool: a link with one convex shape collides with
    the plate far faster than a link holding two (Bullet's compound-compound path).
    Returns ``(urdf, mass_properties)`` (SI, heights along the flange z axis).
    """
    root = ET.parse(PANDA_URDF).getroot()
    mesh_dir = PANDA_URDF.parent
    keep_links = {f"panda_link{i}" for i in range(9)}
    keep_joints = {f"panda_joint{i}" for i in range(1, 9)}
    for el in list(root):
        if el.tag == "link" and el.get("name") not in keep_links:
            root.remove(el)
        elif el.tag == "joint" and el.get("name") not in keep_joints:
            root.remove(el)
    for link in root.findall("link"):
        for col in link.findall("collision"):
            link.remove(col)
        for mesh in link.iter("mesh"):
            mesh.set("filename", str(mesh_dir / mesh.get("filename").replace("package://", "")))
    body, (m_peg, pix, piy, piz) = _tool_parts(g, extra_mass)
    z_peg = SENSOR_THICKNESS + HOLDER_THICKNESS
    tcp_offset = z_peg + g.peg_length
    L = g.peg_length
    # The tool link keeps the sensor's tool side; holder and extra mass are shared out to the
    # peg links. A light peg link at the end of the chain let Bullet's solver sink an
    # interference-fitted peg under 200 N; with the holder's mass on it, it held (docs/sim3d.md).
    Mb, zb, Ib = _lump(body[:1])
    share = _lump(body[1:])
    m_share = share[0] / g.pegs
    mp = m_peg + m_share
    zc_local = (m_peg * 0.5 * L + m_share * (share[1] - z_peg)) / mp  # in the peg link frame
    pix = pix + m_peg * (0.5 * L - zc_local) ** 2 + m_share * (share[1] - z_peg - zc_local) ** 2 + share[2][0] / g.pegs
    piy = piy + m_peg * (0.5 * L - zc_local) ** 2 + m_share * (share[1] - z_peg - zc_local) ** 2 + share[2][1] / g.pegs
    piz = piz + share[2][2] / g.pegs
    pegs = ""
    for i, (ox, oy) in enumerate(g.peg_offsets):
        geom = f'<geometry><mesh filename="{peg_obj}"/></geometry>'
        if g.peg_collision == "cylinder":
            col = (f'<collision><origin xyz="0 0 {0.5 * L:.9g}" rpy="0 0 0"/><geometry>'
                   f'<cylinder radius="{g.peg_radius:.9g}" length="{L:.9g}"/></geometry></collision>')
        else:
            col = f'<collision><origin xyz="0 0 0" rpy="0 0 0"/>{geom}</collision>'
        pegs += f"""
  <joint name="peg{i}_joint" type="fixed">
    <parent link="tool"/><child link="peg{i}"/><origin xyz="{ox:.9g} {-oy:.9g} {z_peg:.9g}" rpy="0 0 0"/>
  </joint>
  <link name="peg{i}">
    <inertial><origin xyz="0 0 {zc_local:.9g}" rpy="0 0 0"/><mass value="{mp:.9g}"/>
      <inertia ixx="{pix:.9g}" iyy="{piy:.9g}" izz="{piz:.9g}" ixy="0" ixz="0" iyz="0"/></inertial>
    {col}<visual><origin xyz="0 0 0" rpy="0 0 0"/>{geom}<material name="peg"/></visual>
  </link>"""
    if g.pegs == 1:
        holder = f'<cylinder radius="{0.5 * g.peg_diameter + 0.01:.9g}" length="{HOLDER_THICKNESS}"/>'
    else:
        holder = (f'<box size="{geo.DUAL_PEG_SPACING + g.peg_diameter + 0.02:.9g} '
                  f'{g.peg_diameter + 0.02:.9g} {HOLDER_THICKNESS}"/>')
    tool = f"""
  <material name="sensor"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="peg"><color rgba="0.85 0.55 0.2 1"/></material>
  <joint name="ft_sensor_joint" type="fixed">
    <parent link="panda_link8"/><child link="tool"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial><origin xyz="0 0 {zb:.9g}" rpy="0 0 0"/><mass value="{Mb:.9g}"/>
      <inertia ixx="{Ib[0]:.9g}" iyy="{Ib[1]:.9g}" izz="{Ib[2]:.9g}" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 {0.5 * SENSOR_THICKNESS}" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0225" length="{SENSOR_THICKNESS}"/></geometry><material name="sensor"/></visual>
    <visual><origin xyz="0 0 {SENSOR_THICKNESS + 0.5 * HOLDER_THICKNESS}" rpy="0 0 0"/>
      <geometry>{holder}</geometry><material name="sensor"/></visual>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="tool"/><child link="tcp"/><origin xyz="0 0 {tcp_offset:.9g}" rpy="0 0 0"/>
  </joint>
  <link name="tcp"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  {pegs}
"""
    text = ET.tostring(root, encoding="unicode")
    text = text.replace("</robot>", tool + "</robot>")
    m_total = Mb + g.pegs * mp
    z_total = (Mb * zb + g.pegs * mp * (z_peg + zc_local)) / m_total  # peg offsets are symmetric in x
    return text, {"tool_body_mass": Mb, "tool_body_com_z": zb, "mass": m_total, "com_z": z_total,
                  "tcp_offset": tcp_offset}


# ---------------------------------------------------------------------------- the simulator

class InsertionSim:
    """Panda + F/T sensor + tool with one or two pegs + plate with hole(s), in pybullet DIRECT.

    Args:
        geometry: peg/hole dimensions.
        rng: the owner's generator (sensor noise); the sim draws from nothing else.
        ft_noise: sensor noise/bias/drift on (``True``) or an ideal sensor (``False``).
        sensor: figures of the sensor model.
        spec: numerical settings.
    """

    SENSOR_JOINT = 8
    TOOL_LINK = 8
    TCP_LINK = 9

    def __init__(self, geometry: geo.PegHoleGeometry, rng: np.random.Generator, *, ft_noise: bool = True,
                 sensor: FTSensorSpec = FTSensorSpec(), spec: SimSpec = SimSpec()):
        self.g, self.spec = geometry, spec
        self._tmp = tempfile.TemporaryDirectory(prefix="peginhole_sim_")
        tmp = Path(self._tmp.name)
        peg_obj = tmp / "peg.obj"
        geo.write_peg_obj(geometry, peg_obj)
        urdf, mp = robot_urdf(geometry, peg_obj, spec.tool_mass_extra)
        self.tool_mass, self.tool_com_z = mp["mass"], mp["com_z"]  # everything below the sensor
        self.tool_body_com_z, self.tcp_offset = mp["tool_body_com_z"], mp["tcp_offset"]
        self._weight = np.array([0.0, 0.0, -self.tool_mass * units.GRAVITY])  # [N] of the tool, base frame
        (tmp / "robot.urdf").write_text(urdf)
        plate, self.plate_half_x, self.plate_half_y = geo.plate_urdf(geometry, tmp)
        (tmp / "plate.urdf").write_text(plate)

        self.bc = connect_direct()
        bc = self.bc
        # the calls of the per-step hot path, bound once (BulletClient builds a partial per call)
        cid = bc._client
        self._step, self._joint_states, self._joint_state, self._link_state, self._quat_matrix, \
            self._contact_points, self._motor_array = (
                functools.partial(f, physicsClientId=cid) for f in (
                    pb.stepSimulation, pb.getJointStates, pb.getJointState, pb.getLinkState,
                    pb.getMatrixFromQuaternion, pb.getContactPoints, pb.setJointMotorControlArray))
        bc.setPhysicsEngineParameter(fixedTimeStep=spec.physics_dt, numSolverIterations=spec.solver_iterations,
                                     numSubSteps=0, deterministicOverlappingPairs=1)
        bc.setGravity(0, 0, -units.engine_gravity())
        s = units.LENGTH_SCALE
        self.robot = bc.loadURDF(str(tmp / "robot.urdf"), [0, 0, 0], useFixedBase=True, globalScaling=s,
                                 flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER)
        self.hole_xy = np.array(HOLE_XY, float)
        self.plate = bc.loadURDF(str(tmp / "plate.urdf"),
                                 list(units.to_engine_length([HOLE_XY[0], HOLE_XY[1], PLATE_TOP_Z])),
                                 useFixedBase=True, globalScaling=s)
        names = {bc.getJointInfo(self.robot, j)[12].decode(): j for j in range(bc.getNumJoints(self.robot))}
        assert names["tool"] == self.TOOL_LINK and names["tcp"] == self.TCP_LINK, "unexpected robot chain"
        self.peg_links = [names[f"peg{i}"] for i in range(geometry.pegs)]
        # Bullet multiplies the two bodies' coefficients: the plate carries mu, the peg 1.
        for link in (-1, geo.TOP_LINK):
            bc.changeDynamics(self.plate, link, lateralFriction=spec.friction, restitution=0.0)
        if spec.top_stiffness is not None:
            # pybullet's soft contact on the top layer only: an implicit spring-damper per contact
            # point (combined in series with the peg's, which stays rigid); walls stay rigid
            bc.changeDynamics(self.plate, geo.TOP_LINK,
                              contactStiffness=float(units.to_engine_stiffness(spec.top_stiffness)),
                              contactDamping=float(units.to_engine_damping(spec.top_damping)))
            # only touching points of the top enter the solver: its speculative points (a peg in
            # the bore lies within Bullet's 2 mm breaking distance of all 48 top pieces) made a
            # tight-fit insertion 1.5x slower; the soft contact acts on penetration only, and
            # the rigid body beneath keeps its speculative points (docs/sim3d.md)
            bc.changeDynamics(self.plate, geo.TOP_LINK, contactProcessingThreshold=0.0)
        # no velocity drag on the tool: it would read as a force on the sensor
        for link in range(-1, bc.getNumJoints(self.robot)):
            bc.changeDynamics(self.robot, link, linearDamping=0.0, angularDamping=0.0)
        for link in self.peg_links:
            bc.changeDynamics(self.robot, link, lateralFriction=1.0, restitution=0.0)
        bc.enableJointForceTorqueSensor(self.robot, self.SENSOR_JOINT, True)
        self.kin = PandaKinematics(self.tcp_offset)
        self.max_force = units.to_engine_torque(
            [87.0] * 4 + [12.0] * 3)  # [Nm] URDF effort limits → engine
        self.q_rest = np.array(HOME_Q)
        self.sensor = FTSensorModel(sensor, spec.physics_dt, enabled=ft_noise, rng=rng)
        self._joints = list(range(N_ARM))
        self._set_q(self.q_rest)
        self._state0 = bc.saveState()
        self.q_cmd = self.q_rest.copy()
        self.max_penetration = 0.0  # [m] deepest into the rigid parts this episode
        self.max_top_penetration = 0.0  # [m] deepest into the compliant top layer this episode
        self.wrench = np.zeros(6)
        self.true_wrench = np.zeros(6)

    # ------------------------------------------------------------------ state
    def _set_q(self, q: np.ndarray) -> None:
        for j in self._joints:
            self.bc.resetJointState(self.robot, j, float(q[j]), 0.0)

    def joint_positions(self) -> np.ndarray:
        return np.array([s[0] for s in self._joint_states(self.robot, self._joints)])

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured TCP position [m] and rotation matrix in the base frame."""
        ls = self._link_state(self.robot, self.TCP_LINK, computeForwardKinematics=True)
        pos = units.from_engine_length(ls[4])
        R = np.array(self._quat_matrix(ls[5])).reshape(3, 3)
        return pos, R

    def peg_tips(self, pos: np.ndarray | None = None, R: np.ndarray | None = None) -> np.ndarray:
        """(pegs, 3) positions [m] of the peg tip centres in the base frame."""
        if pos is None:
            pos, R = self.tcp_pose()
        offs = np.column_stack([self.g.peg_offsets[:, 0], -self.g.peg_offsets[:, 1], np.zeros(self.g.pegs)])
        return pos + offs @ R.T

    def sensor_origin(self) -> np.ndarray:
        """Position [m] of the F/T sensor origin (the flange) in the base frame."""
        # index 4 is the URDF link frame (the sensor joint's frame), not the link's COM
        ls = self._link_state(self.robot, self.TOOL_LINK, computeForwardKinematics=True)
        return units.from_engine_length(ls[4])

    def hole_centres(self) -> np.ndarray:
        """(pegs, 3) hole centres on the plate top [m], base frame."""
        offs = self.g.peg_offsets
        return np.column_stack([self.hole_xy[0] + offs[:, 0], self.hole_xy[1] + offs[:, 1],
                                np.full(len(offs), PLATE_TOP_Z)])

    def depth(self) -> float:
        """Insertion depth [m] of the shallowest peg tip below the plate top."""
        return float(PLATE_TOP_Z - np.max(self.peg_tips()[:, 2]))

    # ------------------------------------------------------------------ sensing
    def _true_external_wrench(self) -> np.ndarray:
        """External wrench on the tool at the sensor origin, base frame [N, Nm], weight removed."""
        reaction = self._joint_state(self.robot, self.SENSOR_JOINT)[2]
        R = np.array(self._quat_matrix(
            self._link_state(self.robot, self.TOOL_LINK, computeForwardKinematics=False)[5])).reshape(3, 3)
        s = units.LENGTH_SCALE
        # pybullet reports, in the tool link's inertial (COM) frame, the wrench the flange exerts
        # on the tool link about that link's COM c_t (checked: a hanging tool reads its weight
        # upward and no moment at any tilt). With the pegs' links below it, total weight W at
        # the total COM c: f_ext = -f_fl - W and, about the sensor origin,
        # m_ext = -m_fl - c_t x f_fl - c x W.
        f_flange = R @ np.array(reaction[:3]) / s
        m_com = R @ np.array(reaction[3:]) / (s * s)
        z = R[:, 2]
        W = self._weight
        f_ext = -f_flange - W
        m_ext = -m_com - cross(z * self.tool_body_com_z, f_flange) - cross(z * self.tool_com_z, W)
        return np.concatenate([f_ext, m_ext])

    def contacts(self) -> list[tuple]:
        """Peg-plate contact points: (position [m], normal on peg, normal force [N], distance [m])."""
        out = []
        for c in self.bc.getContactPoints(self.robot, self.plate):
            out.append((units.from_engine_length(c[5]), np.array(c[7]),
                        float(units.from_engine_force(c[9])), float(units.from_engine_length(c[8]))))
        return out

    def contact_force_sum(self) -> np.ndarray:
        """Sum over contact points of normal force × normal (on the peg), base frame [N]."""
        f = np.zeros(3)
        for _, n, fn, _ in self.contacts():
            f += fn * n
        return f

    def _penetration(self) -> tuple[float, float]:
        """Deepest penetration [m] into the rigid parts (walls, chamfers, floor) and into the
        compliant top layer, now."""
        rigid = top = 0.0
        for c in self._contact_points(self.robot, self.plate):
            if c[8] < 0.0:
                if c[4] == geo.TOP_LINK:
                    top = min(top, c[8])
                else:
                    rigid = min(rigid, c[8])
        return -rigid / units.LENGTH_SCALE, -top / units.LENGTH_SCALE

    # ------------------------------------------------------------------ episode control
    def reset(self, pos: np.ndarray, rot: np.ndarray, settle_steps: int = 20,
              sensor_offset: np.ndarray | None = None) -> None:
        """Restore the initial world and place the TCP at ``pos``/``rot`` (must be contact-free).

        The sensor is tared on the last samples of the settle, unless ``sensor_offset`` (6,)
        [N, N m] is given: then it reads with exactly that offset and no tare (the offset an
        earlier tare and the drift since have left, see :meth:`FTSensorModel.reset`).
        """
        # restoreState keeps Bullet's persistent contact manifolds: a peg re-placed within the
        # contact breaking distance would start with the previous episode's points and warm-start
        # impulses (the same press read different wrenches after different histories). Moving
        # the arm to its home posture, far from the plate, and detecting collisions once drops them.
        self._set_q(self.q_rest)
        self.bc.performCollisionDetection()
        self.bc.restoreState(self._state0)
        q, err = self.kin.inverse(pos, rot, self.q_rest, q_rest=self.q_rest)
        if err > 1e-7:
            raise ParameterError(f"initial pose is out of the arm's reach (IK residual {err:.2e})")
        self._set_q(q)
        self.q_cmd = q
        self.pos_cmd, self.rot_cmd = np.array(pos, float), np.array(rot, float)
        self._release_motors()
        self._servo_model(q)
        self._q_from = q.copy()
        self.max_penetration = 0.0
        self.max_top_penetration = 0.0
        # the joint reaction is stale (last step of the previous episode) until we step
        self.sensor.reset(np.zeros(6), offset=sensor_offset)
        raws = []
        for i in range(settle_steps):
            self._servo_substep(q, np.zeros(N_ARM))
            self._step()
            self.true_wrench = self._true_external_wrench()
            raw = self.sensor.raw(self.true_wrench)
            if i >= settle_steps - self.sensor.spec.tare_samples:
                raws.append(raw.copy())
        if sensor_offset is None:
            self.sensor.tare(np.array(raws))
        self.wrench = self.sensor.value.copy()

    def _release_motors(self) -> None:
        # pybullet's default velocity motors would fight the torque servo
        self.bc.setJointMotorControlArray(self.robot, self._joints, pb.VELOCITY_CONTROL, forces=[0.0] * N_ARM)

    def _servo_model(self, q: np.ndarray) -> None:
        """Mass matrix and gravity torques at ``q`` (engine units), held for one control step."""
        ql = [float(v) for v in q]
        self._M = np.array(self.bc.calculateMassMatrix(self.robot, ql))
        self._g = np.array(self.bc.calculateInverseDynamics(self.robot, ql, [0.0] * N_ARM, [0.0] * N_ARM))

    def cartesian_stiffness(self, q: np.ndarray | None = None) -> np.ndarray:
        """(6, 6) stiffness of the joint servo at the TCP, SI, base frame, at ``q`` (default: now).

        The servo's joint stiffness is ``M(q) w^2``; seen at the TCP of the redundant arm it is
        the operational-space inertia times ``w^2``: ``K = (J M^-1 J^T)^-1 w^2``. Rows/columns are
        [x, y, z, rx, ry, rz]: N/m, N/rad (= N m/m) and N m/rad. Its off-diagonal terms couple z
        with tilt (``docs/sim3d.md``, flat presses).
        """
        q = self.joint_positions() if q is None else np.asarray(q, float)
        _, _, J = self.kin.jacobian(q)
        M = np.array(self.bc.calculateMassMatrix(self.robot, [float(v) for v in q])) / units.LENGTH_SCALE ** 2
        return np.linalg.inv(J @ np.linalg.solve(M, J.T)) * self.spec.servo_bandwidth ** 2

    def solve_ik(self, pos: np.ndarray, rot: np.ndarray) -> tuple[np.ndarray, float]:
        return self.kin.inverse(pos, rot, self.q_cmd, q_rest=self.q_rest)

    def apply_increment(self, delta: np.ndarray, substeps: int) -> float:
        """Move the commanded TCP pose by ``delta`` (dx, dy, dz [m], rotation vector [rad], base
        frame, rotation about the TCP) and servo there over ``substeps`` physics steps.

        Returns the IK residual of the new command (0 when reachable).
        """
        delta = np.asarray(delta, float)
        pos = self.pos_cmd + delta[:3]
        rot = rotvec_to_matrix(delta[3:]) @ self.rot_cmd
        # following-error supervision, as an industrial controller has: a command may not lead
        # the measured pose by more than a bound, so a blocked peg cannot wind the servo up to
        # its torque limits (about 250 N at the servo's 1.25e5 N/m) and fling the arm on release
        p_meas, R_meas = self.tcp_pose()
        e = pos - p_meas
        n = float(np.linalg.norm(e))
        if n > self.spec.max_following_error:
            pos = p_meas + e * (self.spec.max_following_error / n)
        er = matrix_to_rotvec(rot @ R_meas.T)
        nr = float(np.linalg.norm(er))
        if nr > self.spec.max_following_rotation:
            rot = rotvec_to_matrix(er * (self.spec.max_following_rotation / nr)) @ R_meas
        q, err = self.solve_ik(pos, rot)
        if err < 1e-6:  # an unreachable pose keeps the last reachable command
            self.pos_cmd, self.rot_cmd = pos, rot
        else:
            q = self.q_cmd
        self.move(q, substeps)
        return err

    def _servo_substep(self, q_d: np.ndarray, qd_d: np.ndarray) -> None:
        """Joint position servo: PD with gains scaled by the mass matrix, plus gravity.

        tau = g(q) + M(q) [w^2 (q_d - q) + 2 zeta w (qd_d - qd)]: every joint direction gets the
        same bandwidth w, which keeps the explicit torque loop stable at the physics step
        (per-joint gains on the strongly coupled Panda were not). Its stiffness is M w^2 in
        joint space, i.e. the TCP's operational-space inertia times w^2 in Cartesian space.
        """
        st = self._joint_states(self.robot, self._joints)
        q = np.array([s_[0] for s_ in st])
        qd = np.array([s_[1] for s_ in st])
        w, z = self.spec.servo_bandwidth, self.spec.servo_damping
        tau = self._g + self._M @ (w * w * (q_d - q) + 2.0 * z * w * (qd_d - qd))
        tau = np.clip(tau, -self.max_force, self.max_force)
        self._motor_array(self.robot, self._joints, pb.TORQUE_CONTROL, forces=tau.tolist())

    def move(self, q_target: np.ndarray, substeps: int) -> None:
        """Servo to ``q_target`` over ``substeps`` physics steps (linear joint interpolation,
        as an industrial controller's interpolator), sampling the sensor each step."""
        q0 = self.q_cmd
        q1 = np.array(q_target, float)
        # no velocity feed-forward: in contact it would push with 2 zeta w Lambda v on top of
        # the spring and make the force loop's gain depend on the commanded speed
        qd = np.zeros(N_ARM)
        self._servo_model(self.joint_positions())
        step = self._step
        for k in range(1, substeps + 1):
            self._servo_substep(q0 + (k / substeps) * (q1 - q0), qd)
            step()
            self.true_wrench = self._true_external_wrench()
            self.sensor.raw(self.true_wrench)  # the tared value is read once, after the loop
            pen, pen_top = self._penetration()
            if pen > self.max_penetration:
                self.max_penetration = pen
            if pen_top > self.max_top_penetration:
                self.max_top_penetration = pen_top
        self.q_cmd = q1
        self.wrench = self.sensor.value.copy()

    # ------------------------------------------------------------------ camera
    def render(self, width: int = 320, height: int = 240) -> np.ndarray:
        """RGB image (height, width, 3) uint8 from pybullet's TinyRenderer (CPU)."""
        target = units.to_engine_length([HOLE_XY[0], HOLE_XY[1], PLATE_TOP_Z + 0.02])
        view = self.bc.computeViewMatrixFromYawPitchRoll(list(target), float(units.to_engine_length(0.35)),
                                                         45.0, -25.0, 0.0, 2)
        proj = self.bc.computeProjectionMatrixFOV(50.0, width / height, 0.01, 100.0)
        img = self.bc.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))
        return rgba[:, :, :3].copy()

    def close(self) -> None:
        if getattr(self, "bc", None) is not None:
            try:
                self.bc.disconnect()
            except pb.error:
                pass
            self.bc = None
        if getattr(self, "_tmp", None) is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __del__(self):
        self.close()
