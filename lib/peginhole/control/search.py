"""Hole-search strategies and a simulator-agnostic search loop (paper 000, section IV-A).

The searching phase of paper 000: the peg touches down on the hole surface, the force loop
holds the contact force along z, and an upper-level planner picks the next xy move; the peg is
in the hole when it has dropped more than 3 mm below its start height. This module holds:

- strategies, all with one interface ``next_step(xy, wrench) -> dxy`` [m]:
  :class:`MLPGuided` (the paper's: a classifier's label -> a 0.5 mm move),
  :class:`Spiral` (Archimedean spiral with the same step, a classic blind search) and
  :class:`RandomWalk` (a seeded lattice random walk, the naive baseline);
- :func:`run_search`, the loop ``probe -> strategy -> probe ...`` with a success test and a
  step cap, where ``probe(xy) -> (wrench, drop)`` is supplied by the caller;
- :class:`SimProbe`, the live probe on the 3D simulator (touch down, then each move through
  the force loop of :mod:`peginhole.control.force_loop`, as Section IV-A, meeting the
  measurement-error model of :mod:`peginhole.control.measurement`), and
  :func:`search_hole`, the MLP search on an ``InsertEnv`` (also the search of the entire
  process, notebook 02); a cheap stand-in probe read off a recorded collection is
  :class:`peginhole.control.map_probe.MapProbe`;
- measures of finished searches: :func:`min_moves`, :func:`is_cycling`,
  :func:`force_regulated` (the safety-and-stability test of Section III-A-1) and
  :func:`lateral_force_against_moves`.

Frames and units: ``xy`` is the commanded peg position in the plane of the hole surface [m],
in whatever frame the caller's probe uses (the strategies never see the hole position);
``wrench`` is ``[Fx, Fy, Fz, Mx, My, Mz]`` [N, N m] in the same base frame; ``drop`` is how far
the peg tip is below its height at the start of the search [m], positive downwards.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from peginhole.axes import MOVES
from peginhole.config import ParameterError
from peginhole.control.force_loop import MM, ForceLoop, PressSettings
from peginhole.control.measurement import MeasurementErrors
from peginhole.learn.direction_mlp import N_LABELS

SEARCH_STEP = 0.5e-3        # [m] the paper's search increment ("set to 0.5 mm")
DROP_THRESHOLD = 3e-3       # [m] success: the peg is more than 3 mm below its start height
STRATEGIES = ("MLP", "spiral", "random walk")  # display names of the three strategies, in this order


def _check_step(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not np.isfinite(value) or value <= 0:
        raise ParameterError(f"{name} = {value!r} must be a finite number > 0 [m]")
    return float(value)


@runtime_checkable
class SearchStrategy(Protocol):
    """What :func:`run_search` needs from a strategy."""

    step: float
    """length of one move [m]"""

    def reset(self) -> None:
        """Start a new search (called by :func:`run_search` before the first move)."""

    def next_step(self, xy: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        """The next xy move ``(2,)`` [m] from the current position and wrench reading."""


# ----------------------------------------------------------------------------- ALGO LOGIC: strategies
class MLPGuided:
    """The paper's planner: the classifier's label for the live wrench -> one step that way.

    Paper 000, section IV-A: "the force/torque values in the x and y directions measured by
    the sensor were the input of the network, and the next search action was obtained in real
    time. The searching increment was set to 0.5 mm."

    Args:
        classify: maps one wrench ``(6,)`` to a label in ``0..3`` (up, down, left, right; see
            :data:`peginhole.learn.direction_mlp.LABEL_NAMES`), e.g. a trained
            :class:`~peginhole.learn.direction_mlp.DirectionModel`.
        step: move length [m], > 0.
    """

    def __init__(self, classify: Callable[[np.ndarray], int], step: float = SEARCH_STEP):
        if not callable(classify):
            raise ParameterError(f"classify must be callable (wrench -> label), got {type(classify).__name__}")
        self.classify = classify
        self.step = _check_step("step", step)
        self.last_label: int | None = None

    def reset(self) -> None:
        self.last_label = None

    def next_step(self, xy, wrench) -> np.ndarray:
        label = self.classify(np.asarray(wrench, dtype=float))
        if isinstance(label, np.ndarray):
            label = label.item() if label.size == 1 else label
        if isinstance(label, bool) or not isinstance(label, (int, np.integer)) or not 0 <= label < N_LABELS:
            raise ParameterError(f"classify returned {label!r}; it must return one label in 0..{N_LABELS - 1}")
        self.last_label = int(label)
        return MOVES[self.last_label] * self.step


def spiral_arc_length(theta, pitch: float) -> np.ndarray:
    """Arc length [m] of the Archimedean spiral ``r = pitch * theta / (2 pi)`` from 0 to ``theta``.

    ``s(theta) = b/2 * (theta * sqrt(1 + theta^2) + asinh(theta))`` with ``b = pitch / (2 pi)``.
    """
    theta = np.asarray(theta, dtype=float)
    b = pitch / (2 * np.pi)
    return 0.5 * b * (theta * np.sqrt(1 + theta * theta) + np.arcsinh(theta))


class Spiral:
    """Archimedean spiral search from the start position, equal arc length per move.

    The k-th visited point lies on ``r = pitch * theta / (2 pi)`` at arc length ``k * step``
    from the start (found by Newton's method on :func:`spiral_arc_length`), so successive
    turns are ``pitch`` apart and successive points one ``step`` apart along the curve (the
    straight move is a chord, slightly shorter than ``step`` near the centre). The spiral
    ignores the wrench: it is the classic blind search.

    Reaching radius ``R`` takes about ``pi R^2 / (pitch * step)`` moves (the area swept per move
    is ``pitch * step``); every point of that disc is then within about
    ``hypot(pitch, step) / 2`` of a visited point.

    Args:
        step: arc length between visited points [m], > 0 (the paper's search increment).
        pitch: distance between successive turns [m], > 0; defaults to ``step``.
        clockwise: turn direction (counter-clockwise by default).
    """

    def __init__(self, step: float = SEARCH_STEP, pitch: float | None = None, clockwise: bool = False):
        self.step = _check_step("step", step)
        self.pitch = self.step if pitch is None else _check_step("pitch", pitch)
        self.clockwise = bool(clockwise)
        self.reset()

    def reset(self) -> None:
        self._k = 0
        self._theta = 0.0

    def point(self, theta: float) -> np.ndarray:
        """Offset [m] of the spiral point at angle ``theta`` from the start."""
        r = self.pitch * theta / (2 * np.pi)
        sign = -1.0 if self.clockwise else 1.0
        return np.array([r * np.cos(theta), sign * r * np.sin(theta)])

    def _theta_at(self, s: float, guess: float) -> float:
        b = self.pitch / (2 * np.pi)
        # a good start: the large-theta inverse s ~ b theta^2 / 2, or the previous angle
        theta = max(guess, np.sqrt(2 * s / b))
        for _ in range(50):
            f = float(spiral_arc_length(theta, self.pitch)) - s
            theta_new = theta - f / (b * np.sqrt(1 + theta * theta))
            theta_new = max(theta_new, 0.0)
            if abs(theta_new - theta) <= 1e-13 * max(1.0, theta):
                return theta_new
            theta = theta_new
        return theta

    def next_step(self, xy=None, wrench=None) -> np.ndarray:
        theta_next = self._theta_at((self._k + 1) * self.step, self._theta)
        move = self.point(theta_next) - self.point(self._theta)
        self._k += 1
        self._theta = theta_next
        return move


class RandomWalk:
    """A lattice random walk: each move is one of up / down / left / right, uniformly.

    Same action set and step as :class:`MLPGuided`, with the classifier replaced by a fair
    four-sided die. All randomness comes from the generator passed in, so the same seed gives
    the same walk.

    Args:
        rng: the caller's ``np.random.Generator``.
        step: move length [m], > 0.
    """

    def __init__(self, rng: np.random.Generator, step: float = SEARCH_STEP):
        if not isinstance(rng, np.random.Generator):
            raise ParameterError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.rng = rng
        self.step = _check_step("step", step)

    def reset(self) -> None:
        """Nothing to reset: the generator's stream simply continues."""

    def next_step(self, xy=None, wrench=None) -> np.ndarray:
        return MOVES[int(self.rng.integers(N_LABELS))] * self.step


# ----------------------------------------------------------------------------- the search loop
@dataclass(frozen=True)
class SearchResult:
    """Outcome of one :func:`run_search`.

    Attributes:
        success: the peg dropped more than ``drop_threshold`` below its start height.
        steps: moves taken (0 if the peg was already in the hole at the start).
        trajectory: ``(steps + 1, 2)`` commanded xy positions [m], start first.
        wrenches: ``(steps + 1, 6)`` wrench read at each position [N, N m].
        drops: ``(steps + 1,)`` drop below the start height at each position [m].
        reason: ``"dropped"``, ``"max_steps"`` or ``"left_area"``.
    """

    success: bool
    steps: int
    trajectory: np.ndarray
    wrenches: np.ndarray
    drops: np.ndarray
    reason: str


def run_search(strategy: SearchStrategy, probe: Callable[[np.ndarray], tuple], start_xy=(0.0, 0.0), *,
               max_steps: int = 200, drop_threshold: float = DROP_THRESHOLD,
               max_offset: float | None = None) -> SearchResult:
    """Search until the peg drops into the hole (paper 000, section IV-A).

    Loop: probe the start; while the peg has not dropped more than ``drop_threshold``, ask the
    strategy for the next move, command it, probe again. The paper's success test is "P_z
    became larger than 3 mm compared with the initial start point".

    Args:
        strategy: a :class:`SearchStrategy`; it is ``reset()`` first.
        probe: ``probe(xy) -> (wrench, drop)``: move the peg to ``xy`` [m] in contact, let the
            force loop settle, return the wrench ``(6,)`` [N, N m] and the drop below the start
            height [m]. The notebook binds this to the simulator.
        start_xy: the start position [m].
        max_steps: cap on moves, >= 0.
        drop_threshold: success drop [m], > 0.
        max_offset: if given [m], the search also stops (failed) when ``|x|`` or ``|y|`` of the
            commanded position exceeds it, e.g. the edge of the plate.
    """
    if not isinstance(strategy, SearchStrategy):
        raise ParameterError(f"strategy must have step, reset() and next_step(xy, wrench); got {type(strategy).__name__}")
    if not callable(probe):
        raise ParameterError(f"probe must be callable (xy -> (wrench, drop)), got {type(probe).__name__}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 0:
        raise ParameterError(f"max_steps = {max_steps!r} must be a non-negative integer")
    drop_threshold = _check_step("drop_threshold", drop_threshold)
    if max_offset is not None:
        max_offset = _check_step("max_offset", max_offset)
    xy = np.asarray(start_xy, dtype=float)
    if xy.shape != (2,) or not np.all(np.isfinite(xy)):
        raise ParameterError(f"start_xy = {start_xy!r} must be two finite numbers [m]")

    def _probe(at: np.ndarray) -> tuple[np.ndarray, float]:
        out = probe(at.copy())
        if not isinstance(out, tuple) or len(out) != 2:
            raise ParameterError("probe must return a pair (wrench, drop)")
        wrench = np.asarray(out[0], dtype=float)
        if wrench.shape != (6,) or not np.all(np.isfinite(wrench)):
            raise ParameterError(f"probe returned wrench of shape {wrench.shape}; it must be 6 finite values")
        drop = np.asarray(out[1], dtype=float)
        if drop.shape != () or not np.isfinite(drop):
            raise ParameterError(f"probe returned drop = {out[1]!r}; it must be one finite number [m]")
        return wrench, float(drop)

    strategy.reset()
    trajectory, wrenches, drops = [xy.copy()], [], []
    wrench, drop = _probe(xy)
    wrenches.append(wrench)
    drops.append(drop)
    reason = "max_steps"
    steps = 0
    while True:
        if drop > drop_threshold:
            reason = "dropped"
            break
        if max_offset is not None and np.any(np.abs(xy) > max_offset):
            reason = "left_area"
            break
        if steps >= max_steps:
            break
        move = np.asarray(strategy.next_step(xy.copy(), wrench.copy()), dtype=float)
        if move.shape != (2,) or not np.all(np.isfinite(move)):
            raise ParameterError(f"{type(strategy).__name__}.next_step returned {move!r}; it must be 2 finite values [m]")
        xy = xy + move
        steps += 1
        wrench, drop = _probe(xy)
        trajectory.append(xy.copy())
        wrenches.append(wrench)
        drops.append(drop)
    return SearchResult(reason == "dropped", steps, np.array(trajectory), np.array(wrenches),
                        np.array(drops), reason)


# ----------------------------------------------------------------------------- the search in the simulator
MOVE_MODES = ("peck", "slide")  # how a search move is executed (see SimProbe)
PROBE_STARTS = ("touch_down", "here")  # how a search begins (see SimProbe)
PECK_LIFT = 0.3 * MM  # [m] lift before a move: 0.1 mm left the arm's lateral stick force behind
TILT_STREAM = 11  # child stream of a search's seed for the tool's tilt at each press


class SimProbe:
    """``probe(xy) -> (wrench, drop)`` on the 3D simulator, for :func:`run_search` (Section IV-A).

    The first call touches down at ``xy`` (reset above the plate, the sensor tared there, press
    until the force has settled) and takes the tip height there as the start height -- or, with
    ``start="here"``, takes over the peg where another phase left it on the plate (no reset: the
    tip height at that moment is the start height, then the force loop settles); every later
    call moves the peg by ``xy - last xy`` through the hybrid controller (the move waits for a
    settled force, then the force loop settles again) and returns the settled sensor wrench and
    how far the tip is below its start height. A peg over the hole keeps falling under the force
    loop and the settle ends once it is ``stop_depth`` deep (so a success costs no more periods
    than needed).

    The measurement-error model ``errors`` meets the search as it meets a collection: the one
    tare at the touch-down, the sensor's drift over ``errors.seconds_per_point`` of real time per
    move, and a fresh tilt of the tool at every press (the touch-down and each peck).

    ``xy`` is the commanded peg offset from the hole centre [m] (the strategies never use it;
    a real robot would command base-frame positions instead).

    Args:
        loop: a :class:`ForceLoop` on an env.
        seed: the env's reset seed (sensor noise of this search) and the seed of its tilts.
        stop_depth: [m] fall depth at which a settle stops (default: just past the success drop).
        mode: ``"peck"`` (lift, move, press again) or ``"slide"`` (the move in contact; no new tilt).
        lift: [m] the peck's lift.
        errors: the measurement-error model (default: the model at 1x).
        start: ``"touch_down"`` (reset the env at the first ``xy``) or ``"here"`` (continue from
            the env's current state, e.g. after an approach phase; ``seed`` then seeds the tilts only).
    """

    def __init__(self, loop: ForceLoop, *, seed: int, stop_depth: float = DROP_THRESHOLD + 0.2 * MM,
                 mode: str = "peck", lift: float = PECK_LIFT, errors: MeasurementErrors = MeasurementErrors(),
                 start: str = "touch_down"):
        if mode not in MOVE_MODES:
            raise ParameterError(f"mode = {mode!r} is not allowed: choose {', '.join(MOVE_MODES)}")
        if not isinstance(errors, MeasurementErrors):
            raise ParameterError(f"errors must be a MeasurementErrors, got {type(errors).__name__}")
        if start not in PROBE_STARTS:
            raise ParameterError(f"start = {start!r} is not allowed: choose {', '.join(PROBE_STARTS)}")
        self.start = start
        self.mode = mode
        self.lift = float(lift)
        self.loop = loop
        self.seed = int(seed)
        self.errors = errors
        self.rng = np.random.default_rng([self.seed, TILT_STREAM])
        self.stop_depth = float(stop_depth)
        self.xy: np.ndarray | None = None
        self.z0 = 0.0
        self.periods = 0
        self.max_fz = 0.0
        self.settled_fz: list[float] = []

    def __call__(self, xy) -> tuple[np.ndarray, float]:
        xy = np.asarray(xy, dtype=float)
        if self.xy is None and self.start == "here":
            self.z0 = self._take_over()
        elif self.xy is None:
            self.loop.touch_down(xy, seed=self.seed, tilt=self.errors.draw_tilt(self.rng))
            self.z0 = self.loop.tip_z
        else:
            self.loop.wait(self.errors.seconds_per_point)
            if self.mode == "slide":
                self.loop.move(xy - self.xy, stop_depth=self.stop_depth)
            else:
                self.loop.peck(xy - self.xy, lift=self.lift, stop_depth=self.stop_depth,
                               tilt=self.errors.draw_tilt(self.rng))
        self.xy = xy.copy()
        self.periods = len(self.loop.fz_trace)
        self.max_fz = max(self.loop.fz_trace)
        self.settled_fz.append(float(self.loop.wrench[2]))
        return self.loop.wrench, float(self.z0 - self.loop.tip_z)

    def _take_over(self) -> float:
        """Hold the pose one control period for a fresh reading, take the tip height there as the
        start height, then let the force loop settle on the contact; returns the start height [m]."""
        loop = self.loop
        _, _, _, _, loop.info = loop.env.step_pose(np.zeros(6))
        loop.ctl.reset()
        loop.fz_trace, loop.moves = [float(loop.info["wrench"][2])], []
        z0 = loop.tip_z
        loop.settle(stop_depth=self.stop_depth)
        if loop.frames is not None:
            loop.frames.append(loop.env.sim.render())
        return z0


def search_hole(env, model, start_offset, *, seed: int = 0, press: PressSettings = PressSettings(),
                step: float = 0.5 * MM, max_steps: int = 120, max_offset: float = 15 * MM,
                mode: str = "peck", errors: MeasurementErrors = MeasurementErrors(), start: str = "touch_down",
                render: bool = False) -> SearchResult:
    """The searching phase of paper 000 on ``env``: touch down at ``start_offset`` [m] from the
    hole centre, then let ``model`` pick each ``step`` [m] move from the live wrench until the peg
    has dropped more than 3 mm (Section IV-A).

    With ``start="here"`` the search continues from the env's current state instead (the peg
    where an approach phase left it on the plate; ``start_offset`` is then where that is), as in
    the entire process of notebook 02 (:mod:`peginhole.control.entire_process`): after a success
    the env is left with the peg in the hole and the force loop settled, ready for insertion.

    Args:
        env: an unwrapped ``InsertEnv`` (e.g. from :func:`peginhole.envs.insert.search_env`,
            whose default sensor is the error model's at 1x); it is reset here unless
            ``start="here"``.
        model: a trained :class:`~peginhole.learn.direction_mlp.DirectionModel` (or any
            callable wrench -> label in 0..3).
        start_offset: ``(2,)`` start error of the peg from the hole centre [m].
        seed: reset seed of the env (sensor noise).
        press: the force loop's settings.
        step, max_steps, max_offset: search increment [m], cap on moves, give-up distance [m].
        mode: ``"peck"`` (lift 0.3 mm, move, press again: the default, see :class:`SimProbe`) or
            ``"slide"`` (the move executed in contact by the hybrid controller).
        errors: the measurement-error model the search meets (tare at the start, drift per
            move, a tilt per press; default: the model at 1x).
        start: ``"touch_down"`` (reset at ``start_offset`` and press) or ``"here"`` (no reset).
        render: also collect one RGB frame per move (returned in ``result.frames``).

    Returns:
        :class:`~peginhole.control.search.SearchResult` with extra attributes ``fz`` (the z force
        of every control period), ``moves`` (the periods at which a move executed),
        ``settled_fz`` (the settled z force after each move) and ``frames`` (when ``render``).
    """
    loop = ForceLoop(env, press)
    if render:
        loop.frames = []
    probe = SimProbe(loop, seed=seed, mode=mode, errors=errors, start=start)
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


# ----------------------------------------------------------------------------- measures of a search
def min_moves(start: np.ndarray, step: float, capture: float = 0.0) -> int:
    """Four-direction moves of ``step`` [m] from ``start`` [m] to within ``capture`` [m] of the
    hole centre per axis; with ``capture = 0`` the claim's yardstick ``(|dx| + |dy|) / step``
    (rounded up per axis)."""
    return int(sum(max(0, math.ceil((abs(c) - capture) / step)) for c in np.asarray(start, float)))


def is_cycling(result: SearchResult, window: int = 8) -> bool:
    """True if a failed search spent its last ``window`` moves on at most two positions (two
    neighbouring nodes whose predicted moves point at each other)."""
    if result.success or len(result.trajectory) < window:
        return False
    tail = np.round(np.asarray(result.trajectory[-window:]) / 1e-6).astype(np.int64)
    return len(np.unique(tail, axis=0)) <= 2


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


__all__ = ["DROP_THRESHOLD", "MLPGuided", "MOVE_MODES", "PECK_LIFT", "PROBE_STARTS", "RandomWalk", "SEARCH_STEP", "STRATEGIES",
           "SearchResult", "SearchStrategy", "SimProbe", "SimSearch", "Spiral", "force_regulated", "is_cycling",
           "lateral_force_against_moves", "min_moves", "run_search", "search_hole", "spiral_arc_length"]
