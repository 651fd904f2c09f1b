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
