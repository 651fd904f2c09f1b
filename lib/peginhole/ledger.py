"""The claim ledger: every quantitative or qualitative claim of the three papers, the
values we measure for it (one per seed), and a verdict computed from them.

Flow: ``data/paper_claims.yaml`` (the papers' claims, written by hand from the paper texts)
-> each notebook records measured values with :meth:`Ledger.record` into
``<results>/claims/<notebook>.json`` -> :func:`write_report` merges them into
``<results>/claims.json`` and renders ``<results>/REPORT.md``.

Comparison kinds (``compare.kind`` in the YAML):

- ``close``: ours should equal the paper's value within ``tol`` (absolute) or ``rel_tol``
  (relative to the paper's value). Reproduced if the mean lies in the band; partly if the
  95% CI overlaps the band or the mean lies within twice the tolerance; else not reproduced.
- ``at_least`` / ``at_most``: ours should be >= / <= ``threshold``. Reproduced if the
  whole 95% CI is on the right side; partly if only the mean is; else not reproduced.
- ``holds``: a qualitative claim, one boolean (1/0) per seed. Reproduced if it holds in
  every seed, partly if in some, not reproduced if in none.

A claim nobody measured yet has the verdict ``not yet run``; no verdict without values.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable

import numpy as np
import yaml
from scipy import stats

from peginhole import paths

VERDICTS = ("reproduced", "partly", "not reproduced", "not yet run")
KINDS = ("close", "at_least", "at_most", "holds")
PAPER_NAMES = {"p1": "Zou et al. (paper 000)", "p2": "Hou et al., FLDVTSP-RL (paper 001)",
               "p3": "Passive compliance (paper 002)"}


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

    @property
    def paper(self) -> str:
        return self.id.split(".", 1)[0]


def load_claims(path: Path | str = paths.CLAIMS_YAML) -> dict[str, Claim]:
    """Parse and check the claims file; returns claims by id, in file order."""
    return dict(_load_claims_cached(str(Path(path).resolve())))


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
        try:
            claim = Claim(
                id=str(raw["id"]), notebook=str(raw["notebook"]), source=str(raw["source"]),
                claim=str(raw["claim"]), paper_value=raw.get("paper_value"),
                unit=str(raw.get("unit", "")), compare=dict(raw["compare"]),
                note=str(raw.get("note", "")))
        except (KeyError, TypeError) as exc:
            raise LedgerError(f"{path}: claim #{i} lacks field {exc}") from None
        _check_claim(claim, path)
        if claim.id in out:
            raise LedgerError(f"{path}: duplicate claim id {claim.id!r}")
        out[claim.id] = claim
    return tuple(out.items())


def _check_claim(c: Claim, path: str) -> None:
    if c.paper not in PAPER_NAMES:
        raise LedgerError(f"{path}: claim {c.id!r} must start with p1, p2 or p3")
    kind = c.compare.get("kind")
    if kind not in KINDS:
        raise LedgerError(f"{path}: claim {c.id!r} has compare.kind {kind!r}; use one of {KINDS}")
    if kind == "close" and not ({"tol", "rel_tol"} & set(c.compare)):
        raise LedgerError(f"{path}: claim {c.id!r} (close) needs tol or rel_tol")
    if kind == "close" and c.paper_value is None:
        raise LedgerError(f"{path}: claim {c.id!r} (close) needs a paper_value")
    if kind in ("at_least", "at_most") and "threshold" not in c.compare:
        raise LedgerError(f"{path}: claim {c.id!r} ({kind}) needs a threshold")


# ---------------------------------------------------------------- statistics and verdicts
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


def verdict(claim: Claim, values: Iterable[float]) -> str:
    """The verdict for measured per-seed ``values`` (see the module docstring)."""
    values = list(values)
    if not values:
        return "not yet run"
    s = summarize(values)
    mean = s["mean"]
    lo, hi = s["ci95"] if s["ci95"] is not None else (mean, mean)
    kind = claim.compare["kind"]
    if kind == "close":
        pv = float(claim.paper_value)
        tol = float(claim.compare.get("tol", 0.0))
        tol = max(tol, abs(pv) * float(claim.compare.get("rel_tol", 0.0)))
        if abs(mean - pv) <= tol:
            return "reproduced"
        if (lo <= pv + tol and hi >= pv - tol) or abs(mean - pv) <= 2 * tol:
            return "partly"
        return "not reproduced"
    if kind == "at_least":
        t = float(claim.compare["threshold"])
        return "reproduced" if lo >= t else ("partly" if mean >= t else "not reproduced")
    if kind == "at_most":
        t = float(claim.compare["threshold"])
        return "reproduced" if hi <= t else ("partly" if mean <= t else "not reproduced")
    # holds: one boolean per seed
    held = [bool(x) for x in values]
    return "reproduced" if all(held) else ("partly" if any(held) else "not reproduced")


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

    def record(self, claim_id: str, values: float | Iterable[float], *, figure: str | None = None,
               note: str = "") -> dict[str, Any]:
        """Record measured values (one per seed) for ``claim_id`` and save at once.

        ``figure`` is a file name under this notebook's figure folder. Booleans are stored
        as 1.0 / 0.0. Returns the stored entry with mean, ci95, n and verdict.
        """
        claims = load_claims(self.claims_path)
        if claim_id not in claims:
            raise LedgerError(f"unknown claim id {claim_id!r}: add it to data/paper_claims.yaml first")
        claim = claims[claim_id]
        if claim.notebook != self.number:
            raise LedgerError(
                f"claim {claim_id!r} belongs to notebook {claim.notebook}, not {self.number}")
        if isinstance(values, (int, float, np.number, bool, np.bool_)):
            values = [values]
        vals = [float(v) for v in values]
        entry = {**summarize(vals), "values": vals, "verdict": verdict(claim, vals)}
        if figure:
            entry["figure"] = f"figures/{self.notebook}/{figure}"
        if note:
            entry["note"] = note
        self.entries[claim_id] = entry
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
        return [_row(c, self.entries.get(c.id)) for c in claims.values() if c.notebook == self.number]

    def table(self) -> str:
        """Markdown table of this notebook's rows (the notebook's closing cell shows it)."""
        return _markdown_table(self.rows(), with_figure=False)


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
    if c.paper_value is None:
        return "holds" if c.compare["kind"] == "holds" else "—"
    if isinstance(c.paper_value, (int, float)):
        return _value_text(float(c.paper_value), c.unit)
    return f"{c.paper_value} {c.unit}".strip()


def _ours_text(c: Claim, e: dict[str, Any] | None) -> str:
    if e is None:
        return "—"
    if c.compare["kind"] == "holds":
        return f"{sum(1 for v in e['values'] if v)}/{e['n']} seeds"
    if e["ci95"] is None:
        return f"{_value_text(e['mean'], c.unit)} (n=1)"
    half = (e["ci95"][1] - e["ci95"][0]) / 2
    return f"{_value_text(e['mean'], c.unit)} ± {_value_text(half, c.unit)} (n={e['n']})"


def _row(c: Claim, e: dict[str, Any] | None) -> dict[str, str]:
    return {"id": c.id, "claim": c.claim, "source": c.source, "paper": _paper_text(c),
            "ours": _ours_text(c, e), "verdict": e["verdict"] if e else "not yet run",
            "figure": (e or {}).get("figure", "")}


def _markdown_table(rows: list[dict[str, str]], with_figure: bool = True) -> str:
    head = "| claim | source | paper | ours (mean ± 95% CI) | verdict |"
    sep = "|---|---|---|---|---|"
    if with_figure:
        head, sep = head + " figure |", sep + "---|"
    lines = [head, sep]
    for r in rows:
        text = f"`{r['id']}` {r['claim']}".replace("|", "\\|")
        line = f"| {text} | {r['source']} | {r['paper']} | {r['ours']} | {r['verdict']} |"
        if with_figure:
            line += f" [png]({r['figure']}) |" if r["figure"] else " |"
        lines.append(line)
    return "\n".join(lines)


# ---------------------------------------------------------------- merged report
def collect(results_dir: Path | str, claims_path: Path = paths.CLAIMS_YAML) -> dict[str, Any]:
    """Merge every ``claims/<notebook>.json`` under ``results_dir`` with the YAML claims."""
    results_dir = Path(results_dir)
    claims = load_claims(claims_path)
    measured: dict[str, dict[str, Any]] = {}
    runs: dict[str, Any] = {}
    for f in sorted((results_dir / "claims").glob("*.json")):
        doc = json.loads(f.read_text(encoding="utf-8"))
        runs[doc["notebook"]] = doc.get("params", {})
        for cid, entry in doc["claims"].items():
            if cid in claims:  # a claim removed from the YAML drops out of the report
                measured[cid] = entry
    out = {}
    for cid, c in claims.items():
        e = measured.get(cid)
        out[cid] = {"paper": c.paper, "notebook": c.notebook, "source": c.source,
                    "claim": c.claim, "paper_value": c.paper_value, "unit": c.unit,
                    "compare": c.compare,
                    **({"values": e["values"], "mean": e["mean"], "ci95": e["ci95"],
                        "n": e["n"], "verdict": e["verdict"]} if e else
                       {"values": [], "mean": None, "ci95": None, "n": 0,
                        "verdict": "not yet run"}),
                    **({"figure": e["figure"]} if e and "figure" in e else {})}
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
    """REPORT.md text: per paper, claim | source | paper | ours | verdict | figure."""
    claims = load_claims(claims_path)
    lines = [f"# {title}", "",
             "Generated by `python -m peginhole reproduce` from the notebooks' recorded values; "
             "nothing here is typed by hand. Paper values come from `data/paper_claims.yaml`.",
             "Ours: mean ± 95% Student-t CI over n independent seeds.", ""]
    counts = {v: 0 for v in VERDICTS}
    for e in merged["claims"].values():
        counts[e["verdict"]] += 1
    lines.append("Verdicts: " + ", ".join(f"{v}: {n}" for v, n in counts.items()) + ".")
    lines.append("")
    for paper, name in PAPER_NAMES.items():
        rows = [_row(claims[cid], e if e["n"] else None)
                for cid, e in merged["claims"].items() if e["paper"] == paper and cid in claims]
        lines += [f"## {paper}: {name}", "", _markdown_table(rows), ""]
    if merged["runs"]:
        lines += ["## Runs", ""]
        for nb, params in sorted(merged["runs"].items()):
            lines.append(f"- `{nb}`: " + ", ".join(f"{k}={v}" for k, v in params.items()))
        lines.append("")
    return "\n".join(lines)
