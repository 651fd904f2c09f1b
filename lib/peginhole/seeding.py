"""The one seeding helper.

Call :func:`seed_everything` once per run (or per independent seed inside a run) and hand
the returned ``np.random.Generator`` -- or seeds drawn from it -- to simulators and envs.
Nothing else in the package seeds global state.

Besides the seeds, the arithmetic: :func:`pinned_kernels_env` is the environment the runner gives
every notebook process, so that machines of different CPU models run the same linear-algebra kernels.
"""

from __future__ import annotations

import os
import random
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from peginhole import paths


def seed_everything(seed: int, *, torch_threads: int | None = 1) -> np.random.Generator:
    """Seed python, numpy's legacy global RNG and torch; make torch deterministic.

    Args:
        seed: non-negative integer run seed.
        torch_threads: number of intra-op threads for torch (1 keeps CPU results
            bit-identical run to run); ``None`` leaves torch's setting alone.

    Returns:
        A fresh ``np.random.Generator`` seeded with ``seed`` for the caller to own.
    """
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    seed = int(seed)
    random.seed(seed)
    np.random.seed(seed % 2**32)
    os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
    os.environ.setdefault("TORCHINDUCTOR_CACHE_DIR", str(paths.TORCH_CACHE_DIR))  # not the system temp dir
    try:
        import torch
    except ImportError:  # torch is a pinned dependency; tolerate its absence for light use
        pass
    else:
        torch.manual_seed(seed)
        torch.use_deterministic_algorithms(True, warn_only=True)
        if torch_threads is not None:
            torch.set_num_threads(torch_threads)
    return np.random.default_rng(seed)


def spawn_seeds(seed: int, n: int) -> list[int]:
    """``n`` independent child seeds derived from ``seed`` (numpy SeedSequence)."""
    if n < 0:
        raise ValueError(f"n must be non-negative, got {n}")
    children = np.random.SeedSequence(seed).spawn(n)
    return [int(c.generate_state(1, dtype=np.uint32)[0]) for c in children]


BLAS_CORE = "Haswell"
"""OpenBLAS kernel family a notebook process is pinned to on a CPU with AVX2 and FMA (numpy's
OpenBLAS picks it itself on the project's AMD EPYC machine; on an AVX-512 CPU it would pick other
kernels whose sums differ in the last bits, and contact episodes amplify such bits into other results)"""


def cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> set[str]:
    """The CPU's feature flags from ``/proc/cpuinfo`` (empty where there is none, e.g. not Linux)."""
    try:
        text = cpuinfo.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return set()
    line = next((ln for ln in text.splitlines() if ln.startswith("flags")), "")
    return set(line.partition(":")[2].split())


def pinned_kernels_env(environ: Mapping[str, str] | None = None, flags: set[str] | None = None) -> dict[str, str]:
    """Variables to add to a process's environment before it imports numpy: ``OPENBLAS_CORETYPE`` =
    :data:`BLAS_CORE` where the CPU has AVX2 and FMA (``flags``; default: this CPU's) and the user has
    not set it (``environ``; default: ``os.environ``). Elsewhere nothing: forcing those kernels on a
    CPU without the instructions would crash, and such a CPU's results may differ in the last bits."""
    environ = os.environ if environ is None else environ
    flags = cpu_flags() if flags is None else flags
    if "OPENBLAS_CORETYPE" in environ or not {"avx2", "fma"} <= flags:
        return {}
    return {"OPENBLAS_CORETYPE": BLAS_CORE}
