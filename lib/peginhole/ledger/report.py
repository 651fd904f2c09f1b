"""The report: every notebook's claims file merged with the claims, judged afresh, and rendered
as ``claims.json`` and ``REPORT.md`` (paper beside ours, the verdict and the rule that decided it)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from peginhole import paths
from peginhole.ledger.rules import fmt_number, judge_all, success_rates
from peginhole.ledger.schema import (CHECK_VERDICTS, PAPER_NAMES, REPRODUCTION_VERDICTS, Claim,
                                     is_number, load_claims)
from peginhole.tables import markdown_table

_ENTRY_EXTRAS = ("figure", "arms", "conditions", "groups", "note", "cap", "success", "success_time")
"""stored fields carried from a notebook's claims file into the merged ``claims.json``"""


def write_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and ``os.replace``,
    so a reader (or an interrupt) sees the old file or the whole new one, never half of it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# ---------------------------------------------------------------- one row
def _value_text(x: float, unit: str) -> str:
    """A value with its unit; fractions (success rates, reductions) shown as percent."""
    if unit == "fraction":
        return f"{100.0 * x:.1f}".rstrip("0").rstrip(".") + "%"
    return f"{fmt_number(x)}{f' {unit}' if unit else ''}"


def _paper_text(c: Claim) -> str:
    kind = c.kind
    if kind == "paired":
        a, b = c.compare["arms"]
        if c.compare.get("measure") == "reduction":
            size = _value_text(float(c.paper_value), c.unit) + " " if is_number(c.paper_value) else ""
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


def _success_text(c: Claim, e: dict[str, Any]) -> str:
    """For a capped claim: each arm's success rate and mean time over its successful runs (arms in
    the claim's order)."""
    rates = success_rates(e)
    if rates is None:
        return ""
    order = [a for a in c.compare.get("arms", []) if a in rates] or list(rates)
    rates = {a: rates[a] for a in order}
    times = []
    for arm in order:
        ok = [x for x in (e.get("success_time") or {}).get(arm, []) if x is not None]
        times.append(f"{arm} {fmt_number(float(np.mean(ok)))}" if ok else f"{arm} —")
    text = "; success " + ", ".join(f"{arm} {_value_text(r, 'fraction')}" for arm, r in rates.items())
    return text + (f"; steps over successful runs {', '.join(times)}" if times else "")


def _ours_text(c: Claim, e: dict[str, Any] | None, j: dict[str, Any]) -> str:
    if e is None or j["n"] == 0:
        return "—"
    kind = c.kind
    if kind == "holds":
        return f"{sum(1 for v in e['values'] if v)}/{j['n']} seeds" + _success_text(c, e)
    if kind == "trend":
        rows = len(e["values"])
        cells = f"{rows}×{len(e['values'][0])} cells, {j['n']} seeds"
        if j["ci95"] is None:
            return f"τ = {fmt_number(j['mean'])} ({cells})"
        return f"τ = {fmt_number(j['mean'])} [{fmt_number(j['ci95'][0])}, {fmt_number(j['ci95'][1])}] ({cells})"
    unit = c.unit
    prefix = "Δ " if kind == "paired" and c.compare.get("measure") != "reduction" else ""
    if j["ci95"] is None:
        return f"{prefix}{_value_text(j['mean'], unit)} (n=1)" + _success_text(c, e)
    half = (j["ci95"][1] - j["ci95"][0]) / 2
    return f"{prefix}{_value_text(j['mean'], unit)} ± {_value_text(half, unit)} (n={j['n']})" + _success_text(c, e)


def row(c: Claim, e: dict[str, Any] | None, j: dict[str, Any]) -> dict[str, str]:
    """One report row: the claim, the paper's value, ours, the verdict and its rule (with the
    claim's ``simulator`` reason, where the simulator decides it)."""
    rule = j["rule"] + (f"; decided by the simulator: {c.simulator}" if c.simulator else "")
    return {"id": c.id, "claim": c.claim, "source": c.source, "paper": _paper_text(c),
            "ours": _ours_text(c, e, j), "verdict": j["verdict"], "rule": rule,
            "figure": (e or {}).get("figure", "")}


def claims_table(rows: list[dict[str, str]], with_figure: bool = True) -> str:
    """Rows (:func:`row`) as the report's Markdown table (:func:`peginhole.tables.markdown_table`)."""
    cells = []
    for r in rows:
        cell = {"claim": f"`{r['id']}` {r['claim']}", "source": r["source"], "paper": r["paper"],
                "ours (mean ± 95% CI)": r["ours"], "verdict": r["verdict"], "decided by": r["rule"]}
        if with_figure:
            cell["figure"] = f"[png]({r['figure']})" if r["figure"] else ""
        cells.append(cell)
    if not cells:
        return "(no rows)"
    return markdown_table(cells)


# ---------------------------------------------------------------- counts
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
    rows = []
    for paper in PAPER_NAMES:
        c = verdict_counts(merged, paper)
        chk = ", ".join(f"{v} {n}" for v, n in c["consistency_checks"].items() if n) or "—"
        rows.append({"paper": paper, **{v: c["reproductions"][v] for v in REPRODUCTION_VERDICTS},
                     "consistency checks": chk})
    return markdown_table(rows)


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
    judged = judge_all(claims, measured, params_by_nb)
    out = {}
    for cid, c in claims.items():
        e = measured.get(cid)
        j = judged[cid]
        extra = {k: e[k] for k in _ENTRY_EXTRAS if e and k in e}
        out[cid] = {"paper": c.paper, "notebook": c.notebook, "source": c.source,
                    "claim": c.claim, "paper_value": c.paper_value, "unit": c.unit,
                    "compare": c.compare, "role": c.role,
                    "values": e["values"] if e and j["n"] else [],
                    "mean": j["mean"], "ci95": j["ci95"], "n": j["n"],
                    "verdict": j["verdict"], "rule": j["rule"], **extra}
    return {"runs": runs, "claims": out}


def write_report(results_dir: Path | str, claims_path: Path = paths.CLAIMS_YAML,
                 title: str = "Replication report") -> tuple[Path, Path]:
    """Write ``claims.json`` and ``REPORT.md`` into ``results_dir`` (each atomically); returns both paths."""
    results_dir = Path(results_dir)
    merged = collect(results_dir, claims_path)
    claims_json = write_atomic(results_dir / "claims.json", json.dumps(merged, indent=1, sort_keys=True) + "\n")
    report = write_atomic(results_dir / "REPORT.md", render_report(merged, title, claims_path))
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
             "seed-bootstrap 95% CI; capped times: the restricted mean time to the cap, with each arm's "
             "success rate and its time over successful runs beside it). Verdict counts (consistency "
             "checks apart, not counted as reproductions):", "",
             _counts_table(merged), "",
             "All papers: " + _counts_text(verdict_counts(merged)), ""]
    for paper, name in PAPER_NAMES.items():
        ids = [cid for cid, e in merged["claims"].items() if e["paper"] == paper and cid in claims]
        rows: dict[str, list] = {"main": [], "check": []}
        for cid in ids:
            e = merged["claims"][cid]
            j = {k: e[k] for k in ("verdict", "rule", "mean", "ci95", "n")}
            rows["check" if e.get("role") == "consistency_check" else "main"].append(
                row(claims[cid], e if e["n"] else None, j))
        lines += [f"## {paper}: {name}", "",
                  "Summary: " + _counts_text(verdict_counts(merged, paper)), "",
                  claims_table(rows["main"]), ""]
        if rows["check"]:
            lines += [f"Consistency checks of {paper} (our model against its own definitions; not "
                      "counted as reproductions):", "", claims_table(rows["check"]), ""]
    if merged["runs"]:
        lines += ["## Runs", ""]
        for nb, params in sorted(merged["runs"].items()):
            lines.append(f"- `{nb}`: " + ", ".join(f"{k}={v}" for k, v in params.items()))
        lines.append("")
    return "\n".join(lines)
