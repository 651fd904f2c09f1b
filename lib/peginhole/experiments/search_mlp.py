"""Notebook 01 (paper 000, searching phase): its parameters and the thin composition
functions its cells call.

Mechanisms live elsewhere:

- the force loop of Section III-A-1 (:class:`~peginhole.control.force_loop.ForceLoop`, the
  selection-matrix hybrid controller over eq. (1) driving ``peginhole/Insert-v0``) in
  :mod:`peginhole.control.force_loop`, the scene in :func:`peginhole.envs.insert.search_env`;
- the measurement-error model (F/T noise with the robot's vibration, one tare per collection
  and the drift since, a tilt per press, the hole-centre error) in
  :mod:`peginhole.control.measurement`;
- the data-collection stage of Section III-A-2 in :mod:`peginhole.control.collection`;
- the labels, dataset, classifier and learning curve in :mod:`peginhole.learn.direction_mlp`;
- the search strategies, the search loop, the live simulator probe
  (:class:`~peginhole.control.search.SimProbe`), :func:`~peginhole.control.search.search_hole`
  (also the search of the entire-process notebook 02) and the measures of a search in
  :mod:`peginhole.control.search`;
- the recorded-map probe of the many-start comparison in :mod:`peginhole.control.map_probe`;
- what the wrench of a flat press carries (moments about the tip, the servo's stiffness, rigid
  against compliant plate top) in :mod:`peginhole.experiments.press_wrench`;
- the figures in :mod:`peginhole.plotting.search`, the Markdown tables by
  :func:`peginhole.plotting.markdown_table`.

This module holds the notebook's :class:`Config`, its stages (:func:`collect`,
:func:`run_seed`) and the tables and claim values it reads from their results; section 3's
measurement study (the paper's grid, the sensitivity table, the error terms alone) is in
:mod:`peginhole.experiments.measurement_sensitivity`.

Units: SI at every function boundary (m, N, N m, s); the ``Config`` fields carry their unit in
the name (``_mm``, ``_n``) because papermill parameters are literals a reader types.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from peginhole.config import NotebookConfig, ParameterError, bounded
from peginhole.control.collection import collect_dataset, point_seed
from peginhole.control.force_loop import MM, ForceLoop, PressSettings
from peginhole.control.map_probe import MapProbe
from peginhole.control.measurement import TERMS, MeasurementErrors
from peginhole.control.search import (
    STRATEGIES, MLPGuided, RandomWalk, SimSearch, Spiral, force_regulated, is_cycling, min_moves, run_search,
    search_hole,
)
from peginhole.envs.insert import search_env
from peginhole.learn import direction_mlp as dm
from peginhole.progress import progress as with_progress
from peginhole.sim.arm3d import TOP_STIFFNESS, SimSpec


# ----------------------------------------------------------------------------- parameters
@dataclass
class Config(NotebookConfig):
    """Parameters of notebook 01 (mirrors its ``parameters`` cell)."""

    seeds: int = bounded(5, 1, 20)
    """independent seeds 0..seeds-1; every rate is a mean over them with a 95% CI

    Each collects its own dataset (its own draws of the measurement-error model), trains its
    own MLP on it (split and initial weights) and runs every search with its own errors and
    random starts."""
    grid_half_range_mm: float = bounded(10.0, 0.5, 14.0)
    """half width of the square collection grid around the hole centre [mm] (paper: 10)"""
    grid_spacing_mm: float = bounded(0.5, 0.1, 5.0)
    """collection grid spacing of every seed's collection [mm] (paper: 0.2)

    Coarser than the paper's, for time: a collection at 0.2 mm is 10 201 presses, at 0.5 mm 1 681.
    What the coarser grid costs is measured, not assumed: the learning curve of every seed and
    one collection at ``paper_grid_spacing_mm``."""
    error_scale: float = bounded(1.0, 0.0, 4.0)
    """magnitude of the measurement-error model in every collection and search (1: the model)"""
    learning_curve_sizes: list[int] = bounded([150, 300, 600], 4, 100000)
    """training-set sizes of the learning curve below the whole training split (subsets of it)"""
    sensitivity_scales: list[float] = bounded([0.0, 0.5, 1.0, 2.0], 0.0, 4.0)
    """error-model magnitudes of the sensitivity table (the primary verdicts use error_scale)"""
    paper_grid_spacing_mm: float = bounded(0.2, 0.0, 5.0)
    """spacing of one more collection (seed 0, the error model at ``error_scale``) on the paper's
    grid [mm], with its own learning curve up to its whole training split (0: none)"""
    paper_grid_curve_sizes: list[int] = bounded([150, 300, 600, 1260, 2520, 5040], 4, 100000)
    """training-set sizes of that collection's learning curve (subsets of its training split)"""
    sensitivity_tops: list[float] = bounded([20000.0, 0.0], 0.0, 1e8)
    """plate-top stiffness per contact point of the sensitivity table [N/m] (0: rigid): the
    simulator's compliant top and a rigid one"""
    error_terms: list[str] = bounded(["noise", "drift", "tilt", "centre"], choices=tuple(TERMS))
    """terms of the error model measured alone (the others off) at ``error_scale`` on the
    compliant top, in the sensitivity table's collections and seeds: which term decides the
    accuracy ([]: none)"""
    sensitivity_seeds: int = bounded(3, 1, 20)
    """seeds (each its own collection) per cell of the sensitivity table"""
    sensitivity_spacing_mm: float = bounded(1.0, 0.1, 5.0)
    """collection grid spacing of the sensitivity table [mm] (a multiple of grid_spacing_mm)"""
    force_target_n: float = bounded(5.0, 0.5, 40.0)
    """normal force the force loop holds during collection and search [N]

    The paper does not state it; the authors' search code holds Fz = 5 N."""
    force_band_n: float = bounded(0.5, 0.05, 5.0)
    """|Fz - target| that counts as settled [N] (authors' code: 0.5 N)"""
    steady_steps: int = bounded(3, 1, 50)
    """settled control periods in a row before a sample is taken or a move executes"""
    damping_z: float = bounded(800.0, 50.0, 1e5)
    """eq. (1) damping B_d along z [N s/m] (authors' code: 800)"""
    settle_max_steps: int = bounded(40, 5, 1000)
    """cap on control periods (8 ms each) spent settling one grid point"""
    clearance_mm: float = bounded(1.0, 0.02, 5.0)
    """diametral peg-hole clearance [mm] (paper: 1 mm)"""
    peg_diameter_mm: float = bounded(30.0, 10.0, 40.0)
    """peg diameter [mm] (paper: not stated; the simulator's default)"""
    fig8_offset_mm: float = bounded(6.0, 0.5, 10.0)
    """Fig. 8 start errors (+-a, +-a), one per quadrant [mm] (paper: not given)"""
    search_step_mm: float = bounded(0.5, 0.05, 5.0)
    """search increment [mm] (paper: 0.5)"""
    max_search_steps: int = bounded(120, 5, 5000)
    """cap on moves of one search in the 3D simulator"""
    sim_starts: int = bounded(4, 0, 500)
    """random starts per seed searched by the MLP in the 3D simulator, besides Fig. 8's four

    They also check the map probe of the comparison reading by reading."""
    compare_starts: int = bounded(100, 4, 5000)
    """random starts per seed for the MLP / spiral / random-walk comparison"""
    compare_max_steps: int = bounded(1500, 10, 100000)
    """cap on moves per search in the comparison (a spiral from 10 mm needs ~1300)"""
    map_half_range_mm: float = bounded(12.0, 0.5, 14.0)
    """half width of the second collection, the recorded map the comparison reads [mm]

    Its nodes are the search lattice (spacing = ``search_step_mm``), pressed with the error
    model off (the probe adds the sensor's errors at every reading); wider than the starts'
    ±10 mm because searches wander."""
    slide_check: bool = True
    """also run Fig. 8's four searches with each move executed in contact (deviation 3)"""
    render_gif: bool = True
    """write an animated GIF of one search"""

    QUICK: ClassVar[dict[str, Any]] = {"seeds": 1, "grid_half_range_mm": 2.0, "map_half_range_mm": 2.0,
                                       "learning_curve_sizes": [20, 40], "paper_grid_spacing_mm": 1.0,
                                       "paper_grid_curve_sizes": [8], "error_terms": ["drift"],
                                       "sensitivity_scales": [0.0, 1.0],
                                       "sensitivity_tops": [20000.0, 0.0], "sensitivity_seeds": 1,
                                       "sim_starts": 0, "compare_starts": 8, "compare_max_steps": 300,
                                       "max_search_steps": 30, "fig8_offset_mm": 2.0, "slide_check": False,
                                       "render_gif": False}

    def check(self) -> None:
        for name, half in (("grid_spacing_mm", "grid_half_range_mm"), ("search_step_mm", "grid_half_range_mm"),
                           ("search_step_mm", "map_half_range_mm"), ("sensitivity_spacing_mm", "grid_half_range_mm"),
                           ("paper_grid_spacing_mm", "grid_half_range_mm")):
            if getattr(self, name) == 0:  # only paper_grid_spacing_mm may be 0 (bounded)
                continue
            k = getattr(self, half) / getattr(self, name)
            if abs(k - round(k)) > 1e-6:
                raise ParameterError(f"{name} = {getattr(self, name)!r} must divide "
                                     f"{half} = {getattr(self, half)!r} into whole steps")
        k = self.sensitivity_spacing_mm / self.grid_spacing_mm
        if abs(k - round(k)) > 1e-6:
            raise ParameterError(f"sensitivity_spacing_mm = {self.sensitivity_spacing_mm!r} must be a whole "
                                 f"multiple of grid_spacing_mm = {self.grid_spacing_mm!r}")
        if self.map_half_range_mm < self.grid_half_range_mm:
            raise ParameterError(f"map_half_range_mm = {self.map_half_range_mm!r} must cover the starts "
                                 f"(>= grid_half_range_mm = {self.grid_half_range_mm!r})")
        k = self.fig8_offset_mm / self.search_step_mm
        if abs(k - round(k)) > 1e-6:
            raise ParameterError(f"fig8_offset_mm = {self.fig8_offset_mm!r} must be a whole number of "
                                 f"search steps (search_step_mm = {self.search_step_mm!r})")
        if self.fig8_offset_mm > self.grid_half_range_mm:
            raise ParameterError(f"fig8_offset_mm = {self.fig8_offset_mm!r} must lie inside the grid "
                                 f"(<= grid_half_range_mm = {self.grid_half_range_mm!r})")
        for top in self.sensitivity_tops:
            if 0 < top < 1e2:
                raise ParameterError(f"sensitivity_tops has {top!r}: a compliant top needs >= 1e2 N/m (0: rigid)")

    # ---------------------------------------------------------------- derived
    def press(self) -> PressSettings:
        return PressSettings(force_target=self.force_target_n, force_band=self.force_band_n,
                             steady_steps=self.steady_steps, damping_z=self.damping_z,
                             settle_max_steps=self.settle_max_steps)

    def errors(self, scale: float | None = None) -> MeasurementErrors:
        """The measurement-error model at ``scale`` (default: ``error_scale``)."""
        return MeasurementErrors(scale=self.error_scale if scale is None else float(scale))

    def scene(self, top: float = TOP_STIFFNESS):
        """The env factory of the search scene (:func:`search_env`) with the plate-top stiffness
        ``top`` [N/m per contact point] (0: rigid); call it with ``sensor=...``."""
        spec = None if top == TOP_STIFFNESS else SimSpec(top_stiffness=None if top == 0 else float(top))
        return functools.partial(search_env, clearance_mm=self.clearance_mm, peg_diameter_mm=self.peg_diameter_mm,
                                 sim_spec=spec)

    @property
    def fig8_starts(self) -> np.ndarray:
        """(4, 2) start offsets [m] in the order of Fig 8: left-up, right-up, left-down, right-down."""
        a = self.fig8_offset_mm * MM
        return np.array([[-a, a], [a, a], [-a, -a], [a, -a]])


# ----------------------------------------------------------------------------- the strategy comparison (map probe)
def random_starts(rng: np.random.Generator, n: int, half_range: float, step: float) -> np.ndarray:
    """``(n, 2)`` start errors [m] uniform over the nodes of the search lattice (spacing
    ``step`` [m]) in the square ``±half_range`` [m], so that a four-direction search only visits
    nodes of a collection on that lattice."""
    k = int(round(half_range / step))
    return rng.integers(-k, k + 1, (int(n), 2)).astype(float) * step


def compare_strategies(seed: int, model, map_data: dm.DirectionDataset, map_spacing: float, starts: np.ndarray,
                       *, errors: MeasurementErrors, step: float = 0.5 * MM, max_steps: int = 1500,
                       max_offset: float = 25 * MM, progress: bool = True) -> dict:
    """MLP vs Archimedean spiral vs random walk from the same ``starts`` [m], on a :class:`MapProbe`
    that adds the sensor terms of ``errors`` (a fresh tare per search).

    The spiral's pitch equals its step (every point of the swept disc within about 0.35 mm of a
    visited point, inside the drop region); the random walk uses the MLP's four moves.

    Returns ``{strategy: {"success": (n,), "steps": (n,), "reason": [...], "end": (n, 2)}}``.
    """
    rng = np.random.default_rng([int(seed), 7])
    probe = MapProbe(map_data, map_spacing, rng, errors)
    makers = {"MLP": lambda: MLPGuided(model, step), "spiral": lambda: Spiral(step),
              "random walk": lambda: RandomWalk(rng, step)}
    out = {}
    for name, make in makers.items():
        res = []
        for s in with_progress(starts, f"{name} (seed {seed})", disable=not progress, mininterval=2.0):
            probe.reset()
            res.append(run_search(make(), probe, s, max_steps=max_steps, max_offset=max_offset))
        out[name] = {"success": np.array([r.success for r in res]), "steps": np.array([r.steps for r in res]),
                     "reason": [r.reason for r in res], "end": np.array([r.trajectory[-1] for r in res])}
    return out


# ----------------------------------------------------------------------------- one seed
def train_seed(seed: int, dataset: dm.DirectionDataset) -> dm.DirectionModel:
    """The paper's classifier trained with ``seed`` (split + initial weights)."""
    return dm.train_direction_mlp(dataset, seed=seed)


def sim_searches(seed: int, model, starts: np.ndarray, *, press: PressSettings, scene, errors: MeasurementErrors,
                 step: float, max_steps: int, mode: str = "peck", progress: bool = True) -> list[SimSearch]:
    """MLP searches in the 3D simulator from each of ``starts`` [m] (one env from the factory
    ``scene`` with the sensor of ``errors``, reset per search; each search meets ``errors``)."""
    env = scene(sensor=errors.sensor_spec())
    try:
        return [search_hole(env, model, s, seed=point_seed(seed, 10_000 + i), press=press, step=step,
                            max_steps=max_steps, mode=mode, errors=errors)
                for i, s in enumerate(with_progress(starts, f"3D searches (seed {seed})", disable=not progress,
                                                mininterval=2.0))]
    finally:
        env.close()


# ----------------------------------------------------------------------------- notebook stages
MAP_SEED = 1000  # collection seed of the map (its errors are off, so it decides nothing)


def collect(run, cfg: Config) -> tuple[list[dict], dict]:
    """The expensive stage: one training collection per seed (each its own session of the error
    model at ``error_scale``) and the map collection of the comparison (error model off), all
    cached (keyed by every parameter and seed) and saved under ``run.data_path``: seed 0's
    training collection as ``01_search_mlp_dataset.npz`` and ``.csv``, the others as
    ``01_search_mlp_dataset_seed<k>.npz``, the map as ``01_search_mlp_map.npz`` and ``.csv``
    (see :meth:`DirectionDataset.save`)."""
    fn = run.memory.cache(collect_dataset, ignore=["n_jobs", "progress"])
    half = cfg.grid_half_range_mm * MM
    train = [fn(seed, half, cfg.grid_spacing_mm * MM, cfg.press(), cfg.scene(), errors=cfg.errors(),
                n_jobs=cfg.n_jobs) for seed in range(cfg.seeds)]
    # the map: the search lattice, errors off (the probe adds the sensor's errors at each reading)
    probe_map = fn(MAP_SEED, cfg.map_half_range_mm * MM, cfg.search_step_mm * MM, cfg.press(), cfg.scene(),
                   errors=cfg.errors(0.0), n_jobs=cfg.n_jobs)
    for seed, part in enumerate(train):
        for ext in ("npz", "csv") if seed == 0 else ("npz",):
            part["dataset"].save(run.data_path(dataset_file(seed, ext)))
    for ext in ("npz", "csv"):
        probe_map["dataset"].save(run.data_path(f"01_search_mlp_map.{ext}"))
    return train, probe_map


def dataset_file(seed: int, ext: str = "npz") -> str:
    """File name of seed ``seed``'s training collection under ``results/data/01_search_mlp/``."""
    return f"01_search_mlp_dataset.{ext}" if seed == 0 else f"01_search_mlp_dataset_seed{seed}.{ext}"


def run_seed(seed: int, dataset: dm.DirectionDataset, other: tuple | None, map_data: dm.DirectionDataset,
             cfg_dict: dict) -> dict:
    """Everything of one seed: train the MLP on its own collection, Table-1 metrics, the learning
    curve, the accuracy on another seed's collection (``other`` = its features and true labels,
    or None), the direction field, the four Fig 8 searches and ``sim_starts`` random searches in
    the 3D simulator, and the strategy comparison on the map probe. ``cfg_dict`` is
    ``Config.result_dict()`` (plain values, for the cache key)."""
    from peginhole.seeding import seed_everything

    cfg = Config(**cfg_dict)
    rng = seed_everything(seed)
    model = train_seed(seed, dataset)
    metrics = dm.evaluate(model, dataset, split="test")
    curve = dm.curve_below_split(model, dataset, cfg.learning_curve_sizes)
    transfer = (dm.classification_metrics(other[1], model.predict_features(other[0])) if other is not None
                else None)
    field_ = dm.direction_field(model, dataset, cfg.grid_spacing_mm * MM)
    half = cfg.grid_half_range_mm * MM
    step = cfg.search_step_mm * MM
    errors = cfg.errors()
    sim_start = np.vstack([cfg.fig8_starts, random_starts(rng, cfg.sim_starts, half, step)])
    searches = sim_searches(seed, model, sim_start, press=cfg.press(), scene=cfg.scene(), errors=errors,
                            step=step, max_steps=cfg.max_search_steps)
    starts = random_starts(rng, cfg.compare_starts, half, step)
    comparison = compare_strategies(seed, model, map_data, step, starts, errors=errors, step=step,
                                    max_steps=cfg.compare_max_steps)
    # the map probe from the 3D simulator's own starts, MLP only, to check it against the simulator
    check = compare_strategies(seed, model, map_data, step, sim_start, errors=errors, step=step,
                               max_steps=cfg.max_search_steps, progress=False)["MLP"]
    return {"seed": seed, "model": model, "metrics": metrics, "curve": curve, "transfer": transfer,
            "field": field_, "sim_starts": sim_start, "searches": searches, "starts": starts,
            "comparison": comparison, "map_check": check}


def per_seed(results: list[dict], key: str) -> list:
    return [r[key] for r in results]


def table1_values(results: list[dict]) -> dict[str, np.ndarray]:
    """Per-seed Table 1 entries keyed by the claim id suffix (``precision_up``, ..., ``accuracy``)."""
    out = {"accuracy": np.array([r["metrics"].accuracy for r in results])}
    for k, name in enumerate(dm.LABEL_NAMES):
        for what in ("precision", "recall", "f1"):
            out[f"{what}_{name}"] = np.array([getattr(r["metrics"], what)[k] for r in results])
    return out


def search_claims(results: list[dict], cfg: Config, force_limit: float) -> dict[str, np.ndarray]:
    """Per-seed values of the search claims from the 3D-simulator searches.

    ``success``: success rate over the Fig 8 starts and the random starts;
    ``steps_small``: 1 if the mean steps of the successful searches is at most twice the mean
    of their lower bounds :func:`min_moves`; ``force``: 1 if :func:`force_regulated` holds.
    """
    step = cfg.search_step_mm * MM
    success, small, force = [], [], []
    for r in results:
        s = r["searches"]
        ok = [x for x in s if x.success]
        success.append(np.mean([x.success for x in s]))
        if ok:
            bound = np.mean([max(1, min_moves(x.trajectory[0], step)) for x in ok])
            small.append(float(np.mean([x.steps for x in ok]) <= 2 * bound))
        else:
            small.append(0.0)
        force.append(float(force_regulated(s, cfg.press(), force_limit)["holds"]))
    return {"success": np.array(success), "steps_small": np.array(small), "force": np.array(force)}


def comparison_table(results: list[dict]) -> list[dict]:
    """Success rate and steps-to-success per strategy: mean over seeds and 95% CI half-width."""
    from peginhole.plotting import mean_ci

    rows = []
    for name in STRATEGIES:
        rate = np.array([r["comparison"][name]["success"].mean() for r in results])
        steps = np.array([r["comparison"][name]["steps"][r["comparison"][name]["success"]].mean()
                          if r["comparison"][name]["success"].any() else np.nan for r in results])
        m, h = mean_ci(rate[:, None])
        row = {"strategy": name, "success": float(m[0]), "success_ci": float(h[0])}
        fin = steps[np.isfinite(steps)]
        if fin.size:
            ms, hs = mean_ci(fin[:, None])
            row.update(steps=float(ms[0]), steps_ci=float(hs[0]))
        else:
            row.update(steps=float("nan"), steps_ci=float("nan"))
        rows.append(row)
    return rows


def failure_regions(results: list[dict], strategy: str = "MLP", edges_mm=(0, 2, 4, 6, 8, 10, 15)) -> list[dict]:
    """MLP failures by start distance from the hole, pooled over seeds, with their end reasons."""
    starts = np.vstack([r["starts"] for r in results])
    comp = [r["comparison"][strategy] for r in results]
    ok = np.concatenate([c["success"] for c in comp])
    reason = np.concatenate([c["reason"] for c in comp])
    end = np.vstack([c["end"] for c in comp])
    dist = np.hypot(*starts.T) / MM
    rows = []
    for a, b in zip(edges_mm[:-1], edges_mm[1:]):
        m = (dist >= a) & (dist < b)
        if m.any():
            rows.append({"start distance [mm]": f"{a}-{b}", "starts": int(m.sum()),
                         "success": float(ok[m].mean()),
                         "failed: step cap": int(np.sum(~ok[m] & (reason[m] == "max_steps"))),
                         "failed: left area": int(np.sum(~ok[m] & (reason[m] == "left_area"))),
                         "median end distance of failures [mm]":
                             float(np.median(np.hypot(*end[m & ~ok].T)) / MM) if np.any(m & ~ok) else float("nan")})
    return rows


def gif_frames(model, start, cfg: Config, *, seed: int = 0) -> tuple[SimSearch, list[np.ndarray]]:
    """One search in the simulator, rendered: the camera image after every settled probe beside
    the path and the drop so far (:func:`peginhole.plotting.search.search_gif_frames`)."""
    from peginhole.plotting.search import search_gif_frames

    errors = cfg.errors()
    env = cfg.scene()(sensor=errors.sensor_spec(), render=True)
    try:
        res = search_hole(env, model, start, seed=point_seed(seed, 99_999), press=cfg.press(),
                          step=cfg.search_step_mm * MM, max_steps=cfg.max_search_steps, errors=errors, render=True)
    finally:
        env.close()
    return res, search_gif_frames(res, res.frames, hole_radius=0.5 * cfg.clearance_mm * MM)


# ----------------------------------------------------------------------------- tables and figures
def hole_radius(cfg: Config) -> float:
    """Hole radius [m] of the scene."""
    return 0.5 * (cfg.peg_diameter_mm + cfg.clearance_mm) * MM


def fig8_rows(results: list[dict], cfg: Config) -> list[dict]:
    """Steps of the four Fig 8 searches per seed, beside the fewest possible moves."""
    step = cfg.search_step_mm * MM
    rows = []
    for k, title in enumerate(("left-up", "right-up", "left-down", "right-down")):
        s = [r["searches"][k] for r in results]
        e = s[0].trajectory[0] / MM
        rows.append({"start": title, "start error [mm]": f"({e[0]:+.1f}, {e[1]:+.1f})",
                     "successes / seeds": f"{sum(x.success for x in s)} / {len(s)}",
                     "steps (seed 0)": s[0].steps,
                     "mean steps of successes": float(np.mean([x.steps for x in s if x.success]))
                     if any(x.success for x in s) else float("nan"),
                     "direct moves": min_moves(s[0].trajectory[0], step)})
    return rows


def map_check_rows(results: list[dict]) -> list[dict]:
    """The MLP on the 3D simulator and on the map probe from the same starts, pooled over seeds."""
    sim_ok = np.concatenate([[s.success for s in r["searches"]] for r in results])
    sim_steps = np.concatenate([[s.steps for s in r["searches"]] for r in results])
    map_ok = np.concatenate([r["map_check"]["success"] for r in results])
    map_steps = np.concatenate([r["map_check"]["steps"] for r in results])
    both = sim_ok & map_ok
    return [{"probe": "3D simulator", "starts": int(sim_ok.size), "success": float(sim_ok.mean()),
             "mean steps of successes": float(sim_steps[sim_ok].mean()) if sim_ok.any() else float("nan")},
            {"probe": "map", "starts": int(map_ok.size), "success": float(map_ok.mean()),
             "mean steps of successes": float(map_steps[map_ok].mean()) if map_ok.any() else float("nan")},
            {"probe": "same outcome", "starts": int(sim_ok.size), "success": float(np.mean(sim_ok == map_ok)),
             "mean steps of successes": float(np.mean(np.abs(sim_steps[both] - map_steps[both])))
             if both.any() else float("nan")}]


def map_reading_residuals(results: list[dict], map_data: dm.DirectionDataset, step: float, errors: MeasurementErrors,
                          ring: float = 2.0 * MM, level: float = 0.2 * MM) -> dict:
    """Live readings of the 3D-simulator searches against the map's node at the same commanded
    position, pooled over seeds, on the flat plate only (as in :func:`force_regulated`: more than
    ``ring`` [m] from the hole centre, tip within ``level`` [m] of its start height; elsewhere the
    peg may hang in the hole's mouth while the commanded position runs away, which no press of
    the map reproduces).

    Returns ``readings`` (count), ``median`` and ``p95`` ``(6,)`` of |live - map| [N, N m], and
    ``noise`` ``(6,)``, the reading noise of ``errors`` (a live reading and the error-free map
    node would differ by about ``0.67 * noise`` in the median if the map were the live press
    exactly and the tare's residual and drift were nil).
    """
    probe = MapProbe(map_data, step, np.random.default_rng(0), MeasurementErrors(scale=0.0))
    diffs = []
    for r in results:
        for s in r["searches"]:
            for xy, w, drop in zip(s.trajectory, s.wrenches, s.drops):
                if np.hypot(*xy) > ring and abs(drop) < level:
                    diffs.append(np.asarray(w) - probe(np.asarray(xy))[0])
    d = np.abs(np.array(diffs).reshape(-1, 6))
    empty = np.full(6, np.nan)
    return {"readings": len(d), "median": np.median(d, axis=0) if len(d) else empty,
            "p95": np.percentile(d, 95, axis=0) if len(d) else empty, "noise": errors.reading_noise}


def sim_failure_rows(results: list[dict]) -> list[dict]:
    """Failed MLP searches in the 3D simulator: where they started and ended (commanded), whether
    they cycled, and how far the tip was below its start height at the end."""
    rows = []
    for r in results:
        for s in r["searches"]:
            if not s.success:
                e0, e1 = s.trajectory[0] / MM, s.trajectory[-1] / MM
                rows.append({"seed": r["seed"], "start [mm]": f"({e0[0]:+.1f}, {e0[1]:+.1f})",
                             "end [mm]": f"({e1[0]:+.1f}, {e1[1]:+.1f})", "steps": s.steps, "reason": s.reason,
                             "two-node cycle": is_cycling(s), "drop at end [mm]": float(s.drops[-1] / MM)})
    return rows


def trained_model(seed: int = 0, *, quick: bool = False, out_dir: str = "") -> dm.DirectionModel:
    """The classifier of seed ``seed`` trained on the collection of that seed this notebook saved
    (``<results>/data/01_search_mlp/`` + :func:`dataset_file`), for other notebooks: the same
    model as the notebook's seed ``seed``.

    Example (the entire process of notebook 02)::

        from peginhole.control.search import search_hole
        from peginhole.envs.insert import search_env

        model = search_mlp.trained_model(0)
        env = search_env()  # the sensor of the error model at 1x
        result = search_hole(env, model, np.array([4e-3, -3e-3]), seed=1)
        # result.success -> the peg is in the hole, the force loop settled; insert from here
    """
    from peginhole import paths

    path = paths.results_dir(quick, out_dir) / "data" / "01_search_mlp" / dataset_file(seed)
    if not path.exists():
        raise ParameterError(f"{path} does not exist: run notebook 01 first "
                             "(python -m peginhole reproduce --only 01)")
    return train_seed(seed, dm.DirectionDataset.load(path))
