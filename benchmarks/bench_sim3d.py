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

import audit  # benchmarks/audit.py, beside this script
import numpy as np

from peginhole.envs.insert import InsertEnv


class StepTimer:
    """Times every ``stepSimulation`` call the env makes (benchmark only: wraps the client)."""

    def __init__(self, env):
        self.bc = env.sim.bc
        self.times: list[float] = []
        self._orig = self.bc.stepSimulation

        def timed():
            t = time.perf_counter()
            self._orig()
            self.times.append(time.perf_counter() - t)

        self.bc.stepSimulation = timed

    def take(self) -> float:
        """Mean seconds per bare step since the last call."""
        m = float(np.mean(self.times)) if self.times else float("nan")
        self.times = []
        return m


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
    out = {"pegs": pegs, "substeps": env.substeps}
    try:
        timer = StepTimer(env)
        # random actions from the start pose: mostly free motion, some plate contact
        env.reset(seed=1)
        rng = np.random.default_rng(0)
        n = 60 if quick else 400
        timer.take()
        t = time.perf_counter()
        for _ in range(n):
            env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        out["env_random"] = n / (time.perf_counter() - t)
        out["bare_random"] = 1.0 / timer.take()
        # scripted, contact-rich insertion: chamfer, then sliding along the wall
        t = time.perf_counter()
        r = audit.admittance_insert(env, max_steps=60 if quick else 300,
                                    options={"offset_mm": (0.6, 0.0), "tilt_deg": (0.5, 0.0)},
                                    stop_depth_mm=1e9)
        dt = time.perf_counter() - t
        out["bare_insert"] = 1.0 / timer.take()
        out["contacts"] = len(env.sim.contacts())
        out["env_insert"] = r.steps / dt
        out["insert_depth_mm"] = r.depth_mm
    finally:
        env.close()
    out["overhead_insert"] = (1.0 / out["env_insert"]) / (out["substeps"] / out["bare_insert"])
    out["overhead_random"] = (1.0 / out["env_random"]) / (out["substeps"] / out["bare_random"])
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    print(f"# machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print("| scene | workload | bare stepSimulation/s | env control steps/s | substeps | "
          "overhead env/(substeps x bare) |")
    print("|---|---|---|---|---|---|")
    for pegs in (1, 2):
        o = bench_scene(pegs, args.quick)
        name = f"{pegs} peg{'s' if pegs > 1 else ''}"
        print(f"| {name} | random actions | {o['bare_random']:.0f} | {o['env_random']:.0f} | {o['substeps']} | "
              f"{o['overhead_random']:.2f} |")
        print(f"| {name} | admittance insertion (contact, {o['contacts']} contact points at the end) | "
              f"{o['bare_insert']:.0f} | {o['env_insert']:.0f} | {o['substeps']} | {o['overhead_insert']:.2f} |")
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
