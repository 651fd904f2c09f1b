"""Hybrid force/position control with a selection matrix (paper 000, Sec. III-A-1)."""

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control.hybrid import HybridForcePositionController
from peginhole.control.impedance import AdmittanceController

S_Z = [0, 0, 1, 0, 0, 0]


def make(steady=5, tol=0.5):
    return HybridForcePositionController(S_Z, AdmittanceController(0.008, 1000.0, 0.008),
                                         force_tolerance=tol, steady_steps=steady)


def test_only_selected_directions_are_force_controlled():
    c = make()
    dx, moved = c.step([5.0, -3.0, 0.0, 1.0, 1.0, 1.0], [0, 0, 10.0, 0, 0, 0])
    assert dx[2] < 0 and np.all(dx[[0, 1, 3, 4, 5]] == 0) and not moved


def test_position_step_waits_until_force_is_steady_then_runs_once():
    c = make(steady=5, tol=0.5)
    c.command([0.5e-3, 0, 0, 0, 0, 0])
    target = [0, 0, 10.0, 0, 0, 0]
    # force far from target: the step stays queued
    for _ in range(20):
        dx, moved = c.step([0, 0, 0.0, 0, 0, 0], target)
        assert not moved and dx[0] == 0
    # force within tolerance: after exactly `steady` periods the step executes once
    runs = []
    for _ in range(12):
        dx, moved = c.step([0, 0, 10.2, 0, 0, 0], target)
        runs.append((moved, dx[0]))
    assert [m for m, _ in runs].index(True) == 4
    assert sum(m for m, _ in runs) == 1
    assert runs[4][1] == pytest.approx(0.5e-3)
    assert not c.busy


def test_commanded_force_direction_component_is_ignored():
    c = make(steady=1)
    c.command([1e-3, 0, 5e-3, 0, 0, 0])
    dx, moved = c.step([0, 0, 10.0, 0, 0, 0], [0, 0, 10.0, 0, 0, 0])
    assert moved and dx[0] == pytest.approx(1e-3) and dx[2] == pytest.approx(0.0)


def test_bad_selection_raises():
    with pytest.raises(ParameterError, match="selection"):
        HybridForcePositionController([0, 0, 2, 0, 0, 0], AdmittanceController(1, 1, 0.01))
    with pytest.raises(ParameterError, match="selection"):
        HybridForcePositionController([1, 0], AdmittanceController(1, 1, 0.01))
