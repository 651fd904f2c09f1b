"""What the wrench of a flat press of the search scene carries (notebook 01, section 2).

A peg pressed on the plate beside the hole is carried on the crescent of its face outside the
hole, so the moment about the tip centre points "around" the offset. Whether the simulator
shows that depends on what shares the load: with a rigid plate top the joint servo's
Cartesian stiffness decides it, with the simulator's compliant top the contact does. This
module holds the readings that show it: moments about the tip from sensor readings, the
servo's stiffness at a press, presses on a rigid and a compliant top side by side, and the
quadrant means of a collection.

The functions take the notebook's config (:class:`peginhole.experiments.search_mlp.Config`)
for its scene and force loop. Units: SI (m, N, N m).
"""

from __future__ import annotations

import numpy as np

from peginhole.control.force_loop import MM, ForceLoop
from peginhole.learn import direction_mlp as dm
from peginhole.sim.arm3d import TOP_STIFFNESS
from peginhole.sim.rotations import matrix_to_rotvec


def sensor_to_tip(dataset: dm.DirectionDataset) -> float:
    """Distance from the sensor origin to the peg tip centre [m] recorded with a collection."""
    return float(dataset.meta["sensor_to_tip_m"])


def moments_about_tip(wrench: np.ndarray, lever: float) -> np.ndarray:
    """``(n, 2)`` moments ``[Mx, My]`` [N m] about the tip centre of a vertical tool, from sensor
    readings ``(n, 6)`` about the sensor origin ``lever`` [m] above it: ``M - r x F``, ``r = -lever e_z``."""
    w = np.atleast_2d(np.asarray(wrench, float))
    return np.column_stack([w[:, 3] - lever * w[:, 1], w[:, 4] + lever * w[:, 0]])


def flat_press_rows(offsets: np.ndarray, cfg) -> list[dict]:
    """Why a flat press does (or does not) carry the support's geometry: each offset [m] is
    pressed twice with the sensor noise off, on a rigid plate top and on the simulator's
    compliant one. Per press: the cosine between the moment about the tip, (-My, Mx), and the
    offset (+1: the load sits on the crescent on the far side from the hole); the load centroid
    about the tip, (-My, Mx) / Fz [mm]; the centroid that the joint servo's stiffness predicts,
    ``K (commanded - measured TCP pose)`` with ``K = Lambda w^2`` (a rigid contact cannot
    move the peg, so the sensor reads what the servo spring pushes with); the share of the
    normal force on the most loaded contact point; the top's penetration [µm]."""
    rows = []
    for label, top in (("rigid", 0.0), ("compliant", TOP_STIFFNESS)):
        env = cfg.scene(top)(sensor=None)
        try:
            loop = ForceLoop(env, cfg.press())
            for off in np.atleast_2d(np.asarray(offsets, float)):
                info = loop.touch_down(off, seed=0)
                sim = env.sim
                w = info["wrench_tcp"]
                p, R = sim.tcp_pose()
                push = -sim.cartesian_stiffness() @ np.concatenate(
                    [sim.pos_cmd - p, matrix_to_rotvec(sim.rot_cmd @ R.T)])  # on the peg, about the TCP
                cen, cen_k = np.array([-w[4], w[3]]) / w[2], np.array([-push[4], push[3]]) / push[2]
                fn = np.array([c[2] for c in sim.contacts() if c[3] <= 0.0])
                rows.append({"offset [mm]": f"({off[0] / MM:+.1f}, {off[1] / MM:+.1f})", "top": label,
                             "cos(moment, offset)": float(cen @ off / (np.linalg.norm(cen) * np.linalg.norm(off))),
                             "load centroid [mm]": f"({cen[0] / MM:+.1f}, {cen[1] / MM:+.1f})",
                             "servo's prediction [mm]": f"({cen_k[0] / MM:+.1f}, {cen_k[1] / MM:+.1f})",
                             "largest point's share": float(fn.max() / fn.sum()) if fn.sum() > 0 else float("nan"),
                             "top penetration [µm]": float(sim.max_top_penetration * 1e6)})
        finally:
            env.close()
    return rows


def servo_stiffness_summary(cfg) -> dict:
    """The joint servo's Cartesian stiffness at a flat press beside the hole (the search scene):
    the z-tilt couplings K_rx,z / K_zz and K_ry,z / K_zz [m], K_zz [N/m] and the tilt
    stiffnesses K_rx,rx, K_ry,ry [N m/rad]."""
    env = cfg.scene()(sensor=None)
    try:
        ForceLoop(env).touch_down(np.array([5.0, 5.0]) * MM, seed=0)
        K = env.sim.cartesian_stiffness()
    finally:
        env.close()
    return {"K_rx,z / K_zz [mm]": float(K[3, 2] / K[2, 2] / MM), "K_ry,z / K_zz [mm]": float(K[4, 2] / K[2, 2] / MM),
            "K_zz [N/m]": float(K[2, 2]), "K_rx,rx [N m/rad]": float(K[3, 3]), "K_ry,ry [N m/rad]": float(K[4, 4])}


QUADRANTS = ("(+,+)", "(-,+)", "(-,-)", "(+,-)")


def quadrant_moment_table(dataset: dm.DirectionDataset) -> list[dict]:
    """Mean moments per open quadrant of ``(Px, Py)``, about the sensor and about the tip, with
    the signs an ideal crescent support predicts (``Mx ~ +Py``, ``My ~ -Px`` about the tip)."""
    tip = moments_about_tip(dataset.wrench, sensor_to_tip(dataset))
    px, py = dataset.column("Px"), dataset.column("Py")
    rows = []
    for name, sx, sy in zip(QUADRANTS, (1, -1, -1, 1), (1, 1, -1, -1)):
        m = (np.sign(px) == sx) & (np.sign(py) == sy)
        mt = tip[m].mean(axis=0)
        rows.append({"quadrant (Px, Py)": name, "samples": int(m.sum()),
                     "Mx sensor [N m]": float(dataset.column("Mx")[m].mean()),
                     "My sensor [N m]": float(dataset.column("My")[m].mean()),
                     "Mx tip [N m]": float(mt[0]), "My tip [N m]": float(mt[1]),
                     "ideal signs (Mx, My) tip": f"({'+' if sy > 0 else '-'}, {'-' if sx > 0 else '+'})",
                     "tip signs match": bool(np.sign(mt[0]) == sy and np.sign(mt[1]) == -sx)})
    return rows
