"""Throughput of the 3D simulator (not a test: prints numbers for docs/sim3d.md).

For the single- and dual-peg scenes it reports:
  * bare ``stepSimulation`` rate (no Python per step), with the peg free and in contact;
  * env control steps/s for a contact-rich scripted insertion (admittance, eq. 1) and for
    random actions;
  * the overhead ratio  env step time / (substeps × bare step time).
It also prints the clearance audit table and the sensor's noise figures as modelled.

Run: ``.venv/bin/python benchmarks/bench_sim3d.py [--quick]``. Timings depend on the
machine and on whatever else runs on it; state that when quoting them.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from peginhole.envs.insert import InsertEnv
from peginhole.sim import audit


def bare_rate(env, n: int) -> float:
    """stepSimulation calls per second from the env's current state (state restored after)."""
    bc = env.sim.bc
    sid = bc.saveState()
    t = time.perf_counter()
    for _ in range(n):
        bc.stepSimulation()
    dt = time.perf_counter() - t
    bc.restoreState(sid)
    bc.removeState(sid)
    return n / dt


def contact_state(env, steps: int = 40):
    """Peg on the chamfer, pressed at 20 N with the compliant admittance setting."""
    env.reset(seed=0, options={"offset_mm": (0.6, 0.0), "tilt_deg": (0.5, 0.0)})
    from peginhole.control.impedance import AdmittanceController
    ctl = AdmittanceController(audit.COMPLIANT_M, audit.COMPLIANT_B, env.substeps * env.sim.spec.physics_dt)
    info = env._info(unsafe=False, success=False)
    for _ in range(steps):
        _, _, _, _, info = env.step_pose(ctl.step(info["wrench_tcp"], [0, 0, 20.0, 0, 0, 0]))
    return info


def bench_scene(pegs: int, quick: bool) -> dict:
    env = InsertEnv(pegs=pegs, clearance_mm=0.04, hole_depth_mm=20.0, ft_noise=True, max_steps=10**6,
                    terminate_on_unsafe=False)
    n_bare = 300 if quick else 2000
    out = {"pegs": pegs, "substeps": env.substeps}
    try:
        env.reset(seed=0)
        out["bare_free"] = bare_rate(env, n_bare)
        info = contact_state(env)
        out["contacts"] = len(env.sim.contacts())
        out["bare_contact"] = bare_rate(env, n_bare)
        # scripted, contact-rich insertion
        t = time.perf_counter()
        r = audit.admittance_insert(env, max_steps=60 if quick else 300,
                                    options={"offset_mm": (0.6, 0.0), "tilt_deg": (0.5, 0.0)},
                                    stop_depth_mm=1e9)
        dt = time.perf_counter() - t
        out["env_insert"] = r.steps / dt
        out["insert_depth_mm"] = r.depth_mm
        # random actions from a random start
        env.reset(seed=1)
        rng = np.random.default_rng(0)
        n = 60 if quick else 400
        t = time.perf_counter()
        for _ in range(n):
            env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        out["env_random"] = n / (time.perf_counter() - t)
    finally:
        env.close()
    out["overhead_insert"] = (1.0 / out["env_insert"]) / (out["substeps"] / out["bare_contact"])
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    print(f"# machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print("| scene | bare steps/s free | bare steps/s contact | contacts | env steps/s insert | "
          "env steps/s random | overhead env/(substeps x bare) |")
    print("|---|---|---|---|---|---|---|")
    for pegs in (1, 2):
        o = bench_scene(pegs, args.quick)
        print(f"| {pegs} peg{'s' if pegs > 1 else ''} | {o['bare_free']:.0f} | {o['bare_contact']:.0f} | "
              f"{o['contacts']} | {o['env_insert']:.0f} | {o['env_random']:.0f} | {o['overhead_insert']:.2f} |")
    print()
    print("# clearance audit (compliant admittance insertion, 8 mm deep hole, noise off)")
    rows = audit.clearance_audit(clearances_mm=(3.0, 1.0, 0.2, 0.04, 0.02), offsets_mm=(0.0, 0.3),
                                 tilts_deg=(0.0, 0.5, 1.0), hole_depth_mm=8.0, max_steps=150)
    print("| clearance [mm] | offset [mm] | tilt [deg] | inserted | max force [N] | max penetration [µm] | "
          "penetration / clearance |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['clearance_mm']:g} | {r['offset_mm']:g} | {r['tilt_deg']:g} | {r['inserted']} | "
              f"{r['max_force_n']:.1f} | {r['max_penetration_mm'] * 1e3:.2f} | {r['penetration_over_clearance']:.3f} |")
    worst = max(rows, key=lambda r: r["penetration_over_clearance"])
    print(f"\nworst: {worst['max_penetration_mm'] * 1e3:.2f} µm = {worst['penetration_over_clearance']:.2f} x clearance "
          f"at {worst['clearance_mm']} mm")
    env = InsertEnv(ft_noise=False, clearance_mm=1.0, hole_depth_mm=10.0)
    try:
        for off in (2.5, 1.5):
            o = audit.offset_information(env, offset_mm=off, n_dirs=12)
            print(f"offset information at {off} mm: mean cos {o['mean_cos']:.3f}, median angle error "
                  f"{np.median(o['angle_error_deg']):.1f} deg, sign flips {o['sign_flips']}/12")
    finally:
        env.close()


if __name__ == "__main__":
    main()
