"""Recording: a notebook run's measured values, one file per notebook,
``<results>/claims/<notebook>.json``, each entry judged as it is stored."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from peginhole import paths, stats
from peginhole.ledger.report import claims_table, row, write_atomic
from peginhole.ledger.rules import judge, judge_all, paired_differences
from peginhole.ledger.schema import Claim, LedgerError, load_claims


def _capped_arm(claim: Claim, cap: float, arm: str, times: Any, success: Any) -> tuple[list[float], list[float], list]:
    """Per seed: restricted mean time, success rate and mean time over successes of one arm's runs
    (``times`` and ``success`` one sequence of runs per seed)."""
    if len(times) != len(success) or len(times) == 0:
        raise LedgerError(f"claim {claim.id!r}: arm {arm!r} needs the runs of every seed, times and success "
                          f"flags alike (got {len(times)} and {len(success)} seeds)")
    rm, rate, mean_s = [], [], []
    for t, s in zip(times, success):
        try:
            r = stats.restricted_mean(np.atleast_1d(t), np.atleast_1d(s), cap)
        except stats.StatsError as exc:
            raise LedgerError(f"claim {claim.id!r}, arm {arm!r}: {exc}") from None
        rm.append(r.restricted_mean)
        rate.append(r.success_rate)
        mean_s.append(r.success_mean)
    return rm, rate, mean_s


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
               conditions: Sequence[float] | None = None, groups: Sequence[int] | None = None,
               runs: dict[str, tuple[Any, Any]] | None = None) -> dict[str, Any]:
        """Record measured values for ``claim_id`` and save at once.

        One value per seed (booleans are stored as 1.0 / 0.0); for a ``trend`` claim a matrix,
        one row per seed (or per seed and setting of another factor, with ``groups`` naming each
        row's seed) and one column per condition (``conditions``, default the claim's).
        ``paired`` claims use :meth:`record_paired`. A claim over a capped quantity
        (``compare.cap``) also needs ``runs``: for each arm the value is computed from,
        ``(times, success)``, one sequence of runs per seed, so the ledger can tell whether the
        times are censored. ``figure`` is a file name under this notebook's figure folder.
        Returns the stored entry with mean, ci95, n, verdict, rule.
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
        if claim.cap is None and runs is not None:
            raise LedgerError(f"claim {claim_id!r} compares no capped quantity: runs= is for claims with compare.cap")
        if claim.cap is not None:
            cap = self._cap(claim)
            if not runs:
                raise LedgerError(f"claim {claim_id!r} is over a quantity capped at {cap:g} steps: pass "
                                  "runs={arm: (times, success)}, one sequence of runs per seed")
            entry.update(self._success(cap, {arm: _capped_arm(claim, cap, arm, *ts) for arm, ts in runs.items()}))
        return self._store(claim, entry, figure, note)

    def record_paired(self, claim_id: str, a: Sequence[Any], b: Sequence[Any], *,
                      figure: str | None = None, note: str = "",
                      success: tuple[Sequence[Any], Sequence[Any]] | None = None) -> dict[str, Any]:
        """Record a paired claim: arm A's and arm B's value in each seed (same seed order).

        The stored values are the per-seed differences (or reductions, see the claim's
        ``compare.measure``); both arms are kept beside them. For a claim over a capped time
        (``compare.cap``), ``a`` and ``b`` are the runs' times per seed (one sequence per seed)
        and ``success`` their success flags in the same shape: each arm's value per seed is then
        the restricted mean time to the cap (:func:`peginhole.stats.restricted_mean`), and its
        success rate and mean time over successes are stored beside it.
        """
        claim = self._claim(claim_id)
        if claim.kind != "paired":
            raise LedgerError(f"claim {claim_id!r} is {claim.kind}, not paired: use record()")
        arms = claim.compare["arms"]
        extra: dict[str, Any] = {}
        if claim.cap is not None:
            cap = self._cap(claim)
            if success is None:
                raise LedgerError(f"claim {claim_id!r} compares times capped at {cap:g} steps: pass "
                                  "success=(a_flags, b_flags), one flag per run, with a and b the runs' times per seed")
            ca = _capped_arm(claim, cap, arms[0], a, success[0])
            cb = _capped_arm(claim, cap, arms[1], b, success[1])
            a_, b_ = ca[0], cb[0]
            extra = self._success(cap, {arms[0]: ca, arms[1]: cb})
        else:
            if success is not None:
                raise LedgerError(f"claim {claim_id!r} compares no capped time: success= is for claims with compare.cap")
            a_ = [float(x) for x in np.asarray(a, dtype=float).ravel()]
            b_ = [float(x) for x in np.asarray(b, dtype=float).ravel()]
        d = paired_differences(a_, b_, claim.compare.get("measure", "difference"))
        return self._store(claim, {"values": d, "arms": {arms[0]: a_, arms[1]: b_}, **extra}, figure, note)

    def _cap(self, claim: Claim) -> float:
        """[steps] the run's value of the parameter a capped claim names (``compare.cap``)."""
        v = self.params.get(claim.cap)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise LedgerError(f"claim {claim.id!r} is capped by the run parameter {claim.cap!r}, which this "
                              f"run does not have as a positive number (got {v!r})")
        return float(v)

    @staticmethod
    def _success(cap: float, per_arm: dict[str, tuple[list, list, list]]) -> dict[str, Any]:
        return {"cap": cap, "success": {arm: v[1] for arm, v in per_arm.items()},
                "success_time": {arm: v[2] for arm, v in per_arm.items()}}

    def _store(self, claim: Claim, entry: dict[str, Any], figure: str | None, note: str) -> dict[str, Any]:
        claims = load_claims(self.claims_path)
        entry = self._judged(claim, entry, claims)
        if figure:
            entry["figure"] = f"figures/{self.notebook}/{figure}"
        if note:
            entry["note"] = note
        self.entries[claim.id] = entry
        self._rejudge_dependents(claim.id, claims)
        self.save()
        return entry

    def _judged(self, claim: Claim, entry: dict[str, Any], claims: dict[str, Claim]) -> dict[str, Any]:
        """``entry`` with its statistic, verdict and rule, read against its control's stored entry
        (not yet recorded: "not yet run")."""
        ctl = None
        if claim.control is not None:
            ce = self.entries.get(claim.control) or judge(claims[claim.control], None, params=self.params)
            ctl = (ce["verdict"], ce["rule"])
        j = judge(claim, entry, params=self.params, control_verdict=ctl)
        return {**entry, **{k: j[k] for k in ("mean", "ci95", "n", "verdict", "rule")}}

    def _rejudge_dependents(self, control_id: str, claims: dict[str, Claim]) -> None:
        """Entries recorded before their control ``control_id``: judged again against it now (and so
        on down the chain), so that none keeps "not yet run" as its control's state."""
        for cid, e in list(self.entries.items()):
            c = claims.get(cid)
            if c is not None and c.control == control_id and cid != control_id:
                self.entries[cid] = self._judged(c, e, claims)
                self._rejudge_dependents(cid, claims)

    def save(self) -> Path:
        """Write this run's entries (atomically: the file is the old one or the whole new one)."""
        doc = {"notebook": self.notebook, "params": self.params, "claims": self.entries}
        return write_atomic(self.path, json.dumps(doc, indent=1, sort_keys=True) + "\n")

    def rows(self) -> list[dict[str, str]]:
        """This notebook's ledger rows (measured or not), paper beside ours."""
        claims = load_claims(self.claims_path)
        judged = judge_all(claims, self.entries, {self.number: self.params})
        return [row(c, self.entries.get(c.id), judged[c.id]) for c in claims.values()
                if c.notebook == self.number]

    def table(self) -> str:
        """Markdown table of this notebook's rows (the notebook's closing cell shows it)."""
        return claims_table(self.rows(), with_figure=False)
