"""The claims file ``data/paper_claims.yaml``: what a claim is, and the checks every claim passes
when the file is loaded (a malformed claim is a one-line :class:`LedgerError` naming it)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml

from peginhole import paths

VERDICTS = ("reproduced", "partly", "inconclusive", "not reproduced", "not testable",
            "paper inconsistent", "consistent", "not consistent", "not yet run")
REPRODUCTION_VERDICTS = ("reproduced", "partly", "inconclusive", "not reproduced", "not testable",
                         "paper inconsistent", "not yet run")
CHECK_VERDICTS = ("consistent", "inconclusive", "not consistent", "not yet run")
KINDS = ("close", "at_least", "at_most", "holds", "paired", "trend")
ROLES = ("reproduction", "consistency_check", "paper_inconsistent")
PAPER_NAMES = {"p1": "Zou et al. (paper 000)", "p2": "Hou et al., FLDVTSP-RL (paper 001)",
               "p3": "Passive compliance (paper 002)",
               "w": "Whitney's quasi-static theory (validation of the 3D simulator)"}
"""Sections of the ledger by id prefix: the three papers, and the classical theory the 3D
simulator is validated against (notebook 00), judged by the same rules"""

_COMPARE_FIELDS = {
    "close": ({"kind"}, {"tol", "rel_tol", "cap"}),
    "at_least": ({"kind", "threshold"}, {"cap"}),
    "at_most": ({"kind", "threshold"}, {"cap_param", "cap"}),
    "holds": ({"kind"}, {"cap"}),
    "paired": ({"kind", "arms", "direction"}, {"measure", "threshold", "cap"}),
    "trend": ({"kind", "over", "direction"}, {"conditions"}),
}
_CLAIM_FIELDS = {"id", "notebook", "source", "claim", "paper_value", "unit", "compare", "note",
                 "role", "testable", "reason", "control", "computation", "simulator"}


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
    """reproduction, consistency_check or paper_inconsistent (:mod:`peginhole.ledger`)"""
    testable: bool = True
    """false: the claim cannot fail under the run's protocol (``reason`` says why)"""
    reason: str = ""
    control: str | None = None
    """id of the claim whose success this claim is read against (its positive control)"""
    computation: str = ""
    """for paper_inconsistent: the computation from the paper's own numbers"""
    simulator: str = ""
    """non-empty: the verdict speaks about our simulator more than about the paper's method, and
    this says why (shown beside the rule in the report)"""

    @property
    def paper(self) -> str:
        return self.id.split(".", 1)[0]

    @property
    def kind(self) -> str:
        return self.compare["kind"]

    @property
    def cap(self) -> str | None:
        """The run parameter that holds the step budget a capped quantity (steps to success,
        assembly time) is cut at, e.g. ``max_steps``; None when the claim's quantity is not capped"""
        return self.compare.get("cap")


def load_claims(path: Path | str = paths.CLAIMS_YAML) -> dict[str, Claim]:
    """Parse and check the claims file; returns claims by id, in file order."""
    return dict(_load_claims_cached(str(Path(path).resolve())))


def paper_value(claim_id: str, path: Path | str = paths.CLAIMS_YAML) -> float:
    """The paper's number for ``claim_id`` (the one source for plots and printed comparisons)."""
    claims = load_claims(path)
    if claim_id not in claims:
        raise LedgerError(f"unknown claim id {claim_id!r} in {Path(path).name}")
    value = claims[claim_id].paper_value
    if not is_number(value):
        raise LedgerError(f"claim {claim_id!r} has no numeric paper_value")
    return float(value)


def is_number(x: Any) -> bool:
    """A finite int or float that is not a bool."""
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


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
                control=raw.get("control"), computation=str(raw.get("computation", "")),
                simulator=str(raw.get("simulator", "")))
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


def _check_claim(c: Claim, path: str) -> None:
    where = f"{path}: claim {c.id!r}"
    if c.paper not in PAPER_NAMES:
        raise LedgerError(f"{where} must start with {', '.join(list(PAPER_NAMES)[:-1])} or {list(PAPER_NAMES)[-1]}")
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
        if not is_number(c.paper_value):
            raise LedgerError(f"{where} (close) needs a numeric paper_value")
        for k in ("tol", "rel_tol"):
            if k in cmp and not (is_number(cmp[k]) and cmp[k] > 0):
                raise LedgerError(f"{where}: compare.{k} must be a positive number, got {cmp[k]!r}")
    if "threshold" in cmp and not is_number(cmp["threshold"]):
        raise LedgerError(f"{where}: compare.threshold must be a number, got {cmp['threshold']!r}")
    if "cap" in cmp and not (isinstance(cmp["cap"], str) and cmp["cap"].isidentifier()):
        raise LedgerError(f"{where}: compare.cap must name the run parameter that holds the step cap, "
                          f"got {cmp['cap']!r}")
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
        if not (isinstance(conds, list) and len(conds) >= 2 and all(is_number(x) for x in conds)
                and len(set(conds)) >= 2):
            raise LedgerError(f"{where}: compare.conditions must list at least two distinct numbers")
        if cmp["direction"] not in ("increasing", "decreasing"):
            raise LedgerError(f"{where}: compare.direction must be increasing or decreasing, "
                              f"got {cmp['direction']!r}")
    if "cap_param" in cmp and not isinstance(cmp["cap_param"], str):
        raise LedgerError(f"{where}: compare.cap_param must name a run parameter")
    if kind in ("holds", "paired", "trend") and c.paper_value is not None and not is_number(c.paper_value):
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
