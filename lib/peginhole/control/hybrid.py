"""Hybrid force/position control with a selection matrix (paper 000, Sec. III-A-1).

Force is regulated along the directions selected by S (the hole normal), position along the
others (the tangential directions). The force loop is the position-based impedance law of
eq. (1) (:class:`~peginhole.control.impedance.AdmittanceController`), run every control
period; a commanded position step is executed only once the force has been steady (within
``force_tolerance`` of its target for ``steady_steps`` consecutive periods), so the position
loop runs about ten times slower than the force loop, as the paper prescribes ("position
control only executes after force control has been steady").

Pure: no simulator inside. Output: a 6-vector pose increment (m, rad) for the arm.
"""

from __future__ import annotations

import numpy as np

from peginhole.config import ParameterError
from peginhole.control.impedance import AdmittanceController


class HybridForcePositionController:
    """Selection-matrix hybrid controller.

    Args:
        selection: 6 booleans/0-1, True = force-controlled direction (S), False = position.
        admittance: the force loop (its output is used only in the selected directions).
        force_tolerance: |F − F_d| in the selected directions [N or Nm] counted as steady.
        steady_steps: consecutive steady periods before a position step may execute.
    """

    def __init__(self, selection, admittance: AdmittanceController, *, force_tolerance: float = 1.0,
                 steady_steps: int = 10):
        s = np.asarray(selection)
        if s.shape != (6,):
            raise ParameterError(f"selection must have 6 entries, got shape {s.shape}")
        if not np.all(np.isin(s, (0, 1))):
            raise ParameterError(f"selection must be 0/1 (or booleans), got {selection!r}")
        if not force_tolerance > 0:
            raise ParameterError(f"force_tolerance = {force_tolerance!r} must be > 0")
        if not (isinstance(steady_steps, (int, np.integer)) and steady_steps >= 1):
            raise ParameterError(f"steady_steps = {steady_steps!r} must be an integer >= 1")
        self.S = s.astype(bool)
        self.admittance = admittance
        self.force_tolerance = float(force_tolerance)
        self.steady_steps = int(steady_steps)
        self.reset()

    def reset(self) -> None:
        self.admittance.reset()
        self.steady_count = 0
        self.pending = np.zeros(6)

    def command(self, position_step) -> None:
        """Queue a position step (6; only the unselected directions are used)."""
        step = np.asarray(position_step, float)
        if step.shape != (6,):
            raise ParameterError(f"position_step must have 6 entries, got shape {step.shape}")
        self.pending = np.where(self.S, 0.0, step)

    @property
    def busy(self) -> bool:
        """True while a queued position step waits for the force to settle."""
        return bool(np.any(self.pending != 0.0))

    def step(self, wrench, target) -> tuple[np.ndarray, bool]:
        """Pose increment for one control period and whether the queued position step ran."""
        wrench = np.asarray(wrench, float)
        target = np.asarray(target, float)
        dx_force = self.admittance.step(wrench, target)
        # the position directions are not the force loop's: keep its state there at rest
        self.admittance.v[~self.S] = 0.0
        self.admittance.x[~self.S] = 0.0
        dx = np.where(self.S, dx_force, 0.0)
        steady = bool(np.all(np.abs(wrench - target)[self.S] <= self.force_tolerance))
        self.steady_count = self.steady_count + 1 if steady else 0
        moved = False
        if self.busy and self.steady_count >= self.steady_steps:
            dx = dx + self.pending
            self.pending = np.zeros(6)
            self.steady_count = 0
            moved = True
        return dx, moved
