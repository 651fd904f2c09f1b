"""``results/timings.json``: how long each timed full run took, what it measured, and what a Dask
cluster would take for it.

A timed run is a full run at the papers' budgets that computed every stage (a resumed run, which
reused cached stages, is not timed). Per notebook the file keeps the seconds of its latest timed
run (``"04_passive_compliance": 746.7``) and, under ``_records``, what that run measured::

    "_records": {"04_passive_compliance": {"seconds": 746.7, "date": "2026-12-15", "machine": "2 cores",
                 "source": "<package source digest>", "claims": "<sha256 of its claims file>",
                 "measured": ["p3.fig5...", ...], "segments": [[serial, [task, ...]], ...]}}

``claims`` is the digest of the claims file the run wrote (it holds the run's parameters too), so
a time is shown as the time of today's claims only while the committed claims file is still the
one that run produced: a later untimed run that changed a claim makes the time *predate* the
claims, and the targets table says so instead of using it. ``segments`` are the run's serial parts
and its stages' independent tasks in seconds (:class:`peginhole.run.Run` records them), from
which :mod:`peginhole.projection` projects the run onto N cluster workers.

``_runs`` keeps the latest timed run of each set of notebooks run together (keyed ``"01+02+04"``,
with each notebook's claims digest), ``_collection`` the latest run of the whole collection. A
time recorded before runs recorded what they measured has no ``_records`` entry: its claims are
unknown.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from peginhole import projection
from peginhole.tables import markdown_table

TASKS_FILE = "tasks.json"
"""the file a run under the runner writes its segments to, in its stage's results folder"""

WORKERS = (2, 5, 15, None)
"""cluster sizes of the projection (None: unlimited workers, the critical path)"""


@dataclass(frozen=True)
class Target:
    """A wall-time target of full runs on the project's 2-core machine."""

    what: str
    """what is timed, as the README states it"""
    notebooks: tuple[str, ...]
    """notebook numbers; empty: the whole collection"""
    minutes: float
    """[min] the limit on the wall time"""


TARGETS = (
    Target("the whole collection at the papers' budgets, notebook 03 included", (), 60.0),
    Target("notebooks 01, 02 and 04 at the papers' budgets", ("01", "02", "04"), 30.0),
)


# ---------------------------------------------------------------- the file
def read(results_dir: Path) -> dict[str, Any]:
    path = Path(results_dir) / "timings.json"
    return json.loads(path.read_text()) if path.exists() else {}


def merged(results_dir: Path, new: dict[str, Any], machine: str | None = None) -> dict[str, Any]:
    """``timings.json`` of ``results_dir`` with ``new`` merged in (a notebook's seconds replace its
    earlier ones; ``_runs`` and ``_records`` are merged by key)."""
    old = read(results_dir)
    new = dict(new)
    for part in ("_runs", "_records"):  # merged by key: a notebook's entry replaces its earlier one
        merged_part = {**old.get(part, {}), **new.pop(part, {})}
        if merged_part:
            old[part] = merged_part
    old.update(new)
    old["_machine"] = machine or f"{os.cpu_count()} cores"
    return old


def text(timings: dict[str, Any]) -> str:
    return json.dumps(timings, indent=1, sort_keys=True) + "\n"


def file_digest(path: Path) -> str | None:
    """sha256 of a file's bytes (None if it does not exist)."""
    path = Path(path)
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.exists() else None


def record(seconds: float, claims_file: Path, segments: Sequence[Sequence[Any]], *, date: str,
           machine: str, source: str) -> dict[str, Any]:
    """The ``_records`` entry of one timed notebook run: its ``seconds``, the digest and measured
    claim ids of the ``claims_file`` it wrote, its ``segments`` (:func:`read_segments`) and the
    package ``source`` digest."""
    doc = json.loads(Path(claims_file).read_text()) if Path(claims_file).exists() else {}
    measured = sorted(cid for cid, c in doc.get("claims", {}).items() if c.get("n", 0) > 0)
    return {"seconds": round(float(seconds), 1), "date": date, "machine": machine, "source": source,
            "claims": file_digest(claims_file), "measured": measured,
            "segments": [[round(float(s), 2), [round(float(t), 2) for t in tasks]] for s, tasks in segments]}


def read_segments(stage_results: Path, seconds: float) -> list[list[Any]]:
    """The segments a run recorded in ``stage_results/tasks.json`` (each stage: the serial
    seconds before it and its tasks' seconds), closed by the serial rest of the run's ``seconds``
    (kernel start, the cells after the last stage); a run that recorded no stage is one serial
    segment."""
    path = Path(stage_results) / TASKS_FILE
    stages = json.loads(path.read_text())["stages"] if path.exists() else []
    segs = [[st["serial"], list(st["tasks"])] for st in stages]
    rest = float(seconds) - sum(st["serial"] + st["wall"] for st in stages)
    segs.append([max(rest, 0.0), []])
    return segs


def claims_digests(results_dir: Path, new: Mapping[str, Path] | None = None) -> dict[str, str | None]:
    """Per notebook stem the digest of its claims file under ``results_dir/claims`` (``new``: stem ->
    a claims file about to take its place)."""
    out = {f.stem: file_digest(f) for f in sorted((Path(results_dir) / "claims").glob("*.json"))}
    out.update({stem: file_digest(f) for stem, f in (new or {}).items()})
    return out


def predates(timings: dict[str, Any], stem: str, current: Mapping[str, str | None]) -> bool:
    """Whether the claims file of ``stem`` (``current``: stem -> digest, :func:`claims_digests`)
    is not the one its timed run wrote (a later run changed it, or the time was recorded before
    runs recorded what they measured)."""
    want = timings.get("_records", {}).get(stem, {}).get("claims")
    return want is None or want != current.get(stem)


def run_entry(seconds: float, jobs: int | None, machine: str, date: str, claims: dict[str, str | None]) -> dict[str, Any]:
    """The record of a set of notebooks run together: wall ``seconds`` and each notebook's claims digest."""
    return {"seconds": round(float(seconds), 1), "jobs": jobs, "machine": machine, "date": date, "claims": claims}


# ---------------------------------------------------------------- the targets table
def _measured_run(timings: dict[str, Any], needed: set[str], every: set[str]) -> tuple[str, dict] | None:
    """The recorded run (``_runs``, or ``_collection`` for every notebook) that contains the
    notebooks ``needed`` with the fewest others; ``(key, entry)``."""
    runs = dict(timings.get("_runs", {}))
    whole = current_collection(timings, every)
    if whole and "+".join(sorted(every)) not in runs:
        runs["+".join(sorted(every))] = whole
    fits = [(len(k.split("+")), k) for k in runs if needed <= set(k.split("+"))]
    if not fits:
        return None
    key = min(fits)[1]
    return key, runs[key]


def current_collection(timings: dict[str, Any], every: set[str]) -> dict | None:
    """The recorded whole-collection run, if it ran the notebooks the collection has now (a run
    from before a notebook was added says nothing about today's collection)."""
    whole = timings.get("_collection")
    return whole if whole and set(whole.get("notebooks", ())) == every else None


def _separate_runs(timings: dict[str, Any], needed: set[str], notebooks: dict[str, Path],
                   limit: float) -> tuple[str, str]:
    """The last two cells of a target row measured in no single run: the sum of the needed
    notebooks' latest separate full runs, when every one has run, with the verdict that sum
    allows (over the limit: no; within it: undecided until one run measures it)."""
    seconds = [timings.get(notebooks[k].stem) for k in sorted(needed) if k in notebooks]
    if not seconds or any(not isinstance(v, (int, float)) for v in seconds):
        return "not measured yet", "–"
    minutes = sum(seconds) / 60
    verdict = "no (by the sum)" if minutes > limit else "not measured in one run"
    return (f"not measured in one run; the notebooks' latest separate full runs add up to "
            f"{minutes:.1f} min", verdict)


def _stale(entry: dict[str, Any], needed: set[str], notebooks: dict[str, Path],
           current: Mapping[str, str | None] | None) -> list[str]:
    """The needed notebooks whose committed claims file is not the one the run ``entry`` wrote."""
    if current is None:
        return []
    digests = entry.get("claims") or {}
    return [notebooks[k].stem for k in sorted(needed) if k in notebooks
            and (digests.get(notebooks[k].stem) is None or digests[notebooks[k].stem] != current.get(notebooks[k].stem))]


def targets_markdown(timings: dict[str, Any], claims: dict[str, Any] | None, notebooks: dict[str, Path],
                     current: Mapping[str, str | None] | None = None) -> str:
    """The README's targets table: each :data:`TARGETS` entry beside the wall time of the latest
    recorded full run that contains its notebooks, and the notebooks of that run that recorded no
    measurement (``claims``, the merged ``claims.json``). With ``current`` (:func:`claims_digests`),
    a run whose claims files are no longer the committed ones is named, and its time not judged."""
    every = set(notebooks)
    measured = {k: 0 for k in every}
    total = {k: 0 for k in every}
    for entry in (claims or {}).get("claims", {}).values():
        nb = str(entry.get("notebook", ""))
        if nb in total:
            total[nb] += 1
            measured[nb] += entry.get("n", 0) > 0
    lines = ["Targets of a full run (`python -m peginhole reproduce`, the papers' budgets) on the project's "
             "2-core machine, beside the latest measured wall time, generated from `results/timings.json`:", ""]
    rows, notes = [], []
    for t in TARGETS:
        needed = set(t.notebooks) or every
        found = _measured_run(timings, needed, every)
        if found is None:
            wall, verdict = _separate_runs(timings, needed, notebooks, t.minutes)
            rows.append(_target_row(t, wall, verdict))
            for k in sorted(needed):
                if claims is not None and 0 < measured[k] < total[k]:
                    notes.append(f"{notebooks[k].stem} recorded {measured[k]} of its {total[k]} claims in its latest "
                                 "run: the time of the rest of its paper's budget is not in these figures.")
            continue
        key, entry = found
        minutes = entry["seconds"] / 60
        machine = entry.get("machine", timings.get("_machine", "?"))
        how = machine if entry.get("jobs") is None else f"{entry['jobs']} notebooks at a time, {machine}"
        if entry.get("date"):
            how = f"{entry['date']}, {how}"
        extra = sorted(set(key.split("+")) - needed)
        if extra:
            how += "; run together with " + ", ".join(
                f"{notebooks[k].stem} ({timings.get(notebooks[k].stem, 0) / 60:.1f} min)"
                for k in extra if k in notebooks)
        empty = [k for k in sorted(needed) if claims is not None and total.get(k) and not measured[k]]
        verdict = "yes" if minutes <= t.minutes else "no"
        stale = _stale(entry, needed, notebooks, current)
        if stale:
            verdict = "not judged (the committed claims of " + ", ".join(stale) + " are not that run's)"
            notes.append(f"The time {minutes:.1f} min predates the committed claims of {', '.join(stale)}: they were "
                         "changed by a later run that was not timed (or before runs recorded what they measured).")
        elif empty:
            verdict = "not yet measured (" + ", ".join(notebooks[k].stem for k in empty) + " recorded no claims)"
        rows.append(_target_row(t, f"{minutes:.1f} min ({how})", verdict))
        for k in empty:
            notes.append(f"{notebooks[k].stem} recorded none of its {total[k]} claims in the latest run: "
                         "its paper's budget is not yet part of the measured time.")
    lines.append(markdown_table(rows))
    for note in dict.fromkeys(notes):
        lines += ["", note]
    return "\n".join(lines) + "\n"


def _target_row(t: Target, wall: str, verdict: str) -> dict[str, str]:
    return {"target": t.what, "limit": f"≤ {t.minutes:g} min", "measured wall time": wall, "within the limit": verdict}


# ---------------------------------------------------------------- per notebook, and on a cluster
def segments_of(entry: Mapping[str, Any] | None) -> list[projection.Segment] | None:
    """The segments of a ``_records`` entry as :class:`projection.Segment` (None: not recorded)."""
    if not entry or not entry.get("segments"):
        return None
    return [projection.Segment(serial=float(s), tasks=tuple(float(t) for t in tasks)) for s, tasks in entry["segments"]]


def _minutes(seconds: float) -> str:
    return f"{seconds / 60:.1f} min"


def notebook_lines(timings: dict[str, Any], current: Mapping[str, str | None] | None = None) -> list[str]:
    """Markdown: each notebook's latest timed full run, the claims it measured, and its projection
    onto :data:`WORKERS` single-thread Dask workers from its recorded tasks (``current``: the
    committed claims files' digests, to name a time that predates them)."""
    heads = [f"{n} workers" if n else "unlimited" for n in WORKERS]
    heads[0] = f"projected on a Dask cluster: {heads[0]}"
    rows = []
    records = timings.get("_records", {})
    for nb in sorted(k for k in timings if not k.startswith("_")):
        entry = records.get(nb)
        if entry and entry.get("claims"):
            what = f"{len(entry.get('measured', []))}"
            if current is not None and predates(timings, nb, current):
                what += " (the committed claims are a later run's)"
        else:
            what = "not recorded"
        segs = segments_of(entry)
        proj = ["–"] * len(WORKERS) if segs is None else \
            [_minutes(v) for v in projection.projections([segs], WORKERS).values()]
        rows.append({"notebook": f"`{nb}`", "full run": _minutes(timings[nb]), "claims measured": what,
                     **dict(zip(heads, proj))})
    if not rows:  # the header alone
        return markdown_table([dict.fromkeys(["notebook", "full run", "claims measured", *heads], "")]).splitlines()[:2]
    return markdown_table(rows).splitlines()


def collection_projection(timings: dict[str, Any], stems: Sequence[str]) -> dict[str, float] | None:
    """[s] the notebooks ``stems`` run together, projected onto :data:`WORKERS` workers (keys as
    :func:`projection.projections`); None unless every one recorded its segments."""
    segs = [segments_of(timings.get("_records", {}).get(stem)) for stem in stems]
    if not segs or any(s is None for s in segs):
        return None
    return projection.projections(segs, WORKERS)
