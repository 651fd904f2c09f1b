"""The one statistics module: Student-t intervals against scipy, the single-seed answer,
refusal of non-finite values, the blocked Kendall tau and the restricted mean of capped runs."""

import math

import numpy as np
import pytest
from scipy import stats as sp

from peginhole import stats


@pytest.mark.parametrize("n", [2, 3, 5, 17])
def test_t_interval_matches_scipy_on_random_data(n):
    rng = np.random.default_rng(n)
    v = rng.normal(3.0, 2.0, n)
    s = stats.t_interval(v)
    lo, hi = sp.t.interval(0.95, n - 1, loc=v.mean(), scale=sp.sem(v))
    assert s.n == n and s.mean == pytest.approx(v.mean(), abs=1e-15)
    assert s.ci == pytest.approx((lo, hi), rel=1e-12)
    m, h = stats.mean_halfwidth(np.stack([v, 2 * v], axis=1))
    assert m == pytest.approx([v.mean(), 2 * v.mean()])
    assert h == pytest.approx([s.half, 2 * s.half], rel=1e-12)


def test_one_seed_has_no_interval():
    s = stats.t_interval([4.2])
    assert (s.mean, s.half, s.ci, s.n) == (4.2, None, None, 1)
    assert s.text() == "4.2 (n=1)"
    assert stats.as_dict(s) == {"mean": 4.2, "ci95": None, "n": 1}
    m, h = stats.mean_halfwidth(np.array([[1.0, 2.0, 3.0]]))
    assert m.tolist() == [1.0, 2.0, 3.0] and np.isnan(h).all()


@pytest.mark.parametrize("bad, where", [([1.0, float("nan"), 2.0], "index 1"), ([float("inf")], "index 0")])
def test_non_finite_values_are_refused_in_one_line(bad, where):
    with pytest.raises(stats.StatsError) as exc:
        stats.t_interval(bad)
    assert "finite" in str(exc.value) and where in str(exc.value) and "\n" not in str(exc.value)
    with pytest.raises(stats.StatsError, match="finite"):
        stats.mean_halfwidth(np.array(bad)[:, None])


def test_empty_values_are_refused():
    with pytest.raises(stats.StatsError, match="no values"):
        stats.t_interval([])


def test_blocked_tau_equals_scipy_for_one_row_and_pools_rows():
    rng = np.random.default_rng(1)
    x = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    y = rng.normal(size=5)
    assert stats.blocked_kendall_tau([y], x) == pytest.approx(sp.kendalltau(x, y).statistic)
    # an offset between rows (seeds) is no trend; each row increasing is tau = 1
    assert stats.blocked_kendall_tau([[0, 1, 2, 3, 4], [10, 11, 12, 13, 14]], x) == 1.0
    assert stats.blocked_kendall_tau([[0, 1, 2, 3, 4], [4, 3, 2, 1, 0]], x) == 0.0


def test_trend_statistic_is_deterministic_and_brackets_tau():
    m = [[0, 1, 3, 2], [1, 2, 2, 4], [0, 0, 1, 2]]
    a = stats.trend_statistic(m, [1, 2, 3, 4])
    b = stats.trend_statistic(m, [1, 2, 3, 4])
    assert a == b and a.n == 3
    lo, hi = stats.clipped_ci(a)
    assert -1.0 <= lo <= a.mean <= hi <= 1.0
    assert stats.trend_statistic([[0, 1, 2]], [1, 2, 3]).ci is None  # one seed: no interval


def test_restricted_mean_of_capped_runs_known_answer():
    # three successes at 10, 20, 30 steps and one failure: RMST (10 + 20 + 30 + 200) / 4 = 65
    r = stats.restricted_mean([10, 20, 30, 57], [True, True, True, False], cap=200)
    assert r.restricted_mean == 65.0 and r.success_rate == 0.75 and r.success_mean == 20.0
    assert r.n_runs == 4
    none = stats.restricted_mean([200, 15], [False, False], cap=200)
    assert none.restricted_mean == 200.0 and none.success_rate == 0.0 and none.success_mean is None
    with pytest.raises(stats.StatsError, match="longer than the cap"):
        stats.restricted_mean([250], [True], cap=200)
    with pytest.raises(stats.StatsError, match="one time and one success flag"):
        stats.restricted_mean([1, 2], [True], cap=200)
    assert math.isfinite(r.restricted_mean)


def test_the_runner_and_the_ledger_import_without_scipy_stats():
    """scipy.stats (about 2 s of CPU to import) comes with the first interval, not with the modules:
    the runner's commands, a job's worker processes and the ledger's readers never pay for it."""
    import subprocess
    import sys

    code = ("import sys, peginhole.runner, peginhole.run, peginhole.ledger, peginhole.stats\n"
            "print(sorted(m for m in sys.modules if m.startswith('scipy.stats')))\n"
            "peginhole.stats.t_interval([1.0, 2.0])\n"
            "print('scipy.stats' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "[]", out[0]
    assert out[1] == "True"


# ---------------------------------------------------------------- success counts and learning curves
def test_binomial_interval_known_answers():
    """Clopper-Pearson: for k = n the lower end is (alpha/2)^(1/n), for k = 0 the upper end is
    1 - (alpha/2)^(1/n); in between it brackets the rate."""
    all_ok = stats.binomial_interval(25, 25)
    assert all_ok.rate == 1.0 and all_ok.high == 1.0 and all_ok.low == pytest.approx(0.025 ** (1 / 25))
    none = stats.binomial_interval(0, 5)
    assert none.low == 0.0 and none.high == pytest.approx(1 - 0.025 ** (1 / 5))
    mid = stats.binomial_interval(12, 25)
    assert mid.low < 12 / 25 < mid.high and mid.text().startswith("12/25 = 0.48 [")
    for k, n in ((6, 5), (0, 0), (-1, 5), (2.0, 5), (True, 5)):
        with pytest.raises(stats.StatsError, match="successes|count"):
            stats.binomial_interval(k, n)


def test_segment_summary_is_the_mean_and_spread_of_each_row_over_the_segment():
    curves = [[9, 9, 1, 2, 3, 4, 5], [9, 9, 2, 2, 2, 2, 2]]
    mean, sd = stats.segment_summary(curves, 2)
    np.testing.assert_allclose(mean, [3.0, 2.0])
    np.testing.assert_allclose(sd, [np.std([1, 2, 3, 4, 5], ddof=1), 0.0])
    np.testing.assert_allclose(stats.segment_summary(curves, 2, 4)[0], [1.5, 2.0])
    with pytest.raises(stats.StatsError, match="at least two"):
        stats.segment_summary(curves, 6)


def test_settling_episode_known_answers():
    """A curve that steps from 10 to 5 at episode 20, moving average of 5: the averages are
    within 10 % of the final 5 from the window starting at episode 20 (0-based), so the curve
    has settled at the end of that window, episode 25 (1-based). A flat curve settles with its
    first window; a curve still moving at its end cannot settle later than its length."""
    x = [10.0] * 20 + [5.0] * 20
    assert stats.settling_episode(x, 5, 0.1) == 25
    assert stats.settling_episode([3.0] * 30, 5, 0.1) == 5
    rising = np.arange(1.0, 41.0)
    assert stats.settling_episode(rising, 5, 0.1) <= rising.size
    np.testing.assert_allclose(stats.moving_average([1, 2, 3, 4], 2), [1.5, 2.5, 3.5])
    with pytest.raises(stats.StatsError, match="window"):
        stats.moving_average([1, 2, 3], 4)
    with pytest.raises(stats.StatsError, match="band"):
        stats.settling_episode(x, 5, 0.0)
