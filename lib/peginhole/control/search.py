"""Hole-search strategies and a simulator-agnostic search loop (paper 000, section IV-A).

The searching phase of paper 000: the peg touches down on the hole surface, the force loop
holds the contact force along z, and an upper-level planner picks the next xy move; the peg is
in the hole when it has dropped more than 3 mm below its start height. This module holds the
planner side only:

- strategies, all with one interface ``next_step(xy, wrench) -> dxy`` [m]:
  :class:`MLPGuided` (the paper's: a classifier's label -> a 0.5 mm move),
  :class:`Spiral` (Archimedean spiral with the same step, a classic blind search) and
  :class:`RandomWalk` (a seeded lattice random walk, the naive baseline);
- :func:`run_search`, the loop ``probe -> strategy -> probe ...`` with a success test and a
  step cap, where ``probe(xy) -> (wrench, drop)`` is supplied by the caller (the notebook binds
  it to the simulator and the hybrid force/position controller).

Frames and units: ``xy`` is the commanded peg position in the plane of the hole surface [m],
in whatever frame the caller's probe uses (the strategies never see the hole position);
``wrench`` is ``[Fx, Fy, Fz, Mx, My, Mz]`` [N, N m] in the same base frame; ``drop`` is how far
the peg tip is below its height at the start of the search [m], positive downwards.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from peginhole.config import ParameterError
from peginhole.learn.direction_mlp import DIRECTIONS, N_LABELS

SEARCH_STEP = 0.5e-3        # [m] the paper's search increment ("set to 0.5 mm")
DROP_THRESHOLD = 3e-3       # [m] success: the peg is more than 3 mm below its start height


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
        return DIRECTIONS[self.last_label] * self.step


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
        return DIRECTIONS[int(self.rng.integers(N_LABELS))] * self.step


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


__all__ = ["DROP_THRESHOLD", "MLPGuided", "RandomWalk", "SEARCH_STEP", "SearchResult",
           "SearchStrategy", "Spiral", "run_search", "spiral_arc_length"]
