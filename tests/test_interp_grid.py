"""Trilinear interpolation on the tile grid (peginhole.learn.interp_grid)."""

from __future__ import annotations

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control.insertion_pg import paper_grid
from peginhole.learn.interp_grid import InterpGrid


def test_linear_field_is_reproduced_exactly():
    grid = paper_grid()
    A = np.array([[2.0, -1.0, 0.5], [0.3, 4.0, -2.0], [-1.5, 0.7, 3.0]])
    c = np.array([0.1, -0.2, 0.05])
    params = grid.node_points() @ A.T + c  # a linear field, (n_nodes, 3)
    rng = np.random.default_rng(0)
    pts = rng.uniform(grid.lows, grid.highs, size=(500, 3))
    np.testing.assert_allclose(grid.interpolate(params, pts), pts @ A.T + c, atol=1e-12)


def test_weights_are_a_partition_of_unity_over_eight_neighbours():
    grid = paper_grid()
    pts = np.random.default_rng(1).uniform(grid.lows, grid.highs, size=(200, 3))
    idx, w = grid.locate(pts)
    assert idx.shape == (200, 8) and w.shape == (200, 8)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(w >= 0)
    assert np.all((idx >= 0) & (idx < grid.n_nodes))
    # the 8 neighbours of one point are distinct nodes
    assert all(len(set(row)) == 8 for row in idx)


def test_bin_edges():
    grid = InterpGrid(lows=(0.0, 0.0, 0.0), highs=(10.0, 10.0, 10.0), n_points=(11, 11, 11))
    # exactly on an inner grid line: the cell above, fraction 0
    i0, f = grid.cell(np.array([[3.0, 0.0, 7.0]]))
    assert i0.tolist() == [[3, 0, 7]] and f.tolist() == [[0.0, 0.0, 0.0]]
    # on the upper face: the last cell, fraction 1
    i0, f = grid.cell(np.array([[10.0, 10.0, 10.0]]))
    assert i0.tolist() == [[9, 9, 9]] and f.tolist() == [[1.0, 1.0, 1.0]]
    # a grid node returns exactly its own parameters
    params = np.arange(grid.n_nodes * 2, dtype=float).reshape(-1, 2)
    node = np.array([[4.0, 2.0, 9.0]])
    flat = 4 * 121 + 2 * 11 + 9
    np.testing.assert_array_equal(grid.interpolate(params, node)[0], params[flat])
    # outside the box: clamped to the face
    np.testing.assert_array_equal(grid.interpolate(params, np.array([[-5.0, 2.0, 12.0]])),
                                  grid.interpolate(params, np.array([[0.0, 2.0, 10.0]])))


def test_paper_grid_spacing():
    grid = paper_grid()
    np.testing.assert_allclose(grid.spacing, [0.015, 0.015, np.radians(6)])
    assert grid.n_nodes == 11**3


def test_several_grids_pick_their_own():
    grid = InterpGrid((0, 0), (1, 1), (3, 3))
    params = np.stack([np.zeros((9, 1)), np.ones((9, 1))])
    out = grid.interpolate(params, np.array([[0.3, 0.4], [0.3, 0.4]]), which=np.array([1, 0]))
    assert out[:, 0].tolist() == [1.0, 0.0]


def test_bad_grids_are_reported():
    with pytest.raises(ParameterError, match="highs"):
        InterpGrid((0, 0), (1, -1), (3, 3))
    with pytest.raises(ParameterError, match="n_points"):
        InterpGrid((0,), (1,), (1,))
    with pytest.raises(ParameterError, match="columns"):
        paper_grid().locate(np.zeros((2, 2)))
