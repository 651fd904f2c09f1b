"""The data-collection stage of paper 000 (Section III-A-2) on the 3D simulator.

:func:`collect_dataset`: the arm is *reset* to each grid offset just above the plate (no
driving across it), the force loop (:class:`peginhole.control.force_loop.ForceLoop`) presses
until the force has settled, and the sensor wrench (noise model on) is recorded; rows of the
grid run in parallel processes and every point has its own seed (:func:`point_seed`), so the
result does not depend on how the grid was split. The scene comes from the caller (``scene``, e.g.
:func:`peginhole.envs.insert.search_env`): the control layer builds no environment of its own.

Units: SI (m, N, N m).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from peginhole.config import ParameterError
from peginhole.control.force_loop import MM, ForceLoop, PressSettings
from peginhole.learn import direction_mlp as dm
from peginhole.progress import Progress


def point_seed(seed: int, index: int) -> int:
    """Seed of one grid point: independent of how the grid is split between processes."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1, dtype=np.uint32)[0])


def collect_points(offsets: np.ndarray, indices: np.ndarray, *, seed: int, press: PressSettings,
                   scene: Callable, env_kwargs: dict) -> dict:
    """Press at each offset [m] (one reset each) in ``scene(**env_kwargs)`` and read the settled
    wrench.

    Returns arrays: ``wrench`` (n, 6) [N, N m], ``position`` (n, 3) [m] (commanded Px, Py;
    measured Pz of the tip relative to the plate top), ``settle_steps`` (n,), ``settled`` (n,),
    ``measured_xy`` (n, 2) [m], ``max_fz`` (n,) [N], ``lever`` (n,) sensor origin to tip [m].
    """
    env = scene(**env_kwargs)
    try:
        loop = ForceLoop(env, press)
        n = len(offsets)
        out = {"wrench": np.empty((n, 6)), "position": np.empty((n, 3)), "settle_steps": np.empty(n, int),
               "settled": np.empty(n, bool), "measured_xy": np.empty((n, 2)), "max_fz": np.empty(n),
               "lever": np.full(n, env.sim.tcp_offset)}
        for i, (off, idx) in enumerate(zip(offsets, indices)):
            loop.touch_down(off, seed=point_seed(seed, idx))
            out["wrench"][i] = loop.wrench
            out["position"][i] = (off[0], off[1], loop.tip_z)
            out["settle_steps"][i] = len(loop.fz_trace)
            out["settled"][i] = loop.settled
            out["measured_xy"][i] = loop.offset
            out["max_fz"][i] = max(loop.fz_trace)
        return out
    finally:
        env.close()


def collect_dataset(seed: int, half_range: float, spacing: float, press: PressSettings, scene: Callable,
                    env_kwargs: dict, n_jobs: int = 1, progress: bool = True) -> dict:
    """The data-collection stage of Section III-A-2 over the square grid, rows in parallel.

    Args:
        seed: collection seed (sensor noise of every point is derived from it and the point).
        half_range, spacing: the grid [m] (:func:`peginhole.learn.direction_mlp.grid_offsets`).
        press: the force loop.
        scene: builds the scene in each process (picklable, e.g.
            :func:`peginhole.envs.insert.search_env`), called with ``env_kwargs``.
        n_jobs: processes; rows are dealt out in ``4 * n_jobs`` chunks.

    Returns a dict with ``dataset`` (:class:`~peginhole.learn.direction_mlp.DirectionDataset`)
    and the per-point diagnostics of :func:`collect_points`.
    """
    import joblib

    if not callable(scene):
        raise ParameterError(f"scene = {scene!r} must be a function that builds the scene (envs.insert.search_env)")
    xy = dm.grid_offsets(half_range, spacing)
    n_side = int(round(math.sqrt(len(xy))))
    rows = np.arange(len(xy)).reshape(n_side, n_side)
    # a few chunks per process balance the load; small grids get one per process (each chunk
    # builds its own scene, ~0.5 s)
    n_chunks = max(1, min(n_side, int(n_jobs) * (4 if len(xy) > 1000 else 1)))
    chunks = [c.ravel() for c in np.array_split(rows, n_chunks)]
    job = joblib.delayed(collect_points)
    calls = [job(xy[c], c, seed=seed, press=press, scene=scene, env_kwargs=env_kwargs) for c in chunks]
    bar = Progress(len(xy), f"collect seed {seed}", disable=not progress, mininterval=2.0)
    parts = []
    if n_jobs == 1:
        for call, c in zip(calls, chunks):
            fn, args, kwargs = call
            parts.append(fn(*args, **kwargs))
            bar.update(len(c))
    else:
        par = joblib.Parallel(n_jobs=int(n_jobs), backend="loky", return_as="generator")
        for part, c in zip(par(calls), chunks):
            parts.append(part)
            bar.update(len(c))
    bar.close()
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    meta = {"seed": int(seed), "grid_half_range_m": float(half_range), "grid_spacing_m": float(spacing),
            "force_target_n": press.force_target, "force_band_n": press.force_band,
            "steady_steps": press.steady_steps, "damping_z_n_s_per_m": press.damping_z,
            "ft_noise": str(bool(env_kwargs.get("ft_noise", True))),
            "clearance_m": env_kwargs.get("clearance_mm", 1.0) * MM,
            "peg_diameter_m": env_kwargs.get("peg_diameter_mm", 30.0) * MM,
            "sensor_to_tip_m": float(out["lever"][0]),
            "frame": "robot base frame; moments about the F/T sensor origin; P relative to the hole centre"}
    out["dataset"] = dm.DirectionDataset.from_samples(out["wrench"], out["position"], meta=meta)
    return out
