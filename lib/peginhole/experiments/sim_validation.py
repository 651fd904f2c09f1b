"""Notebook 00 (validation of the 3D simulator against quasi-static peg-in-hole theory): its
parameters and the scripted episodes it runs on ``peginhole/Insert-v0``.

The theory's formulas live in :mod:`peginhole.sim.quasistatic`; the controllers are the
package's admittance law (:class:`~peginhole.control.impedance.AdmittanceController`) for the
pushes and the compliance-centre runs, and the wrench loop
(:class:`~peginhole.control.wrench_loop.WrenchLoop`) wherever a wrench must be *held* (wedging
and jamming). Each episode function takes one task (a dict of plain numbers) and returns plain
numbers, so the notebook can map the tasks over processes (:meth:`peginhole.run.Run.map_seeds`)
and cache them.

Sign conventions of the force analysis (as in :mod:`peginhole.sim.quasistatic`): the peg is
tilted about the base y axis so that its top leans to +x; the wrench *applied to the peg* by
the arm is minus the contact wrench the sensor reads (``info["wrench"]``: force of the plate on
the peg, pressing down reads +F_z), so ``F_x/F_z = −w_x / w_z`` and ``M/(r F_z) = w_tcp,y / (r w_z)``
with the moment about the tip (``info["wrench_tcp"]``). A peg tilted the other way (``side = −1``)
is the mirror image: its ratios are given in its own contact's frame, ``side`` times the base
frame's, so that both contacts share one diagram.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from peginhole.config import NotebookConfig, ParameterError, bounded
from peginhole.control.impedance import AdmittanceController
from peginhole.control.wrench_loop import WrenchLoop
from peginhole.envs.insert import InsertEnv
from peginhole.sim import arm3d
from peginhole.sim import quasistatic as qs
from peginhole.sim import rotations
from peginhole.sim.geometry import HULL_MARGIN

HELD = 1e12  # [N s/m or Nm s/rad] admittance damping of a direction held by position control
VIRTUAL_MASS = 0.008  # [kg], [kg m^2] virtual inertia of the admittance law (as paper 000)
FORCE_DAMPING = 1000.0  # [N s/m] damping of the force-controlled translations: loop gain
# k T_c / B = 1.25e5 x 0.008 / 1000 = 1 against the arm's stiffness (300 limit-cycled when a
# two-point contact blocked the lateral motion)
SETTLE_WINDOW = 20  # [steps] a stall: depth within SETTLE_TOL over this many steps
SETTLE_TOL = 0.002  # [mm]
APPROACH_STEP = 0.0004  # [m] per control step of the free descent before the first contact
CONTACT_FORCE = 3.0  # [N] a force above this ends the free descent (the tool's inertia reads up
# to 0.8 N while it follows 0.5 mm steps in free motion)
FREE_FRACTION = 0.8  # [-] free descent at most to this fraction of the expected contact depth
PEG_DIAMETER_MM = 30.0  # [mm] the env's default peg
MIN_DEPTH_FACTOR = 1.15  # [-] two-point depths at least this times the shallowest possible one
MAX_TILT_DEG = 8.0  # [deg] commanded tilts at most (the env's reset allows 10)
WEDGE_DEPTH_FACTOR = 1.5  # [-] wedging pushes: two-point depth over the shallowest possible one
FLOOR_MARGIN_MM = 0.3  # [mm] a tip this close to the floor has reached it
# the wrench loop: x, z and the rotation in the tilt plane are wrench-controlled; y, the
# rotation out of the plane and the twist keep their commanded pose (the planar statics)
WRENCH_SELECTION = (True, False, True, False, True, False)
FOLLOWING_ERROR = 0.006  # [m] following-error bound of the wrench-loop scenes (SimSpec's default
# 2 mm): a lateral force at the tip with no moment about it needs the wrist to lead by about
# 0.1 mm and 0.4 mrad per newton, because the servo's stiffness couples the two
FOLLOWING_ROTATION = 0.05  # [rad] the same for orientation (default 0.02 rad)
FZ_MIN = 0.5  # [-] a delivered window's mean F_z is at least this fraction of its setpoint (the
# theory takes the ratios; F_z only sets their scale, and a sliding peg lets it sag)
RELEASE_STEPS = 3  # [steps] the wedging pushes' release from the squeeze to the pure push
SENSOR_TO_TIP = arm3d.SENSOR_THICKNESS + arm3d.HOLDER_THICKNESS + 0.06  # [m] the env's peg is 60 mm
# long in holes up to 40 mm deep (InsertEnv: max(60 mm, hole depth + 20 mm))


@dataclass
class Config(NotebookConfig):
    """Parameters of notebook 00 (mirrors its ``parameters`` cell)."""

    seeds: int = bounded(6, 1, 20)
    """seeds of the compliance-centre runs (each draws the directions of the initial error)"""
    hole_depth_mm: float = bounded(40.0, 10.0, 40.0)
    """depth of the blind hole of every section [mm]"""
    twopoint_force_n: float = bounded(10.0, 1.0, 40.0)
    """insertion force setpoint of the two-point pushes [N]
    (the smaller, the less the arm's rotational compliance gives way)"""
    push_force_n: float = bounded(20.0, 1.0, 40.0)
    """insertion force setpoint of the compliance-centre runs [N]"""
    max_steps: int = bounded(350, 50, 2000)
    """control steps (8 ms) at most of one push to a stall"""
    clearances_mm: list[float] = bounded([1.0, 0.5, 0.2, 0.04], 0.01, 3.0)
    """diametral clearances of the two-point contact section [mm]"""
    twopoint_depths_mm: list[float] = bounded([5.0, 10.0, 15.0, 20.0], 1.0, 30.0)
    """two-point depths l [mm] that set the commanded tilts
    (the theory's tilt for each l)"""
    wrench_force_n: float = bounded(5.0, 1.0, 20.0)
    """F_z the wrench loop holds in the wedging and jamming sections [N]
    (lateral forces reach 4 F_z: the arm's following bound limits them)"""
    loop_gain: float = bounded(0.6, 0.05, 1.0)
    """fraction of the wrench error the loop removes per step against a rigid contact"""
    loop_gain_check: float = bounded(0.3, 0.05, 1.0)
    """a second loop gain, the corner paths only (does where the peg moves depend on how fast the loop follows?)"""
    ratio_tol: float = bounded(0.1, 0.01, 0.5)
    """acceptance tolerance as a fraction of the diagram's half-widths (1/mu in F_x/F_z, jam_lambda in M/(r F_z))
    (|dF_x/F_z| at most ratio_tol / mu and |dM/(r F_z)| at most ratio_tol * jam_lambda, in both sections)"""
    window_steps: int = bounded(10, 3, 100)
    """control steps over which the delivered ratios are averaged before a decision"""
    move_mm: float = bounded(0.05, 0.005, 5.0)
    """advance of the tip that counts as moving in [mm] (50 times the solver's contact overlap)"""
    leg_steps: int = bounded(30, 5, 500)
    """control steps of each leg along which the wrench loop's target moves"""
    wedging_frictions: list[float] = bounded([0.3, 0.4, 0.5], 0.05, 1.5)
    """Coulomb coefficients of the wedging section (SimSpec.friction)"""
    wedging_lambdas: list[float] = bounded([0.5, 0.75, 1.3, 1.6], 0.05, 10.0)
    """commanded lambda, l/(mu D), of the wedging pushes (some below 1, some above)"""
    squeeze: float = bounded(3.0, 0.0, 10.0)
    """extra moment pressing the peg into both contacts before the release, M/(r F_z) below the stall's"""
    wedge_hold_steps: int = bounded(100, 10, 1000)
    """control steps of the pure push after the release"""
    jam_friction: float = bounded(0.3, 0.05, 1.5)
    """Coulomb coefficient of the jamming section"""
    jam_lambda: float = bounded(1.5, 1.0, 5.0)
    """commanded lambda of the two-point contact the jamming paths start from"""
    jam_clearance_mm: float = bounded(1.0, 0.02, 3.0)
    """clearance of the jamming section [mm]"""
    jam_fx: list[float] = bounded([-2.0, -1.0, 0.0, 1.0, 2.0], -3.0, 2.5)
    """F_x/F_z of the two-point cells (a hold below the two-point line, then a crossing)"""
    jam_mirror_fx: list[float] = bounded([-1.0, 1.0], -3.0, 2.5)
    """two-point cells repeated in the mirror-image contact (top leaning to -x)"""
    jam_corner_sides: list[int] = bounded([1, -1], -1, 1)
    """tilt directions of the one-point corner paths (1: top leaning to +x, -1: the mirror image)"""
    jam_margin: float = bounded(0.6, 0.1, 3.0)
    """distance in M/(r F_z) of a cell's target from the boundary its path tests"""
    jam_corner_dx: float = bounded(0.9, 0.1, 2.0)
    """distance in F_x/F_z of a corner path's hold beyond, and of its crossing's end inside, the corner"""
    jam_hold_steps: int = bounded(40, 5, 1000)
    """control steps a hold cell's target is held"""
    jam_slide_steps: int = bounded(100, 10, 1000)
    """control steps at most after a crossing leg, waiting for the tip to move"""
    rcc_clearance_mm: float = bounded(0.1, 0.02, 3.0)
    """clearance of the compliance-centre section [mm]"""
    rcc_offset_mm: float = bounded(0.6, 0.0, 1.0)
    """initial lateral error of the compliance-centre runs [mm] (direction drawn per seed)"""
    rcc_tilt_deg: float = bounded(1.0, 0.0, 5.0)
    """initial tilt error of the compliance-centre runs [deg] (direction drawn per seed)"""
    rcc_rot_damping: float = bounded(15.0, 1.0, 1e4)
    """rotational damping of both compliance-centre laws [Nm s/rad]
    (1.5 times the least, 10, at which the wrist law can have the tip law's lateral compliance at the tip)"""
    rcc_rot_damping_check: float = bounded(30.0, 1.0, 1e4)
    """a second rotational damping of both laws [Nm s/rad], the same seeds (not in the claims)"""
    rcc_steps: int = bounded(150, 10, 2000)
    """control steps at most of one compliance-centre insertion"""
    rcc_goal_mm: float = bounded(10.0, 2.0, 40.0)
    """tip depth [mm] that counts as inserted in the compliance-centre runs"""

    QUICK: ClassVar[dict[str, Any]] = {"seeds": 2, "clearances_mm": [1.0, 0.2], "twopoint_depths_mm": [5.0],
                                       "wedging_frictions": [0.3], "wedging_lambdas": [0.5, 1.6],
                                       "wedge_hold_steps": 30, "jam_fx": [0.0], "jam_mirror_fx": [0.0],
                                       "jam_corner_sides": [1], "jam_hold_steps": 20, "jam_slide_steps": 50,
                                       "max_steps": 250, "rcc_steps": 60}

    def check(self) -> None:
        if max(self.twopoint_depths_mm) >= self.hole_depth_mm - 2.0:
            raise ParameterError("twopoint_depths_mm must stay 2 mm above the floor (hole_depth_mm)")
        if not (min(self.wedging_lambdas) < 1.0 < max(self.wedging_lambdas)):
            raise ParameterError("wedging_lambdas must include a value below 1 and one above 1")
        if any(s not in (-1, 1) for s in self.jam_corner_sides):
            raise ParameterError(f"jam_corner_sides = {self.jam_corner_sides!r}: each must be 1 or -1")
        for name in ("rcc_rot_damping", "rcc_rot_damping_check"):
            if rcc_wrist_translation_compliance(getattr(self, name)) <= 0.0:
                raise ParameterError(f"{name} = {getattr(self, name)!r} Nm s/rad is too small: the wrist law's "
                                     "rotation alone would be more compliant at the tip than the tip law")

    def wrench_settings(self) -> "WrenchSettings":
        """The wrench-loop protocol of the wedging and jamming sections."""
        return WrenchSettings(force=self.wrench_force_n, gain=self.loop_gain, ratio_tol=self.ratio_tol,
                              tol_m=self.ratio_tol * self.jam_lambda, window=self.window_steps,
                              move_mm=self.move_mm, leg_steps=self.leg_steps, max_steps=self.max_steps,
                              hole_depth_mm=self.hole_depth_mm)


@dataclass(frozen=True)
class WrenchSettings:
    """The wrench-loop protocol shared by the wedging and jamming sections (from
    :meth:`Config.wrench_settings`; the fields' meanings are the config's)."""

    force: float
    """F_z held [N] (``wrench_force_n``)"""
    gain: float
    """the loop's gain (``loop_gain``; a jamming task may name its own)"""
    ratio_tol: float
    """tolerance on F_x/F_z times mu (``ratio_tol``)"""
    tol_m: float
    """tolerance on M/(r F_z) (``ratio_tol * jam_lambda``)"""
    window: int
    """control steps of a delivered window (``window_steps``)"""
    move_mm: float
    """advance that counts as moving in [mm] (``move_mm``)"""
    leg_steps: int
    """control steps of one leg (``leg_steps``)"""
    max_steps: int
    """control steps at most of the push to a stall (``max_steps``)"""
    hole_depth_mm: float
    """depth of the hole [mm] (``hole_depth_mm``)"""

    def tolerances(self, mu: float) -> tuple[float, float]:
        """The acceptance tolerances ``(on F_x/F_z, on M/(r F_z))`` at friction ``mu``."""
        return self.ratio_tol / mu, self.tol_m


# ---------------------------------------------------------------- shared pieces
def make_env(clearance_mm: float, hole_depth_mm: float, *, friction: float = arm3d.FRICTION_AL_AL,
             ft_noise: bool = False, wrench_loop: bool = False) -> InsertEnv:
    """The single-peg scene of every section (30 mm peg, 1 mm x 45° chamfer), unsafe steps not
    terminating (the theory's forces may exceed the papers' safety limits). ``wrench_loop``:
    the following-error bounds raised to ``FOLLOWING_ERROR`` / ``FOLLOWING_ROTATION``."""
    spec = arm3d.SimSpec(friction=friction)
    if wrench_loop:
        spec = arm3d.SimSpec(friction=friction, max_following_error=FOLLOWING_ERROR,
                             max_following_rotation=FOLLOWING_ROTATION)
    return InsertEnv(clearance_mm=clearance_mm, hole_depth_mm=hole_depth_mm, ft_noise=ft_noise,
                     max_steps=100_000, terminate_on_unsafe=False, init_height_mm=0.5, sim_spec=spec)


def _dims(env: InsertEnv) -> tuple[float, float, float]:
    """``(D, d, h)`` [m]: hole and peg diameters and the chamfer's axial height."""
    g = env.geometry
    return 2.0 * g.hole_radius, g.peg_diameter, g.chamfer_height


def tilt_of(info: dict) -> float:
    """The measured tilt [rad] of the peg axis from the hole axis (not the commanded one)."""
    return float(math.hypot(info["tilt_rad"][0], info["tilt_rad"][1]))


def applied_ratios(info: dict, r: float, side: int = 1) -> tuple[float, float]:
    """``(F_x/F_z, M/(r F_z))`` of the wrench the arm applies to the peg at its tip (module
    docstring), from the contact wrench the sensor reads, in the frame of the contact of tilt
    direction ``side``."""
    w, wt = info["wrench"], info["wrench_tcp"]
    fz = float(w[2])
    if abs(fz) < 1e-9:
        return float("nan"), float("nan")
    return float(-side * w[0] / fz), float(side * wt[4] / (r * fz))


def contact_length(depth_mm: float, tilt: float, chamfer_height: float, r: float) -> float:
    """Axial distance l [m] from the tip to the mouth edge for a tip centre ``depth_mm`` below
    the top at tilt ``tilt`` (inverts ``z = h + l cos θ − r sin θ``)."""
    return (depth_mm * 1e-3 - chamfer_height + r * math.sin(tilt)) / math.cos(tilt)


def wall_penetrations(env: InsertEnv) -> tuple[float, float]:
    """Deepest overlap [m] of the peg with the hole now, on the −x and on the +x side of the axis
    (the two walls of a two-point contact in the tilt plane); 0 where nothing touches."""
    hole_x = float(env.sim.hole_centres()[0][0])
    lo = hi = 0.0
    for pos, _, _, dist in env.sim.contacts():
        if dist < 0.0:
            if pos[0] < hole_x:
                lo = max(lo, -dist)
            else:
                hi = max(hi, -dist)
    return lo, hi


def push_to_stall(env: InsertEnv, info: dict, force: float, max_steps: int, *, free_until_mm: float = 0.0,
                  B=None, wrench_key: str = "wrench_tcp") -> tuple[dict, int, bool, float]:
    """Push down with the admittance law (force setpoint ``force`` along the hole axis, lateral
    directions force-controlled at zero, rotations held unless ``B`` says otherwise) until the
    tip stalls or ``max_steps`` pass. Before the first contact the tool descends in position
    steps of 0.4 mm while the tip is above ``free_until_mm`` (no physics is skipped: it is free
    motion). Returns ``(info, steps, stalled, peak force)``."""
    dt = env.substeps * env.sim.spec.physics_dt
    B = [FORCE_DAMPING, FORCE_DAMPING, FORCE_DAMPING, HELD, HELD, HELD] if B is None else B
    ctl = AdmittanceController(VIRTUAL_MASS, B, dt)
    target = np.array([0.0, 0.0, force, 0.0, 0.0, 0.0])
    depths: list[float] = []
    peak = 0.0
    k = 0
    free = True
    for k in range(1, max_steps + 1):
        touching = float(np.max(np.abs(info["true_wrench"][:3]))) > CONTACT_FORCE
        free = free and not touching and info["depth_mm"] < free_until_mm
        if free:
            delta = np.array([0.0, 0.0, -APPROACH_STEP, 0.0, 0.0, 0.0])
        else:
            delta = ctl.step(info[wrench_key], target)
        _, _, _, _, info = env.step_pose(delta)
        peak = max(peak, float(np.linalg.norm(info["true_wrench"][:3])))
        depths.append(info["depth_mm"])
        if (len(depths) > SETTLE_WINDOW and abs(depths[-1] - depths[-1 - SETTLE_WINDOW]) < SETTLE_TOL
                and abs(info["wrench"][2] - force) < 0.1 * force):
            return info, k, True, peak
    return info, k, False, peak


def two_point_stall(env: InsertEnv, tilt_deg: float, side: int, force: float, max_steps: int,
                    hole_depth_mm: float, seed: int) -> dict:
    """Reset with the peg tilted by ``side * tilt_deg`` about y, push into two-point contact with
    the tilt held, and read the state the wrench phase starts from: ``info``, whether it stalled
    in two-point contact off the floor, its measured tilt, depth, l and lambda-free pieces."""
    D, d, h = _dims(env)
    _, info = env.reset(seed=seed, options={"offset_mm": (0.0, 0.0), "tilt_deg": (0.0, side * tilt_deg)})
    z_cmd = float(qs.two_point_depth(D, d, math.radians(tilt_deg), h)) * 1e3
    info, steps, stalled, peak = push_to_stall(env, info, force, max_steps, free_until_mm=FREE_FRACTION * z_cmd)
    th = tilt_of(info)
    lo, hi = wall_penetrations(env)
    floor = info["depth_mm"] > hole_depth_mm - FLOOR_MARGIN_MM
    return {"info": info, "steps": steps, "stalled": bool(stalled and not floor), "floor": bool(floor),
            "two_point": bool(lo > 0.0 and hi > 0.0 and th > 1e-4), "tilt": th, "depth_mm": info["depth_mm"],
            "l": contact_length(info["depth_mm"], th, h, 0.5 * d), "peak": peak, "pen_lo": lo, "pen_hi": hi}


# ---------------------------------------------------------------- section 1: two-point contact
def twopoint_tasks(cfg: Config) -> list[dict]:
    """One task per (clearance, two-point depth): the commanded tilt is the theory's tilt for
    that depth (sharp edges)."""
    out = []
    for c in cfg.clearances_mm:
        D, d = (PEG_DIAMETER_MM + c) * 1e-3, PEG_DIAMETER_MM * 1e-3
        for l_mm in cfg.twopoint_depths_mm:
            # a depth near the shallowest possible one needs a tilt beyond the workspace
            if l_mm * 1e-3 < MIN_DEPTH_FACTOR * math.sqrt(D * D - d * d):
                continue
            tilt = math.degrees(float(qs.tilt_for_two_point_length(D, d, l_mm * 1e-3)))
            if tilt <= MAX_TILT_DEG:
                out.append({"clearance_mm": c, "l_mm": l_mm, "tilt_cmd_deg": tilt})
    return out


def twopoint_episode(seed: int, tasks: list[dict], hole_depth_mm: float, force: float, max_steps: int) -> dict:
    """Section 1, one task: hold the commanded tilt (rotations position-controlled, the lateral
    directions compliant), push down and read the stall depth, the tilt the arm actually holds
    and each wall's contact overlap there, beside Whitney's two-point depth at that measured tilt:
    sharp-edged, rounded by the simulator's margin, and rounded plus the overlaps' lever
    ``(δ− + δ+)/tan θ`` (an overlap widens the hole by that much at the contacts)."""
    t = tasks[seed]
    env = make_env(t["clearance_mm"], hole_depth_mm)
    try:
        D, d, h = _dims(env)
        s = two_point_stall(env, t["tilt_cmd_deg"], 1, force, max_steps, hole_depth_mm, seed)
        th, info = s["tilt"], s["info"]
        sharp = float(qs.two_point_depth(D, d, th, h)) * 1e3 if th > 1e-6 else float("inf")
        rounded = float(qs.two_point_depth(D, d, th, h, rho=HULL_MARGIN)) * 1e3 if th > 1e-6 else float("inf")
        lever = (s["pen_lo"] + s["pen_hi"]) / math.tan(th) * 1e3 if th > 1e-6 else float("inf")
        return {**t, "tilt_deg": math.degrees(th), "depth_mm": s["depth_mm"], "steps": s["steps"],
                "stalled": s["stalled"], "floor": s["floor"], "in_two_point": s["two_point"],
                "valid": bool(s["stalled"] and s["two_point"]),
                "theory_sharp_mm": sharp, "theory_rounded_mm": rounded, "lever_mm": lever,
                "theory_corrected_mm": rounded + lever, "rounding_offset_mm": rounded - sharp,
                "theory_at_cmd_mm": float(qs.two_point_depth(D, d, math.radians(t["tilt_cmd_deg"]), h)) * 1e3,
                "peak_force_n": s["peak"], "overlap_lo_um": s["pen_lo"] * 1e6, "overlap_hi_um": s["pen_hi"] * 1e6,
                "max_penetration_um": info["max_penetration_mm"] * 1e3}
    finally:
        env.close()


def twopoint_residuals(rows: list[dict]) -> dict[str, np.ndarray]:
    """Per valid episode (stalled in two-point contact, off the floor): stall depth minus the
    corrected, rounded-edge and sharp-edged theory [mm], and the expected offset of the sharp
    theory (edge rounding plus the overlaps' lever) [mm]."""
    pts = [r for r in rows if r["valid"]]
    return {"corrected": np.array([r["depth_mm"] - r["theory_corrected_mm"] for r in pts]),
            "rounded": np.array([r["depth_mm"] - r["theory_rounded_mm"] for r in pts]),
            "sharp": np.array([r["depth_mm"] - r["theory_sharp_mm"] for r in pts]),
            "sharp_expected": np.array([r["rounding_offset_mm"] + r["lever_mm"] for r in pts]),
            "lever": np.array([r["lever_mm"] for r in pts])}


# ---------------------------------------------------------------- the wrench phase
def wrench_target(x: float, m: float, force: float, r: float, side: int) -> np.ndarray:
    """The reading (contact wrench about the tip, base frame) at which the arm applies the ratios
    ``(x, m)`` of the contact frame ``side`` with ``F_z = force``."""
    return np.array([-side * x * force, 0.0, force, 0.0, side * m * r * force, 0.0])


def follow(env: InsertEnv, info: dict, loop: WrenchLoop, side: int, legs: list[tuple[float, float, int]],
           force: float, start: tuple[float, float], *, stop_mm: float | None = None) -> tuple[dict, list[dict]]:
    """Run the wrench loop along ``legs``: each ``(x, m, steps)`` moves the target ratios linearly
    from the previous point (``start`` first) to ``(x, m)`` over ``steps`` control steps (a leg
    of one point held: the same point again). With ``stop_mm`` the run ends at the first step whose
    tip lies that far below where the run began. Returns the last ``info`` and one record per
    step: target and delivered ratios (contact frame), F_z, tip depth, signed tilt, l."""
    r = 0.5 * env.geometry.peg_diameter
    h = env.geometry.chamfer_height
    z0 = info["depth_mm"]
    trace: list[dict] = []
    a0, b0 = start
    for a1, b1, n in legs:
        for k in range(1, n + 1):
            x, m = a0 + k / n * (a1 - a0), b0 + k / n * (b1 - b0)
            _, _, _, _, info = env.step_pose(loop.step(info["wrench_tcp"], wrench_target(x, m, force, r, side)))
            dx, dm = applied_ratios(info, r, side)
            th = tilt_of(info)
            trace.append({"x": x, "m": m, "dx": dx, "dm": dm, "fz": float(info["wrench"][2]),
                          "depth_mm": info["depth_mm"], "tilt": math.copysign(th, side * info["tilt_rad"][1]),
                          "l": contact_length(info["depth_mm"], th, h, r)})
            if stop_mm is not None and info["depth_mm"] - z0 >= stop_mm:
                return info, trace
        a0, b0 = a1, b1
    return info, trace


def window(trace: list[dict], end: int, steps: int) -> dict:
    """The delivered ratios and F_z averaged over the ``steps`` records before index ``end``
    (exclusive), their spread, and the state at the last of them."""
    rows = trace[max(0, end - steps):end]
    dx, dm, fz = (np.array([r[k] for r in rows]) for k in ("dx", "dm", "fz"))
    last = rows[-1]
    return {"dx": float(np.mean(dx)), "dm": float(np.mean(dm)), "dx_sd": float(np.std(dx)),
            "dm_sd": float(np.std(dm)), "fz": float(np.mean(fz)), "tilt": last["tilt"], "l": last["l"],
            "depth_mm": last["depth_mm"], "x": last["x"], "m": last["m"]}


def delivered(w: dict, x: float, m: float, force: float, tol: tuple[float, float]) -> bool:
    """The acceptance rule: the window's mean ratios within ``tol`` of ``(x, m)``, their spread
    within ``tol``, and its mean F_z at least ``FZ_MIN`` of ``force``."""
    return bool(abs(w["dx"] - x) <= tol[0] and abs(w["dm"] - m) <= tol[1] and steady(w, force, tol))


def steady(w: dict, force: float, tol: tuple[float, float]) -> bool:
    """A window in which the loop pushed in and held steady ratios (whatever the ratios were)."""
    return bool(w["dx_sd"] <= tol[0] and w["dm_sd"] <= tol[1] and w["fz"] >= FZ_MIN * force)


def theory_at(w: dict, mu: float, D: float, r: float) -> dict:
    """Both theories at a window's delivered ratios and its final tilt and l: the exact
    finite-tilt statics and Whitney's small-angle parallelogram (at lambda = l/(mu D))."""
    th, l = abs(w["tilt"]), max(w["l"], 0.0)
    lam = float(qs.wedging_lambda(l, mu, D))
    out = {"lambda": lam, "tilt_deg": math.degrees(w["tilt"]),
           "exact_slides": bool(th > 0 and qs.exact_slides(w["dx"], w["dm"], mu, th, l, r)),
           "exact_line": float(qs.exact_two_point_line(w["dx"], mu, th, l, r)) if th > 0 else float("nan"),
           "small_line": float(qs.two_point_line(w["dx"], mu, lam)),
           "small_slides": bool(qs.slides(w["dx"], w["dm"], mu, lam)) if lam >= 1.0 else None}
    return out


# ---------------------------------------------------------------- section 2: wedging
def wedging_clearance_mm(l_mm: float) -> float:
    """Clearance [mm] of a wedging push at two-point depth ``l_mm``: the largest (at most 1 mm,
    at least 0.02 mm) whose shallowest two-point depth sqrt(D^2 - d^2) is ``l / WEDGE_DEPTH_FACTOR``;
    a large clearance needs a large tilt, which the arm holds better."""
    c = (l_mm / WEDGE_DEPTH_FACTOR) ** 2 / (2.0 * PEG_DIAMETER_MM)
    return float(min(1.0, max(0.02, round(c, 3))))


def wedging_tasks(cfg: Config) -> list[dict]:
    """One task per (friction, lambda) with the squeeze, and one per lambda at the first friction
    without it (``check``: the open choice's sensitivity)."""
    out = []
    for mu in cfg.wedging_frictions:
        for lam in cfg.wedging_lambdas:
            out.append({"friction": mu, "lambda_cmd": lam, "clearance_mm": wedging_clearance_mm(lam * mu * PEG_DIAMETER_MM),
                        "squeeze": cfg.squeeze, "check": False})
    mu = cfg.wedging_frictions[0]
    for lam in cfg.wedging_lambdas:
        out.append({"friction": mu, "lambda_cmd": lam, "clearance_mm": wedging_clearance_mm(lam * mu * PEG_DIAMETER_MM),
                    "squeeze": 0.0, "check": True})
    return out


def wedging_episode(seed: int, tasks: list[dict], ws: WrenchSettings, hold_steps: int) -> dict:
    """Section 2, one task: push into two-point contact with the tilt held (as in section 1),
    read l and lambda = l/(mu D) at the measured tilt; then the wrench loop presses the peg into
    both contacts (the moment ``squeeze`` below the stall's, lateral force zero), releases in
    ``RELEASE_STEPS`` to a pure push (zero lateral force and moment about the tip, F_z held) and
    holds it ``hold_steps``. Held: the last window delivered the pure push (acceptance rule) and
    the tip moved less than ``move_mm`` over the hold; moved: it moved at least that. Valid: the
    push stalled in two-point contact off the floor, the squeeze pressed the moment at least half
    of ``squeeze`` below the stall's, the last window pushed in with steady ratios, the measured
    lambda lies at least 0.2 from 1 on the commanded side, and the push was held or moved."""
    t = tasks[seed]
    mu = t["friction"]
    env = make_env(t["clearance_mm"], ws.hole_depth_mm, friction=mu, wrench_loop=True)
    try:
        D, d, h = _dims(env)
        r = 0.5 * d
        tol = ws.tolerances(mu)
        tilt = math.degrees(float(qs.tilt_for_two_point_length(D, d, t["lambda_cmd"] * mu * D)))
        s = two_point_stall(env, tilt, 1, ws.force, ws.max_steps, ws.hole_depth_mm, seed)
        info, F = s["info"], ws.force
        lam0 = float(qs.wedging_lambda(max(s["l"], 0.0), mu, D))
        loop = WrenchLoop(env.sim.cartesian_stiffness(), WRENCH_SELECTION, ws.gain)
        x0, m0 = applied_ratios(info, r)
        legs = []
        if t["squeeze"] > 0:
            legs = [(0.0, m0 - t["squeeze"], ws.leg_steps), (0.0, m0 - t["squeeze"], 2 * ws.window)]
        info, pre = follow(env, info, loop, 1, legs, F, (x0, m0))
        squeezed = window(pre, len(pre), ws.window)["dm"] <= m0 - 0.5 * t["squeeze"] if pre else True
        z_release = info["depth_mm"]
        start = (pre[-1]["x"], pre[-1]["m"]) if pre else (x0, m0)
        info, hold = follow(env, info, loop, 1, [(0.0, 0.0, RELEASE_STEPS), (0.0, 0.0, hold_steps)], F, start)
        w = window(hold, len(hold), ws.window)
        advance = info["depth_mm"] - z_release
        held = bool(delivered(w, 0.0, 0.0, F, tol) and advance < ws.move_mm)
        moved = bool(advance >= ws.move_mm)
        valid = bool(s["stalled"] and s["two_point"] and squeezed and steady(w, F, tol) and (held or moved)
                     and abs(lam0 - 1.0) >= 0.2 and (lam0 < 1.0) == (t["lambda_cmd"] < 1.0))
        return {**t, "tilt_cmd_deg": tilt, "tilt_deg": math.degrees(s["tilt"]), "stall_depth_mm": s["depth_mm"],
                "stalled": s["stalled"], "two_point": s["two_point"], "l_mm": s["l"] * 1e3, "lambda": lam0,
                "squeezed": bool(squeezed), "advance_mm": advance, "delivered_fx": w["dx"], "delivered_m": w["dm"],
                "delivered_fz": w["fz"], "line_m": float(qs.exact_two_point_line(w["dx"], mu, abs(w["tilt"]), max(w["l"], 0.0), r)),
                "held": held, "moved": moved, "valid": valid}
    finally:
        env.close()


# ---------------------------------------------------------------- section 3: jamming diagram
def jamming_tasks(cfg: Config) -> list[dict]:
    """One task per path: a two-point path per ``jam_fx`` (and per ``jam_mirror_fx`` in the
    mirror-image contact), a wall and a mouth corner path per ``jam_corner_sides``, and the
    corner paths of the first side again at ``loop_gain_check`` (``check``: not in the claims)."""
    g = cfg.loop_gain
    out = [{"kind": "twopoint", "fx": x, "side": 1, "gain": g, "check": False} for x in cfg.jam_fx]
    out += [{"kind": "twopoint", "fx": x, "side": -1, "gain": g, "check": False} for x in cfg.jam_mirror_fx]
    out += [{"kind": k, "fx": None, "side": s, "gain": g, "check": False}
            for s in cfg.jam_corner_sides for k in ("wall", "mouth")]
    out += [{"kind": k, "fx": None, "side": cfg.jam_corner_sides[0], "gain": cfg.loop_gain_check, "check": True}
            for k in ("wall", "mouth")]
    return out


def jamming_path(kind: str, fx, mu: float, theta: float, l: float, r: float, margin: float, dx: float,
                 leg: int, hold: int) -> tuple[list, tuple[float, float], list, tuple[float, float]]:
    """The legs of one path from the exact theory at the starting contact (tilt ``theta``, ``l``):
    ``(to_hold, hold_target, crossing, crossing_target)``.

    Two-point (``kind="twopoint"``, ``F_x/F_z = fx``): along a chord ``margin`` below the
    two-point line to the hold target ``(fx, line(fx) − margin)``, then up across the line to
    ``(fx, line(fx) + margin)``. Corners (``"wall"`` at ``−1/μ``, ``"mouth"`` at ``cot(θ + φ)``):
    to a hold target ``dx`` beyond the corner, ``margin`` below the one-point moment there; then
    the target moment is raised to ``margin`` above the corner's (more than one contact alone
    balances, so the peg turns about it) and the target ratio moved ``dx`` inside the corner,
    across the one-point side. Every leg before the crossing stays where the exact theory says
    the peg is static."""
    corners = qs.exact_corners(mu, theta, l, r)
    if kind == "twopoint":
        m_line = float(qs.exact_two_point_line(fx, mu, theta, l, r))
        hold_t = (float(fx), m_line - margin)
        return [(*hold_t, leg), (*hold_t, hold)], hold_t, [(fx, m_line + margin, leg)], (float(fx), m_line + margin)
    if kind not in ("wall", "mouth"):
        raise ParameterError(f"kind = {kind!r} is not allowed: choose 'twopoint', 'wall' or 'mouth'")
    cx, cm = corners[0] if kind == "wall" else corners[1]
    out = -1.0 if kind == "wall" else 1.0  # which way is beyond the corner
    xh = cx + out * dx
    hold_t = (xh, float(qs.one_point_moment(xh, mu, theta, l, r, kind)) - margin)
    cross_t = (cx - out * dx, cm + margin)
    crossing = [(xh, cm + margin, leg), (*cross_t, 2 * leg)]
    return [(*hold_t, 2 * leg), (*hold_t, hold)], hold_t, crossing, cross_t


def jamming_episode(seed: int, tasks: list[dict], ws: WrenchSettings, friction: float, lam: float,
                    clearance_mm: float, margin: float, corner_dx: float, hold_steps: int,
                    slide_steps: int) -> list[dict]:
    """Section 3, one path: two-point contact at the commanded ``lam`` with the tilt held
    (``side``: top leaning to +x or its mirror image), then the wrench loop (F_z = ``ws.force``)
    follows the path of :func:`jamming_path`: a **hold cell** (a target the exact theory puts
    outside the slide region, held ``hold_steps``) and a **crossing cell** (a target inside,
    reached across the boundary the path tests; ``slide_steps`` more steps at most, ending when
    the tip has moved ``ws.move_mm``). Returns one row per cell: target,
    delivered window (mean ratios over ``window_steps`` before the decision), whether the tip
    moved, and both theories at the delivered ratios and the tilt and l of the decision."""
    t = tasks[seed]
    mu, side = friction, t["side"]
    env = make_env(clearance_mm, ws.hole_depth_mm, friction=mu, wrench_loop=True)
    try:
        D, d, h = _dims(env)
        r = 0.5 * d
        tol = ws.tolerances(mu)
        F = ws.force
        tilt = math.degrees(float(qs.tilt_for_two_point_length(D, d, lam * mu * D)))
        s = two_point_stall(env, tilt, side, F, ws.max_steps, ws.hole_depth_mm, seed)
        info = s["info"]
        base = {**t, "start_ok": bool(s["stalled"] and s["two_point"]), "tilt0_deg": math.degrees(s["tilt"]),
                "lambda0": float(qs.wedging_lambda(max(s["l"], 0.0), mu, D)), "l0_mm": s["l"] * 1e3,
                "depth0_mm": s["depth_mm"]}
        to_hold, hold_t, crossing, cross_t = jamming_path(t["kind"], t["fx"], mu, s["tilt"], s["l"], r, margin,
                                                          corner_dx, ws.leg_steps, hold_steps)
        loop = WrenchLoop(env.sim.cartesian_stiffness(), WRENCH_SELECTION, t["gain"])
        info, tr1 = follow(env, info, loop, side, to_hold, F, applied_ratios(info, r, side))
        w = window(tr1, len(tr1), ws.window)
        moved = info["depth_mm"] - s["depth_mm"] >= ws.move_mm
        hold = {**base, "cell": "hold", "target_fx": hold_t[0], "target_m": hold_t[1], "moved": bool(moved),
                "advance_mm": info["depth_mm"] - s["depth_mm"],
                "delivered": bool(delivered(w, *hold_t, F, tol) and w["tilt"] > 0), **_cell(w, mu, D, r)}
        z1 = info["depth_mm"]
        info, tr2 = follow(env, info, loop, side, crossing + [(*cross_t, slide_steps)], F, hold_t,
                           stop_mm=ws.move_mm)
        moved = info["depth_mm"] - z1 >= ws.move_mm
        w = window(tr2, len(tr2), ws.window)
        at_target = delivered(w, *cross_t, F, tol)
        cross = {**base, "cell": "crossing", "target_fx": cross_t[0], "target_m": cross_t[1], "moved": bool(moved),
                 "advance_mm": info["depth_mm"] - z1, "delivered": bool(at_target),
                 "counts": bool(steady(w, F, tol) and w["tilt"] > 0 and (moved or at_target)), **_cell(w, mu, D, r)}
        return [hold, cross]
    finally:
        env.close()


def _cell(w: dict, mu: float, D: float, r: float) -> dict:
    th = theory_at(w, mu, D, r)
    corners = qs.exact_corners(mu, abs(w["tilt"]), max(w["l"], 0.0), r)
    small = qs.jamming_parallelogram(mu, max(th["lambda"], 0.0))
    return {"delivered_fx": w["dx"], "delivered_m": w["dm"], "delivered_fz": w["fz"], "delivered_fx_sd": w["dx_sd"],
            "delivered_m_sd": w["dm_sd"], "tilt_deg": th["tilt_deg"], "same_contact": bool(w["tilt"] > 0),
            "lambda": th["lambda"], "exact_slides": th["exact_slides"], "small_slides": th["small_slides"],
            "exact_line_m": th["exact_line"], "small_line_m": th["small_line"],
            "wall_corner_exact_m": float(corners[0, 1]), "mouth_corner_exact_fx": float(corners[1, 0]),
            "mouth_corner_exact_m": float(corners[1, 1]), "wall_corner_small_m": float(small[0, 1]),
            "mouth_corner_small_m": float(small[3, 1])}


def delivered_at(row: dict, force: float, tol: tuple[float, float]) -> bool:
    """The acceptance rule applied to a cell row (its delivered window against its target) at
    another tolerance ``tol``: for the sensitivity of the count of delivered cells."""
    w = {"dx": row["delivered_fx"], "dm": row["delivered_m"], "dx_sd": row["delivered_fx_sd"],
         "dm_sd": row["delivered_m_sd"], "fz": row["delivered_fz"]}
    return bool(delivered(w, row["target_fx"], row["target_m"], force, tol) and row["same_contact"])


def crossing_residuals(rows: list[dict], mu: float) -> dict[str, np.ndarray]:
    """Where the crossing cells that moved moved, against the boundary their path crossed:
    two-point cells, the delivered M/(r F_z) minus the exact and the small-angle two-point line
    at the delivered F_x/F_z; corner cells, the delivered F_x/F_z minus the exact corner's
    (−1/μ at the wall, cot(θ + φ) at the mouth) and the small-angle corner's (∓1/μ)."""
    moved = [r for r in rows if r["cell"] == "crossing" and r["counts"] and r["moved"]]
    tp = [r for r in moved if r["kind"] == "twopoint"]
    cn = [r for r in moved if r["kind"] != "twopoint"]
    exact_x = [(-1.0 / mu if r["kind"] == "wall" else r["mouth_corner_exact_fx"]) for r in cn]
    small_x = [(-1.0 / mu if r["kind"] == "wall" else 1.0 / mu) for r in cn]
    return {"twopoint_exact": np.array([r["delivered_m"] - r["exact_line_m"] for r in tp]),
            "twopoint_small": np.array([r["delivered_m"] - r["small_line_m"] for r in tp]),
            "corner_exact": np.array([r["delivered_fx"] - x for r, x in zip(cn, exact_x)]),
            "corner_small": np.array([r["delivered_fx"] - x for r, x in zip(cn, small_x)])}


# ---------------------------------------------------------------- section 4: compliance centre
def rcc_wrist_translation_compliance(rot_damping: float) -> float:
    """``1/B`` [m/(N s)] of the wrist law's translations that gives it the tip law's lateral
    compliance at the tip, ``1/FORCE_DAMPING``: the wrist's rotation adds ``L²/B_rot`` there,
    ``L = SENSOR_TO_TIP``."""
    return 1.0 / FORCE_DAMPING - SENSOR_TO_TIP ** 2 / rot_damping


def rcc_episode(seed: int, centre: str, clearance_mm: float, hole_depth_mm: float, force: float,
                offset_mm: float, tilt_deg: float, steps: int, goal_mm: float, rot_damping: float) -> dict:
    """Section 4, one seed and one compliance centre (``"tip"`` or ``"wrist"``): the same
    admittance law about the chosen point, from an initial lateral and tilt error whose
    directions are drawn from the seed, with the same lateral compliance at the tip (module
    function :func:`rcc_wrist_translation_compliance`) and the same rotational damping. About
    the wrist, the force and the moment measured at the sensor origin drive a translation of that
    point and a rotation about it; the tool increment at the tip adds the rotation's lever. Runs
    all ``steps``: inserted = the tip reached ``goal_mm`` at some step, depth = where it is at
    the end."""
    if centre not in ("tip", "wrist"):
        raise ParameterError(f"centre = {centre!r} is not allowed: choose 'tip' or 'wrist'")
    rng = np.random.default_rng([seed, 4])
    phi, psi = rng.uniform(0.0, 2.0 * math.pi, 2)
    off = (offset_mm * math.cos(phi), offset_mm * math.sin(phi))
    tilt = (tilt_deg * math.cos(psi), tilt_deg * math.sin(psi))
    env = make_env(clearance_mm, hole_depth_mm, ft_noise=True)
    try:
        _, info = env.reset(seed=2000 + seed, options={"offset_mm": off, "tilt_deg": tilt})
        b = FORCE_DAMPING if centre == "tip" else 1.0 / rcc_wrist_translation_compliance(rot_damping)
        B = [b, b, FORCE_DAMPING, rot_damping, rot_damping, rot_damping]
        ctl = AdmittanceController(VIRTUAL_MASS, B, env.substeps * env.sim.spec.physics_dt)
        target = np.array([0.0, 0.0, force, 0.0, 0.0, 0.0])
        lever = arm3d.SENSOR_THICKNESS + arm3d.HOLDER_THICKNESS + env.geometry.peg_length  # [m] sensor to tip
        if abs(lever - SENSOR_TO_TIP) > 1e-9:
            raise ParameterError(f"hole_depth_mm = {hole_depth_mm!r}: the peg is longer than SENSOR_TO_TIP assumes")
        peak = 0.0
        reached = 0  # first step at which the tip reached goal_mm (0: never)
        for k in range(1, steps + 1):
            if centre == "tip":
                delta = ctl.step(info["wrench_tcp"], target)
            else:
                dw = ctl.step(info["wrench"], target)
                axis = rotations.rotvec_to_matrix(info["tilt_rad"]) @ np.array([0.0, 0.0, -1.0])
                delta = np.concatenate([dw[:3] + rotations.cross(dw[3:], lever * axis), dw[3:]])
            _, _, _, _, info = env.step_pose(delta)
            peak = max(peak, float(np.linalg.norm(info["true_wrench"][:3])))
            if not reached and info["depth_mm"] >= goal_mm:
                reached = k
        return {"seed": seed, "centre": centre, "success": bool(reached), "steps": reached or steps,
                "depth_mm": info["depth_mm"], "peak_force_n": peak, "offset_mm": off, "tilt_deg": tilt}
    finally:
        env.close()


def write_rows(path, rows: list[dict]) -> None:
    """The episodes of one section as a CSV table (one row per episode), for readers to load."""
    import csv

    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
