"""Notebook 01 (paper 000, searching phase): its parameters, the simulator bindings and the
thin composition functions its cells call.

Mechanisms live elsewhere: the eq. (1) force loop and the selection-matrix hybrid controller in
:mod:`peginhole.control.impedance` / :mod:`peginhole.control.hybrid`, the labels, dataset and
classifier in :mod:`peginhole.learn.direction_mlp`, the search strategies and loop in
:mod:`peginhole.control.search`, the arm in :mod:`peginhole.envs.insert`. This module binds
them to the simulator:

- :class:`ForceLoop` -- the hybrid force/position controller of Section III-A-1 driving
  ``peginhole/Insert-v0`` (force along z to ``force_target``, x/y by position, attitude held;
  a position step only once the force has been inside its band for ``steady_steps`` periods);
- :func:`collect_dataset` -- the data-collection stage of Section III-A-2: the arm is *reset*
  to each grid offset just above the plate (no driving across it), the force loop presses
  until the force has settled, and the sensor wrench (noise model on) is recorded; rows of the
  grid run in parallel processes and every point has its own seed, so the result does not
  depend on how the grid was split;
- :class:`SimProbe` -- ``probe(xy) -> (wrench, drop)`` for :func:`peginhole.control.search.run_search`
  (touch down, then each move through the hybrid controller, as Section IV-A);
- :func:`search_hole` -- the function the entire-process notebook (02) calls:
  ``search_hole(env, model, start_offset) -> SearchResult`` (with :func:`make_env` for the scene
  and :func:`trained_model` for a classifier trained on the dataset this notebook saved);
- :class:`MapProbe` -- a cheap stand-in probe that reads the wrench off a *second*, independent
  collection over the plate (bilinear between its nodes), used only for the many-start
  comparison of strategies that the 3D simulator cannot afford (see the notebook).

Units: SI at every function boundary (m, N, N m, s); the ``Config`` fields carry their unit in
the name (``_mm``, ``_n``) because papermill parameters are literals a reader types.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from peginhole.config import NotebookConfig, ParameterError, bounded
from peginhole.control.hybrid import HybridForcePositionController
from peginhole.control.impedance import AdmittanceController
from peginhole.control.search import (
    DROP_THRESHOLD, MLPGuided, RandomWalk, SearchResult, Spiral, run_search,
)
from peginhole.learn import direction_mlp as dm

MM = 1e-3  # [m/mm]
M_VIRTUAL = 0.008  # [kg] eq. (1) virtual inertia, paper 000 Section IV ("set as 0.008")
SELECT_Z = (0, 0, 1, 0, 0, 0)  # selection matrix S: force along the hole normal only
APPROACH_HEIGHT = 0.05 * MM  # [m] reset height of the peg tip above the plate before a press
CONTROL_DT = 0.008  # [s] the env's default control period (paper 000's T_c = 8 ms)
MOVE_MODES = ("peck", "slide")  # how a search move is executed (see SimProbe)
PECK_LIFT = 0.3 * MM  # [m] lift before a move: 0.1 mm left the arm's lateral stick force behind


# ----------------------------------------------------------------------------- parameters
@dataclass
class Config(NotebookConfig):
    """Parameters of notebook 01 (mirrors its ``parameters`` cell)."""

    seeds: int = bounded(5, 1, 20)
    """independent seeds 0..seeds-1: each trains its own MLP (split and initial weights) on the
    one collected dataset and runs every search with its own sensor noise and random starts;
    every reported rate is a mean over these with a 95% CI"""
    collection_seed: int = bounded(0, 0, 10**6)
    """seed of the training collection (its sensor noise); the map collection uses the next one"""
    grid_half_range_mm: float = bounded(10.0, 0.5, 14.0)
    """half width of the square collection grid around the hole centre [mm] (paper: 10)"""
    grid_spacing_mm: float = bounded(0.2, 0.1, 5.0)
    """collection grid spacing [mm] (paper: 0.2, i.e. 101 x 101 points)"""
    force_target_n: float = bounded(5.0, 0.5, 40.0)
    """normal contact force the force loop holds during collection and search [N]
    (paper: not stated; the authors' search code holds Fz = 5 N)"""
    force_band_n: float = bounded(0.5, 0.05, 5.0)
    """|Fz - target| that counts as settled [N] (authors' code: 0.5 N)"""
    steady_steps: int = bounded(3, 1, 50)
    """consecutive settled control periods before a sample is taken or a move executes"""
    damping_z: float = bounded(800.0, 50.0, 1e5)
    """eq. (1) damping B_d along z [N s/m] (authors' code: 800)"""
    settle_max_steps: int = bounded(40, 5, 1000)
    """cap on control periods (8 ms each) spent settling one grid point"""
    ft_noise: bool = True
    """sensor noise, bias, drift model on (the issue asks for it on during collection)"""
    clearance_mm: float = bounded(1.0, 0.02, 5.0)
    """diametral peg-hole clearance [mm] (paper: 1 mm)"""
    peg_diameter_mm: float = bounded(30.0, 10.0, 40.0)
    """peg diameter [mm] (paper: not stated; the simulator's default)"""
    fig8_offset_mm: float = bounded(6.0, 0.5, 10.0)
    """Fig 8 start errors: (+-a, +-a) [mm], one per quadrant (paper: values not given)"""
    search_step_mm: float = bounded(0.5, 0.05, 5.0)
    """search increment [mm] (paper: 0.5)"""
    max_search_steps: int = bounded(120, 5, 5000)
    """cap on moves of one search in the 3D simulator"""
    sim_starts: int = bounded(4, 0, 500)
    """random starts per seed searched by the MLP in the 3D simulator, besides the four Fig 8
    starts (they also check the map probe of the comparison)"""
    compare_starts: int = bounded(100, 4, 5000)
    """random starts per seed for the MLP / spiral / random-walk comparison (issue: >= 100)"""
    compare_max_steps: int = bounded(1500, 10, 100000)
    """cap on moves per search in the comparison (a spiral from 10 mm needs ~1300)"""
    map_half_range_mm: float = bounded(12.0, 0.5, 14.0)
    """half width of the second, independent collection the comparison's probe reads [mm]; its
    nodes are the search lattice (spacing = ``search_step_mm``), pressed with the sensor noise
    off (the probe adds the sensor's noise at every reading); wider than the starts' ±10 mm
    because searches wander"""
    slide_check: bool = True
    """also run the four Fig 8 searches with each move executed in contact (deviation 3)"""
    render_gif: bool = True
    """write an animated GIF of one search"""

    QUICK: ClassVar[dict[str, Any]] = {"seeds": 1, "grid_half_range_mm": 3.0, "grid_spacing_mm": 0.5,
                                       "map_half_range_mm": 4.0, "sim_starts": 0, "compare_starts": 8,
                                       "compare_max_steps": 300, "max_search_steps": 30,
                                       "fig8_offset_mm": 2.5, "slide_check": False}

    def check(self) -> None:
        for name, half in (("grid_spacing_mm", "grid_half_range_mm"), ("search_step_mm", "grid_half_range_mm"),
                           ("search_step_mm", "map_half_range_mm")):
            k = getattr(self, half) / getattr(self, name)
            if abs(k - round(k)) > 1e-6:
                raise ParameterError(f"{name} = {getattr(self, name)!r} must divide "
                                     f"{half} = {getattr(self, half)!r} into whole steps")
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

    # ---------------------------------------------------------------- derived
    def press(self) -> PressSettings:
        return PressSettings(force_target=self.force_target_n, force_band=self.force_band_n,
                             steady_steps=self.steady_steps, damping_z=self.damping_z,
                             settle_max_steps=self.settle_max_steps)

    def env_kwargs(self) -> dict:
        return {"clearance_mm": self.clearance_mm, "peg_diameter_mm": self.peg_diameter_mm,
                "ft_noise": self.ft_noise}

    @property
    def fig8_starts(self) -> np.ndarray:
        """(4, 2) start offsets [m] in the order of Fig 8: left-up, right-up, left-down, right-down."""
        a = self.fig8_offset_mm * MM
        return np.array([[-a, a], [a, a], [-a, -a], [a, -a]])


# ----------------------------------------------------------------------------- the force loop
@dataclass(frozen=True)
class PressSettings:
    """The force loop of Section III-A-1 (SI units)."""

    force_target: float = 5.0  # [N] Fz the plate should push back with
    force_band: float = 0.5  # [N] settled band around the target
    steady_steps: int = 3  # [-] settled periods before a sample / a move
    damping_z: float = 800.0  # [N s/m] B_d along z
    settle_max_steps: int = 40  # [-] cap per settle (control periods)

    def __post_init__(self):
        for name in ("force_target", "force_band", "damping_z"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(f"{name} = {v!r} must be a finite number > 0")
        for name in ("steady_steps", "settle_max_steps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ParameterError(f"{name} = {v!r} must be an integer >= 1")


class ForceLoop:
    """The hybrid force/position controller of paper 000 (Sec. III-A-1) on an ``InsertEnv``.

    Force along z by eq. (1) (``AdmittanceController`` with ``M_d = 0.008``, ``B_d = damping_z``,
    at the env's control period), position in x, y (queued steps executed only after the force
    has been settled for ``steady_steps`` periods), attitude held. The wrench fed back is the
    sensor's (``info["wrench"]``, base frame, at the sensor origin): only its z force is used.

    Args:
        env: a ``peginhole.envs.insert.InsertEnv`` (unwrapped).
        press: :class:`PressSettings`.
    """

    def __init__(self, env, press: PressSettings = PressSettings()):
        self.env = env
        self.press = press
        dt = env.substeps * env.sim.spec.physics_dt
        B = np.array([1.0, 1.0, press.damping_z, 1.0, 1.0, 1.0])  # only z is used (S)
        self.ctl = HybridForcePositionController(
            SELECT_Z, AdmittanceController(M_VIRTUAL, B, dt), force_tolerance=press.force_band,
            steady_steps=press.steady_steps)
        self.target = np.array([0.0, 0.0, press.force_target, 0.0, 0.0, 0.0])
        self.info: dict | None = None
        self.fz_trace: list[float] = []
        self.moves: list[int] = []  # indices into fz_trace where a position step executed
        self.frames: list[np.ndarray] | None = None

    def touch_down(self, offset: np.ndarray, *, seed: int) -> dict:
        """Reset the arm with the peg tip ``APPROACH_HEIGHT`` above the plate at ``offset`` [m]
        from the hole centre, then press until the force has settled (or the peg fell)."""
        off = np.asarray(offset, dtype=float)
        _, self.info = self.env.reset(seed=int(seed), options={"offset_mm": tuple(off / MM), "tilt_deg": (0.0, 0.0)})
        self.ctl.reset()
        self.fz_trace, self.moves = [], []
        self.settle()
        self._frame()
        return self.info

    def _period(self) -> bool:
        dx, moved = self.ctl.step(self.info["wrench"], self.target)
        _, _, _, _, self.info = self.env.step_pose(dx)
        self.fz_trace.append(float(self.info["wrench"][2]))
        if moved:
            self.moves.append(len(self.fz_trace) - 1)
        return moved

    def settle(self, *, stop_depth: float | None = None) -> int:
        """Run control periods until the force has been settled ``steady_steps`` times in a row
        (and no move is pending), or the peg is ``stop_depth`` [m] into the hole, or the cap.
        Returns the periods run."""
        cap = self.press.settle_max_steps
        for k in range(1, cap + 1):
            self._period()
            if not self.ctl.busy and self.ctl.steady_count >= self.press.steady_steps:
                return k
            if stop_depth is not None and self.info["depth_mm"] * MM > stop_depth:
                return k
        return cap

    @property
    def settled(self) -> bool:
        return (not self.ctl.busy) and self.ctl.steady_count >= self.press.steady_steps

    def move(self, dxy, *, stop_depth: float | None = None) -> int:
        """Queue an xy step [m]; it executes once the force is steady; then settle again."""
        step = np.zeros(6)
        step[:2] = np.asarray(dxy, dtype=float)
        self.ctl.command(step)
        n = 0
        while self.ctl.busy and n < self.press.settle_max_steps:
            self._period()
            n += 1
        if self.ctl.busy:  # the force never settled: the paper's rule forbids the move
            self.ctl.command(np.zeros(6))
        n += self.settle(stop_depth=stop_depth)
        self._frame()
        return n

    def peck(self, dxy, *, lift: float, stop_depth: float | None = None) -> int:
        """Lift the peg ``lift`` [m] off the plate, step ``dxy`` [m] in free space, press again.

        One period each for the lift and the step (pure position increments), then the force
        loop approaches and settles as in :meth:`touch_down`. The reading after a move is then
        taken in the same contact state as the collection's (a fresh press), not with the
        sliding friction a move in contact leaves behind. Returns the periods run.
        """
        self.ctl.reset()
        for delta in ((0.0, 0.0, float(lift)), (float(dxy[0]), float(dxy[1]), 0.0)):
            _, _, _, _, self.info = self.env.step_pose(np.array([*delta, 0.0, 0.0, 0.0]))
            self.fz_trace.append(float(self.info["wrench"][2]))
        self.moves.append(len(self.fz_trace) - 1)
        n = 2 + self.settle(stop_depth=stop_depth)
        self._frame()
        return n

    def _frame(self) -> None:
        if self.frames is not None:
            self.frames.append(self.env.sim.render())

    # readings
    @property
    def wrench(self) -> np.ndarray:
        return np.asarray(self.info["wrench"], dtype=float).copy()

    @property
    def tip_z(self) -> float:
        """Peg tip height above the plate top [m] (negative inside the hole)."""
        return -self.info["depth_mm"] * MM

    @property
    def offset(self) -> np.ndarray:
        """Measured lateral offset of the peg tip from the hole centre [m]."""
        return np.asarray(self.info["offset_mm"], dtype=float) * MM


def make_env(*, clearance_mm: float = 1.0, peg_diameter_mm: float = 30.0, ft_noise: bool = True,
             render: bool = False):
    """The ``Insert-v0`` scene of the search: one peg, the paper's 1 mm clearance, a 40 mm hole.

    The episode cap and the unsafe-force termination of the env are not used here (the force
    loop keeps its own cap); the reset height is :data:`APPROACH_HEIGHT`.
    """
    from peginhole.envs.insert import InsertEnv
    return InsertEnv(clearance_mm=clearance_mm, peg_diameter_mm=peg_diameter_mm, ft_noise=ft_noise,
                     init_height_mm=APPROACH_HEIGHT / MM, terminate_on_unsafe=False, max_steps=10**9,
                     render_mode="rgb_array" if render else None)


def point_seed(seed: int, index: int) -> int:
    """Seed of one grid point: independent of how the grid is split between processes."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1, dtype=np.uint32)[0])


# ----------------------------------------------------------------------------- data collection
def collect_points(offsets: np.ndarray, indices: np.ndarray, *, seed: int, press: PressSettings,
                   env_kwargs: dict) -> dict:
    """Press at each offset [m] (one reset each) and read the settled wrench.

    Returns arrays: ``wrench`` (n, 6) [N, N m], ``position`` (n, 3) [m] (commanded Px, Py;
    measured Pz of the tip relative to the plate top), ``settle_steps`` (n,), ``settled`` (n,),
    ``measured_xy`` (n, 2) [m], ``max_fz`` (n,) [N], ``lever`` (n,) sensor origin to tip [m].
    """
    env = make_env(**env_kwargs)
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


def collect_dataset(seed: int, half_range: float, spacing: float, press: PressSettings, env_kwargs: dict,
                    n_jobs: int = 1, progress: bool = True) -> dict:
    """The data-collection stage of Section III-A-2 over the square grid, rows in parallel.

    Args:
        seed: collection seed (sensor noise of every point is derived from it and the point).
        half_range, spacing: the grid [m] (:func:`peginhole.learn.direction_mlp.grid_offsets`).
        press: the force loop.
        env_kwargs: :func:`make_env` arguments.
        n_jobs: processes; rows are dealt out in ``4 * n_jobs`` chunks.

    Returns a dict with ``dataset`` (:class:`~peginhole.learn.direction_mlp.DirectionDataset`)
    and the per-point diagnostics of :func:`collect_points`.
    """
    import joblib
    from tqdm.auto import tqdm

    xy = dm.grid_offsets(half_range, spacing)
    n_side = int(round(math.sqrt(len(xy))))
    rows = np.arange(len(xy)).reshape(n_side, n_side)
    # a few chunks per process balance the load; small grids get one per process (each chunk
    # builds its own scene, ~0.5 s)
    n_chunks = max(1, min(n_side, int(n_jobs) * (4 if len(xy) > 1000 else 1)))
    chunks = [c.ravel() for c in np.array_split(rows, n_chunks)]
    job = joblib.delayed(collect_points)
    calls = [job(xy[c], c, seed=seed, press=press, env_kwargs=env_kwargs) for c in chunks]
    bar = tqdm(total=len(xy), desc=f"collect seed {seed}", mininterval=2.0, disable=not progress)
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


# ----------------------------------------------------------------------------- the search in the simulator
class SimProbe:
    """``probe(xy) -> (wrench, drop)`` on the 3D simulator, for :func:`run_search` (Section IV-A).

    The first call touches down at ``xy`` (reset above the plate, press until the force has
    settled) and takes the tip height there as the start height; every later call moves the peg
    by ``xy - last xy`` through the hybrid controller (the move waits for a settled force, then
    the force loop settles again) and returns the settled sensor wrench and how far the tip is
    below its start height. A peg over the hole keeps falling under the force loop and the
    settle ends once it is ``stop_depth`` deep (so a success costs no more periods than needed).

    ``xy`` is the commanded peg offset from the hole centre [m] (the strategies never use it;
    a real robot would command base-frame positions instead).

    Args:
        loop: a :class:`ForceLoop` on an env.
        seed: the env's reset seed (sensor noise of this search).
        stop_depth: [m] fall depth at which a settle stops (default: just past the success drop).
    """

    def __init__(self, loop: ForceLoop, *, seed: int, stop_depth: float = DROP_THRESHOLD + 0.2 * MM,
                 mode: str = "peck", lift: float = PECK_LIFT):
        if mode not in MOVE_MODES:
            raise ParameterError(f"mode = {mode!r} is not allowed: choose {', '.join(MOVE_MODES)}")
        self.mode = mode
        self.lift = float(lift)
        self.loop = loop
        self.seed = int(seed)
        self.stop_depth = float(stop_depth)
        self.xy: np.ndarray | None = None
        self.z0 = 0.0
        self.periods = 0
        self.max_fz = 0.0
        self.settled_fz: list[float] = []

    def __call__(self, xy) -> tuple[np.ndarray, float]:
        xy = np.asarray(xy, dtype=float)
        if self.xy is None:
            self.loop.touch_down(xy, seed=self.seed)
            self.z0 = self.loop.tip_z
        else:
            if self.mode == "slide":
                self.loop.move(xy - self.xy, stop_depth=self.stop_depth)
            else:
                self.loop.peck(xy - self.xy, lift=self.lift, stop_depth=self.stop_depth)
        self.xy = xy.copy()
        self.periods = len(self.loop.fz_trace)
        self.max_fz = max(self.loop.fz_trace)
        self.settled_fz.append(float(self.loop.wrench[2]))
        return self.loop.wrench, float(self.z0 - self.loop.tip_z)


def search_hole(env, model, start_offset, *, seed: int = 0, press: PressSettings = PressSettings(),
                step: float = 0.5 * MM, max_steps: int = 120, max_offset: float = 15 * MM,
                mode: str = "peck", render: bool = False) -> SearchResult:
    """The searching phase of paper 000 on ``env``: touch down at ``start_offset`` [m] from the
    hole centre, then let ``model`` pick each ``step`` [m] move from the live wrench until the peg
    has dropped more than 3 mm (Section IV-A).

    This is the entry point of the entire-process experiment (notebook 02): after a success
    the env is left with the peg in the hole and the force loop settled, ready for insertion.

    Args:
        env: an unwrapped ``InsertEnv`` (e.g. from :func:`make_env`); it is reset here.
        model: a trained :class:`~peginhole.learn.direction_mlp.DirectionModel` (or any
            callable wrench -> label in 0..3).
        start_offset: ``(2,)`` start error of the peg from the hole centre [m].
        seed: reset seed of the env (sensor noise).
        press: the force loop's settings.
        step, max_steps, max_offset: search increment [m], cap on moves, give-up distance [m].
        mode: ``"peck"`` (lift 0.3 mm, move, press again: the default, see :class:`SimProbe`) or
            ``"slide"`` (the move executed in contact by the hybrid controller).
        render: also collect one RGB frame per move (returned in ``result.frames``).

    Returns:
        :class:`~peginhole.control.search.SearchResult` with extra attributes ``fz`` (the z force
        of every control period), ``moves`` (the periods at which a move executed),
        ``settled_fz`` (the settled z force after each move) and ``frames`` (when ``render``).
    """
    loop = ForceLoop(env, press)
    if render:
        loop.frames = []
    probe = SimProbe(loop, seed=seed, mode=mode)
    result = run_search(MLPGuided(model, step), probe, start_offset, max_steps=max_steps,
                        max_offset=max_offset)
    return SimSearch(**vars(result), fz=np.array(loop.fz_trace), moves=np.array(loop.moves, int),
                     settled_fz=np.array(probe.settled_fz), frames=loop.frames or [])


@dataclass(frozen=True)
class SimSearch(SearchResult):
    """A :class:`SearchResult` from the simulator, with the force loop's record."""

    fz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    moves: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    settled_fz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    frames: list = field(default_factory=list)

    def summary(self) -> dict:
        """Plain numbers (no frames) for caching and tables."""
        return {"success": self.success, "steps": self.steps, "reason": self.reason,
                "start": self.trajectory[0].copy(), "max_fz": float(self.fz.max()) if self.fz.size else 0.0}


# ----------------------------------------------------------------------------- the map probe (comparison only)
FELL_DEPTH = 1.0 * MM  # [m] a collection point whose tip settled this far below the plate top fell into the hole


class MapProbe:
    """A cheap ``probe(xy) -> (wrench, drop)`` read off a collection over the plate.

    The wrench is bilinear between the four nodes around ``xy`` (clamped at the grid's edge)
    plus a fresh draw of the sensor's filtered white noise, so that a revisit does not repeat a
    reading exactly; the peg "drops" (``drop = 2 * DROP_THRESHOLD``) where the nearest node is
    one at which the peg fell into the hole during that collection (tip more than
    :data:`FELL_DEPTH` below the plate top), else ``drop = 0``.

    It stands in for :class:`SimProbe` in the many-start strategy comparison, where the 3D
    simulator would need hours. Built on a noise-free collection whose nodes are the search
    lattice (spacing = search step, starts on nodes), every reading of a four-direction search
    is the simulator's own press at that node (a peck search presses afresh after every move)
    plus the sensor's white noise; what it leaves out is the tare's residual offset (about
    0.01 N, one per search) and the drift over a search (below 1e-3 N). The notebook checks it
    against the simulator on common starts. Use a collection *independent* of the classifier's
    training data.

    Args:
        dataset: a :class:`DirectionDataset` on a square grid (e.g. from :func:`collect_dataset`).
        spacing: its node spacing [m].
        rng: the caller's generator for the added noise.
        noise: std of the added noise per wrench component ``(6,)`` [N, N m]; default: the
            sensor model's white noise after its low-pass filter.
    """

    def __init__(self, dataset: dm.DirectionDataset, spacing: float, rng: np.random.Generator,
                 noise: np.ndarray | None = None):
        px, py = dataset.column("Px"), dataset.column("Py")
        ix, iy = np.round(px / spacing).astype(int), np.round(py / spacing).astype(int)
        nx, ny = ix.max() - ix.min() + 1, iy.max() - iy.min() + 1
        if nx * ny != len(dataset):
            raise ParameterError(f"dataset must be a full square grid of spacing {spacing!r} m "
                                 f"({nx} x {ny} nodes expected, got {len(dataset)} samples)")
        self.spacing = float(spacing)
        self.x0, self.y0 = ix.min() * spacing, iy.min() * spacing
        self.shape = (ny, nx)
        self.wrench = np.empty((ny, nx, 6))
        self.wrench[iy - iy.min(), ix - ix.min()] = dataset.wrench
        self.fell = np.zeros((ny, nx), bool)
        self.fell[iy - iy.min(), ix - ix.min()] = dataset.column("Pz") < -FELL_DEPTH
        self.rng = rng
        self.noise = filtered_sensor_noise() if noise is None else np.asarray(noise, float)

    def node(self, xy) -> tuple[float, float]:
        """Fractional node coordinates (column, row) of ``xy`` [m], clamped to the grid."""
        cx = np.clip((xy[0] - self.x0) / self.spacing, 0, self.shape[1] - 1)
        cy = np.clip((xy[1] - self.y0) / self.spacing, 0, self.shape[0] - 1)
        return float(cx), float(cy)

    def in_hole(self, xy) -> bool:
        cx, cy = self.node(xy)
        return bool(self.fell[int(round(cy)), int(round(cx))])

    def __call__(self, xy) -> tuple[np.ndarray, float]:
        cx, cy = self.node(np.asarray(xy, float))
        i0, j0 = min(int(cy), self.shape[0] - 2), min(int(cx), self.shape[1] - 2)
        ty, tx = cy - i0, cx - j0
        w = ((1 - ty) * ((1 - tx) * self.wrench[i0, j0] + tx * self.wrench[i0, j0 + 1])
             + ty * ((1 - tx) * self.wrench[i0 + 1, j0] + tx * self.wrench[i0 + 1, j0 + 1]))
        w = w + self.noise * self.rng.standard_normal(6)
        return w, (2 * DROP_THRESHOLD if self.fell[int(round(cy)), int(round(cx))] else 0.0)


def filtered_sensor_noise() -> np.ndarray:
    """Std ``(6,)`` [N, N m] of the sensor model's white noise after its first-order low-pass
    (``sigma * sqrt(a / (2 - a))`` for ``y += a (x - y)``)."""
    from peginhole.sim.arm3d import SimSpec
    from peginhole.sim.ft_sensor import FTSensorSpec
    s, dt = FTSensorSpec(), SimSpec().physics_dt
    a = 1.0 if s.cutoff_hz == 0 else dt / (1.0 / (2 * math.pi * s.cutoff_hz) + dt)
    return np.array([s.noise_force] * 3 + [s.noise_torque] * 3) * math.sqrt(a / (2 - a))


STRATEGIES = ("MLP", "spiral", "random walk")


def random_starts(rng: np.random.Generator, n: int, half_range: float, step: float) -> np.ndarray:
    """``(n, 2)`` start errors [m] uniform over the nodes of the search lattice (spacing
    ``step`` [m]) in the square ``±half_range`` [m], so that a four-direction search only visits
    nodes of a collection on that lattice."""
    k = int(round(half_range / step))
    return rng.integers(-k, k + 1, (int(n), 2)).astype(float) * step


def compare_strategies(seed: int, model, map_data: dm.DirectionDataset, map_spacing: float, starts: np.ndarray,
                       *, step: float = 0.5 * MM, max_steps: int = 1500, max_offset: float = 25 * MM,
                       progress: bool = True) -> dict:
    """MLP vs Archimedean spiral vs random walk from the same ``starts`` [m], on a :class:`MapProbe`.

    The spiral's pitch equals its step (every point of the swept disc within about 0.35 mm of a
    visited point, inside the drop region); the random walk uses the MLP's four moves.

    Returns ``{strategy: {"success": (n,), "steps": (n,), "reason": [...], "end": (n, 2)}}``.
    """
    from tqdm.auto import tqdm

    rng = np.random.default_rng([int(seed), 7])
    probe = MapProbe(map_data, map_spacing, rng)
    makers = {"MLP": lambda: MLPGuided(model, step), "spiral": lambda: Spiral(step),
              "random walk": lambda: RandomWalk(rng, step)}
    out = {}
    for name, make in makers.items():
        res = [run_search(make(), probe, s, max_steps=max_steps, max_offset=max_offset)
               for s in tqdm(starts, desc=f"{name} (seed {seed})", mininterval=2.0, disable=not progress)]
        out[name] = {"success": np.array([r.success for r in res]), "steps": np.array([r.steps for r in res]),
                     "reason": [r.reason for r in res], "end": np.array([r.trajectory[-1] for r in res])}
    return out


# ----------------------------------------------------------------------------- one seed
def train_seed(seed: int, dataset: dm.DirectionDataset) -> dm.DirectionModel:
    """The paper's classifier trained with ``seed`` (split + initial weights)."""
    return dm.train_direction_mlp(dataset, seed=seed)


def sim_searches(seed: int, model, starts: np.ndarray, *, press: PressSettings, env_kwargs: dict,
                 step: float, max_steps: int, mode: str = "peck", progress: bool = True) -> list[SimSearch]:
    """MLP searches in the 3D simulator from each of ``starts`` [m] (one env, reset per search)."""
    from tqdm.auto import tqdm

    env = make_env(**env_kwargs)
    try:
        return [search_hole(env, model, s, seed=point_seed(seed, 10_000 + i), press=press, step=step,
                            max_steps=max_steps, mode=mode)
                for i, s in enumerate(tqdm(starts, desc=f"3D searches (seed {seed})", mininterval=2.0,
                                           disable=not progress))]
    finally:
        env.close()


def min_moves(start: np.ndarray, step: float, capture: float = 0.0) -> int:
    """Four-direction moves of ``step`` [m] from ``start`` [m] to within ``capture`` [m] of the
    hole centre per axis; with ``capture = 0`` the claim's yardstick ``(|dx| + |dy|) / step``
    (rounded up per axis)."""
    return int(sum(max(0, math.ceil((abs(c) - capture) / step)) for c in np.asarray(start, float)))


def force_regulated(results: list[SimSearch], press: PressSettings, force_limit: float,
                    ring: float = 2.0 * MM, level: float = 0.2 * MM) -> dict:
    """The safety-and-stability test of Section III-A-1 over searches.

    ``holds`` if (a) after every move on the flat plate (commanded more than ``ring`` [m] from
    the hole centre, beyond the 0.5 mm radial clearance and the 1 mm chamfer, with the tip
    within ``level`` [m] of its start height) the force settled in its band within the cap,
    and (b) the z force never reached ``force_limit`` [N]. Elsewhere the peg may be sliding down
    the chamfer, falling, or caught in the hole's mouth (then the arm no longer follows the
    commanded xy), which no force loop settles; those moves are returned apart.

    Returns ``holds``, ``fraction_settled`` (flat plate), ``max_fz`` [N], the settled forces
    ``settled`` (flat plate) and ``settled_near`` (elsewhere) [N].
    """
    flat, near = [], []
    for r in results:
        for xy, fz, drop in zip(r.trajectory, r.settled_fz, r.drops):
            on_plate = np.hypot(*xy) > ring and abs(drop) < level
            (flat if on_plate else near).append(fz)
    flat, near = np.array(flat), np.array(near)
    in_band = np.abs(flat - press.force_target) <= press.force_band
    max_fz = max(float(r.fz.max()) for r in results)
    return {"fraction_settled": float(in_band.mean()) if flat.size else float("nan"), "max_fz": max_fz,
            "holds": bool(in_band.all() and max_fz < force_limit), "settled": flat, "settled_near": near}


def lateral_force_against_moves(results: list[SearchResult]) -> np.ndarray:
    """Per move, the lateral sensor force [N] against the move just made, ``-F_xy . u``
    (``u`` the move's unit vector): the friction a move in contact leaves behind."""
    out = []
    for r in results:
        d = np.diff(np.asarray(r.trajectory), axis=0)
        n = np.linalg.norm(d, axis=1)
        ok = n > 0
        u = d[ok] / n[ok, None]
        out.append(-np.sum(np.asarray(r.wrenches)[1:][ok, :2] * u, axis=1))
    return np.concatenate(out) if out else np.zeros(0)


# ----------------------------------------------------------------------------- notebook stages
def collect(run, cfg: Config) -> tuple[dict, dict]:
    """The expensive stage: the training collection on the paper's grid and the independent map
    collection of the comparison, both cached (keyed by every parameter and seed) and saved
    under ``run.data_path`` as ``.npz`` and ``.csv`` (see :meth:`DirectionDataset.save`)."""
    fn = run.memory.cache(collect_dataset, ignore=["n_jobs", "progress"])
    half = cfg.grid_half_range_mm * MM
    train = fn(cfg.collection_seed, half, cfg.grid_spacing_mm * MM, cfg.press(), cfg.env_kwargs(),
               n_jobs=cfg.n_jobs)
    # the map: the search lattice, noise off (the probe adds the sensor noise at each reading)
    probe_map = fn(cfg.collection_seed + 1, cfg.map_half_range_mm * MM, cfg.search_step_mm * MM, cfg.press(),
                   {**cfg.env_kwargs(), "ft_noise": False}, n_jobs=cfg.n_jobs)
    for name, part in (("dataset", train), ("map", probe_map)):
        for ext in ("npz", "csv"):
            part["dataset"].save(run.data_path(f"01_search_mlp_{name}.{ext}"))
    return train, probe_map


def run_seed(seed: int, dataset: dm.DirectionDataset, map_data: dm.DirectionDataset, cfg_dict: dict) -> dict:
    """Everything of one seed: train the MLP, Table-1 metrics, direction field, the four Fig 8
    searches and ``sim_starts`` random searches in the 3D simulator, and the strategy comparison
    on the map probe. ``cfg_dict`` is ``Config.as_dict()`` (plain values, for the cache key)."""
    from peginhole.seeding import seed_everything

    cfg = Config(**cfg_dict)
    rng = seed_everything(seed)
    model = train_seed(seed, dataset)
    metrics = dm.evaluate(model, dataset, split="test")
    field_ = dm.direction_field(model, dataset, cfg.grid_spacing_mm * MM)
    half = cfg.grid_half_range_mm * MM
    step = cfg.search_step_mm * MM
    sim_start = np.vstack([cfg.fig8_starts, random_starts(rng, cfg.sim_starts, half, step)])
    searches = sim_searches(seed, model, sim_start, press=cfg.press(), env_kwargs=cfg.env_kwargs(),
                            step=step, max_steps=cfg.max_search_steps)
    starts = random_starts(rng, cfg.compare_starts, half, step)
    comparison = compare_strategies(seed, model, map_data, step, starts, step=step,
                                    max_steps=cfg.compare_max_steps)
    # the map probe from the 3D simulator's own starts, MLP only, to check it against the simulator
    check = compare_strategies(seed, model, map_data, step, sim_start, step=step,
                               max_steps=cfg.max_search_steps, progress=False)["MLP"]
    return {"seed": seed, "model": model, "metrics": metrics, "field": field_, "sim_starts": sim_start,
            "searches": searches, "starts": starts, "comparison": comparison, "map_check": check}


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


def markdown_table(rows: list[dict], digits: int = 2) -> str:
    """Rows of dicts as a Markdown table (numbers rounded)."""
    if not rows:
        return "(no rows)"
    keys = list(rows[0])
    def fmt(v):
        if isinstance(v, (float, np.floating)):
            return "n/a" if not np.isfinite(v) else f"{v:.{digits}f}"
        return str(v)
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(fmt(r[k]) for k in keys) + " |" for r in rows]
    return "\n".join(lines)


def gif_frames(model, start, cfg: Config, *, seed: int = 0) -> tuple[SimSearch, list[np.ndarray]]:
    """One search in the simulator, rendered: the camera image after every settled probe beside
    the path and the drop so far (:func:`peginhole.plotting.search.search_gif_frames`)."""
    from peginhole.plotting.search import search_gif_frames

    env = make_env(**cfg.env_kwargs(), render=True)
    try:
        res = search_hole(env, model, start, seed=point_seed(seed, 99_999), press=cfg.press(),
                          step=cfg.search_step_mm * MM, max_steps=cfg.max_search_steps, render=True)
    finally:
        env.close()
    return res, search_gif_frames(res, res.frames, hole_radius=0.5 * cfg.clearance_mm * MM)


# ----------------------------------------------------------------------------- tables and figures
def hole_radius(cfg: Config) -> float:
    """Hole radius [m] of the scene."""
    return 0.5 * (cfg.peg_diameter_mm + cfg.clearance_mm) * MM


def sensor_to_tip(dataset: dm.DirectionDataset) -> float:
    """Distance from the sensor origin to the peg tip centre [m] recorded with a collection."""
    return float(dataset.meta["sensor_to_tip_m"])


def moments_about_tip(wrench: np.ndarray, lever: float) -> np.ndarray:
    """``(n, 2)`` moments ``[Mx, My]`` [N m] about the tip centre of a vertical tool, from sensor
    readings ``(n, 6)`` about the sensor origin ``lever`` [m] above it: ``M - r x F``, ``r = -lever e_z``."""
    w = np.atleast_2d(np.asarray(wrench, float))
    return np.column_stack([w[:, 3] - lever * w[:, 1], w[:, 4] + lever * w[:, 0]])


def contact_load_share(offsets: np.ndarray, *, press: PressSettings, env_kwargs: dict) -> list[dict]:
    """How the plate carries a settled press: for each offset [m] (sensor noise off), the share
    of the normal force on the most loaded contact point, the touching points (distance <= 0),
    and where the load sits relative to the tip centre (force-weighted centroid [mm], its
    distance from the peg axis, and the cosine between it and the offset: +1 = on the far side
    from the hole, as an evenly loaded crescent would be)."""
    env = make_env(**{**env_kwargs, "ft_noise": False})
    try:
        loop = ForceLoop(env, press)
        rows = []
        for off in np.atleast_2d(np.asarray(offsets, float)):
            loop.touch_down(off, seed=0)
            tip = env.sim.peg_tips()[0]
            cps = [c for c in env.sim.contacts() if c[3] <= 0.0]
            fn = np.array([c[2] for c in cps])
            xy = np.array([c[0][:2] - tip[:2] for c in cps]).reshape(-1, 2)
            cen = (fn @ xy) / fn.sum() if fn.sum() > 0 else np.full(2, np.nan)
            rows.append({"offset [mm]": f"({off[0] / MM:+.1f}, {off[1] / MM:+.1f})", "touching points": len(cps),
                         "largest point's share": float(fn.max() / fn.sum()) if fn.sum() > 0 else float("nan"),
                         "centroid [mm]": f"({cen[0] / MM:+.1f}, {cen[1] / MM:+.1f})",
                         "centroid radius [mm]": float(np.hypot(*cen) / MM),
                         "cos(centroid, offset)": float(cen @ off / (np.linalg.norm(cen) * np.linalg.norm(off)))})
        return rows
    finally:
        env.close()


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


def confusion_and_field_figure(result: dict, cfg: Config):
    from peginhole.plotting import plt
    from peginhole.plotting import search as plots

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), constrained_layout=True,
                             gridspec_kw={"width_ratios": [1, 1.45]})
    plots.plot_confusion(axes[0], result["metrics"], title=f"confusion matrix (held-out, seed {result['seed']})")
    step = max(1, int(round(1.0 / cfg.grid_spacing_mm)))
    plots.plot_direction_field(axes[1], result["field"], arrows_every=step, hole_radius=hole_radius(cfg),
                               title="predicted move over the grid (all samples)")
    return fig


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


def map_reading_residuals(results: list[dict], map_data: dm.DirectionDataset, step: float,
                          ring: float = 2.0 * MM, level: float = 0.2 * MM) -> dict:
    """Live readings of the 3D-simulator searches against the map's node at the same commanded
    position, pooled over seeds, on the flat plate only (as in :func:`force_regulated`: more than
    ``ring`` [m] from the hole centre, tip within ``level`` [m] of its start height; elsewhere the
    peg may hang in the hole's mouth while the commanded position runs away, which no press of
    the map reproduces).

    Returns ``readings`` (count), ``median`` and ``p95`` ``(6,)`` of |live - map| [N, N m], and
    ``noise`` ``(6,)``, the std of the sensor's filtered white noise (a live reading and the
    noise-free map node would differ by about ``0.67 * noise`` in the median if the map were
    the live press exactly).
    """
    probe = MapProbe(map_data, step, np.random.default_rng(0), noise=np.zeros(6))
    diffs = []
    for r in results:
        for s in r["searches"]:
            for xy, w, drop in zip(s.trajectory, s.wrenches, s.drops):
                if np.hypot(*xy) > ring and abs(drop) < level:
                    diffs.append(np.asarray(w) - probe(np.asarray(xy))[0])
    d = np.abs(np.array(diffs).reshape(-1, 6))
    empty = np.full(6, np.nan)
    return {"readings": len(d), "median": np.median(d, axis=0) if len(d) else empty,
            "p95": np.percentile(d, 95, axis=0) if len(d) else empty, "noise": filtered_sensor_noise()}


def comparison_figure(results: list[dict], cfg: Config):
    from peginhole.plotting import plt
    from peginhole.plotting import search as plots

    fig = plt.figure(figsize=(14, 4.4), constrained_layout=True)
    gs = fig.add_gridspec(1, 4, width_ratios=[1, 1, 1.5, 1.5])
    ax_rate, ax_steps = fig.add_subplot(gs[0]), fig.add_subplot(gs[1])
    per = {name: [[_Outcome(bool(ok), int(st)) for ok, st in zip(r["comparison"][name]["success"],
                                                                  r["comparison"][name]["steps"])]
                  for r in results] for name in STRATEGIES}
    plots.plot_strategy_comparison([ax_rate, ax_steps], per)
    ax_rate.set_title(f"{len(results)} seeds x {len(results[0]['starts'])} starts", fontsize=10)
    for j, name in enumerate(("MLP", "spiral")):
        ax = fig.add_subplot(gs[2 + j])
        c = results[0]["comparison"][name]
        plots.plot_outcomes_over_starts(ax, results[0]["starts"], c["success"], steps=c["steps"],
                                        title=f"{name}: outcome by start (seed 0)")
    return fig


@dataclass(frozen=True)
class _Outcome:
    success: bool
    steps: int


def is_cycling(result: SearchResult, window: int = 8) -> bool:
    """True if a failed search spent its last ``window`` moves on at most two positions (two
    neighbouring nodes whose predicted moves point at each other)."""
    if result.success or len(result.trajectory) < window:
        return False
    tail = np.round(np.asarray(result.trajectory[-window:]) / 1e-6).astype(np.int64)
    return len(np.unique(tail, axis=0)) <= 2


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
    """The classifier of seed ``seed`` trained on the dataset this notebook saved
    (``<results>/data/01_search_mlp/01_search_mlp_dataset.npz``), for other notebooks.

    Example (the entire process of notebook 02)::

        model = search_mlp.trained_model(0)
        env = search_mlp.make_env()
        result = search_mlp.search_hole(env, model, np.array([4e-3, -3e-3]), seed=1)
        # result.success -> the peg is in the hole, the force loop settled; insert from here
    """
    from peginhole import paths

    path = paths.results_dir(quick, out_dir) / "data" / "01_search_mlp" / "01_search_mlp_dataset.npz"
    if not path.exists():
        raise ParameterError(f"{path} does not exist: run notebook 01 first "
                             "(python -m peginhole reproduce --only 01)")
    return train_seed(seed, dm.DirectionDataset.load(path))
