"""The fuzzy gain map of paper 001 (Table I): ranges, the rule tables' monotonicity, both
defuzzifications, and the min/max centroid mechanism it adds to peginhole.learn.fuzzy."""

import numpy as np
import pytest

from peginhole.axes import AXES
from peginhole.config import ParameterError
from peginhole.learn.fls_gains import GAIN_INPUTS, GAIN_MAX, FuzzyGainMap, rule_grid
from peginhole.learn.fuzzy import MamdaniSystem, TriangularSets

# The monotonicity the rule tables imply, per gain: the sign of the change of K_p as |first
# input| and as |second input| grow from 0 with the other input held (+1 never decreases,
# -1 never increases). E.g. K_p^z is largest with no lateral force: it never grows with |V_Fx|
# or |V_Fy|; K_p^x never falls as |V_Fx| grows and never grows with |V_My|.
MONOTONE = {"x": (1, -1), "y": (1, -1), "z": (-1, -1), "rx": (-1, 1), "ry": (-1, 1), "rz": (1, -1)}
GRID = np.linspace(-1.0, 1.0, 81)  # includes 0 at index 40


def _outward_steps(K, axis):
    """Differences of K along ``axis`` walking outwards from the centre (index 40) both ways."""
    pos = np.take(K, np.arange(40, 81), axis=axis)
    neg = np.take(K, np.arange(40, -1, -1), axis=axis)
    return np.concatenate([np.diff(pos, axis=axis).ravel(), np.diff(neg, axis=axis).ravel()])


def test_the_rule_tables_themselves_are_monotone_as_stated():
    for axis, (s1, s2) in MONOTONE.items():
        grid = rule_grid(axis).astype(float)  # L=0 < M=1 < H=2
        rows = np.concatenate([np.diff(grid[2:], axis=0).ravel(), np.diff(grid[2::-1], axis=0).ravel()])
        cols = np.concatenate([np.diff(grid[:, 2:], axis=1).ravel(), np.diff(grid[:, 2::-1], axis=1).ravel()])
        assert np.all(s1 * rows >= 0) and np.all(s2 * cols >= 0), axis
        assert np.any(rows != 0) and np.any(cols != 0), axis  # the statement is not vacuous


@pytest.mark.parametrize("defuzz, slack", [("weighted_average", 1e-12), ("centroid", 0.02)])
def test_gains_stay_in_table_1_ranges_and_follow_the_rules_monotonicity(defuzz, slack):
    """Weighted average: exactly monotone (multilinear interpolation of a monotone grid).
    Min/max centroid: monotone up to 2% of the range (it measures about 1%: clipping two
    overlapping output sets at unequal strengths shifts the centroid non-monotonically)."""
    fls = FuzzyGainMap(defuzz)
    A, B = np.meshgrid(GRID, GRID, indexing="ij")
    for k, axis in enumerate(AXES):
        K = fls.gain(axis, A, B)
        assert K.min() >= 0.0 and K.max() <= GAIN_MAX[k] + 1e-15, axis
        s1, s2 = MONOTONE[axis]
        assert (s1 * _outward_steps(K, 0)).min() >= -slack * GAIN_MAX[k], axis
        assert (s2 * _outward_steps(K, 1)).min() >= -slack * GAIN_MAX[k], axis
    # beyond [-1, 1] the shoulders clip: same as at the edge
    p = np.array([3.0, -2.0, 0.1, 1.5, -7.0, 0.4])
    np.testing.assert_allclose(fls(p), fls(np.clip(p, -1, 1)))


def test_weighted_average_reproduces_the_table_at_the_set_centres():
    fls = FuzzyGainMap("weighted_average")
    c = np.linspace(-1, 1, 5)
    for k, axis in enumerate(AXES):
        K = fls.gain(axis, c[:, None], c[None, :])
        np.testing.assert_allclose(K, rule_grid(axis) * GAIN_MAX[k] / 2, atol=1e-15)


def test_six_predictions_are_routed_to_the_inputs_of_table_1():
    fls = FuzzyGainMap("weighted_average")
    rng = np.random.default_rng(0)
    p = rng.uniform(-1, 1, (20, 6))
    K = fls(p)
    names = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
    for k, axis in enumerate(AXES):
        a, b = (names.index(n) for n in GAIN_INPUTS[axis])
        np.testing.assert_allclose(K[:, k], fls.gain(axis, p[:, a], p[:, b]))
    assert GAIN_INPUTS["z"] == ("Fx", "Fy")  # Table I: K_p^z from V_Fx and V_Fy


def test_centroid_of_one_fully_firing_rule_is_its_triangles_centroid():
    s = TriangularSets.uniform(-1.0, 1.0, 5)
    out = TriangularSets.uniform(0.0, 0.03, 3)
    rules = np.zeros((5, 5), int)
    rules[2, 2] = 2  # ZE and ZE -> H
    m = MamdaniSystem([s, s], out, rules, resolution=3001)
    # at (0, 0) only that rule fires: the H set on [0.015, 0.03] (right end at 0.03), centroid 0.025
    assert m(np.array([0.0, 0.0])) == pytest.approx(0.025, rel=1e-3)
    # at a centre of L only: L's triangle [0, 0.015] with its peak at 0, centroid 0.005
    assert m(np.array([-1.0, 1.0])) == pytest.approx(0.005, rel=1e-3)


def test_bad_inputs_raise_one_line_errors():
    with pytest.raises(ParameterError, match="defuzzification = 'mean'"):
        FuzzyGainMap("mean")
    with pytest.raises(ParameterError, match="gain_max"):
        FuzzyGainMap(gain_max=[0.1] * 5)
    fls = FuzzyGainMap()
    with pytest.raises(ParameterError, match="6 entries"):
        fls(np.zeros(5))
    with pytest.raises(ParameterError, match="finite"):
        fls(np.full(6, np.nan))
    with pytest.raises(ParameterError, match="axis = 'w'"):
        fls.gain("w", 0.0, 0.0)
    s = TriangularSets.uniform(-1.0, 1.0, 5)
    with pytest.raises(ParameterError, match="rules must give one output set"):
        MamdaniSystem([s, s], TriangularSets.uniform(0, 1, 3), np.full((5, 5), 3))
