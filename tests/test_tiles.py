"""Tile coding (paper 001 section IV-B-2; Sutton & Barto 9.5.4): structure, generalisation,
edges, hashing and input validation."""

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.learn.tiles import TileCoder, asymmetric_displacement

RNG_SEED = 20261212


def points(n, low, high, seed=RNG_SEED):
    return np.random.default_rng(seed).uniform(low, high, size=(n, np.size(low)))


def test_exactly_one_active_tile_per_tiling():
    coder = TileCoder([-1.0, 0.0, 2.0], [1.0, 5.0, 3.0], [4, 3, 6], n_tilings=8)
    per_tiling = int(np.prod(coder.bins + 1))
    assert coder.n_features == 8 * per_tiling
    idx = coder.indices(points(500, coder.low, coder.high))
    assert idx.shape == (500, 8)
    # tiling k owns the index block [k * per_tiling, (k + 1) * per_tiling)
    assert np.array_equal(idx // per_tiling, np.broadcast_to(np.arange(8), idx.shape))
    dense = coder.dense(points(50, coder.low, coder.high))
    assert set(np.unique(dense)) == {0.0, 1.0}
    assert np.all(dense.reshape(50, 8, per_tiling).sum(axis=-1) == 1.0)


def test_every_tile_but_the_undisplaced_top_one_is_reachable():
    coder = TileCoder([0.0], [1.0], [5], n_tilings=4)
    idx = coder.indices(np.linspace(0.0, 1.0, 2001)[:, None])
    # tiling 0 is not displaced: its tile 5 would only hold x = 1.0 exactly, which is coded
    # as the point just below (continuity at the edge), so feature 5 is never active
    assert np.array_equal(np.unique(idx), np.setdiff1d(np.arange(coder.n_features), [5]))


def test_displacement_is_the_asymmetric_odd_vector_coprime_with_n_tilings():
    assert asymmetric_displacement(4, 8).tolist() == [1, 3, 5, 7]  # the textbook vector
    # with the paper's ten tilings, 5 would repeat every second tiling; it is skipped
    assert asymmetric_displacement(6, 10).tolist() == [1, 3, 7, 9, 11, 13]
    coder = TileCoder(np.zeros(6), np.ones(6), 10, n_tilings=10)
    offsets = coder.displacement()
    for j in range(6):
        assert len(np.unique(offsets[:, j])) == 10, f"input {j} sees repeated displacements"
    assert np.array_equal(offsets[1], np.array([1, 3, 7, 9, 11, 13]) % 10 / 10)


def test_nearby_inputs_share_tiles_and_sharing_falls_linearly_with_distance():
    n = 8
    coder = TileCoder([0.0], [1.0], [10], n_tilings=n)
    width = 0.1
    x0 = 0.4321  # not on any tiling boundary
    base = set(coder.indices([x0]).tolist())
    for m in range(n + 1):
        shifted = set(coder.indices([x0 + m * width / n]).tolist())
        # a shift of m / n tile widths moves exactly m of the n displaced grids
        assert len(base & shifted) == n - m, m
    # farther than a tile width apart: nothing in common
    assert not base & set(coder.indices([x0 + 1.01 * width]).tolist())


def test_nearby_points_share_tiles_in_several_dimensions():
    coder = TileCoder(-np.ones(3), np.ones(3), 6, n_tilings=16)
    x = points(200, coder.low, coder.high) * 0.5
    step = (2.0 / 6) / 16  # one displacement step: a tile width over the number of tilings
    near = x + 0.18 * step  # crosses a tiling boundary along an input with probability 0.18
    shared = (coder.indices(x)[:, :, None] == coder.indices(near)[:, None, :]).any(-1).sum(-1)
    far = x + 0.4  # more than a tile width (1/3) along every input
    shared_far = (coder.indices(x)[:, :, None] == coder.indices(far)[:, None, :]).any(-1).sum(-1)
    assert shared.min() >= 16 - 3  # at most one tiling boundary crossed per input
    assert shared.mean() > 14.5
    assert shared_far.max() == 0


def test_range_edges_are_inside_and_distinct():
    coder = TileCoder([-1.0, 0.0], [1.0, 2.0], [4, 5], n_tilings=4)
    lo, hi = coder.indices(coder.low), coder.indices(coder.high)
    for idx in (lo, hi):
        assert idx.shape == (4,) and idx.min() >= 0 and idx.max() < coder.n_features
    assert not set(lo.tolist()) & set(hi.tolist())
    # the low edge is tile (0, 0) of tiling 0; the top edge is coded as the point just
    # inside it, in every tiling (tiling 0: tile (bins - 1, bins - 1) of its (bins + 1)^2 grid)
    assert lo[0] == 0 and hi[0] == (4 - 1) * 6 + (5 - 1)
    assert np.array_equal(coder.indices(coder.high - 1e-9), hi)
    assert np.array_equal(coder.indices(coder.low + 1e-9), lo)


def test_out_of_range_raises_a_one_line_error_or_clips():
    coder = TileCoder([0.0, -1.0], [1.0, 1.0], 4, n_tilings=4, names=("depth", "Fz"))
    message = r"Fz = 1\.5 is outside its tile-coding range \[-1\.0, 1\.0\]"
    with pytest.raises(ParameterError, match=message) as e:
        coder.indices([0.5, 1.5])
    assert "\n" not in str(e.value)
    with pytest.raises(ParameterError, match="depth"):
        coder.indices([[0.5, 0.0], [-0.01, 0.0]])
    clipping = TileCoder([0.0, -1.0], [1.0, 1.0], 4, n_tilings=4, out_of_range="clip")
    assert np.array_equal(clipping.indices([0.5, 1.5]), clipping.indices([0.5, 1.0]))
    assert np.array_equal(clipping.indices([-3.0, -1.0]), clipping.indices([0.0, -1.0]))


@pytest.mark.parametrize("kwargs, match", [
    (dict(low=[0, 0], high=[1, 1, 1], bins=4), "low has 2 entries but the inputs number 3"),
    (dict(low=[0.0], high=[0.0], bins=4), r"x\[0\] must have low < high"),
    (dict(low=[0.0], high=[np.inf], bins=4), "must be finite"),
    (dict(low=[0.0], high=[1.0], bins=0), "bins must be integers >= 1"),
    (dict(low=[0.0], high=[1.0], bins=2.5), "bins must be integers >= 1"),
    (dict(low=[0.0], high=[1.0], bins=4, n_tilings=0), "n_tilings = 0 must be an integer >= 1"),
    (dict(low=[0.0], high=[1.0], bins=4, memory_size=0), "memory_size = 0"),
    (dict(low=[0.0], high=[1.0], bins=4, out_of_range="wrap"), "out_of_range = 'wrap'"),
    (dict(low=[0.0, 0.0], high=[1.0, 1.0], bins=4, groups=[(0, 2)]), r"group \(0, 2\)"),
    (dict(low=[0.0, 0.0], high=[1.0, 1.0], bins=4, names=("a",)), "names has 1 entries"),
])
def test_bad_construction_raises_one_line_errors(kwargs, match):
    n_tilings = kwargs.pop("n_tilings", 4)
    with pytest.raises(ParameterError, match=match) as e:
        TileCoder(n_tilings=n_tilings, **kwargs)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("x, match", [
    ([0.5], r"must have 2 inputs on its last axis, got shape \(1,\)"),
    (0.5, r"got shape \(\)"),
    ([0.5, np.nan], r"x\[1\] must be finite"),
    (["a", "b"], "must be an array of numbers"),
])
def test_bad_inputs_raise_one_line_errors(x, match):
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], 4, n_tilings=4)
    with pytest.raises(ParameterError, match=match) as e:
        coder.indices(x)
    assert "\n" not in str(e.value)


def test_batch_equals_row_by_row():
    coder = TileCoder(-np.ones(4), np.ones(4), [3, 4, 5, 6], n_tilings=8)
    x = points(20, coder.low, coder.high).reshape(4, 5, 4)
    batch = coder.indices(x)
    assert batch.shape == (4, 5, 8)
    for i in range(4):
        for j in range(5):
            assert np.array_equal(batch[i, j], coder.indices(x[i, j]))


def test_hashing_stays_in_memory_is_deterministic_and_consistent_with_dense():
    # the paper's joint reading: 6 inputs, 10 tilings, hashed into 1024 entries
    make = lambda: TileCoder(-np.ones(6), np.ones(6), 10, n_tilings=10, memory_size=1024)
    coder = make()
    assert coder.hashed == (True,) and coder.n_features == 1024
    x = points(300, coder.low, coder.high)
    idx = coder.indices(x)
    assert idx.min() >= 0 and idx.max() < 1024
    assert np.array_equal(idx, make().indices(x))  # no state, no randomness
    # order-independent: coding the points in reverse gives the same indices
    assert np.array_equal(make().indices(x[::-1])[::-1], idx)
    w = np.random.default_rng(1).normal(size=1024)
    assert np.allclose(coder.dense(x) @ w, w[idx].sum(-1))
    assert np.all(coder.dense(x).sum(-1) == 10)
    # the tiling number is part of the hash: one point's ten tiles rarely collide
    # (about 10 * 9 / 2 / 1024 = 4 % of points have a collision)
    distinct = np.array([len(set(row)) for row in idx.tolist()])
    assert distinct.mean() > 9.9
    # the hash spreads tiles over the memory: 300 points x 10 tilings touch most entries
    assert len(np.unique(idx)) > 900
    # nearby points still share tiles after hashing (same tiles hash to the same entry)
    near = coder.indices(np.clip(x + 1e-4, -1.0, 1.0))
    assert ((idx[:, :, None] == near[:, None, :]).any(-1).sum(-1) >= 9).mean() > 0.9


def test_memory_large_enough_means_no_hashing():
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], [4, 4], n_tilings=8, memory_size=1024)
    exact = TileCoder([0.0, 0.0], [1.0, 1.0], [4, 4], n_tilings=8)
    assert coder.hashed == (False,) and coder.n_features == 1024
    x = points(100, coder.low, coder.high)
    assert np.array_equal(coder.indices(x), exact.indices(x))


def test_per_dimension_groups_are_separate_blocks():
    low, high = -np.ones(6), np.ones(6)
    coder = TileCoder.per_dimension(low, high, bins=20, n_tilings=10, memory_size=1024)
    assert coder.n_active == 60 and coder.n_features == 6 * 1024
    assert coder.hashed == (False,) * 6  # 10 x 21 tiles fit into 1024
    x = points(50, low, high)
    idx = coder.indices(x).reshape(50, 6, 10)
    assert np.array_equal(idx // 1024, np.broadcast_to(np.arange(6)[:, None], (50, 6, 10)))
    # each block is the 1-D coding of its own input
    one_d = TileCoder([-1.0], [1.0], [20], n_tilings=10)
    for j in range(6):
        assert np.array_equal(idx[:, j] - 1024 * j, one_d.indices(x[:, j:j + 1]))
    # moving one input changes only that input's block
    y = x.copy()
    y[:, 3] = -y[:, 3]
    changed = (coder.indices(y).reshape(50, 6, 10) != idx).any(-1)
    assert not changed[:, [0, 1, 2, 4, 5]].any() and changed[:, 3].mean() > 0.8
