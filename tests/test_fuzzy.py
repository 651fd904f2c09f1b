"""The fuzzy-inference mechanism: partition of unity, normalised firing, exact interpolation."""

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.learn.fuzzy import FuzzySystem, RuleBase, TriangularSets


@pytest.fixture
def uneven():
    # non-uniform spacing, as the fuzzy reward's second layer uses
    return TriangularSets([-1.0, -0.5, -0.25, -0.125, -0.0625], name="grade")


def test_memberships_sum_to_one_over_and_beyond_the_range(uneven):
    x = np.linspace(-1.5, 0.5, 2001)
    mu = uneven(x)
    assert mu.shape == (2001, 5)
    np.testing.assert_allclose(mu.sum(axis=-1), 1.0, rtol=0, atol=1e-12)
    assert mu.min() >= 0.0 and mu.max() <= 1.0
    # at most two neighbouring sets fire anywhere
    assert np.count_nonzero(mu > 0, axis=-1).max() <= 2


def test_each_set_peaks_at_its_centre_and_vanishes_at_the_neighbours(uneven):
    mu = uneven(uneven.centres)
    np.testing.assert_array_equal(mu, np.eye(5))


def test_membership_is_linear_between_centres():
    s = TriangularSets([0.0, 1.0, 4.0], name="x")
    np.testing.assert_allclose(s(0.25), [0.75, 0.25, 0.0])
    np.testing.assert_allclose(s(3.25), [0.0, 0.25, 0.75])


def test_shoulders_clip_outside_the_range():
    s = TriangularSets.uniform(0.0, 2.0, 5, name="x")
    np.testing.assert_array_equal(s(-7.0), [1, 0, 0, 0, 0])
    np.testing.assert_array_equal(s(2.0), [0, 0, 0, 0, 1])
    np.testing.assert_array_equal(s(1e9), [0, 0, 0, 0, 1])


def test_uniform_sets_have_equal_spacing():
    s = TriangularSets.uniform(-3.0, 5.0, 5)
    np.testing.assert_allclose(s.centres, [-3, -1, 1, 3, 5])
    assert s.range == (-3.0, 5.0)


def test_rule_firing_is_normalised_and_rule_order_is_row_major():
    a = TriangularSets.uniform(0.0, 1.0, 5, name="a")
    b = TriangularSets([0.0, 0.2, 1.0], name="b")
    rb = RuleBase([a, b])
    assert rb.n_rules == 15 and rb.shape == (5, 3)
    x = np.random.default_rng(3).uniform(-0.2, 1.2, size=(7, 4, 2))
    phi = rb.firing(x)
    assert phi.shape == (7, 4, 15)
    np.testing.assert_allclose(phi.sum(axis=-1), 1.0, rtol=0, atol=1e-12)
    # at the centre pair (a set 3, b set 1) only rule 3 * 3 + 1 fires
    phi = rb.firing([a.centres[3], b.centres[1]])
    assert rb.rule_index(3, 1) == 10
    np.testing.assert_array_equal(phi, np.eye(15)[10])
    # firing is the product of memberships
    x = np.array([0.3, 0.5])
    np.testing.assert_allclose(phi := rb.firing(x), np.outer(a(0.3), b(0.5)).ravel())
    assert phi.sum() == pytest.approx(1.0)


def test_three_input_rule_base_is_normalised():
    sets = [TriangularSets.uniform(0.0, 1.0, n, name=f"x{n}") for n in (2, 3, 4)]
    rb = RuleBase(sets)
    phi = rb.firing(np.random.default_rng(0).uniform(0, 1, size=(50, 3)))
    assert phi.shape == (50, 24)
    np.testing.assert_allclose(phi.sum(axis=-1), 1.0, atol=1e-12)


def test_linear_consequents_are_reproduced_at_the_centres_and_in_between():
    a = TriangularSets([0.0, 0.1, 0.5, 0.6, 2.0], name="a")
    b = TriangularSets.uniform(-1.0, 1.0, 5, name="b")
    f = lambda u, v: 1.5 - 2.0 * u + 0.7 * v  # noqa: E731
    grid = f(a.centres[:, None], b.centres[None, :])
    fs = FuzzySystem(RuleBase([a, b]), grid, name="lin")
    uu, vv = np.meshgrid(a.centres, b.centres, indexing="ij")
    centres = np.stack([uu, vv], axis=-1)
    np.testing.assert_allclose(fs(centres), grid, rtol=0, atol=1e-12)
    # product inference over a partition of unity is multilinear interpolation: exact for
    # a linear function anywhere inside the range, not only at the centres
    x = np.random.default_rng(1).uniform([0.0, -1.0], [2.0, 1.0], size=(200, 2))
    np.testing.assert_allclose(fs(x), f(x[:, 0], x[:, 1]), rtol=0, atol=1e-12)


def test_weighted_average_between_two_rules():
    s = TriangularSets([0.0, 1.0], name="x")
    fs = FuzzySystem(RuleBase([s]), [10.0, 20.0])
    assert fs([0.25]) == pytest.approx(12.5)
    assert fs([-5.0]) == pytest.approx(10.0)


def test_flat_and_vector_consequents():
    a = TriangularSets.uniform(0.0, 1.0, 2, name="a")
    rb = RuleBase([a, a])
    flat = FuzzySystem(rb, [0.0, 1.0, 2.0, 3.0])
    grid = FuzzySystem(rb, [[0.0, 1.0], [2.0, 3.0]])
    x = np.array([[0.2, 0.9], [0.6, 0.1]])
    np.testing.assert_allclose(flat(x), grid(x))
    vec = FuzzySystem(rb, np.arange(8.0).reshape(2, 2, 2))
    assert vec(x).shape == (2, 2)


@pytest.mark.parametrize("centres, match", [
    ([0.0, 0.0, 1.0], "strictly increasing"),
    ([1.0, 0.0], "strictly increasing"),
    ([0.5], "at least 2"),
    ([0.0, np.inf], "finite"),
])
def test_bad_centres_raise_one_line_errors(centres, match):
    with pytest.raises(ParameterError, match=match) as err:
        TriangularSets(centres, name="depth")
    assert "depth" in str(err.value) and "\n" not in str(err.value)


def test_bad_inputs_raise_one_line_errors():
    s = TriangularSets.uniform(0.0, 1.0, 5, name="velocity")
    with pytest.raises(ParameterError, match="velocity must be finite"):
        s(np.array([0.1, np.nan]))
    with pytest.raises(ParameterError, match="velocity"):
        s("fast")
    with pytest.raises(ParameterError, match="integer >= 2"):
        TriangularSets.uniform(0.0, 1.0, 1)
    with pytest.raises(ParameterError, match="lo < hi"):
        TriangularSets.uniform(1.0, 1.0, 5)
    rb = RuleBase([s, s])
    with pytest.raises(ParameterError, match="2 inputs") as err:
        rb.firing([0.1, 0.2, 0.3])
    assert "\n" not in str(err.value)
    with pytest.raises(ParameterError, match="25 rules"):
        FuzzySystem(rb, np.zeros(24))
    with pytest.raises(ParameterError, match="labels"):
        TriangularSets([0.0, 1.0], labels=("lo",))
    with pytest.raises(ParameterError, match="TriangularSets"):
        RuleBase([])
