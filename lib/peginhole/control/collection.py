"""The data-collection stage of paper 000 (Section III-A-2) on the 3D simulator.

:func:`collect_dataset`: one collection *session* over the square grid. The arm is *reset* to
each grid offset just above the plate (no driving across it), the force loop
(:class:`peginhole.control.force_loop.ForceLoop`) presses until the force has settled, and the
sensor wrench is recorded. The measurement-error model
(:class:`peginhole.control.measurement.MeasurementErrors`) is drawn once per session: one tare
and the drift since it (each press reads with the offset its time in the paper's raster gives),
a tilt of the tool per press, and one error of the estimated hole centre (every press happens
at its commanded offset plus that error and is labelled by the commanded offset). Rows of the
grid run in parallel processes; every draw is made up front and every point has its own sensor
seed (:func:`point_seed`), so the result does not depend on how the grid was split.

The scene comes from the caller: ``env_factory(sensor=...)`` builds it with the sensor figures
of the error model (e.g. a ``functools.partial`` of :func:`peginhole.envs.insert.search_env`).

Units: SI (m, N, N m).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from peginhole.config import ParameterError
from peginhole.control.force_loop import MM, ForceLoop, PressSettings
from peginhole.control.measurement import MeasurementErrors
from peginhole.learn import direction_mlp as dm
from peginhole.progress import Progress

SESSION_STREAM = 7  # child stream of a collection seed for its session's error draws


def point_seed(seed: int, index: int) -> int:
    """Seed of one grid point: independent of how the grid is split between processes."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1, dtype=np.uint32)[0])


def collect_points(env_factory: Callable, sensor, offsets: np.ndarray, indices: np.ndarray, *, seed: int,
                   press: PressSettings, tilt: np.ndarray, sensor_offset: np.ndarray) -> dict:
    """Press at each true offset [m] (one reset each, tool tilted by ``tilt`` (n, 2) [rad], the
    sensor reading with ``sensor_offset`` (n, 6) [N, N m], not tared) and read the settled
    wrench.

    Returns arrays: ``wrench`` (n, 6) [N, N m] (the sensor's reading), ``true_wrench`` (n, 6)
    (the error-free wrench at the sensor origin, for checks), ``tip_z`` (n,) [m] (measured tip height
    relative to the plate top), ``settle_steps`` (n,), ``settled`` (n,), ``measured_xy`` (n, 2)
    [m], ``max_fz`` (n,) [N], ``tilt_measured`` (n, 2) [rad], and the scene's ``lever`` (sensor
    origin to tip), ``clearance`` and ``peg_diameter`` (n,) [m].
    """
    env = env_factory(sensor=sensor)
    try:
        loop = ForceLoop(env, press)
        n = len(offsets)
        out = {"wrench": np.empty((n, 6)), "true_wrench": np.empty((n, 6)), "tip_z": np.empty(n),
               "settle_steps": np.empty(n, int),
               "settled": np.empty(n, bool), "measured_xy": np.empty((n, 2)), "max_fz": np.empty(n),
               "tilt_measured": np.empty((n, 2)), "lever": np.full(n, env.sim.tcp_offset),
               "clearance": np.full(n, env.geometry.clearance), "peg_diameter": np.full(n, env.geometry.peg_diameter)}
        for i, (off, idx) in enumerate(zip(offsets, indices)):
            info = loop.touch_down(off, seed=point_seed(seed, idx), tilt=tilt[i], sensor_offset=sensor_offset[i])
            out["wrench"][i] = loop.wrench
            out["true_wrench"][i] = info["true_wrench"]
            out["tip_z"][i] = loop.tip_z
            out["settle_steps"][i] = len(loop.fz_trace)
            out["settled"][i] = loop.settled
            out["measured_xy"][i] = loop.offset
            out["max_fz"][i] = max(loop.fz_trace)
            out["tilt_measured"][i] = info["tilt_rad"][:2]
        return out
    finally:
        env.close()


def collect_dataset(seed: int, half_range: float, spacing: float, press: PressSettings, env_factory: Callable, *,
                    errors: MeasurementErrors = MeasurementErrors(), n_jobs: int = 1, progress: bool = True) -> dict:
    """One collection session of Section III-A-2 over the square grid, rows in parallel.

    Args:
        seed: collection seed (the session's error draws and every point's sensor noise).
        half_range, spacing: the grid [m] (:func:`peginhole.learn.direction_mlp.grid_offsets`).
        press: the force loop.
        env_factory: ``env_factory(sensor=FTSensorSpec | None) -> InsertEnv``, the scene; it is
            pickled to the worker processes (a ``functools.partial`` of a module function).
        errors: the measurement-error model (default: the model at 1x).
        n_jobs: processes; rows are dealt out in ``4 * n_jobs`` chunks.

    Returns a dict with ``dataset`` (:class:`~peginhole.learn.direction_mlp.DirectionDataset`:
    the wrench and the *commanded* offset ``Px, Py`` from the estimated hole centre, labelled by
    it, and the measured tip height ``Pz``), the session's draws (``centre_error`` (2,),
    ``tilt`` (n, 2), ``sensor_offset`` (n, 6), ``time`` (n,)), ``true_xy`` (n, 2) (the offsets
    from the true hole centre) and the per-point diagnostics of :func:`collect_points`.
    """
    import joblib

    if not callable(env_factory):
        raise ParameterError(f"env_factory = {env_factory!r} must be a function that builds the scene "
                             "(envs.insert.search_env)")
    xy = dm.grid_offsets(half_range, spacing)
    session = errors.draw_session(np.random.default_rng([int(seed), SESSION_STREAM]), xy)
    true_xy = xy + session["centre_error"]
    n_side = int(round(math.sqrt(len(xy))))
    rows = np.arange(len(xy)).reshape(n_side, n_side)
    # a few chunks per process balance the load; small grids get one per process (each chunk
    # builds its own scene, ~0.5 s)
    n_chunks = max(1, min(n_side, int(n_jobs) * (4 if len(xy) > 1000 else 1)))
    chunks = [c.ravel() for c in np.array_split(rows, n_chunks)]
    sensor = errors.sensor_spec()
    job = joblib.delayed(collect_points)
    calls = [job(env_factory, sensor, true_xy[c], c, seed=seed, press=press, tilt=session["tilt"][c],
                 sensor_offset=session["offset"][c]) for c in chunks]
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
    lever, clearance, diameter = (float(out.pop(k)[0]) for k in ("lever", "clearance", "peg_diameter"))
    e = session["centre_error"]
    meta = {"seed": int(seed), "grid_half_range_m": float(half_range), "grid_spacing_m": float(spacing),
            "force_target_n": press.force_target, "force_band_n": press.force_band,
            "steady_steps": press.steady_steps, "damping_z_n_s_per_m": press.damping_z,
            "error_scale": float(errors.scale), "centre_error_x_m": float(e[0]), "centre_error_y_m": float(e[1]),
            "clearance_m": clearance, "peg_diameter_m": diameter, "sensor_to_tip_m": lever,
            "frame": "robot base frame; moments about the F/T sensor origin; Px, Py commanded from the "
                     "estimated hole centre (true offset = P + centre_error); Pz measured tip height"}
    position = np.column_stack([xy, out["tip_z"]])
    out["dataset"] = dm.DirectionDataset.from_samples(out["wrench"], position, meta=meta)
    out.update(centre_error=e, tilt=session["tilt"], sensor_offset=session["offset"], time=session["time"],
               true_xy=true_xy)
    return out


def true_labels(collection: dict) -> np.ndarray:
    """Labels of a collection's presses by their offsets from the *true* hole centre."""
    return dm.direction_labels(collection["true_xy"][:, 0], collection["true_xy"][:, 1])


def subsample(collection: dict, spacing: float) -> dict:
    """The presses of ``collection`` on the coarser grid of ``spacing`` [m] (a whole multiple of
    its own): its dataset, true offsets and measured tool tilts at those nodes (every other
    draw of the session, so a collection at ``spacing`` in distribution)."""
    ds = collection["dataset"]
    px, py = ds.column("Px"), ds.column("Py")
    keep = np.flatnonzero((np.abs(px / spacing - np.round(px / spacing)) < 1e-6)
                          & (np.abs(py / spacing - np.round(py / spacing)) < 1e-6))
    return {"dataset": ds.subset(keep), "true_xy": collection["true_xy"][keep],
            "tilt_measured": collection["tilt_measured"][keep]}


def session_rows(collection: dict, errors: MeasurementErrors) -> list[dict]:
    """What one collection's session drew: the centre error, the sensor offset at its first and
    last press (the drift since the tare), the tool tilt measured at the presses (the drawn
    tilt and what the contact adds to it) beside the drawn one."""
    off, t = collection["sensor_offset"], collection["time"]
    first, last = int(np.argmin(t)), int(np.argmax(t))
    tilt = collection["tilt_measured"]
    e = collection["centre_error"] / MM
    return [{"centre error [mm]": f"({e[0]:+.3f}, {e[1]:+.3f})",
             "session [h]": float((t.max() - t.min()) / 3600),
             "offset at first press Fx, Mx": f"{off[first, 0]:+.3f} N, {off[first, 3]:+.5f} N m",
             "offset at last press Fx, Mx": f"{off[last, 0]:+.3f} N, {off[last, 3]:+.5f} N m",
             "tilt measured at the press, std x, y [rad]": f"{tilt[:, 0].std():.1e}, {tilt[:, 1].std():.1e}",
             "tilt drawn, std x, y [rad]": f"{errors.tilt[0]:.1e}, {errors.tilt[1]:.1e}"}]
