"""Paper 000's entire peg-in-hole process (Section IV-C, Figs. 13-14) in one simulation.

One ``peginhole/Insert-v0`` scene, reset once per task: the peg starts above the plate with a
lateral error and an attitude error, and each phase starts where the previous one left it.

1. **Approach** -- the searching phase's force loop (Section III-A-1,
   :class:`peginhole.control.force_loop.ForceLoop`: force along z, position in x and y, attitude
   held) lowers the peg until the contact force has settled on the plate (Section IV-A: "The
   peg moved down along the z-axis ... until it made contact with the hole surface").
2. **Search** -- :func:`peginhole.control.search.search_hole` with ``start="here"``: the MLP
   picks each 0.5 mm move from the live wrench, from the peg's position on the plate, until the
   peg has dropped 3 mm below the height where the approach left it.
3. **Insertion** -- :func:`peginhole.control.damping_insertion.rollout` with ``resume=True``: a
   damping policy (learned or constant) under eq. (1) from where the search left the peg, to the
   goal depth or ``k_max`` steps.

A task succeeds if the approach touched down, the search found the hole, the insertion reached
the goal depth, and no control period of any phase broke the safety bound. Every control period's
wrench at the tool centre point is kept per phase (Fig. 14's mean forces and moments).

Units: SI (m, N, N m); offsets [m].
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from peginhole.config import ParameterError
from peginhole.control.damping_insertion import Episode, rollout
from peginhole.control.force_loop import ForceLoop, PressSettings
from peginhole.control.search import DROP_THRESHOLD, SEARCH_STEP, SimSearch, search_hole
from peginhole.learn.fuzzy_reward import FuzzyReward

PHASES = ("approaching", "searching", "inserting")  # Fig. 14's three panels
APPROACH_MAX_PERIODS = 2000  # [control periods] 16 s: a touch-down from 30 mm at the force loop's free-air speed fits


class WrenchLog:
    """An ``InsertEnv`` seen through a recorder: every :meth:`step_pose` appends the period's TCP
    wrench and unsafe flag to :attr:`wrench` / :attr:`unsafe`; everything else is the env's."""

    def __init__(self, env):
        self.env = env
        self.wrench: list[np.ndarray] = []
        self.unsafe: list[bool] = []

    def step_pose(self, delta):
        out = self.env.step_pose(delta)
        self.wrench.append(np.asarray(out[4]["wrench_tcp"], dtype=float).copy())
        self.unsafe.append(bool(out[4]["unsafe"]))
        return out

    def take(self) -> tuple[np.ndarray, bool]:
        """The periods recorded since the last call, ``(periods, 6)``, and whether any was unsafe."""
        w = np.array(self.wrench).reshape(-1, 6)
        bad = any(self.unsafe)
        self.wrench, self.unsafe = [], []
        return w, bad

    def __getattr__(self, name):
        return getattr(self.env, name)


@dataclass
class TaskResult:
    """One entire-process task."""

    offset: np.ndarray  # (2,) [m] start error of the peg from the hole centre
    approach_end: np.ndarray  # (2,) [m] measured tip offset where the approach left the peg
    approach_depth_mm: float  # tip depth below the plate top when the approach ended (< 0: above)
    approach_periods: int
    touched: bool  # the approach's force settled on a contact (or the peg fell into the hole)
    search: SimSearch | None  # None if the approach did not touch down or fell straight into the hole
    insertion: Episode | None  # None if the search did not find the hole
    wrench: dict[str, np.ndarray] = field(default_factory=dict)  # phase -> (periods, 6) TCP wrench
    unsafe: dict[str, bool] = field(default_factory=dict)  # phase -> some period broke the safety bound
    frames: list = field(default_factory=list)

    @property
    def search_success(self) -> bool:
        return self.touched and (self.search is None or self.search.success)

    @property
    def insert_success(self) -> bool:
        return self.insertion is not None and self.insertion.success

    @property
    def success(self) -> bool:
        return self.search_success and self.insert_success and not any(self.unsafe.values())

    def record(self) -> dict[str, Any]:
        """Plain numbers of this task (mm for positions), with ``phase_mean``: the mean |wrench
        component| of every phase at the TCP (phases x 6, NaN for a phase not reached; Fig. 14)."""
        return {"offset_mm": self.offset * 1e3, "approach_end_mm": self.approach_end * 1e3, "touched": self.touched,
                "search_success": self.search_success, "search_moves": 0 if self.search is None else self.search.steps,
                "search_reason": ("fell in" if self.touched else "no contact") if self.search is None else self.search.reason,
                "insert_success": self.insert_success, "insert_steps": 0 if self.insertion is None else self.insertion.steps,
                "unsafe": any(self.unsafe.values()), "success": self.success,
                "phase_mean": np.stack([np.abs(self.wrench[p]).mean(axis=0) if len(self.wrench.get(p, ())) else
                                        np.full(6, np.nan) for p in PHASES])}


def approach(log: WrenchLog, loop: ForceLoop, *, max_periods: int = APPROACH_MAX_PERIODS,
             frames: list | None = None) -> int:
    """Lower the peg under the force loop from where ``loop`` has it until the force has settled on
    a contact, or the tip is past the search's success drop (it fell into the hole), or
    ``max_periods``; returns the periods run."""
    periods = 0
    while periods < max_periods:
        periods += loop.settle(stop_depth=DROP_THRESHOLD)
        if frames is not None:
            frames.append(log.sim.render())
        if loop.settled or loop.info["depth_mm"] * 1e-3 > DROP_THRESHOLD:
            break
    return periods


def run_task(wrapper, model, policy: Callable[[np.ndarray], np.ndarray], reward: FuzzyReward, *,
             offset, tilt_deg: float, seed: int, press: PressSettings = PressSettings(),
             max_search_steps: int = 150, search_step: float = SEARCH_STEP, depth_input: bool = False,
             render: bool = False) -> TaskResult:
    """One entire process on ``wrapper`` (a :class:`~peginhole.envs.impedance.VariableImpedanceWrapper`
    whose inner ``InsertEnv`` starts the peg at the approach height; ``terminate_on_unsafe`` off,
    so that a task runs to its end and the safety bound is judged here).

    Args:
        model: the search classifier (wrench -> label in 0..3).
        policy, reward: the insertion's damping policy (FQL states -> six SI dampings) and the reward
            its episode is measured with.
        offset: ``(2,)`` start error of the peg from the hole centre [m].
        tilt_deg: the start rotation about x [deg], held through approach and search.
        seed: the env's reset seed (sensor noise of the whole task).
        press: the force loop of approach and search (the one the classifier's data were pressed with).
        max_search_steps: cap on search moves.
        depth_input: the policy's states carry the depth (see :func:`~peginhole.control.damping_insertion.rollout`).
        render: keep RGB frames of the whole task.
    """
    off = np.asarray(offset, dtype=float)
    if off.shape != (2,) or not np.all(np.isfinite(off)):
        raise ParameterError(f"offset = {offset!r} must be two finite numbers [m]")
    frames = [] if render else None
    log = WrenchLog(wrapper.unwrapped)
    _, info = wrapper.reset(seed=int(seed), options={"offset_mm": tuple(off * 1e3), "tilt_deg": (float(tilt_deg), 0.0)})
    if frames is not None:
        frames.append(log.sim.render())
    # 1. approach: the force loop takes the peg from the reset pose down to the plate
    loop = ForceLoop(log, press)
    loop.info = info
    periods = approach(log, loop, frames=frames)
    depth = float(loop.info["depth_mm"])
    fell = depth * 1e-3 > DROP_THRESHOLD
    touched = bool(loop.settled or fell)
    end = np.asarray(loop.info["offset_mm"], dtype=float) * 1e-3
    wrench, unsafe = {}, {}
    wrench["approaching"], unsafe["approaching"] = log.take()
    result = TaskResult(off, end, depth, periods, touched, None, None, wrench, unsafe)
    if not touched:
        return _finish(result, frames)
    # 2. search from where the approach left the peg (no reset)
    if not fell:
        result.search = search_hole(log, model, end, seed=int(seed), press=press, step=search_step,
                                    max_steps=max_search_steps, start="here", render=render)
        if frames is not None:
            frames.extend(result.search.frames)
    wrench["searching"], unsafe["searching"] = log.take()
    if not result.search_success:
        return _finish(result, frames)
    # 3. insertion from where the search left the peg
    result.insertion = rollout(wrapper, policy, reward, seed=None, resume=True, render=render,
                               depth_input=depth_input)
    wrench["inserting"] = result.insertion.wrench
    unsafe["inserting"] = result.insertion.unsafe
    if frames is not None:
        frames.extend(result.insertion.frames or [])
    return _finish(result, frames)


def run_arms(wrapper, model, policies: dict[str, Callable[[np.ndarray], np.ndarray]], reward: FuzzyReward,
             tasks: Sequence[tuple[np.ndarray, int]], *, render_first: bool = False,
             **task_kwargs: Any) -> tuple[dict[str, list[dict[str, Any]]], list]:
    """The same ``tasks`` (``(offset [m], seed)`` pairs) with each insertion policy of ``policies``
    (name -> policy; :func:`run_task` with ``task_kwargs``); returns per policy one
    :meth:`TaskResult.record` per task, and the frames of the first policy's first task with
    ``render_first``.

    The approach and the search do not depend on the insertion policy and the same task seed
    gives the same simulation, so the second and later policies rerun only the tasks whose search
    found the hole (a task whose search failed fails whatever inserts after it); each rerun's
    search is checked to have ended as the first one's.
    """
    names = list(policies)
    out: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    frames: list = []
    for i, (offset, seed) in enumerate(tasks):
        first = run_task(wrapper, model, policies[names[0]], reward, offset=offset, seed=seed,
                         render=render_first and i == 0, **task_kwargs)
        out[names[0]].append(first.record())
        if render_first and i == 0:
            frames = first.frames
        for name in names[1:]:
            if not first.search_success:
                out[name].append(first.record())  # no insertion ran: the same failed task
                continue
            again = run_task(wrapper, model, policies[name], reward, offset=offset, seed=seed, **task_kwargs)
            if (again.search is None) != (first.search is None) or \
                    (again.search is not None and again.search.steps != first.search.steps):
                raise RuntimeError(f"task {i}: the search of policy {name!r} ended unlike that of {names[0]!r} "
                                   "(the simulation is not deterministic)")
            out[name].append(again.record())
    return out, frames


def _finish(result: TaskResult, frames: list | None) -> TaskResult:
    result.frames = frames or []
    return result


__all__ = ["APPROACH_MAX_PERIODS", "PHASES", "TaskResult", "WrenchLog", "approach", "run_arms", "run_task"]
