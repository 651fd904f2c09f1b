"""Throughput of the 3D simulator (not a test: prints numbers for docs/sim3d.md).

Two modes:

``python benchmarks/bench_sim3d.py [--quick]`` prints, for the single- and dual-peg scenes,
  * bare ``stepSimulation`` rate (no Python per step), with the peg free and in contact;
  * env control steps/s for a contact-rich scripted insertion (admittance, eq. 1) and for
    random actions;
  * the overhead ratio  env step time / (substeps × bare step time);
and the clearance audit table and the sensor's offset information.

``python benchmarks/bench_sim3d.py --table [--physics-dt S ...]`` measures env steps/s per
phase of an insertion (free, mouth 0-3 mm, bore 5-30 mm, pressing at the floor, wedged) for
one and two pegs at 0.04 and 0.02 mm clearance, with the overhead ratio per phase, and the
speed-up of 2 Dask workers over 1 on a small seed-parallel workload. It writes
``benchmarks/bench_sim3d.json`` and replaces the generated block of ``docs/sim3d.md``. All
figures of one table come from one run, so their ratios are comparable; absolute rates depend
on the machine and on whatever else runs on it.
"""

from __future__ import annotations

import argparse
import inspect
import json
import logging
import os
import platform
import time
from pathlib import Path

import audit  # benchmarks/audit.py, beside this script
import numpy as np

from peginhole.control.impedance import AdmittanceController
from peginhole.envs.insert import InsertEnv
from peginhole.sim import arm3d

REPO = Path(__file__).resolve().parents[1]
JSON_PATH = REPO / "benchmarks" / "bench_sim3d.json"
DOC_PATH = REPO / "docs" / "sim3d.md"
DOC_START = "<!-- bench-phases:start -->"
DOC_END = "<!-- bench-phases:end -->"
PHASES = ("free", "mouth", "bore", "floor", "wedged")
PHASE_TEXT = {"free": "free", "mouth": "mouth 0–3 mm", "bore": "bore 5–30 mm",
              "floor": "pressing at the floor", "wedged": "wedged"}
HOLE_DEPTH_MM = 32.0  # [mm] deep enough for a 5-30 mm bore phase, shallow enough to reach the floor
DEFAULT_PHYSICS_DT = getattr(arm3d, "PHYSICS_DT", arm3d.SimSpec().physics_dt)  # [s] the env's default
ENV_TAKES_PHYSICS_DT = "physics_dt" in inspect.signature(InsertEnv).parameters


def make_env(physics_dt: float | None = None, **kw) -> InsertEnv:
    """An InsertEnv at physics step ``physics_dt`` [s] (None: the env's default), through the
    env's ``physics_dt`` argument where it has one, else through ``SimSpec(physics_dt=...)``."""
    if physics_dt is not None:
        if ENV_TAKES_PHYSICS_DT:
            kw["physics_dt"] = physics_dt
        else:
            kw["sim_spec"] = arm3d.SimSpec(physics_dt=physics_dt)
    return InsertEnv(**kw)


class StepTimer:
    """Times every ``stepSimulation`` call the env makes (benchmark only: wraps the sim's bound
    step function, or the client's method for a sim that calls it directly)."""

    def __init__(self, env):
        self.times: list[float] = []
        owner, name = (env.sim, "_step") if hasattr(env.sim, "_step") else (env.sim.bc, "stepSimulation")
        orig = getattr(owner, name)

        def timed(*a, **k):
            t = time.perf_counter()
            orig(*a, **k)
            self.times.append(time.perf_counter() - t)

        setattr(owner, name, timed)

    def take(self) -> float:
        """Mean seconds per bare step since the last call."""
        m = float(np.mean(self.times)) if self.times else float("nan")
        self.times = []
        return m


def contact_state(env, steps: int = 40):
    """Peg on the chamfer, pressed at 20 N with the compliant admittance setting."""
    env.reset(seed=0, options={"offset_mm": (0.6, 0.0), "tilt_deg": (0.5, 0.0)})
    ctl = AdmittanceController(audit.COMPLIANT_M, audit.COMPLIANT_B, env.substeps * env.sim.spec.physics_dt)
    info = env._info(unsafe=False, success=False)
    for _ in range(steps):
        _, _, _, _, info = env.step_pose(ctl.step(info["wrench_tcp"], [0, 0, 20.0, 0, 0, 0]))
    return info


def bench_scene(pegs: int, quick: bool) -> dict:
    env = make_env(None, pegs=pegs, clearance_mm=0.04, hole_depth_mm=20.0, ft_noise=True, max_steps=10**6,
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


# ------------------------------------------------------------------------- phase table
def _phase_of(depth_mm: float, in_contact: bool) -> str | None:
    if depth_mm < 0.0 and not in_contact:
        return "free"
    if 0.0 <= depth_mm < 3.0 and in_contact:
        return "mouth"
    if 5.0 <= depth_mm < 30.0:
        return "bore"
    return None


def _stalled(depths: list[float], window: int = 20, tol_mm: float = 0.02) -> bool:
    """The depth advanced less than ``tol_mm`` over the last ``window`` control steps."""
    return len(depths) > window and depths[-1] - depths[-1 - window] < tol_mm


class PhaseClock:
    """Wall time, bare stepSimulation time and steps per phase."""

    def __init__(self, env):
        self.env = env
        self.timer = StepTimer(env)
        self.acc = {p: {"steps": 0, "env_s": 0.0, "bare_s": 0.0, "contacts": []} for p in PHASES}

    def step(self, delta, phase_fn):
        self.timer.times = []
        t = time.perf_counter()
        out = self.env.step_pose(delta)
        dt = time.perf_counter() - t
        bare = float(np.sum(self.timer.times))
        contacts = len(self.env.sim.contacts())  # outside the timed window
        phase = phase_fn(out[4], contacts)
        if phase is not None:
            a = self.acc[phase]
            a["steps"] += 1
            a["env_s"] += dt
            a["bare_s"] += bare
            a["contacts"].append(contacts)
        return out[4]


def bench_phases(pegs: int, clearance_mm: float, physics_dt: float, *, max_free: int = 40,
                 max_floor: int = 25, max_wedged: int = 25, max_steps: int = 400) -> dict:
    """Env steps/s per phase of (a) a compliant admittance insertion from 8 mm above the hole
    down to the floor and on pressing there, and (b) a 2°-tilted insertion with a stiff
    rotational setting that wedges the peg(s) in the mouth (as the jamming test does)."""
    env = make_env(physics_dt, pegs=pegs, clearance_mm=clearance_mm, hole_depth_mm=HOLE_DEPTH_MM,
                   ft_noise=True, max_steps=10**6, terminate_on_unsafe=False, init_height_mm=8.0)
    clock = PhaseClock(env)
    floor_mm = HOLE_DEPTH_MM - 0.3
    target = np.array([0.0, 0.0, audit.PUSH_FORCE, 0.0, 0.0, 0.0])
    control_dt = env.substeps * env.sim.spec.physics_dt
    out = {"pegs": pegs, "clearance_mm": clearance_mm, "physics_dt": env.sim.spec.physics_dt,
           "substeps": env.substeps, "hole_depth_mm": HOLE_DEPTH_MM}
    try:
        # (a) free fall onto the chamfer, mouth, bore, floor
        _, info = env.reset(seed=0, options={"offset_mm": (0.3, 0.0), "tilt_deg": (0.3, 0.0)})
        ctl = AdmittanceController(audit.COMPLIANT_M, audit.COMPLIANT_B, control_dt)
        n_free = n_floor = n_stuck = 0
        depths_a: list[float] = []

        def phase_a(inf, contacts):
            nonlocal n_free, n_floor, n_stuck
            depths_a.append(inf["depth_mm"])
            if inf["depth_mm"] >= floor_mm:
                n_floor += 1
                return "floor"
            p = _phase_of(inf["depth_mm"], contacts > 0)
            if p == "free":
                n_free += 1
                if n_free > max_free:
                    return None
            if p == "bore" and _stalled(depths_a):  # stuck in the bore: wedged, not sliding
                out["wedged_in_bore_mm"] = inf["depth_mm"]
                n_stuck += 1
                return "wedged"
            return p

        for k in range(max_steps):
            info = clock.step(ctl.step(info[audit.WRENCH_KEY], target), phase_a)
            if n_floor >= max_floor or n_stuck >= max_wedged:
                break
        out["reached_depth_mm"] = info["depth_mm"]
        out["steps_a"] = k + 1
        # (b) wedged: stiff rotational setting from a 2° tilt; time the steps once the depth stalls
        _, info = env.reset(seed=0, options={"offset_mm": (0.0, 0.0), "tilt_deg": (2.0, 0.0)})
        ctl = AdmittanceController(audit.COMPLIANT_M, audit.COMPLIANT_B, control_dt,
                                   K=(0, 0, 0, 1000.0, 1000.0, 1000.0))
        depths: list[float] = []
        n_wedged = 0

        def phase_b(inf, contacts):
            nonlocal n_wedged
            depths.append(inf["depth_mm"])
            if _stalled(depths) and contacts > 0 and 0.3 < inf["depth_mm"] < 5.0:
                n_wedged += 1
                return "wedged"
            return None

        for _ in range(250):
            info = clock.step(ctl.step(info[audit.WRENCH_KEY], target), phase_b)
            if n_wedged >= max_wedged:
                break
        out["wedged_depth_mm"] = info["depth_mm"]
    finally:
        env.close()
    for p, a in clock.acc.items():
        if a["steps"] == 0:
            out[p] = None
            continue
        out[p] = {"steps": a["steps"], "env_steps_per_s": a["steps"] / a["env_s"],
                  "bare_steps_per_s": a["steps"] * env.substeps / a["bare_s"] if a["bare_s"] else None,
                  "overhead": a["env_s"] / a["bare_s"] if a["bare_s"] else None,
                  "contacts_median": float(np.median(a["contacts"]))}
    return out


# ------------------------------------------------------------------------- 2 vs 1 Dask worker
def seed_workload(seed: int, physics_dt: float | None = None) -> tuple[float, float]:
    """One seed of a small seed-parallel job: a compliant single-peg insertion into a 0.04 mm
    fit from a seeded random start; returns the depth reached [mm] and the CPU time it took [s]."""
    t = time.process_time()
    env = make_env(physics_dt, clearance_mm=0.04, hole_depth_mm=10.0, ft_noise=True,
                   terminate_on_unsafe=False, init_offset_mm=0.4, init_tilt_deg=0.5)
    try:
        env.reset(seed=seed)
        r = audit.admittance_insert(env, max_steps=60, seed=seed, stop_depth_mm=1e9,
                                    options=None)
        return r.depth_mm, time.process_time() - t
    finally:
        env.close()


def bench_workers(seeds: int = 8, physics_dt: float | None = None) -> dict:
    """Wall time of ``seeds`` independent seeds on a LocalCluster of 1 and of 2 worker
    processes (1 thread each), through the backend the notebooks use."""
    import cloudpickle
    from distributed import LocalCluster

    from peginhole import cluster

    cloudpickle.register_pickle_by_value(audit)  # benchmarks/ is not on the workers' path

    out = {"seeds": seeds}
    results = {}
    for n in (1, 2):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                          silence_logs=logging.CRITICAL) as lc:
            cluster.map_calls(lc.scheduler_address, seed_workload, [{"seed": 0}],
                              shared={"physics_dt": physics_dt})  # warm up: imports on the workers
            t = time.perf_counter()
            results[n] = cluster.map_calls(lc.scheduler_address, seed_workload,
                                           [{"seed": s} for s in range(1, seeds + 1)],
                                           shared={"physics_dt": physics_dt})
            out[f"wall_s_{n}"] = time.perf_counter() - t
            # CPU seconds the tasks got per wall second: how many cores the run really had
            out[f"cores_used_{n}"] = sum(c for _, c in results[n]) / out[f"wall_s_{n}"]
            results[n] = [d for d, _ in results[n]]
            cluster.connect(lc.scheduler_address).close()
    out["speedup_2_over_1"] = out["wall_s_1"] / out["wall_s_2"]
    out["identical_results"] = results[1] == results[2]
    return out


def _fmt(x, digits=0):
    return "–" if x is None else f"{x:,.{digits}f}"


def phase_markdown(data: dict) -> str:
    """The generated block of docs/sim3d.md."""
    m = data["machine"]
    lines = [
        f"Generated by `python benchmarks/bench_sim3d.py --table` on {data['date']} ({m['cpus']} cores, "
        f"load average {m['load_before']:.1f} before and {m['load_after']:.1f} after the run, "
        f"pybullet {m['pybullet']}, {data['total_s']:.0f} s); the numbers are in `benchmarks/bench_sim3d.json`.",
        "",
        "Env control steps per second of wall time, one process, sensor noise on, by phase of an insertion "
        f"into a {HOLE_DEPTH_MM:g} mm blind hole (compliant admittance setting of `sim/audit.py`, 20 N, from a "
        "0.3 mm, 0.3° start 8 mm above the plate; *wedged*: steps whose depth advanced < 0.02 mm over the last 20, "
        "from a 2° tilt with a stiff rotational setting (stalled in the mouth) and from the insertion if it "
        "stalled in the bore). In brackets: the "
        "overhead ratio env step time / (substeps × bare `stepSimulation` time); 1.0 means all time is in Bullet.",
        "",
        "| scene | physics step | substeps | " + " | ".join(PHASE_TEXT[p] for p in PHASES) + " |",
        "|---|---|---|" + "---|" * len(PHASES),
    ]
    for r in data["scenes"]:
        cells = []
        for p in PHASES:
            c = r[p]
            cells.append("–" if c is None else f"{_fmt(c['env_steps_per_s'])} ({_fmt(c['overhead'], 2)})")
        name = f"{r['pegs']} peg{'s' if r['pegs'] > 1 else ''}, {r['clearance_mm']:g} mm"
        lines.append(f"| {name} | {r['physics_dt'] * 1e3:g} ms | {r['substeps']} | " + " | ".join(cells) + " |")
    lines += ["", "Contact points (median over the phase's steps) and steps measured per phase:", "",
              "| scene | physics step | " + " | ".join(PHASE_TEXT[p] for p in PHASES) + " |",
              "|---|---|" + "---|" * len(PHASES)]
    for r in data["scenes"]:
        cells = ["–" if r[p] is None else f"{r[p]['contacts_median']:.0f} pts, {r[p]['steps']} steps" for p in PHASES]
        name = f"{r['pegs']} peg{'s' if r['pegs'] > 1 else ''}, {r['clearance_mm']:g} mm"
        lines.append(f"| {name} | {r['physics_dt'] * 1e3:g} ms | " + " | ".join(cells) + " |")
    missing = [(r, p) for r in data["scenes"] for p in ("floor", "wedged") if r[p] is None]
    for r in data["scenes"]:
        if r.get("wedged_in_bore_mm") is not None:
            lines += ["", f"{r['pegs']} peg(s) at {r['clearance_mm']:g} mm, {r['physics_dt'] * 1e3:g} ms: the "
                      f"insertion stalled in the bore (at {r['wedged_in_bore_mm']:.1f} mm); those steps count as wedged."]
    for r, p in missing:
        lines.append("")
        lines.append(f"{r['pegs']} peg(s) at {r['clearance_mm']:g} mm, {r['physics_dt'] * 1e3:g} ms: no "
                     f"'{PHASE_TEXT[p]}' steps (the insertion reached {r['reached_depth_mm']:.1f} mm in "
                     f"{r['steps_a']} steps; the tilted start ended at {r['wedged_depth_mm']:.1f} mm"
                     + (", inserted past the mouth" if p == "wedged" and r["wedged_depth_mm"] >= 3.0 else "") + ").")
    w = data.get("workers")
    if w:
        lines += ["", f"Seed-parallel speed-up through the Dask backend (`peginhole.cluster`, a `LocalCluster` "
                  f"of worker processes with 1 thread each; {w['seeds']} seeds of a 60-step single-peg insertion): "
                  f"1 worker {w['wall_s_1']:.1f} s, 2 workers {w['wall_s_2']:.1f} s, **speed-up "
                  f"{w['speedup_2_over_1']:.2f}×** on this {m['cpus']}-core machine; results identical: "
                  f"{w['identical_results']}. The tasks' CPU time per wall second (the cores they actually got "
                  f"beside the machine's other load): {w['cores_used_1']:.2f} with 1 worker, "
                  f"{w['cores_used_2']:.2f} with 2."]
    return "\n".join(lines) + "\n"


def write_doc_block(text: str, path: Path = DOC_PATH) -> None:
    """Replace the text between the benchmark's marker comments in docs/sim3d.md."""
    doc = path.read_text(encoding="utf-8")
    if DOC_START not in doc or DOC_END not in doc:
        raise SystemExit(f"{path}: markers {DOC_START} / {DOC_END} not found")
    head, rest = doc.split(DOC_START, 1)
    tail = rest.split(DOC_END, 1)[1]
    path.write_text(head + DOC_START + "\n" + text + DOC_END + tail, encoding="utf-8")


def table(physics_dts: list[float], workers: bool) -> dict:
    import pybullet

    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    scenes = []
    # the physics steps of one scene back to back, so that their comparison sees the same load
    for pegs in (1, 2):
        for clearance in (0.04, 0.02):
            for dt in physics_dts:
                r = bench_phases(pegs, clearance, dt)
                r["load"] = os.getloadavg()[0]
                scenes.append(r)
                print(f"{pegs} peg(s) {clearance} mm {dt * 1e3:g} ms: " + ", ".join(
                    f"{p} {_fmt(r[p] and r[p]['env_steps_per_s'])}" for p in PHASES), flush=True)
    scenes.sort(key=lambda r: (r["physics_dt"], r["pegs"], -r["clearance_mm"]))
    data = {"date": time.strftime("%Y-%m-%d"), "scenes": scenes,
            "env_physics_dt_argument": ENV_TAKES_PHYSICS_DT}
    if workers:
        data["workers"] = bench_workers(physics_dt=physics_dts[0])
        print(f"2 vs 1 workers: {data['workers']}", flush=True)
    data["total_s"] = time.perf_counter() - t0
    data["machine"] = {"cpus": os.cpu_count(), "load_before": load0, "load_after": os.getloadavg()[0],
                       "processor": platform.processor() or platform.machine(),
                       "python": platform.python_version(),
                       "pybullet": getattr(pybullet, "__version__", None) or "3.2.7"}
    return data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="shorter workloads (default mode only)")
    ap.add_argument("--table", action="store_true",
                    help="per-phase table for docs/sim3d.md and benchmarks/bench_sim3d.json")
    ap.add_argument("--physics-dt", type=float, nargs="+", default=[DEFAULT_PHYSICS_DT], metavar="S",
                    help=f"physics step(s) [s] for --table (default: the env's, {DEFAULT_PHYSICS_DT:g})")
    ap.add_argument("--no-workers", action="store_true", help="skip the 2-vs-1 Dask worker speed-up")
    ap.add_argument("--no-write", action="store_true", help="print only; leave the JSON and docs alone")
    ap.add_argument("--render", action="store_true",
                    help="rewrite the docs/sim3d.md block from benchmarks/bench_sim3d.json without measuring")
    args = ap.parse_args()
    if args.render:
        write_doc_block(phase_markdown(json.loads(JSON_PATH.read_text())))
        return
    if args.table:
        if not ENV_TAKES_PHYSICS_DT:
            print("note: InsertEnv has no physics_dt argument here; the physics step goes in through "
                  "SimSpec(physics_dt=...)", flush=True)
        data = table(args.physics_dt, not args.no_workers)
        text = phase_markdown(data)
        print(text)
        if not args.no_write:
            JSON_PATH.write_text(json.dumps(data, indent=1) + "\n")
            write_doc_block(text)
            print(f"wrote {JSON_PATH.relative_to(REPO)} and the block of {DOC_PATH.relative_to(REPO)}")
        return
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
        for off in (2.5, 1.0):  # flat beside the hole; the rim on the chamfer's rigid cone
            o = audit.offset_information(env, offset_mm=off, n_dirs=12)
            print(f"offset information at {off} mm: mean cos {o['mean_cos']:.3f}, median angle error "
                  f"{np.median(o['angle_error_deg']):.1f} deg, sign flips {o['sign_flips']}/12")
    finally:
        env.close()


if __name__ == "__main__":
    main()
