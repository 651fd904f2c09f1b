"""The claim ledger: every quantitative or qualitative claim of the three papers, the
values we measure for it (one per seed), and a verdict computed from them.

Flow: ``data/paper_claims.yaml`` (the papers' claims, written by hand from the paper texts)
-> each notebook records measured values with :meth:`Ledger.record` (or
:meth:`Ledger.record_paired`) into ``<results>/claims/<notebook>.json`` -> :func:`write_report`
re-judges every stored entry with the rules below, merges them into ``<results>/claims.json``
and renders ``<results>/REPORT.md``. Verdicts are always recomputed from the stored per-seed
values, so a change of the rules or of the YAML needs no rerun of the simulations.

Verdict rules (one function, :func:`judge`). "CI" is the two-sided 95% interval of the mean
over independent seeds (Student t); the *whole* interval decides, never the mean alone.

- ``close`` (paper value +- ``tol``, or +- ``rel_tol`` x the paper's value): *reproduced* when
  the whole CI lies inside the band; *not reproduced* when it lies wholly outside; otherwise
  *inconclusive* -- the CI is wider than the band or straddles one of its edges -- and the row
  says roughly how many seeds (or tests per seed) would decide it.
- ``at_least`` / ``at_most`` (``threshold``): the whole CI on the paper's side -> *reproduced*;
  wholly on the other side -> *not reproduced*; otherwise *inconclusive*.
- ``holds`` (one boolean per seed): at least 80% of the seeds -> *reproduced*; at most 20% ->
  *not reproduced*; in between -> *partly*. The row shows k/n.
- ``paired`` ("A beats B", ``arms: [A, B]``, ``direction: greater | less``): both arms are
  measured in every seed; the per-seed difference A - B (``measure: difference``) or the
  relative reduction (B - A) / |B| (``measure: reduction``) is compared with ``threshold``
  (default 0) by its CI, as for ``at_least`` / ``at_most``. With the default threshold the
  direction counts only when the CI of the difference excludes zero.
- ``trend`` (``over`` a condition such as stiffness, noise or sampling period, ``conditions``
  the condition values -- in the YAML or passed when recording --, ``direction: increasing |
  decreasing``): one pooled rank statistic over
  all seeds x conditions -- Kendall's tau between condition and measured value, counted over
  the pairs inside each block (a block is one seed's row, so seed-to-seed offsets do not
  count) -- with a 95% CI from the bootstrap standard error over resampled seeds (2000
  resamples, fixed generator seed, so the same values give the same interval; Student-t
  quantile with n - 1 degrees of freedom, as for the means, because a percentile bootstrap
  over five seeds is too narrow). CI wholly on the claimed side of zero ->
  *reproduced*; wholly on the other side -> *not reproduced*; otherwise *inconclusive*. No
  strict monotonicity per seed is demanded.

Roles and conditions on top of the comparison (fields of the claim, beside ``compare``):

- ``control: <claim id>`` marks a negative claim ("X fails", "does not converge", a 0% cell):
  a failure counts only if the named positive control -- the same measurement succeeding where
  the paper says it should, in the same notebook -- is *reproduced*. Otherwise the claim is
  *not testable*, with the control's state as the reason (a method that fails everywhere would
  "reproduce" every failure). A negative claim that is *not reproduced* (X did not fail) needs
  no control.
- ``testable: false`` with a ``reason``: a claim that cannot fail under the run's protocol is
  *not testable*. ``compare.cap_param: <run parameter>`` (``at_most`` only) makes this
  automatic: when the run's parameter (e.g. the number of training episodes) does not exceed
  the threshold, the measured value cannot exceed it either.
- ``role: consistency_check``: the quantity follows from our own model's definitions (it tests
  that the model is coded as specified, not that the paper's result holds). Judged by the same
  rule but reported apart as *consistent* / *not consistent* / *inconclusive* and never
  counted as a reproduction.
- ``role: paper_inconsistent`` with a ``computation``: the paper contradicts itself (its own
  numbers give another value than its text states). When our measurement agrees with the
  paper's numbers rather than with its statement, the verdict is *paper inconsistent* and the
  row shows the computation; otherwise the comparison's own verdict stands.

A claim nobody measured yet has the verdict *not yet run*; there is no verdict without values.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
import yaml
from scipy import stats

from peginhole import paths

VERDICTS = ("reproduced", "partly", "inconclusive", "not reproduced", "not testable",
            "paper inconsistent", "consistent", "not consistent", "not yet run")
REPRODUCTION_VERDICTS = ("reproduced", "partly", "inconclusive", "not reproduced", "not testable",
                         "paper inconsistent", "not yet run")
CHECK_VERDICTS = ("consistent", "inconclusive", "not consistent", "not yet run")
KINDS = ("close", "at_least", "at_most", "holds", "paired", "trend")
ROLES = ("reproduction", "consistency_check", "paper_inconsistent")
PAPER_NAMES = {"p1": "Zou et al. (paper 000)", "p2": "Hou et al., FLDVTSP-RL (paper 001)",
               "p3": "Passive compliance (paper 002)"}
HOLDS_REPRODUCED = 0.8
"""``holds``: at least this fraction of seeds -> reproduced"""
HOLDS_REFUTED = 0.2
"""``holds``: at most this fraction of seeds -> not reproduced"""
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0
"""fixed generator seed of the trend bootstrap (same values -> same interval)"""

_COMPARE_FIELDS = {
    "close": ({"kind"}, {"tol", "rel_tol"}),
    "at_least": ({"kind", "threshold"}, set()),
    "at_most": ({"kind", "threshold"}, {"cap_param"}),
    "holds": ({"kind"}, set()),
    "paired": ({"kind", "arms", "direction"}, {"measure", "threshold"}),
    "trend": ({"kind", "over", "direction"}, {"conditions"}),
}
_CLAIM_FIELDS = {"id", "notebook", "source", "claim", "paper_value", "unit", "compare", "note",
                 "role", "testable", "reason", "control", "computation"}


class LedgerError(ValueError):
    """A claim id, a value or the claims file is malformed (one-line message)."""


@dataclass(frozen=True)
class Claim:
    """One claim of a paper, as written in ``data/paper_claims.yaml``."""

    id: str
    notebook: str
    source: str
    claim: str
    paper_value: float | None
    unit: str
    compare: dict[str, Any]
    note: str = ""
    role: str = "reproduction"
    """reproduction, consistency_check or paper_inconsistent (module docstring)"""
    testable: bool = True
    """false: the claim cannot fail under the run's protocol (``reason`` says why)"""
    reason: str = ""
    control: str | None = None
    """id of the positive control a negative claim needs"""
    computation: str = ""
    """for paper_inconsistent: the computation from the paper's own numbers"""

    @property
    def paper(self) -> str:
        return self.id.split(".", 1)[0]

    @property
    def kind(self) -> str:
        return self.compare["kind"]


def load_claims(path: Path | str = paths.CLAIMS_YAML) -> dict[str, Claim]:
    """Parse and check the claims file; returns claims by id, in file order."""
    return dict(_load_claims_cached(str(Path(path).resolve())))


def paper_value(claim_id: str, path: Path | str = paths.CLAIMS_YAML) -> float:
    """The paper's number for ``claim_id`` (the one source for plots and printed comparisons)."""
    claims = load_claims(path)
    if claim_id not in claims:
        raise LedgerError(f"unknown claim id {claim_id!r} in {Path(path).name}")
    value = claims[claim_id].paper_value
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise LedgerError(f"claim {claim_id!r} has no numeric paper_value")
    return float(value)


@lru_cache(maxsize=4)
def _load_claims_cached(path: str) -> tuple[tuple[str, Claim], ...]:
    try:
        with open(path, encoding="utf-8") as fh:
            doc = yaml.safe_load(fh)
    except FileNotFoundError:
        raise LedgerError(f"claims file {path} does not exist") from None
    except yaml.YAMLError as exc:
        raise LedgerError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(doc, dict) or "claims" not in doc:
        raise LedgerError(f"{path}: expected a mapping with a 'claims' list")
    out: dict[str, Claim] = {}
    for i, raw in enumerate(doc["claims"]):
        if not isinstance(raw, dict):
            raise LedgerError(f"{path}: claim #{i} is not a mapping")
        unknown = sorted(set(raw) - _CLAIM_FIELDS)
        if unknown:
            raise LedgerError(f"{path}: claim {raw.get('id', i)!r} has unknown field {unknown[0]!r}")
        try:
            claim = Claim(
                id=str(raw["id"]), notebook=str(raw["notebook"]), source=str(raw["source"]),
                claim=str(raw["claim"]), paper_value=raw.get("paper_value"),
                unit=str(raw.get("unit", "")), compare=dict(raw["compare"]),
                note=str(raw.get("note", "")), role=str(raw.get("role", "reproduction")),
                testable=raw.get("testable", True), reason=str(raw.get("reason", "")),
                control=raw.get("control"), computation=str(raw.get("computation", "")))
        except (KeyError, TypeError) as exc:
            raise LedgerError(f"{path}: claim #{i} lacks field {exc}") from None
        _check_claim(claim, path)
        if claim.id in out:
            raise LedgerError(f"{path}: duplicate claim id {claim.id!r}")
        out[claim.id] = claim
    for c in out.values():
        if c.control is None:
            continue
        ctl = out.get(c.control)
        if ctl is None:
            raise LedgerError(f"{path}: claim {c.id!r} names control {c.control!r}, which is not a claim")
        if ctl.id == c.id or ctl.notebook != c.notebook:
            raise LedgerError(f"{path}: claim {c.id!r}: control {c.control!r} must be another claim "
                              f"of notebook {c.notebook}")
        if ctl.control is not None:
            raise LedgerError(f"{path}: claim {c.id!r}: control {c.control!r} needs a control itself")
    return tuple(out.items())


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _check_claim(c: Claim, path: str) -> None:
    where = f"{path}: claim {c.id!r}"
    if c.paper not in PAPER_NAMES:
        raise LedgerError(f"{where} must start with p1, p2 or p3")
    kind = c.compare.get("kind")
    if kind not in KINDS:
        raise LedgerError(f"{where} has compare.kind {kind!r}; use one of {KINDS}")
    required, optional = _COMPARE_FIELDS[kind]
    missing = sorted(required - set(c.compare))
    if missing:
        raise LedgerError(f"{where} ({kind}) needs compare.{missing[0]}")
    extra = sorted(set(c.compare) - required - optional)
    if extra:
        raise LedgerError(f"{where} ({kind}) has unknown compare field {extra[0]!r}")
    cmp = c.compare
    if kind == "close":
        if not ({"tol", "rel_tol"} & set(cmp)):
            raise LedgerError(f"{where} (close) needs tol or rel_tol")
        if not _is_number(c.paper_value):
            raise LedgerError(f"{where} (close) needs a numeric paper_value")
        for k in ("tol", "rel_tol"):
            if k in cmp and not (_is_number(cmp[k]) and cmp[k] > 0):
                raise LedgerError(f"{where}: compare.{k} must be a positive number, got {cmp[k]!r}")
    if "threshold" in cmp and not _is_number(cmp["threshold"]):
        raise LedgerError(f"{where}: compare.threshold must be a number, got {cmp['threshold']!r}")
    if kind == "paired":
        arms = cmp["arms"]
        if not (isinstance(arms, list) and len(arms) == 2 and all(isinstance(a, str) for a in arms)):
            raise LedgerError(f"{where}: compare.arms must be two names [A, B], got {arms!r}")
        if cmp["direction"] not in ("greater", "less"):
            raise LedgerError(f"{where}: compare.direction must be greater or less, got {cmp['direction']!r}")
        if cmp.get("measure", "difference") not in ("difference", "reduction"):
            raise LedgerError(f"{where}: compare.measure must be difference or reduction, "
                              f"got {cmp['measure']!r}")
    if kind == "trend":
        conds = cmp.get("conditions", [0, 1])
        if not (isinstance(conds, list) and len(conds) >= 2 and all(_is_number(x) for x in conds)
                and len(set(conds)) >= 2):
            raise LedgerError(f"{where}: compare.conditions must list at least two distinct numbers")
        if cmp["direction"] not in ("increasing", "decreasing"):
            raise LedgerError(f"{where}: compare.direction must be increasing or decreasing, "
                              f"got {cmp['direction']!r}")
    if "cap_param" in cmp and not isinstance(cmp["cap_param"], str):
        raise LedgerError(f"{where}: compare.cap_param must name a run parameter")
    if kind in ("holds", "paired", "trend") and c.paper_value is not None and not _is_number(c.paper_value):
        raise LedgerError(f"{where}: paper_value must be a number or null")
    if c.role not in ROLES:
        raise LedgerError(f"{where} has role {c.role!r}; use one of {ROLES}")
    if c.role == "paper_inconsistent" and not c.computation.strip():
        raise LedgerError(f"{where} (paper_inconsistent) needs a computation")
    if not isinstance(c.testable, bool):
        raise LedgerError(f"{where}: testable must be true or false, got {c.testable!r}")
    if not c.testable and not c.reason.strip():
        raise LedgerError(f"{where} (testable: false) needs a reason")
    if c.control is not None and not isinstance(c.control, str):
        raise LedgerError(f"{where}: control must be a claim id")


# ---------------------------------------------------------------- statistics
def summarize(values: Iterable[float]) -> dict[str, Any]:
    """Mean and two-sided 95% Student-t confidence interval of per-seed values."""
    v = np.asarray(list(values), dtype=float)
    if v.size == 0:
        raise LedgerError("no values to summarize")
    if not np.all(np.isfinite(v)):
        raise LedgerError(f"values must be finite, got {v.tolist()}")
    mean = float(v.mean())
    if v.size < 2:
        return {"mean": mean, "ci95": None, "n": 1}
    half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return {"mean": mean, "ci95": [mean - half, mean + half], "n": int(v.size)}


def paired_differences(a: Sequence[float], b: Sequence[float], measure: str = "difference") -> list[float]:
    """Per-seed A - B (``difference``) or (B - A) / |B| (``reduction`` of B by A)."""
    a_, b_ = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a_.ndim != 1 or a_.shape != b_.shape or a_.size == 0:
        raise LedgerError(f"paired arms need one value per seed each, got {a_.shape} and {b_.shape}")
    if not (np.all(np.isfinite(a_)) and np.all(np.isfinite(b_))):
        raise LedgerError("paired arms must be finite")
    if measure == "reduction":
        if np.any(b_ == 0):
            raise LedgerError("a reduction needs a non-zero baseline arm in every seed")
        return ((b_ - a_) / np.abs(b_)).tolist()
    return (a_ - b_).tolist()


def blocked_kendall_tau(matrix: Sequence[Sequence[float]], conditions: Sequence[float]) -> float:
    """Kendall's tau between condition and value, pooled over the pairs inside each row.

    ``matrix[i][j]`` is the value of block ``i`` (a seed, or a seed at one setting of another
    factor) at ``conditions[j]``. Each pair of cells in one row with different conditions adds
    sign(dx) * sign(dy); tau is their sum over the number of such pairs (ties in the value add
    0). With one row and no ties it equals scipy's Kendall tau.
    """
    m = np.asarray(matrix, dtype=float)
    x = np.asarray(conditions, dtype=float)
    if m.ndim != 2 or m.shape[1] != x.size or m.shape[0] == 0:
        raise LedgerError(f"trend values must be rows of {x.size} values (one per condition), "
                          f"got shape {m.shape}")
    if not np.all(np.isfinite(m)):
        raise LedgerError("trend values must be finite")
    i, j = np.triu_indices(x.size, k=1)
    sx = np.sign(x[j] - x[i])
    keep = sx != 0
    sy = np.sign(m[:, j] - m[:, i])
    return float((sy[:, keep] * sx[keep]).sum() / (keep.sum() * m.shape[0]))


def trend_statistic(matrix: Sequence[Sequence[float]], conditions: Sequence[float],
                    groups: Sequence[int] | None = None, *, resamples: int = BOOTSTRAP_RESAMPLES,
                    seed: int = BOOTSTRAP_SEED) -> dict[str, Any]:
    """Pooled tau (:func:`blocked_kendall_tau`) and its 95% bootstrap interval.

    The bootstrap resamples ``groups`` (the seed each row belongs to; default: one row per
    seed) with replacement, keeping each seed's rows together; the interval is
    tau +- t(0.975, n - 1) * sqrt(n / (n - 1)) * SE, with SE the standard deviation of tau over
    the resamples and n the number of seeds (the t quantile and the n / (n - 1) factor undo the
    plain bootstrap's too narrow intervals with few seeds), clipped to [-1, 1].
    Deterministic: the generator seed is fixed.
    """
    m = np.asarray(matrix, dtype=float)
    tau = blocked_kendall_tau(m, conditions)
    g = np.arange(m.shape[0]) if groups is None else np.asarray(groups)
    if g.shape != (m.shape[0],):
        raise LedgerError(f"trend groups must give one seed per row ({m.shape[0]}), got {g.shape}")
    ids = np.unique(g)
    if ids.size < 2:
        return {"mean": tau, "ci95": None, "n": int(ids.size)}
    rows = [np.nonzero(g == k)[0] for k in ids]
    rng = np.random.default_rng(seed)
    boot = np.empty(resamples)
    for r in range(resamples):
        pick = np.concatenate([rows[k] for k in rng.integers(0, ids.size, ids.size)])
        boot[r] = blocked_kendall_tau(m[pick], conditions)
    n = ids.size
    half = float(stats.t.ppf(0.975, n - 1) * math.sqrt(n / (n - 1)) * boot.std(ddof=1))
    return {"mean": tau, "ci95": [max(-1.0, tau - half), min(1.0, tau + half)], "n": int(n)}


# ---------------------------------------------------------------- verdicts
def _seeds_to_decide(n: int, half: float, margin: float, scale: float = 1.0) -> str:
    """Roughly how many seeds would shrink the CI's half width below ``margin`` (the distance
    of the mean from the nearest edge), if the spread between seeds stays as it is."""
    if n < 2 or margin <= 1e-9 * max(1.0, abs(scale)):
        return "more seeds cannot decide it while the mean sits on the edge"
    need = max(n + 1, math.ceil(n * (half / margin) ** 2))
    return f"about {need} seeds (or more tests per seed) would decide it if the spread stays"


def _interval(s: dict[str, Any]) -> tuple[float, float]:
    return tuple(s["ci95"]) if s["ci95"] is not None else (s["mean"], s["mean"])


def _f(x: float) -> str:
    return _fmt(x) if abs(x) >= 1e-12 else "0"


def _one_sided(s: dict[str, Any], t: float, above: bool, what: str = "CI",
               strict: bool = False) -> tuple[str, str]:
    """The whole CI on the claimed side of ``t`` (strictly, for differences and trends, whose
    threshold means "no effect")."""
    lo, hi = _interval(s)
    ci = f"{what} [{_f(lo)}, {_f(hi)}]" if s["ci95"] is not None else f"value {_f(s['mean'])}"
    if strict:
        ok, bad = (lo > t, hi < t) if above else (hi < t, lo > t)
        side = "above" if above else "below"
    else:
        ok, bad = (lo >= t, hi < t) if above else (hi <= t, lo > t)
        side = ">=" if above else "<="
    if ok:
        return "reproduced", f"{ci} wholly {side} {_f(t)}"
    if bad:
        return "not reproduced", f"{ci} wholly on the other side of {_f(t)}"
    return "inconclusive", (f"{ci} contains {_f(t)}; "
                            + _seeds_to_decide(s["n"], (hi - lo) / 2, abs(s["mean"] - t), t))


def _judge_close(c: Claim, s: dict[str, Any]) -> tuple[str, str]:
    pv = float(c.paper_value)
    tol = max(float(c.compare.get("tol", 0.0)), abs(pv) * float(c.compare.get("rel_tol", 0.0)))
    b_lo, b_hi = pv - tol, pv + tol
    lo, hi = _interval(s)
    band = f"band [{_f(b_lo)}, {_f(b_hi)}]"
    ci = f"CI [{_f(lo)}, {_f(hi)}]" if s["ci95"] is not None else f"value {_f(s['mean'])}"
    if lo >= b_lo and hi <= b_hi:
        return "reproduced", f"{ci} inside {band}"
    if hi < b_lo or lo > b_hi:
        return "not reproduced", f"{ci} wholly outside {band}"
    half = (hi - lo) / 2
    margin = min(s["mean"] - b_lo, b_hi - s["mean"]) if b_lo <= s["mean"] <= b_hi \
        else min(abs(s["mean"] - b_lo), abs(s["mean"] - b_hi))
    how = _seeds_to_decide(s["n"], half, margin, pv)
    if hi - lo > b_hi - b_lo:
        return "inconclusive", f"{ci} wider than {band}; {how}"
    return "inconclusive", f"{ci} straddles {band}; {how}"


def _judge_holds(values: Sequence[float]) -> tuple[str, str]:
    k, n = sum(1 for v in values if v), len(values)
    frac = k / n
    rule = f"{k}/{n} seeds hold"
    if frac >= HOLDS_REPRODUCED:
        return "reproduced", rule + f" (>= {HOLDS_REPRODUCED:.0%})"
    if frac <= HOLDS_REFUTED:
        return "not reproduced", rule + f" (<= {HOLDS_REFUTED:.0%})"
    return "partly", rule + f" (between {HOLDS_REFUTED:.0%} and {HOLDS_REPRODUCED:.0%})"


def _stats(c: Claim, entry: dict[str, Any]) -> dict[str, Any]:
    values = entry["values"]
    if c.kind == "trend":
        conds = entry.get("conditions", c.compare.get("conditions"))
        if conds is None:
            raise LedgerError(f"claim {c.id!r} (trend): the entry names no conditions")
        return trend_statistic(values, conds, entry.get("groups"))
    return summarize(values)


def judge(c: Claim, entry: dict[str, Any] | None, *, params: dict[str, Any] | None = None,
          control_verdict: tuple[str, str] | None = None) -> dict[str, Any]:
    """Verdict, the rule that decided it, and the statistic (mean, ci95, n) of one entry.

    ``entry`` is a stored ledger entry (``values``; for trends also ``conditions`` and
    ``groups``) or None (not yet run). ``params`` are the run's parameters (for
    ``cap_param``); ``control_verdict`` is (verdict, text) of the claim's positive control.
    """
    if entry is None or not entry.get("values"):
        return {"verdict": "not yet run", "rule": "no measurement", "mean": None, "ci95": None, "n": 0}
    s = _stats(c, entry)
    kind = c.kind
    if kind == "close":
        v, rule = _judge_close(c, s)
    elif kind in ("at_least", "at_most"):
        v, rule = _one_sided(s, float(c.compare["threshold"]), kind == "at_least")
    elif kind == "holds":
        v, rule = _judge_holds(entry["values"])
    elif kind == "paired":
        a, b = c.compare["arms"]
        t = float(c.compare.get("threshold", 0.0))
        what = "reduction" if c.compare.get("measure") == "reduction" else f"{a} - {b}"
        v, rule = _one_sided(s, t, c.compare["direction"] == "greater", what=f"CI of {what}",
                             strict=t == 0.0)
    else:  # trend
        v, rule = _one_sided(s, 0.0, c.compare["direction"] == "increasing", what="tau CI", strict=True)
    # roles and conditions, in order of precedence
    if not c.testable:
        return {**s, "verdict": "not testable", "rule": c.reason}
    cap = c.compare.get("cap_param")
    if cap and params is not None and cap in params and _is_number(params[cap]) \
            and float(params[cap]) <= float(c.compare["threshold"]):
        return {**s, "verdict": "not testable",
                "rule": f"cannot fail: the run's {cap} = {_f(float(params[cap]))} does not exceed the "
                        f"threshold {_f(float(c.compare['threshold']))}, so neither can the measured value"}
    if c.control is not None and v != "not reproduced":
        cv, ctext = control_verdict or ("not yet run", "")
        if cv != "reproduced":
            return {**s, "verdict": "not testable",
                    "rule": f"negative claim without a working positive control: `{c.control}` is {cv}"
                            + (f" ({ctext})" if ctext else "") + f"; ours: {rule}"}
        rule += f"; positive control `{c.control}` reproduced"
    if c.role == "consistency_check":
        v = {"reproduced": "consistent", "not reproduced": "not consistent"}.get(v, "inconclusive")
    elif c.role == "paper_inconsistent" and v == "not reproduced":
        v, rule = "paper inconsistent", f"{rule}; the paper's own numbers: {c.computation.strip()}"
    return {**s, "verdict": v, "rule": rule}


def verdict(claim: Claim, values: Iterable[Any], **kwargs: Any) -> str:
    """The verdict for measured per-seed ``values`` (for ``paired``: the per-seed differences;
    for ``trend``: rows over ``compare.conditions``); see :func:`judge`."""
    return judge(claim, {"values": list(values)}, **kwargs)["verdict"]


# ---------------------------------------------------------------- recording
@dataclass
class Ledger:
    """Measured values of one notebook run, written to ``<results>/claims/<notebook>.json``.

    Args:
        notebook: the notebook's stem, e.g. ``"04_passive_compliance"``.
        results_dir: the run's results folder (``results/`` or ``build/quick/results``).
        params: the run's parameters, stored beside the values.
    """

    notebook: str
    results_dir: Path
    params: dict[str, Any] = field(default_factory=dict)
    claims_path: Path = paths.CLAIMS_YAML
    entries: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def number(self) -> str:
        return self.notebook[:2]

    @property
    def path(self) -> Path:
        return Path(self.results_dir) / "claims" / f"{self.notebook}.json"

    def _claim(self, claim_id: str) -> Claim:
        claims = load_claims(self.claims_path)
        if claim_id not in claims:
            raise LedgerError(f"unknown claim id {claim_id!r}: add it to data/paper_claims.yaml first")
        claim = claims[claim_id]
        if claim.notebook != self.number:
            raise LedgerError(
                f"claim {claim_id!r} belongs to notebook {claim.notebook}, not {self.number}")
        return claim

    def record(self, claim_id: str, values: Any, *, figure: str | None = None, note: str = "",
               conditions: Sequence[float] | None = None, groups: Sequence[int] | None = None
               ) -> dict[str, Any]:
        """Record measured values for ``claim_id`` and save at once.

        One value per seed (booleans are stored as 1.0 / 0.0); for a ``trend`` claim a matrix,
        one row per seed (or per seed and setting of another factor, with ``groups`` naming each
        row's seed) and one column per condition (``conditions``, default the claim's).
        ``paired`` claims use :meth:`record_paired`. ``figure`` is a file name under this
        notebook's figure folder. Returns the stored entry with mean, ci95, n, verdict, rule.
        """
        claim = self._claim(claim_id)
        if claim.kind == "paired":
            raise LedgerError(f"claim {claim_id!r} is paired: use record_paired(claim_id, a, b)")
        if claim.kind == "trend":
            m = np.asarray(values, dtype=float)
            if conditions is None and "conditions" not in claim.compare:
                raise LedgerError(f"claim {claim_id!r} (trend) lists no conditions: pass conditions=")
            conds = list(claim.compare["conditions"] if conditions is None else conditions)
            if m.ndim != 2 or m.shape[1] != len(conds):
                raise LedgerError(f"claim {claim_id!r} (trend): values must be rows of {len(conds)} "
                                  f"values, one per condition, got shape {m.shape}")
            entry: dict[str, Any] = {"values": m.tolist(), "conditions": [float(x) for x in conds]}
            if groups is not None:
                entry["groups"] = [int(g) for g in groups]
        else:
            if conditions is not None or groups is not None:
                raise LedgerError(f"claim {claim_id!r} ({claim.kind}): conditions/groups are for trend claims")
            if isinstance(values, (int, float, np.number, bool, np.bool_)):
                values = [values]
            entry = {"values": [float(v) for v in np.asarray(values, dtype=float).ravel()]}
        return self._store(claim, entry, figure, note)

    def record_paired(self, claim_id: str, a: Sequence[float], b: Sequence[float], *,
                      figure: str | None = None, note: str = "") -> dict[str, Any]:
        """Record a paired claim: arm A's and arm B's value in each seed (same seed order).

        The stored values are the per-seed differences (or reductions, see the claim's
        ``compare.measure``); both arms are kept beside them.
        """
        claim = self._claim(claim_id)
        if claim.kind != "paired":
            raise LedgerError(f"claim {claim_id!r} is {claim.kind}, not paired: use record()")
        a_ = [float(x) for x in np.asarray(a, dtype=float).ravel()]
        b_ = [float(x) for x in np.asarray(b, dtype=float).ravel()]
        d = paired_differences(a_, b_, claim.compare.get("measure", "difference"))
        arms = claim.compare["arms"]
        return self._store(claim, {"values": d, "arms": {arms[0]: a_, arms[1]: b_}}, figure, note)

    def _store(self, claim: Claim, entry: dict[str, Any], figure: str | None, note: str) -> dict[str, Any]:
        ctl = None
        if claim.control is not None:
            claims = load_claims(self.claims_path)
            ce = self.entries.get(claim.control)
            cj = judge(claims[claim.control], ce, params=self.params)
            ctl = (cj["verdict"], cj["rule"])
        j = judge(claim, entry, params=self.params, control_verdict=ctl)
        entry = {**entry, "mean": j["mean"], "ci95": j["ci95"], "n": j["n"],
                 "verdict": j["verdict"], "rule": j["rule"]}
        if figure:
            entry["figure"] = f"figures/{self.notebook}/{figure}"
        if note:
            entry["note"] = note
        self.entries[claim.id] = entry
        self.save()
        return entry

    def save(self) -> Path:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        doc = {"notebook": self.notebook, "params": self.params, "claims": self.entries}
        self.path.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        return self.path

    def rows(self) -> list[dict[str, str]]:
        """This notebook's ledger rows (measured or not), paper beside ours."""
        claims = load_claims(self.claims_path)
        judged = _judge_all(claims, self.entries, {self.notebook[:2]: self.params})
        return [_row(c, self.entries.get(c.id), judged[c.id]) for c in claims.values()
                if c.notebook == self.number]

    def table(self) -> str:
        """Markdown table of this notebook's rows (the notebook's closing cell shows it)."""
        return _markdown_table(self.rows(), with_figure=False)


def _judge_all(claims: dict[str, Claim], entries: dict[str, dict[str, Any]],
               params_by_nb: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Judge every claim; controls first, so negative claims can consult them."""
    out: dict[str, dict[str, Any]] = {}
    order = sorted(claims.values(), key=lambda c: c.control is not None)
    for c in order:
        ctl = None
        if c.control is not None:
            cj = out[c.control]
            ctl = (cj["verdict"], cj["rule"])
        e = entries.get(c.id)
        if e is not None and not _fits(c, e):
            out[c.id] = {**judge(c, None), "rule": f"stored values are not in the {c.kind} form: rerun "
                         f"notebook {c.notebook} (or tools/rederive_claims.py on its saved data)"}
            continue
        out[c.id] = judge(c, e, params=params_by_nb.get(c.notebook), control_verdict=ctl)
    return out


def _fits(c: Claim, e: dict[str, Any]) -> bool:
    """Whether a stored entry has the form its claim's kind needs (both arms of a paired
    claim; rows over conditions for a trend; one number per seed otherwise)."""
    v = e.get("values", [])
    rows = bool(v) and all(isinstance(x, list) for x in v)
    if c.kind == "paired":
        return "arms" in e and not rows
    if c.kind == "trend":
        return rows and "conditions" in e
    return not rows


# ---------------------------------------------------------------- formatting
def _fmt(x: float) -> str:
    if x == 0:
        return "0"
    ax = abs(x)
    if ax >= 100:
        return f"{x:.0f}"
    if ax < 0.01:
        return f"{x:.2g}"
    return f"{x:.{1 if ax >= 10 else 3}f}".rstrip("0").rstrip(".")


def _value_text(x: float, unit: str) -> str:
    """A value with its unit; fractions (success rates, reductions) shown as percent."""
    if unit == "fraction":
        return f"{100.0 * x:.1f}".rstrip("0").rstrip(".") + "%"
    return f"{_fmt(x)}{f' {unit}' if unit else ''}"


def _paper_text(c: Claim) -> str:
    kind = c.kind
    if kind == "paired":
        a, b = c.compare["arms"]
        if c.compare.get("measure") == "reduction":
            size = _value_text(float(c.paper_value), c.unit) + " " if _is_number(c.paper_value) else ""
            return f"{a}: {size}less than {b}"
        return f"{a} {'>' if c.compare['direction'] == 'greater' else '<'} {b}"
    if kind == "trend":
        return f"{c.compare['direction']} with {c.compare['over']}"
    if c.paper_value is None and kind in ("at_least", "at_most"):
        return f"{'≥' if kind == 'at_least' else '≤'} {_value_text(float(c.compare['threshold']), c.unit)} (our reading)"
    if c.paper_value is None:
        return "holds" if kind == "holds" else "—"
    if isinstance(c.paper_value, (int, float)):
        return _value_text(float(c.paper_value), c.unit)
    return f"{c.paper_value} {c.unit}".strip()


def _ours_text(c: Claim, e: dict[str, Any] | None, j: dict[str, Any]) -> str:
    if e is None or j["n"] == 0:
        return "—"
    kind = c.kind
    if kind == "holds":
        return f"{sum(1 for v in e['values'] if v)}/{j['n']} seeds"
    if kind == "trend":
        rows = len(e["values"])
        cells = f"{rows}×{len(e['values'][0])} cells, {j['n']} seeds"
        if j["ci95"] is None:
            return f"τ = {_fmt(j['mean'])} ({cells})"
        return f"τ = {_fmt(j['mean'])} [{_fmt(j['ci95'][0])}, {_fmt(j['ci95'][1])}] ({cells})"
    unit = c.unit
    prefix = "Δ " if kind == "paired" and c.compare.get("measure") != "reduction" else ""
    if j["ci95"] is None:
        return f"{prefix}{_value_text(j['mean'], unit)} (n=1)"
    half = (j["ci95"][1] - j["ci95"][0]) / 2
    return f"{prefix}{_value_text(j['mean'], unit)} ± {_value_text(half, unit)} (n={j['n']})"


def _row(c: Claim, e: dict[str, Any] | None, j: dict[str, Any]) -> dict[str, str]:
    return {"id": c.id, "claim": c.claim, "source": c.source, "paper": _paper_text(c),
            "ours": _ours_text(c, e, j), "verdict": j["verdict"], "rule": j["rule"],
            "figure": (e or {}).get("figure", "")}


def _markdown_table(rows: list[dict[str, str]], with_figure: bool = True) -> str:
    head = "| claim | source | paper | ours (mean ± 95% CI) | verdict | decided by |"
    sep = "|---|---|---|---|---|---|"
    if with_figure:
        head, sep = head + " figure |", sep + "---|"
    lines = [head, sep]
    for r in rows:
        text = f"`{r['id']}` {r['claim']}".replace("|", "\\|")
        rule = r["rule"].replace("|", "\\|")
        line = f"| {text} | {r['source']} | {r['paper']} | {r['ours']} | {r['verdict']} | {rule} |"
        if with_figure:
            line += f" [png]({r['figure']}) |" if r["figure"] else " |"
        lines.append(line)
    return "\n".join(lines)


def verdict_counts(merged: dict[str, Any], paper: str | None = None) -> dict[str, dict[str, int]]:
    """Counts per verdict of the reproductions and, apart, of the consistency checks."""
    rep = {v: 0 for v in REPRODUCTION_VERDICTS}
    chk = {v: 0 for v in CHECK_VERDICTS}
    for e in merged["claims"].values():
        if paper is not None and e["paper"] != paper:
            continue
        (chk if e.get("role") == "consistency_check" else rep)[e["verdict"]] += 1
    return {"reproductions": rep, "consistency_checks": chk}


def _counts_text(counts: dict[str, dict[str, int]]) -> str:
    rep = ", ".join(f"{v} {n}" for v, n in counts["reproductions"].items() if n)
    chk = ", ".join(f"{v} {n}" for v, n in counts["consistency_checks"].items() if n)
    n_rep = sum(counts["reproductions"].values())
    text = f"{n_rep} claims: {rep or 'none'}"
    n_chk = sum(counts["consistency_checks"].values())
    if n_chk:
        text += f"; {n_chk} consistency checks (not counted): {chk}"
    return text + "."


def _counts_table(merged: dict[str, Any]) -> str:
    """Verdict counts per paper: the reproductions, then the consistency checks apart."""
    cols = [v for v in REPRODUCTION_VERDICTS]
    head = "| paper | " + " | ".join(cols) + " | consistency checks |"
    lines = [head, "|---|" + "---|" * (len(cols) + 1)]
    for paper in PAPER_NAMES:
        c = verdict_counts(merged, paper)
        chk = ", ".join(f"{v} {n}" for v, n in c["consistency_checks"].items() if n) or "—"
        lines.append(f"| {paper} | " + " | ".join(str(c["reproductions"][v]) for v in cols)
                     + f" | {chk} |")
    return "\n".join(lines)


# ---------------------------------------------------------------- merged report
def collect(results_dir: Path | str, claims_path: Path = paths.CLAIMS_YAML) -> dict[str, Any]:
    """Merge every ``claims/<notebook>.json`` under ``results_dir`` with the YAML claims and
    judge every claim afresh from its stored values (no stored verdict is trusted)."""
    results_dir = Path(results_dir)
    claims = load_claims(claims_path)
    measured: dict[str, dict[str, Any]] = {}
    runs: dict[str, Any] = {}
    params_by_nb: dict[str, dict[str, Any]] = {}
    for f in sorted((results_dir / "claims").glob("*.json")):
        doc = json.loads(f.read_text(encoding="utf-8"))
        runs[doc["notebook"]] = doc.get("params", {})
        params_by_nb[doc["notebook"][:2]] = doc.get("params", {})
        for cid, entry in doc["claims"].items():
            if cid in claims:  # a claim removed from the YAML drops out of the report
                measured[cid] = entry
    judged = _judge_all(claims, measured, params_by_nb)
    out = {}
    for cid, c in claims.items():
        e = measured.get(cid)
        j = judged[cid]
        extra = {k: e[k] for k in ("figure", "arms", "conditions", "groups", "note") if e and k in e}
        out[cid] = {"paper": c.paper, "notebook": c.notebook, "source": c.source,
                    "claim": c.claim, "paper_value": c.paper_value, "unit": c.unit,
                    "compare": c.compare, "role": c.role,
                    "values": e["values"] if e and j["n"] else [],
                    "mean": j["mean"], "ci95": j["ci95"], "n": j["n"],
                    "verdict": j["verdict"], "rule": j["rule"], **extra}
    return {"runs": runs, "claims": out}


def write_report(results_dir: Path | str, claims_path: Path = paths.CLAIMS_YAML,
                 title: str = "Replication report") -> tuple[Path, Path]:
    """Write ``claims.json`` and ``REPORT.md`` into ``results_dir``; returns both paths."""
    results_dir = Path(results_dir)
    results_dir.mkdir(parents=True, exist_ok=True)
    merged = collect(results_dir, claims_path)
    claims_json = results_dir / "claims.json"
    claims_json.write_text(json.dumps(merged, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    report = results_dir / "REPORT.md"
    report.write_text(render_report(merged, title, claims_path), encoding="utf-8")
    return claims_json, report


def render_report(merged: dict[str, Any], title: str = "Replication report",
                  claims_path: Path = paths.CLAIMS_YAML) -> str:
    """REPORT.md text: per paper a summary line, then claim | source | paper | ours | verdict |
    decided by | figure, with the consistency checks in a table of their own."""
    claims = load_claims(claims_path)
    lines = [f"# {title}", "",
             "Generated by `python -m peginhole reproduce` (or `report`) from the notebooks' recorded "
             "per-seed values; nothing here is typed by hand. Paper values come from "
             "`data/paper_claims.yaml`; the verdict rules are in the README's claim-ledger section.",
             "Ours: mean ± 95% Student-t CI over n independent seeds (trends: Kendall's τ with a "
             "seed-bootstrap 95% CI). Verdict counts (consistency checks apart, not counted as "
             "reproductions):", "",
             _counts_table(merged), "",
             "All papers: " + _counts_text(verdict_counts(merged)), ""]
    for paper, name in PAPER_NAMES.items():
        ids = [cid for cid, e in merged["claims"].items() if e["paper"] == paper and cid in claims]
        rows = {"main": [], "check": []}
        for cid in ids:
            e = merged["claims"][cid]
            j = {k: e[k] for k in ("verdict", "rule", "mean", "ci95", "n")}
            rows["check" if e.get("role") == "consistency_check" else "main"].append(
                _row(claims[cid], e if e["n"] else None, j))
        lines += [f"## {paper}: {name}", "",
                  "Summary: " + _counts_text(verdict_counts(merged, paper)), "",
                  _markdown_table(rows["main"]), ""]
        if rows["check"]:
            lines += [f"Consistency checks of {paper} (our model against its own definitions; not "
                      "counted as reproductions):", "", _markdown_table(rows["check"]), ""]
    if merged["runs"]:
        lines += ["## Runs", ""]
        for nb, params in sorted(merged["runs"].items()):
            lines.append(f"- `{nb}`: " + ", ".join(f"{k}={v}" for k, v in params.items()))
        lines.append("")
    return "\n".join(lines)
