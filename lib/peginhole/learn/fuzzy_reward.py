"""The reward of paper 000's inserting phase (Zou et al., section III-B-2, eqs. 8-9, Table 2).

``r = r1 + r2`` (eq. 8; the printed "r2 c" reads as an extraction artefact):

- ``r1 = 1 - k / k_max`` (eq. 9) once, at the end of a *successful* episode of ``k`` steps;
- ``r2 <= 0`` every step, from a two-layer fuzzy system (Fig. 6, Table 2). The first layer
  has two systems of 25 rules each: (a) step translation ``delta_z`` x depth ``d_z`` -- the
  "motion" grade; (b) force x moment -- the "contact" grade. The second layer (c) maps the
  two grades to ``r2``. Every input has five triangular sets VB, B, N, G, VG ("very bad" ...
  "very good"), 75 rules in all. All three are :class:`peginhole.learn.fuzzy.FuzzySystem`.

Transcription of Table 2 (from the paper text; the tables are kept below exactly in the
order the paper prints them, and turned into rule grids by label, not by position):

- Table (a) prints its first row and column label as "NB"; with the other labels B, N, G,
  VG it can only be VB. Its corner cell reads "d_t^z ... output ... delta_t^z": a diagonal
  header with the column variable top-right and the row variable bottom-left, so columns =
  depth ``d_z``, rows = step translation ``delta_z`` -- also the order of the caption,
  "inputs of translation and depth" (rows first).
- Table (b)'s corner cell is lost. By the caption "inputs of force and moment" and the
  pattern of (a): rows = force, columns = moment. Labels run VG -> VB in print.
- Table (c): rows = the motion grade (a), columns = the contact grade (b), in the order the
  paper introduces them; labels run VG -> VB in print. **This orientation is not stated in
  the paper** (the figure that would show it, Fig. 6, is missing from the text); with it,
  being slow costs more than pushing hard (c[VB][VG] = -0.48 < c[VG][VB] = -0.23).

Choices where the paper is silent (its ranges were "determined according to prior
knowledge"), all constructor arguments:

- depth ``d_z``: five equal sets on ``[0, goal_depth]`` (VB at the start, VG at the goal
  depth 36 mm of section IV-B), so the grade rises as the peg goes in.
- step translation ``delta_z`` (downward displacement in one step): five equal sets on
  ``[0, 2 goal_depth / k_max]``. Its centre N is then exactly the pace ``goal_depth /
  k_max`` (0.72 mm per step) that reaches the goal at the last allowed step; VG is twice
  that pace; no progress (or moving up) is VB.
- force and moment magnitudes: five equal sets on ``[0, force_max]`` and
  ``[0, moment_max]``, VG at zero, VB at the maximum. ``force_max = 30 N`` puts N at 15 N,
  the insertion force target of the authors' code (NOTES.md); ``moment_max = 3 N m`` is
  ``force_max`` at an assumed 0.1 m lever (sensor to peg tip). The notebook should state
  the values it uses for its simulated peg.
- second-layer inputs (the grades of a and b, which lie in ``[-1, -0.0625]``): set centres
  VB, B, N, G, VG at ``-1, -0.5, -0.25, -0.125, -0.0625``. The first-layer table values are
  powers ``-2^(-k/2)``; the centres are the even powers, so a grade of -0.707 (k = 1) sits
  midway between VB and B, and a first-layer output at its best/worst corner is exactly the
  second layer's VG/VB centre.

Fig. 5 (which force and moment feed the reward of each direction's damping) is
:data:`FIG5_INPUTS` / :func:`fig5_inputs`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from peginhole.axes import AXES
from peginhole.config import ParameterError, check_positive, finite_array
from peginhole.learn.fuzzy import FuzzySystem, RuleBase, TriangularSets

__all__ = [
    "FIG5_INPUTS",
    "FuzzyReward",
    "GRADES",
    "RuleTable",
    "TABLE_2A",
    "TABLE_2B",
    "TABLE_2C",
    "fig5_inputs",
]

GOAL_DEPTH = 0.036  # [m] section IV-B
K_MAX = 50  # [steps] section IV-B
FORCE_MAX = 30.0  # [N] VB of the force sets (a choice: N = 15 N, the authors' force target)
MOMENT_MAX = 3.0  # [N m] VB of the moment sets (a choice: FORCE_MAX at a 0.1 m lever)
# [-] second-layer set centres, VB..VG (a choice: the even powers -2^(-k/2) of Table 2 a, b)
GRADE_CENTRES = (-1.0, -0.5, -0.25, -0.125, -0.0625)

GRADES = ("VB", "B", "N", "G", "VG")  # worst to best
_BEST_FIRST = tuple(reversed(GRADES))


@dataclass(frozen=True)
class RuleTable:
    """One printed 5x5 rule table: ``values[i][j]`` is the consequent of
    "``row_input`` is ``rows[i]`` AND ``col_input`` is ``cols[j]``"."""

    name: str
    row_input: str
    col_input: str
    rows: tuple[str, ...]
    cols: tuple[str, ...]
    values: tuple[tuple[float, ...], ...]

    def entry(self, row_label: str, col_label: str) -> float:
        return self.values[self.rows.index(row_label)][self.cols.index(col_label)]

    def grid(self, row_sets: TriangularSets, col_sets: TriangularSets) -> np.ndarray:
        """The consequents laid out in the order of the two inputs' sets (by label)."""
        return np.array([[self.entry(r, c) for c in col_sets.labels] for r in row_sets.labels])


# Table 2 of paper 000, as printed (rows top to bottom, columns left to right).
TABLE_2A = RuleTable(
    "a", row_input="step", col_input="depth", rows=GRADES, cols=GRADES,  # printed "NB" = VB
    values=((-1.0, -0.707, -0.5, -0.177, -0.177),
            (-1.0, -0.5, -0.354, -0.125, -0.177),
            (-0.5, -0.354, -0.25, -0.125, -0.177),
            (-0.25, -0.354, -0.125, -0.177, -0.0625),
            (-0.177, -0.125, -0.177, -0.0625, -0.0625)))
TABLE_2B = RuleTable(
    "b", row_input="force", col_input="moment", rows=_BEST_FIRST, cols=_BEST_FIRST,
    values=((-0.0625, -0.0625, -0.125, -0.177, -0.177),
            (-0.0625, -0.177, -0.177, -0.125, -0.177),
            (-0.177, -0.177, -0.25, -0.5, -0.707),
            (-0.125, -0.125, -0.125, -0.707, -1.0),
            (-0.177, -0.177, -0.5, -0.707, -1.0)))
TABLE_2C = RuleTable(
    "c", row_input="motion", col_input="contact", rows=_BEST_FIRST, cols=_BEST_FIRST,
    values=((-0.11, -0.11, -0.16, -0.16, -0.23),
            (-0.16, -0.16, -0.23, -0.23, -0.33),
            (-0.23, -0.33, -0.33, -0.48, -0.48),
            (-0.33, -0.33, -0.48, -0.69, -0.69),
            (-0.48, -0.48, -0.69, -1.0, -1.0)))

# Fig. 5: the (force, moment) inputs of the reward for each direction's damping, as indices
# into a wrench [Fx, Fy, Fz, Mx, My, Mz]; a pair of indices means the larger magnitude.
FIG5_INPUTS = {
    "x": ((0,), (4,)),  # F_x, M_y
    "y": ((1,), (3,)),  # F_y, M_x
    "z": ((2,), (3, 4)),  # F_z, max(M_x, M_y)
    "rx": ((1,), (3,)),  # F_y, M_x
    "ry": ((0,), (4,)),  # F_x, M_y
    "rz": ((0, 1), (5,)),  # max(F_x, F_y), M_z
}


def fig5_inputs(wrench: np.ndarray | Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Force and moment magnitudes feeding each direction's reward (Fig. 5).

    Args:
        wrench: ``[Fx, Fy, Fz, Mx, My, Mz]`` in [N] and [N m], or a batch ``(..., 6)``.

    Returns:
        ``(force, moment)``, each of shape ``wrench.shape[:-1] + (6,)`` in
        :data:`peginhole.axes.AXES` order, as magnitudes (the sign of a contact
        force says nothing about how bad it is).
    """
    w = np.abs(np.asarray(wrench, dtype=float))
    if w.ndim == 0 or w.shape[-1] != 6:
        raise ParameterError(f"wrench must have 6 components [Fx, Fy, Fz, Mx, My, Mz], got shape {w.shape}")
    if not np.all(np.isfinite(w)):
        raise ParameterError("wrench must be finite")
    force = np.stack([w[..., list(FIG5_INPUTS[d][0])].max(axis=-1) for d in AXES], axis=-1)
    moment = np.stack([w[..., list(FIG5_INPUTS[d][1])].max(axis=-1) for d in AXES], axis=-1)
    return force, moment


# ALGO LOGIC: the two-layer fuzzy reward, Table 2 and eqs. 8-9
class FuzzyReward:
    """Paper 000's reward: ``r2`` every step (Table 2) plus ``r1`` at a successful end (eq. 9).

    Args:
        goal_depth: insertion depth counted as success [m] (36 mm in the paper).
        k_max: maximum steps of an episode (50 in the paper).
        step_max: step translation graded VG [m]; default ``2 goal_depth / k_max``.
        force_max: force magnitude graded VB [N].
        moment_max: moment magnitude graded VB [N m].
        failure_penalty: subtracted from the reward of a step that breaks the safety bound
            (``unsafe``), >= 0. The paper has none (0): an unsafe step that ends the episode
            then ends it with a terminal value of 0, above what going on would be worth.
    """

    def __init__(self, *, goal_depth: float = GOAL_DEPTH, k_max: int = K_MAX,
                 step_max: float | None = None, force_max: float = FORCE_MAX,
                 moment_max: float = MOMENT_MAX, failure_penalty: float = 0.0) -> None:
        check_positive("goal_depth", goal_depth)
        if isinstance(k_max, bool) or not isinstance(k_max, (int, np.integer)) or k_max < 1:
            raise ParameterError(f"k_max = {k_max!r} must be a positive integer")
        if step_max is None:
            step_max = 2.0 * goal_depth / k_max
        check_positive("step_max", step_max)
        check_positive("force_max", force_max)
        check_positive("moment_max", moment_max)
        if isinstance(failure_penalty, bool) or not isinstance(failure_penalty, (int, float, np.number)) \
                or not np.isfinite(failure_penalty) or failure_penalty < 0:
            raise ParameterError(f"failure_penalty = {failure_penalty!r} must be a finite number >= 0")
        self.failure_penalty = float(failure_penalty)
        self.goal_depth = float(goal_depth)
        self.k_max = int(k_max)
        self.step_max = float(step_max)
        self.force_max = float(force_max)
        self.moment_max = float(moment_max)

        depth = TriangularSets.uniform(0.0, goal_depth, 5, name="depth", labels=GRADES)
        step = TriangularSets.uniform(0.0, step_max, 5, name="step", labels=GRADES)
        # larger contact loads are worse: in increasing magnitude the sets run VG -> VB
        force = TriangularSets.uniform(0.0, force_max, 5, name="force", labels=_BEST_FIRST)
        moment = TriangularSets.uniform(0.0, moment_max, 5, name="moment", labels=_BEST_FIRST)
        motion = TriangularSets(GRADE_CENTRES, name="motion", labels=GRADES)
        contact = TriangularSets(GRADE_CENTRES, name="contact", labels=GRADES)
        self.motion = FuzzySystem(RuleBase([step, depth]), TABLE_2A.grid(step, depth), name="motion")
        self.contact = FuzzySystem(RuleBase([force, moment]), TABLE_2B.grid(force, moment), name="contact")
        self.second = FuzzySystem(RuleBase([motion, contact]), TABLE_2C.grid(motion, contact), name="r2")

    def motion_grade(self, depth: np.ndarray | float, step: np.ndarray | float) -> np.ndarray:
        """Table 2 (a): the grade of depth ``d_z`` [m] and downward step translation ``delta_z`` [m]."""
        return self.motion(_pair(step, depth))

    def contact_grade(self, force: np.ndarray | float, moment: np.ndarray | float) -> np.ndarray:
        """Table 2 (b): the grade of a force [N] and a moment [N m] (magnitudes are used)."""
        f, m = np.abs(finite_array(force, "force")), np.abs(finite_array(moment, "moment"))
        return self.contact(_pair(f, m))

    def combine(self, motion: np.ndarray | float, contact: np.ndarray | float) -> np.ndarray:
        """Table 2 (c): ``r2`` from the two first-layer grades."""
        return self.second(_pair(motion, contact))

    def r2(self, depth: np.ndarray | float, step: np.ndarray | float,
           force: np.ndarray | float, moment: np.ndarray | float) -> np.ndarray:
        """The per-step reward ``r2`` in ``[-1, -0.11]`` (broadcasts over its inputs).

        Args:
            depth: insertion depth ``d_z`` reached [m], 0 at the start of the phase.
            step: downward translation ``delta_z`` in this step [m] (negative = moved up).
            force: the force input of Fig. 5 [N].
            moment: the moment input of Fig. 5 [N m].
        """
        return self.combine(self.motion_grade(depth, step), self.contact_grade(force, moment))

    def r1(self, k: int) -> float:
        """Eq. 9: the success bonus after ``k`` steps, ``1 - k / k_max``."""
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k <= self.k_max:
            raise ParameterError(f"k = {k!r} must be an integer step count in [0, {self.k_max}]")
        return 1.0 - k / self.k_max

    def reward(self, depth: np.ndarray | float, step: np.ndarray | float,
               force: np.ndarray | float, moment: np.ndarray | float, *,
               k: int, success: bool, unsafe: bool = False) -> np.ndarray:
        """Eq. 8 for step ``k``: ``r2``, plus ``r1`` if the episode ends successfully here, minus
        :attr:`failure_penalty` if the step broke the safety bound."""
        for name, flag in (("success", success), ("unsafe", unsafe)):
            if not isinstance(flag, (bool, np.bool_)):
                raise ParameterError(f"{name} = {flag!r} must be True or False")
        bonus = self.r1(k)  # validates k whether or not the episode succeeded
        if not success:
            bonus = 0.0
        penalty = self.failure_penalty if unsafe else 0.0
        return self.r2(depth, step, force, moment) + bonus - penalty

    def __repr__(self) -> str:
        return (f"FuzzyReward(goal_depth={self.goal_depth}, k_max={self.k_max}, step_max={self.step_max}, "
                f"force_max={self.force_max}, moment_max={self.moment_max}, failure_penalty={self.failure_penalty})")



def _pair(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    return np.stack(np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float)), axis=-1)

