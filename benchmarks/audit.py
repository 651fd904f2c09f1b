"""Physical checks of the 3D simulator, shared by the physical tests (``tests/test_sim3d_physics.py``),
the benchmark (``bench_sim3d.py``) and the figures of ``docs/sim3d.md``.

Each function runs a short scripted episode on :class:`peginhole.envs.insert.InsertEnv` and
returns measured numbers; none asserts anything (the tests do). The tests import this module
through pytest's ``pythonpath`` setting (``pyproject.toml``); the benchmark finds it beside itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peginhole.control.impedance import AdmittanceController

# a compliant admittance setting for insertion (N s/m and N m s/rad; virtual mass as paper 000)
COMPLIANT_M = 0.008  # [kg], [kg m^2]
COMPLIANT_B = (300.0, 300.0, 1000.0, 3.0, 3.0, 30.0)
PUSH_FORCE = 20.0  # [N] insertion force setpoint
WRENCH_KEY = "wrench_tcp"  # compliance about the peg tip, not about the sensor


@dataclass
class InsertResult:
    depth_mm: float
    steps: int
    max_force_n: float
    max_torque_nm: float
    max_penetration_mm: float
    success: bool
    unsafe_steps: int
    depths_mm: list | None = None  # depth after every step (admittance_insert only)


def _make(**kw):
    from peginhole.envs.insert import InsertEnv
    return InsertEnv(**kw)


def admittance_insert(env, *, B=COMPLIANT_B, K=0.0, force=PUSH_FORCE, max_steps: int = 200, seed: int = 0,
                      options: dict | None = None, stop_depth_mm: float | None = None) -> InsertResult:
    """Insert with eq. (1) of paper 000 in all six directions (force setpoint along −z)."""
    _, info = env.reset(seed=seed, options=options)
    ctl = AdmittanceController(COMPLIANT_M, B, env.substeps * env.sim.spec.physics_dt, K=K)
    target = np.array([0.0, 0.0, force, 0.0, 0.0, 0.0])
    fmax = tmax = 0.0
    unsafe = 0
    k = 0
    goal = stop_depth_mm if stop_depth_mm is not None else env.goal_depth * 1e3
    depths = []
    for k in range(1, max_steps + 1):
        _, _, _, _, info = env.step_pose(ctl.step(info[WRENCH_KEY], target))
        fmax = max(fmax, float(np.max(np.abs(info["true_wrench"][:3]))))
        tmax = max(tmax, float(np.max(np.abs(info["true_wrench"][3:]))))
        unsafe += info["unsafe"]
        depths.append(info["depth_mm"])
        if info["depth_mm"] >= goal:
            break
    return InsertResult(info["depth_mm"], k, fmax, tmax, info["max_penetration_mm"],
                        info["depth_mm"] >= goal, unsafe, depths)


def position_push(env, *, speed_mm_per_step: float = 0.2, max_steps: int = 200, seed: int = 0,
                  options: dict | None = None, force_stop_n: float | None = None,
                  stop_depth_mm: float | None = None) -> InsertResult:
    """Push straight down under pure position control (no force feedback)."""
    _, info = env.reset(seed=seed, options=options)
    delta = np.array([0.0, 0.0, -speed_mm_per_step * 1e-3, 0.0, 0.0, 0.0])
    fmax = tmax = 0.0
    unsafe = 0
    goal = stop_depth_mm if stop_depth_mm is not None else env.goal_depth * 1e3
    k = 0
    for k in range(1, max_steps + 1):
        _, _, _, _, info = env.step_pose(delta)
        fmax = max(fmax, float(np.max(np.abs(info["true_wrench"][:3]))))
        tmax = max(tmax, float(np.max(np.abs(info["true_wrench"][3:]))))
        unsafe += info["unsafe"]
        if info["depth_mm"] >= goal or (force_stop_n is not None and fmax >= force_stop_n):
            break
    return InsertResult(info["depth_mm"], k, fmax, tmax, info["max_penetration_mm"],
                        info["depth_mm"] >= goal, unsafe)


def clearance_audit(clearances_mm=(3.0, 1.0, 0.2, 0.04, 0.02), offsets_mm=(0.0, 0.3), tilts_deg=(0.0, 0.5),
                    hole_depth_mm: float = 12.0, max_steps: int = 120) -> list[dict]:
    """Maximum wall penetration while inserting over a sweep of fits, offsets and tilts.

    A penetration larger than the clearance would mean the fit is fake. Offsets beyond the
    chamfer width are not swept: they land on the flat top, not in the hole.
    """
    rows = []
    for c in clearances_mm:
        env = _make(clearance_mm=c, hole_depth_mm=hole_depth_mm, ft_noise=False, max_steps=max_steps,
                    terminate_on_unsafe=False)
        try:
            for off in offsets_mm:
                for tilt in tilts_deg:
                    r = admittance_insert(env, max_steps=max_steps,
                                          options={"offset_mm": (off, 0.0), "tilt_deg": (tilt, 0.0)})
                    rows.append({"clearance_mm": c, "offset_mm": off, "tilt_deg": tilt,
                                 "depth_mm": r.depth_mm, "inserted": r.success,
                                 "max_force_n": r.max_force_n,
                                 "max_penetration_mm": r.max_penetration_mm,
                                 "penetration_over_clearance": r.max_penetration_mm / c})
        finally:
            env.close()
    return rows


def press_setpoint(env, *, force: float = 10.0, B_z: float = 1000.0, steps: int = 150, seed: int = 0,
                   offset_mm=(25.0, 0.0)) -> dict:
    """Press the peg flat on the plate (away from the hole) under admittance control in z.

    Returns the measured Fz trace and, at the end, the sensor wrench next to the contact
    normal forces summed over the contact points.
    """
    _, info = env.reset(seed=seed, options={"offset_mm": offset_mm, "tilt_deg": (0.0, 0.0)})
    huge = 1e12  # lateral and rotational directions held (position control)
    ctl = AdmittanceController(COMPLIANT_M, [huge, huge, B_z, huge, huge, huge], env.substeps * env.sim.spec.physics_dt)
    target = np.array([0.0, 0.0, force, 0.0, 0.0, 0.0])
    fz = []
    for _ in range(steps):
        _, _, _, _, info = env.step_pose(ctl.step(info[WRENCH_KEY], target))
        fz.append(info["wrench"][2])
    return {"fz": np.array(fz), "wrench": info["wrench"], "true_wrench": info["true_wrench"],
            "contact_sum": env.sim.contact_force_sum(), "contacts": len(env.sim.contacts())}


def offset_information(env, *, offset_mm: float = 2.0, n_dirs: int = 12, force: float = 10.0, steps: int = 60,
                       B=(300.0, 300.0, 1000.0, 1e12, 1e12, 1e12)) -> dict:
    """Press near the hole from ``n_dirs`` directions; compare the moment's direction with the
    offset's. For a peg offset by d from the hole, the plate supports it on the far side, so
    (−M_y, M_x) should point along d.

    Returns per-direction angle errors [deg] and the mean cosine (the correlation).
    """
    errs, coss = [], []
    for i in range(n_dirs):
        phi = 2.0 * math.pi * i / n_dirs
        d = np.array([math.cos(phi), math.sin(phi)])
        _, info = env.reset(seed=i, options={"offset_mm": tuple(offset_mm * d), "tilt_deg": (0.0, 0.0)})
        ctl = AdmittanceController(COMPLIANT_M, B, env.substeps * env.sim.spec.physics_dt)
        target = np.array([0.0, 0.0, force, 0.0, 0.0, 0.0])
        ms = []
        for k in range(steps):
            _, _, _, _, info = env.step_pose(ctl.step(info[WRENCH_KEY], target))
            if k >= steps // 2:
                ms.append(info["wrench"][3:5])
        m = np.mean(ms, axis=0)
        v = np.array([-m[1], m[0]])
        c = float(v @ d / (np.linalg.norm(v) + 1e-12))
        coss.append(c)
        errs.append(math.degrees(math.acos(max(-1.0, min(1.0, c)))))
    return {"angle_error_deg": np.array(errs), "cos": np.array(coss), "mean_cos": float(np.mean(coss)),
            "sign_flips": int(np.sum(np.array(coss) < 0))}


def servo_stiffness_z(env, depths_um=(50.0, 100.0, 150.0), steps: int = 60) -> dict:
    """Vertical stiffness [N/m] of the position-controlled arm: command the TCP below the flat
    plate top by each depth (away from the hole) and read the settled contact force."""
    forces = []
    for d in depths_um:
        env.reset(seed=0, options={"offset_mm": (25.0, 0.0), "tilt_deg": (0.0, 0.0)})
        # go to touching (the start is init_height above the plate), then below by d
        drop = env.init_height + d * 1e-6
        n = int(math.ceil(drop / (0.5 * env.max_translation)))
        for _ in range(n):
            env.step_pose([0.0, 0.0, -drop / n, 0.0, 0.0, 0.0])
        for _ in range(steps):
            _, _, _, _, info = env.step_pose(np.zeros(6))
        forces.append(float(info["true_wrench"][2]))
    slope = np.polyfit(np.array(depths_um) * 1e-6, forces, 1)[0]
    return {"depths_um": list(depths_um), "forces_n": forces, "stiffness_n_per_m": float(slope)}
