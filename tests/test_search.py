"""Hole-search strategies and the search loop (paper 000, section IV-A)."""

import numpy as np
import pytest

from peginhole.axes import MOVES
from peginhole.config import ParameterError
from peginhole.control.search import (
    DROP_THRESHOLD, SEARCH_STEP, MLPGuided, RandomWalk, Spiral, run_search, spiral_arc_length,
)
from peginhole.learn.direction_mlp import LEFT, RIGHT, UP, MLPSettings, train_direction_mlp
from support.toy_contact import toy_dataset, toy_wrench  # the one toy contact model of the tests

MM = 1e-3          # [m]
CAPTURE = 0.5 * MM  # [m] radial clearance of the paper's 1 mm-clearance peg: it drops inside this
DEPTH = 5 * MM     # [m] how far the peg falls once over the hole


def hole_probe(hole, rng=None, noise=0.05):
    """A probe for ``run_search``: toy wrench at the offset from ``hole``, drop inside CAPTURE."""
    hole = np.asarray(hole, dtype=float)
    rng = np.random.default_rng(0) if rng is None else rng

    def probe(xy):
        offset = xy - hole
        drop = DEPTH if np.hypot(*offset) < CAPTURE else 0.0
        return toy_wrench(offset, rng, noise)[0], drop
    return probe


# ----------------------------------------------------------------------------- the loop
def test_loop_counts_steps_to_a_known_hole():
    strategy = MLPGuided(lambda w: RIGHT)            # always +x
    res = run_search(strategy, hole_probe([5 * SEARCH_STEP, 0.0]), max_steps=50)
    assert res.success and res.reason == "dropped"
    assert res.steps == 5                            # exactly five 0.5 mm moves
    np.testing.assert_allclose(res.trajectory[:, 0], np.arange(6) * SEARCH_STEP)
    assert res.trajectory.shape == (6, 2) and res.wrenches.shape == (6, 6)
    assert np.all(res.drops[:-1] == 0.0) and res.drops[-1] > DROP_THRESHOLD


def test_loop_stops_at_the_cap_and_at_the_area_edge():
    away = MLPGuided(lambda w: LEFT)                 # walks away from a hole at +x
    res = run_search(away, hole_probe([3 * MM, 0.0]), max_steps=12)
    assert not res.success and res.reason == "max_steps" and res.steps == 12
    res = run_search(away, hole_probe([3 * MM, 0.0]), max_steps=100, max_offset=2.2 * MM)
    assert not res.success and res.reason == "left_area"
    assert res.steps == 5 and res.trajectory[-1, 0] == pytest.approx(-2.5 * MM)


def test_already_in_the_hole_takes_no_step():
    res = run_search(Spiral(), hole_probe([0.1 * MM, 0.0]))
    assert res.success and res.steps == 0 and res.trajectory.shape == (1, 2)


def test_drop_must_exceed_the_threshold():
    """The paper's test is 'larger than 3 mm': exactly 3 mm is not yet success."""
    res = run_search(Spiral(), lambda xy: (np.zeros(6), DROP_THRESHOLD), max_steps=3)
    assert not res.success and res.steps == 3


# ----------------------------------------------------------------------------- MLP-guided
def test_mlp_guided_moves_the_labelled_direction():
    for label in range(4):
        move = MLPGuided(lambda w, k=label: k, step=0.7 * MM).next_step(np.zeros(2), np.zeros(6))
        np.testing.assert_array_equal(move, MOVES[label] * 0.7 * MM)
    with pytest.raises(ParameterError, match="classify returned 4"):
        MLPGuided(lambda w: 4).next_step(np.zeros(2), np.zeros(6))


@pytest.fixture(scope="module")
def toy_model():
    ds = toy_dataset(np.random.default_rng(4))
    return train_direction_mlp(ds, seed=7, settings=MLPSettings(max_iter=300))


@pytest.mark.parametrize("start_mm", [(6.1, 4.1), (-4.1, 6.1), (-6.1, -4.1), (4.1, -6.1)],
                         ids=["right-up", "left-up", "left-down", "right-down"])
def test_mlp_guided_search_reaches_the_hole_from_each_quadrant(toy_model, start_mm):
    start = np.array(start_mm) * MM
    res = run_search(MLPGuided(toy_model), hole_probe([0.0, 0.0], np.random.default_rng(11)),
                     start, max_steps=80)
    assert res.success
    # a move changes |x| + |y| by at most one step: at least this many moves are needed ...
    manhattan = (np.abs(start).sum() - CAPTURE * np.sqrt(2)) / SEARCH_STEP
    assert res.steps >= np.floor(manhattan)
    # ... and a mostly correct classifier needs not many more (measured 20-24 moves, minimum 20)
    assert res.steps <= 1.5 * manhattan


# ----------------------------------------------------------------------------- spiral
def spiral_points(n, **kw):
    s = Spiral(**kw)
    moves = np.array([s.next_step(None, None) for _ in range(n)])
    return np.vstack([np.zeros(2), np.cumsum(moves, axis=0)])


def test_spiral_is_archimedean_with_equal_arc_steps():
    step, pitch = 0.5 * MM, 0.8 * MM
    pts = spiral_points(400, step=step, pitch=pitch)
    chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert np.all(chords <= step * (1 + 1e-9))      # a chord is never longer than its arc
    assert np.all(chords[20:] > 0.99 * step)          # far out the curve is nearly straight
    # the k-th point is at arc length k*step on r = pitch*theta/(2 pi)
    r = np.hypot(pts[:, 0], pts[:, 1])
    theta = 2 * np.pi * r / pitch
    np.testing.assert_allclose(spiral_arc_length(theta, pitch), np.arange(401) * step, rtol=1e-9, atol=1e-15)
    # unwrapped polar angle agrees with the radius: the curve is the spiral, turning ccw
    phi = np.unwrap(np.arctan2(pts[1:, 1], pts[1:, 0]))
    np.testing.assert_allclose(phi - phi[0], theta[1:] - theta[1], atol=1e-9)


def test_spiral_covers_the_disc_in_the_expected_number_of_steps():
    step = pitch = 0.5 * MM
    radius = 5 * MM
    cover = np.hypot(pitch, step) / 2                 # covering radius of the point set
    bound = int(np.ceil(np.pi * (radius + cover) ** 2 / (pitch * step)))   # area / (area per move)
    pts = spiral_points(bound, step=step, pitch=pitch)
    ticks = np.arange(-50, 51) * 0.1 * MM
    gx, gy = np.meshgrid(ticks, ticks)
    cells = np.column_stack([gx.ravel(), gy.ravel()])
    cells = cells[np.hypot(cells[:, 0], cells[:, 1]) <= radius]   # 0.1 mm cells in the disc
    nearest = np.min(np.linalg.norm(cells[:, None, :] - pts[None, :, :], axis=2), axis=1)
    assert nearest.max() <= cover                     # every cell's centre within reach
    # and not much earlier: at 80% of the bound part of the disc is still unvisited
    early = pts[: int(0.8 * bound)]
    nearest_early = np.min(np.linalg.norm(cells[:, None, :] - early[None, :, :], axis=2), axis=1)
    assert nearest_early.max() > cover


def test_spiral_finds_any_hole_in_the_disc_and_restarts_on_reset():
    strategy = Spiral()
    bound = int(np.ceil(np.pi * (5 * MM + CAPTURE) ** 2 / SEARCH_STEP ** 2))
    for hole in ([3.3 * MM, -2.7 * MM], [-0.9 * MM, 4.4 * MM], [0.0, -4.9 * MM]):
        res = run_search(strategy, hole_probe(hole), max_steps=bound)
        assert res.success and res.steps <= bound
    first = run_search(strategy, hole_probe([9 * MM, 9 * MM]), max_steps=30).trajectory
    again = run_search(strategy, hole_probe([9 * MM, 9 * MM]), max_steps=30).trajectory
    np.testing.assert_array_equal(first, again)


# ----------------------------------------------------------------------------- random walk
def test_random_walk_is_reproducible_with_the_same_seed():
    probe = hole_probe([50 * MM, 50 * MM])            # unreachable: run the full cap
    a = run_search(RandomWalk(np.random.default_rng(3)), probe, max_steps=200).trajectory
    b = run_search(RandomWalk(np.random.default_rng(3)), probe, max_steps=200).trajectory
    c = run_search(RandomWalk(np.random.default_rng(4)), probe, max_steps=200).trajectory
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    moves = np.diff(a, axis=0)
    # every move is one lattice step along x or y
    np.testing.assert_allclose(np.sort(np.abs(moves), axis=1), [[0.0, SEARCH_STEP]] * 200, atol=1e-15)


def test_random_walk_directions_are_uniform():
    walk = RandomWalk(np.random.default_rng(0))
    moves = np.array([walk.next_step() for _ in range(4000)]) / SEARCH_STEP
    counts = np.array([np.sum(np.all(moves == d, axis=1)) for d in MOVES])
    assert counts.sum() == 4000
    chi2 = np.sum((counts - 1000) ** 2 / 1000)
    assert chi2 < 16.3                                # p = 0.001 at 3 degrees of freedom
    assert counts[UP] > 0


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("make", [
    lambda s: MLPGuided(lambda w: 0, step=s),
    lambda s: Spiral(step=s),
    lambda s: Spiral(pitch=s),
    lambda s: RandomWalk(np.random.default_rng(0), step=s),
], ids=["mlp", "spiral-step", "spiral-pitch", "random-walk"])
@pytest.mark.parametrize("bad", [0.0, -0.5 * MM, np.nan])
def test_non_positive_step_is_a_one_line_error(make, bad):
    with pytest.raises(ParameterError, match=r"(step|pitch) = .* must be a finite number > 0 \[m\]") as e:
        make(bad)
    assert "\n" not in str(e.value)


def test_loop_rejects_bad_input():
    good = hole_probe([0.0, 0.0])
    with pytest.raises(ParameterError, match="max_steps"):
        run_search(Spiral(), good, max_steps=-1)
    with pytest.raises(ParameterError, match="start_xy"):
        run_search(Spiral(), good, start_xy=(1.0, 2.0, 3.0))
    with pytest.raises(ParameterError, match="wrench of shape \\(4,\\)"):
        run_search(Spiral(), lambda xy: (np.zeros(4), 0.0))
    with pytest.raises(ParameterError, match="drop = nan"):
        run_search(Spiral(), lambda xy: (np.zeros(6), float("nan")))
    with pytest.raises(ParameterError, match="strategy"):
        run_search(object(), good)
    with pytest.raises(ParameterError, match="rng"):
        RandomWalk(np.random.RandomState(0))


# ----------------------------------------------------------------------------- figures
def test_figures_show_the_data_they_are_given(toy_model):
    import matplotlib.pyplot as plt

    from peginhole.learn.direction_mlp import direction_field, evaluate
    from peginhole.plotting import search as ps

    ds = toy_dataset(np.random.default_rng(4), half_range=3 * MM, spacing=0.5 * MM)
    field = direction_field(toy_model, ds, spacing=0.5 * MM)
    fig, (a, b) = plt.subplots(1, 2)
    ps.plot_direction_field(b, field, hole_radius=CAPTURE)
    np.testing.assert_array_equal(b.images[0].get_array(), field.predicted)
    m = evaluate(toy_model, ds, split="all")
    ps.plot_confusion(a, m)
    np.testing.assert_allclose(a.images[0].get_array().sum(axis=1), 1.0)   # row-normalised
    plt.close(fig)
    starts = [(-2.1, 2.1), (2.1, 2.1), (-2.1, -2.1), (2.1, -2.1)]
    results = [run_search(MLPGuided(toy_model), hole_probe([0.0, 0.0]), np.array(s) * MM, max_steps=20)
               for s in starts]
    fig = ps.plot_search_trajectories(results, hole_radius=CAPTURE)
    for ax, res in zip(fig.axes, results):
        np.testing.assert_allclose(ax.lines[0].get_xydata(), res.trajectory * 1e3)
        assert f"in {res.steps} steps" in ax.get_title()
    plt.close(fig)
    plt.close(ps.plot_table1([m, m]))
    with pytest.raises(ParameterError, match="4 searches"):
        ps.plot_search_trajectories(results[:3])


def test_search_gif_frames_one_per_position_and_checked():
    from peginhole.control.search import SearchResult
    from peginhole.plotting.search import search_gif_frames

    traj = np.array([[2e-3, 1e-3], [1.5e-3, 1e-3], [1.5e-3, 0.5e-3]])
    res = SearchResult(True, 2, traj, np.zeros((3, 6)), np.array([0.0, 0.0, 3.5e-3]), "dropped")
    renders = [np.full((24, 32, 3), 200, np.uint8)] * 3
    frames = search_gif_frames(res, renders, hole_radius=0.5e-3)
    assert len(frames) == 3
    assert all(f.dtype == np.uint8 and f.ndim == 3 and f.shape[2] == 3 for f in frames)
    assert len({f.shape for f in frames}) == 1
    assert not np.array_equal(frames[0], frames[-1])  # the path grows
    with pytest.raises(ParameterError, match="one image per visited position"):
        search_gif_frames(res, renders[:2])
