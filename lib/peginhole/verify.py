"""A rerun's claims against the committed ones: what ``python -m peginhole verify`` reports.

A claim of a rerun is

- **identical**: its record (values, mean, CI, verdict, rule) equals the committed one exactly;
- **within tolerance**: the verdict is the same and the mean moved by at most ``tolerance``
  half-widths of the committed 95 % CI (default 1: the rerun's mean lies inside the committed CI);
- **outside tolerance**: the verdict is the same, the mean moved further;
- **verdict differs**, **missing** (committed, not recorded by the rerun) or **new** (recorded by the
  rerun only).

On the machine that made the committed results a rerun is identical claim by claim (the runs own
their generators, :mod:`peginhole.seeding`); on another machine, arithmetic that differs in its last
bits (BLAS kernels chosen per CPU, the physics engines' own floating point) can be amplified by
contact episodes, so the guarantee there is the verdict and the tolerance. A rerun *agrees* when
no claim's verdict differs, none is missing and none is outside the tolerance.

Imports only neutral modules (:mod:`peginhole.tables`), so comparing needs no simulator.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from peginhole.tables import markdown_table

IDENTICAL = "identical"
WITHIN = "within tolerance"
OUTSIDE = "outside tolerance"
VERDICT = "verdict differs"
MISSING = "missing"
NEW = "new"
FAILING = (OUTSIDE, VERDICT, MISSING)
"""the outcomes that make a rerun disagree with the committed results"""


class VerifyError(ValueError):
    """A comparison that cannot be made (a missing or unreadable claims file, a bad tolerance)."""


@dataclass(frozen=True)
class ClaimCheck:
    """One claim of a rerun beside its committed record."""

    claim: str
    """the claim's id in ``data/paper_claims.yaml``"""
    outcome: str
    """one of :data:`IDENTICAL`, :data:`WITHIN`, :data:`OUTSIDE`, :data:`VERDICT`, :data:`MISSING`, :data:`NEW`"""
    committed: str | None
    """the committed verdict (None for a new claim)"""
    rerun: str | None
    """the rerun's verdict (None for a missing claim)"""
    shift: float | None
    """|rerun mean - committed mean| in half-widths of the committed 95 % CI (inf if that CI has no
    width and the means differ; None where a mean is missing)"""


def mean_shift(committed: dict[str, Any], rerun: dict[str, Any]) -> float | None:
    """|Δ mean| over the half-width of ``committed``'s CI (0 for equal means, inf for a zero-width CI)."""
    a, b, ci = committed.get("mean"), rerun.get("mean"), committed.get("ci95")
    if a is None or b is None:
        return None
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return 0.0 if math.isnan(a) and math.isnan(b) else math.inf
    diff = abs(b - a)
    if diff == 0.0:
        return 0.0
    half = abs(float(ci[1]) - float(ci[0])) / 2 if ci else 0.0
    return diff / half if half > 0 and math.isfinite(half) else math.inf


def compare_claims(committed: dict[str, dict[str, Any]], rerun: dict[str, dict[str, Any]], *,
                   tolerance: float = 1.0) -> list[ClaimCheck]:
    """Every claim of either record set, in the committed order (new ones last), checked."""
    if not (isinstance(tolerance, (int, float)) and tolerance >= 0 and math.isfinite(tolerance)):
        raise VerifyError(f"tolerance = {tolerance!r}: must be a finite number >= 0 (CI half-widths)")
    out = []
    for cid, old in committed.items():
        new = rerun.get(cid)
        if new is None:
            out.append(ClaimCheck(cid, MISSING, old.get("verdict"), None, None))
            continue
        shift = mean_shift(old, new)
        if json.dumps(new, sort_keys=True) == json.dumps(old, sort_keys=True):
            outcome = IDENTICAL
        elif new.get("verdict") != old.get("verdict"):
            outcome = VERDICT
        elif shift is not None and shift <= tolerance:
            outcome = WITHIN
        else:
            outcome = OUTSIDE
        out.append(ClaimCheck(cid, outcome, old.get("verdict"), new.get("verdict"), shift))
    out += [ClaimCheck(cid, NEW, None, new.get("verdict"), None) for cid, new in rerun.items() if cid not in committed]
    return out


def read_claims(path: Path) -> dict[str, dict[str, Any]]:
    """The ``claims`` of one notebook's claims file (``results/claims/<stem>.json``)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise VerifyError(f"{path}: no claims file (has the notebook run?)") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise VerifyError(f"{path}: unreadable claims file ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("claims"), dict):
        raise VerifyError(f"{path}: not a claims file (no 'claims' mapping)")
    return data["claims"]


def compare_dirs(committed_dir: Path, rerun_dir: Path, stems: list[str], *,
                 tolerance: float = 1.0) -> dict[str, list[ClaimCheck]]:
    """Per notebook stem, the checks of ``rerun_dir/claims/<stem>.json`` against ``committed_dir``'s."""
    return {stem: compare_claims(read_claims(Path(committed_dir) / "claims" / f"{stem}.json"),
                                 read_claims(Path(rerun_dir) / "claims" / f"{stem}.json"), tolerance=tolerance)
            for stem in stems}


def agrees(checks: dict[str, list[ClaimCheck]]) -> bool:
    """True if no claim's verdict differs, none is missing and none moved beyond the tolerance."""
    return not any(c.outcome in FAILING for cs in checks.values() for c in cs)


def report_lines(checks: dict[str, list[ClaimCheck]], tolerance: float = 1.0) -> list[str]:
    """A table per notebook (claims, how many identical, within, outside, differing), then every claim
    that is not identical, then the conclusion."""
    def count(cs: list[ClaimCheck], outcome: str) -> int:
        return sum(c.outcome == outcome for c in cs)

    def largest(cs: list[ClaimCheck]) -> str:
        shifts = [c.shift for c in cs if c.shift is not None]
        return f"{max(shifts):.3g}" if shifts else "–"

    rows = [{"notebook": f"`{stem}`", "claims": len(cs), IDENTICAL: count(cs, IDENTICAL), WITHIN: count(cs, WITHIN),
             OUTSIDE: count(cs, OUTSIDE), VERDICT: count(cs, VERDICT), f"{MISSING} / {NEW}": f"{count(cs, MISSING)} / {count(cs, NEW)}",
             "largest mean shift [CI half-widths]": largest(cs)} for stem, cs in checks.items()]
    lines = [markdown_table(rows)]
    differing = [{"claim": f"`{c.claim}`", "outcome": c.outcome, "committed": c.committed or "–", "rerun": c.rerun or "–",
                  "mean shift": "–" if c.shift is None else f"{c.shift:.3g}"}
                 for cs in checks.values() for c in cs if c.outcome != IDENTICAL]
    if differing:
        lines += ["", markdown_table(differing)]
    if all(c.outcome == IDENTICAL for cs in checks.values() for c in cs):
        lines += ["", "every claim identical to the committed one"]
    elif agrees(checks):
        lines += ["", f"agrees: every verdict the same, every mean within {tolerance:g} half-widths of the committed CI"]
    else:
        lines += ["", "disagrees: see the claims above"]
    return lines
