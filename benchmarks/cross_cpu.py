"""Where results differ between CPUs, emulated on one machine: notebook 00's compliance-centre
episodes (§4, its committed parameters, every seed, both centres) in a child process per variant:

- ``native``: this CPU's own choices;
- ``pinned``: the notebook processes' environment (:func:`peginhole.seeding.pinned_kernels_env`);
- ``blas baseline``: OpenBLAS's SSE3 kernels (``OPENBLAS_CORETYPE=Prescott``), as on a CPU without AVX;
- ``libm without FMA``: glibc's maths functions without their AVX2/FMA variants (``GLIBC_TUNABLES``),
  as on a CPU without FMA.

Prints, per variant, how many episodes end at another depth and how many peak forces differ from
the native run (the depth is the trajectory; the peak force is read through ``np.linalg.norm``).
Run: ``.venv/bin/python benchmarks/cross_cpu.py`` (about a minute per variant).
"""

import json
import os
import subprocess
import sys

from peginhole import seeding

VARIANTS = {
    "native": {},
    "pinned": seeding.pinned_kernels_env({}),
    "blas baseline": {"OPENBLAS_CORETYPE": "Prescott"},
    "libm without FMA": {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-FMA4"},
}

CHILD = """
import json
from peginhole.experiments import sim_validation as sv
cfg = sv.Config()
out = [sv.rcc_episode(s, c, cfg.rcc_clearance_mm, cfg.hole_depth_mm, cfg.push_force_n, cfg.rcc_offset_mm,
                      cfg.rcc_tilt_deg, cfg.rcc_steps, cfg.rcc_goal_mm, cfg.rcc_rot_damping)
       for s in range(cfg.seeds) for c in ("tip", "wrist")]
print(json.dumps([[o["depth_mm"], o["peak_force_n"]] for o in out]))
"""


def episodes(extra: dict[str, str]) -> list[list[float]]:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "GLIBC_TUNABLES")}
    done = subprocess.run([sys.executable, "-c", CHILD], env={**env, **extra}, capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.splitlines()[-1])


def main() -> None:
    runs = {name: episodes(extra) for name, extra in VARIANTS.items()}
    ref = runs["native"]
    for name, out in runs.items():
        depth = sum(a[0] != b[0] for a, b in zip(out, ref))
        peak = sum(a[1] != b[1] for a, b in zip(out, ref))
        moved = max(abs(a[0] - b[0]) for a, b in zip(out, ref))
        print(f"{name:18s} {VARIANTS[name] or '(this CPU)'}: {depth}/{len(ref)} depths differ "
              f"(largest {moved:.2g} mm), {peak}/{len(ref)} peak forces differ")


if __name__ == "__main__":
    main()
