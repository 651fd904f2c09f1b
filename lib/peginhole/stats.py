"""The statistics every part of the collection reports: one place, on :mod:`scipy.stats`.

- :func:`t_interval` — mean and two-sided Student-t confidence interval of per-seed values (the
  ledger's "CI", a notebook's printed "mean ± half-width", a plot's band);
  :func:`mean_halfwidth` is the same over one axis of stacked curves.
- :func:`blocked_kendall_tau` and :func:`trend_statistic` — a rank trend pooled over the pairs
  inside each seed's row, with a seed-bootstrap interval (scipy has neither the blocked form nor
  the seed bootstrap).
- :func:`restricted_mean` — the restricted mean time of runs capped at a step budget, with the
  success rate and the mean time over successful runs (a censoring-aware summary of "assembly
  time" where failed runs count at the cap).
- :func:`binomial_interval` — a success count over independent tasks and its exact
  (Clopper-Pearson) interval, for "k of n tasks succeed".
- learning curves (seeds x episodes): :func:`segment_summary` — per seed, the mean and the
  spread over a run of episodes (e.g. the greedy phase after exploration has ended);
  :func:`settling_episode` — the episode after which a moving average stays in a band around its
  final value (a convergence episode); :func:`moving_average`.

One answer for a single seed (n = 1): **no interval**. :func:`t_interval` returns
``half = None`` and ``ci = None``; the array form :func:`mean_halfwidth` returns NaN half-widths,
which matplotlib draws as no band. The ledger shows such a value as "(n=1)".

Non-finite input (NaN, inf) is refused with a one-line :class:`StatsError`: a NaN that reached a
summary is a bug upstream, never a value to average.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

CONFIDENCE = 0.95
"""two-sided confidence level of every interval in the collection"""
BOOTSTRAP_RESAMPLES = 2000
"""resamples of the seed bootstrap of :func:`trend_statistic`"""
BOOTSTRAP_SEED = 0
"""fixed generator seed of the trend bootstrap (same values -> same interval)"""


def _scipy_stats():
    """:mod:`scipy.stats`, imported on the first interval, not with this module: it costs about 2 s
    of CPU per process, and most processes that import the ledger (the runner's commands, a job's
    workers) never compute an interval."""
    from scipy import stats as sp_stats

    return sp_stats


class StatsError(ValueError):
    """Values that cannot be summarised (empty, non-finite, mis-shaped); one-line message."""


def _finite(v: np.ndarray, what: str) -> np.ndarray:
    bad = ~np.isfinite(v)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        where = idx[0] if len(idx) == 1 else idx
        raise StatsError(f"{what} must be finite, got {v[bad].ravel()[0]} at index {where}")
    return v


@dataclass(frozen=True)
class Interval:
    """Mean of ``n`` values and its two-sided Student-t interval (None for n = 1)."""

    mean: float
    half: float | None
    """half-width of the interval; None when n = 1 (no interval)"""
    n: int

    @property
    def ci(self) -> tuple[float, float] | None:
        """(low, high), or None when n = 1"""
        return None if self.half is None else (self.mean - self.half, self.mean + self.half)

    def text(self, fmt: str = ".3g", *, scale: float = 1.0, unit: str = "") -> str:
        """``mean ± half (n=k)``, or ``mean (n=1)``; values multiplied by ``scale`` (100 for %)."""
        m = f"{self.mean * scale:{fmt}}{unit}"
        if self.half is None:
            return f"{m} (n=1)"
        return f"{m} ± {self.half * scale:{fmt}}{unit} (n={self.n})"


def t_interval(values: Sequence[float] | np.ndarray, confidence: float = CONFIDENCE) -> Interval:
    """Mean and Student-t interval of independent values (seeds): mean ± t(1 - a/2, n - 1)·SEM.

    Uses ``scipy.stats.t`` and ``scipy.stats.sem``; n = 1 gives no interval (``half=None``).
    """
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0:
        raise StatsError("no values to summarise")
    _finite(v, "values")
    mean = float(v.mean())
    if v.size < 2:
        return Interval(mean, None, 1)
    sp = _scipy_stats()
    half = float(sp.t.ppf(0.5 + confidence / 2, v.size - 1) * sp.sem(v))
    return Interval(mean, half, int(v.size))


def mean_halfwidth(curves: Sequence[Sequence[float]] | np.ndarray, axis: int = 0,
                   confidence: float = CONFIDENCE) -> tuple[np.ndarray, np.ndarray]:
    """Mean and Student-t half-width over ``axis`` (the seeds) of stacked values, e.g. learning
    curves (seeds × episodes); the half-width is NaN everywhere when there is one seed."""
    c = np.asarray(curves, dtype=float)
    if c.ndim == 0 or c.shape[axis] == 0:
        raise StatsError(f"no values to summarise along axis {axis} (shape {c.shape})")
    _finite(c, "values")
    n = c.shape[axis]
    mean = c.mean(axis=axis)
    if n < 2:
        return mean, np.full_like(mean, np.nan)
    sp = _scipy_stats()
    return mean, sp.t.ppf(0.5 + confidence / 2, n - 1) * sp.sem(c, axis=axis)


def blocked_kendall_tau(matrix: Sequence[Sequence[float]], conditions: Sequence[float]) -> float:
    """Kendall's tau between condition and value, pooled over the pairs inside each row.

    ``matrix[i][j]`` is the value of block ``i`` (a seed, or a seed at one setting of another
    factor) at ``conditions[j]``. Each pair of cells in one row with different conditions adds
    sign(dx) * sign(dy); tau is their sum over the number of such pairs (ties in the value add
    0). With one row and no ties it equals ``scipy.stats.kendalltau``.
    """
    m = np.asarray(matrix, dtype=float)
    x = np.asarray(conditions, dtype=float)
    if m.ndim != 2 or m.shape[1] != x.size or m.shape[0] == 0:
        raise StatsError(f"trend values must be rows of {x.size} values (one per condition), "
                         f"got shape {m.shape}")
    _finite(m, "trend values")
    i, j = np.triu_indices(x.size, k=1)
    sx = np.sign(x[j] - x[i])
    keep = sx != 0
    if not keep.any():
        raise StatsError("trend conditions must hold at least two distinct values")
    sy = np.sign(m[:, j] - m[:, i])
    return float((sy[:, keep] * sx[keep]).sum() / (keep.sum() * m.shape[0]))


def trend_statistic(matrix: Sequence[Sequence[float]], conditions: Sequence[float],
                    groups: Sequence[int] | None = None, *, resamples: int = BOOTSTRAP_RESAMPLES,
                    seed: int = BOOTSTRAP_SEED) -> Interval:
    """Pooled tau (:func:`blocked_kendall_tau`) and its seed-bootstrap interval.

    The bootstrap resamples ``groups`` (the seed each row belongs to; default: one row per seed)
    with replacement, keeping each seed's rows together; the interval is
    tau ± t(0.975, n - 1) · sqrt(n / (n - 1)) · SE, with SE the standard deviation of tau over the
    resamples and n the number of seeds (the t quantile and the n / (n - 1) factor undo the plain
    bootstrap's too narrow intervals with few seeds), clipped to [-1, 1]: the half-width returned
    is that of the unclipped interval, :func:`clipped_ci` gives the clipped one. Deterministic:
    the generator seed is fixed.
    """
    m = np.asarray(matrix, dtype=float)
    tau = blocked_kendall_tau(m, conditions)
    g = np.arange(m.shape[0]) if groups is None else np.asarray(groups)
    if g.shape != (m.shape[0],):
        raise StatsError(f"trend groups must give one seed per row ({m.shape[0]}), got {g.shape}")
    ids = np.unique(g)
    if ids.size < 2:
        return Interval(tau, None, int(ids.size))
    rows = [np.nonzero(g == k)[0] for k in ids]
    rng = np.random.default_rng(seed)
    boot = np.empty(resamples)
    for r in range(resamples):
        pick = np.concatenate([rows[k] for k in rng.integers(0, ids.size, ids.size)])
        boot[r] = blocked_kendall_tau(m[pick], conditions)
    n = ids.size
    half = float(_scipy_stats().t.ppf(0.5 + CONFIDENCE / 2, n - 1) * math.sqrt(n / (n - 1)) * boot.std(ddof=1))
    return Interval(tau, half, int(n))


def clipped_ci(s: Interval, lo: float = -1.0, hi: float = 1.0) -> tuple[float, float] | None:
    """The interval of ``s`` clipped to [lo, hi] (a rank correlation's range), or None."""
    if s.ci is None:
        return None
    return max(lo, s.ci[0]), min(hi, s.ci[1])


@dataclass(frozen=True)
class CappedRuns:
    """Runs that end at success or at a step cap (failed runs count at the cap)."""

    restricted_mean: float
    """[steps] mean of min(T, cap) over the runs, failures at the cap: the restricted mean time
    to success up to the cap (RMST), the standard censoring-aware summary of a capped time"""
    success_rate: float
    """[-] fraction of runs that succeeded within the cap"""
    success_mean: float | None
    """[steps] mean time over the successful runs; None when none succeeded"""
    n_runs: int


def restricted_mean(times: Sequence[float], success: Sequence[bool], cap: float) -> CappedRuns:
    """Summary of one arm's runs in one seed: restricted mean time (a failed run, or a time
    beyond the cap, counts as ``cap``), success rate and mean time over successes."""
    t = np.asarray(times, dtype=float).ravel()
    s = np.asarray(success, dtype=bool).ravel()
    if t.size == 0 or t.shape != s.shape:
        raise StatsError(f"capped runs need one time and one success flag per run, got {t.shape} and {s.shape}")
    _finite(t, "run times")
    if not (math.isfinite(cap) and cap > 0):
        raise StatsError(f"cap must be a positive number, got {cap}")
    if np.any(t[s] > cap):
        raise StatsError(f"a successful run cannot take longer than the cap {cap:g}")
    capped = np.where(s, np.minimum(t, cap), cap)
    return CappedRuns(float(capped.mean()), float(s.mean()),
                      float(t[s].mean()) if s.any() else None, int(t.size))


@dataclass(frozen=True)
class Proportion:
    """``successes`` of ``n`` independent tasks and the exact two-sided interval of the rate."""

    successes: int
    n: int
    low: float
    high: float

    @property
    def rate(self) -> float:
        return self.successes / self.n

    def text(self) -> str:
        """``k/n = rate [low, high]`` (the interval at :data:`CONFIDENCE`)."""
        return f"{self.successes}/{self.n} = {self.rate:.2f} [{self.low:.2f}, {self.high:.2f}]"


def binomial_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> Proportion:
    """The success rate of ``n`` independent tasks and its exact Clopper-Pearson interval
    (``scipy.stats.binomtest(...).proportion_ci(method="exact")``)."""
    for name, v in (("successes", successes), ("n", n)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise StatsError(f"{name} must be an integer count, got {v!r}")
    if n < 1 or not 0 <= successes <= n:
        raise StatsError(f"a binomial count needs 0 <= successes <= n and n >= 1, got {successes} of {n}")
    ci = _scipy_stats().binomtest(int(successes), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return Proportion(int(successes), int(n), float(ci.low), float(ci.high))


def segment_summary(curves: Sequence[Sequence[float]] | np.ndarray, start: int,
                    stop: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per row of ``curves`` (seeds x episodes), the mean and the standard deviation (ddof 1) of
    episodes ``start`` to ``stop`` (0-based, ``stop`` exclusive; None: to the end)."""
    c = np.atleast_2d(np.asarray(curves, dtype=float))
    if c.ndim != 2:
        raise StatsError(f"curves must be seeds x episodes, got shape {c.shape}")
    seg = c[:, start:stop]
    if seg.shape[1] < 2:
        raise StatsError(f"the segment [{start}, {stop}) of {c.shape[1]} episodes holds {seg.shape[1]}; "
                         "a spread needs at least two")
    _finite(seg, "curve values")
    return seg.mean(axis=1), seg.std(axis=1, ddof=1)


def moving_average(x: Sequence[float] | np.ndarray, window: int) -> np.ndarray:
    """The ``window``-point moving average of ``x`` (only full windows: ``len(x) - window + 1`` values)."""
    v = np.asarray(x, dtype=float).ravel()
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or not 1 <= window <= v.size:
        raise StatsError(f"window = {window!r} must be an integer in [1, {v.size}] (the curve's length)")
    _finite(v, "curve values")
    return np.convolve(v, np.ones(window) / window, mode="valid")


def settling_episode(x: Sequence[float] | np.ndarray, window: int, band: float) -> int:
    """The first episode after which the ``window``-episode moving average of ``x`` stays within
    ``band`` (a fraction) of its final value (the mean of the last window): the last episode of
    the first such window, 1-based. It cannot exceed ``len(x)``."""
    ma = moving_average(x, window)
    if not (math.isfinite(band) and band > 0):
        raise StatsError(f"band must be a positive fraction, got {band}")
    final = ma[-1]
    outside = np.nonzero(np.abs(ma - final) > band * abs(final))[0]
    first_in = 0 if outside.size == 0 else int(outside[-1]) + 1
    return first_in + window


def as_dict(s: Interval) -> dict[str, Any]:
    """``{"mean", "ci95", "n"}`` as the ledger stores a statistic (``ci95`` None for n = 1)."""
    ci = s.ci
    return {"mean": s.mean, "ci95": None if ci is None else [ci[0], ci[1]], "n": s.n}
