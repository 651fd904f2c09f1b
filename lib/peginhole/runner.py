"""Batch regeneration of the notebooks with papermill.

``python -m peginhole reproduce [--quick] [--only NN ...] [--jobs N] [-p name value ...] [--fresh]
[--scheduler ADDRESS]``

- Full runs (the default) execute each notebook at the papers' budgets into ``build/full/`` and,
  on success, copy the executed notebook over ``notebooks/NN_*.ipynb`` (outputs committed so
  GitHub shows them); they write ``results/claims.json``, ``results/REPORT.md`` and
  ``results/timings.json`` and refresh the report block of ``README.md``.
- Quick runs (``--quick``) pass ``quick=True`` (each notebook's reduced budgets) and write
  everything under the git-ignored ``build/quick/``; committed notebooks are never touched.
- ``--jobs N`` runs up to N notebooks at once and gives each of them ``n_jobs = N`` processes
  for its independent seeds and grid rows. While two notebooks run, the operating system shares
  the cores between their 2N processes; once only the longest is left it has every core to
  itself (a static ``N // running`` split left a core idle for the last third of a full run).
- ``-p name value`` overrides a parameter (the value is parsed as YAML: ``3``, ``0.5``,
  ``true``, ``[1, 2]``) in every selected notebook that has it; an unknown name is an error.
- ``--fresh`` deletes the selected notebooks' caches first, so every stage is recomputed. A notebook
  that reuses cached stages (a resumed run) is not timed: its seconds would not be its run time.
- ``--scheduler ADDRESS`` (or the environment variable ``PEGINHOLE_SCHEDULER``) sends the
  notebooks, and inside them their independent seeds, to a running Dask cluster
  (:mod:`peginhole.cluster`) instead of local processes; the results are the same.
"""

from __future__ import annotations

import json
import logging
import os
import re
import shutil
import socket
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from peginhole import cluster, ledger, paths
from peginhole.config import RUN_SETTINGS

README_START = "<!-- report:start -->"
README_END = "<!-- report:end -->"
TARGETS_START = "<!-- targets:start -->"
TARGETS_END = "<!-- targets:end -->"
RESERVED = {"quick", *RUN_SETTINGS}


class RunnerError(RuntimeError):
    """A bad command line (one-line message)."""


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


def discover() -> dict[str, Path]:
    """The collection's notebooks by number: ``{"01": notebooks/01_search_mlp.ipynb, ...}``."""
    found = {}
    for p in sorted(paths.NOTEBOOKS_DIR.glob("[0-9][0-9]_*.ipynb")):
        found[p.name[:2]] = p
    return found


def notebook_parameters(path: Path) -> dict[str, Any]:
    """Names and defaults of a notebook's ``parameters`` cell."""
    import papermill

    info = papermill.inspect_notebook(str(path))
    return {name: spec.get("default") for name, spec in info.items()}


def parse_value(text: str) -> Any:
    """A command-line parameter value, parsed as YAML (``3`` → int, ``true`` → bool)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


@dataclass
class Plan:
    """What one ``reproduce`` call will run."""

    notebooks: dict[str, Path]
    parameters: dict[str, dict[str, Any]]
    quick: bool
    jobs: int
    results_dir: Path
    executed_dir: Path
    cache_dir: Path | None
    in_place: bool = False
    """copy executed notebooks over the committed ones (full runs into the repo)"""
    scheduler: str | None = None
    """address of the Dask scheduler the notebooks and their seeds go to; None: this machine"""
    at_budget: bool = False
    """full budgets at the committed parameters: the run's wall time counts for the targets"""


def make_plan(*, quick: bool = False, only: list[str] | None = None, jobs: int | None = None,
              params: list[tuple[str, str]] | None = None, build_dir: str | None = None,
              in_place: bool = False, scheduler: str | None = None) -> Plan:
    """Check the command line against the notebooks and work out what to run.

    The committed notebooks and ``results/`` are the reference: a full run rewrites them only at
    the committed parameters. A run with a ``-p`` value that differs from a notebook's committed
    one goes to :data:`paths.CUSTOM_DIR` (or ``build_dir``) unless ``in_place`` is set.
    ``scheduler`` (``--scheduler``; default: ``PEGINHOLE_SCHEDULER``) is checked here by
    connecting to it, so a bad address fails before anything runs.
    """
    available = discover()
    if not available:
        raise RunnerError(f"no notebooks found under {paths.NOTEBOOKS_DIR}")
    selected = dict(available)
    if only:
        wanted = [o.strip()[:2].zfill(2) for o in only]
        unknown = [w for w in wanted if w not in available]
        if unknown:
            raise RunnerError(f"--only {unknown[0]}: no such notebook (have {', '.join(available)})")
        selected = {k: available[k] for k in sorted(set(wanted))}
    jobs = (os.cpu_count() or 1) if jobs is None else jobs
    if jobs < 1:
        raise RunnerError(f"--jobs {jobs}: must be >= 1")
    overrides = [(name, parse_value(value)) for name, value in (params or [])]
    for name, _ in overrides:
        if name in RESERVED:
            raise RunnerError(f"-p {name}: set by the runner (use --quick / --jobs / --build-dir)")
    per_nb: dict[str, dict[str, Any]] = {}
    known_names: set[str] = set()
    custom = False
    for key, path in selected.items():
        nb_params = notebook_parameters(path)
        known_names |= set(nb_params)
        chosen = {n: v for n, v in overrides if n in nb_params}
        # a value other than the committed one makes this a run at other parameters
        custom = custom or any(v != parse_value(str(nb_params[n])) for n, v in chosen.items())
        if quick:
            chosen["quick"] = True
        per_nb[key] = chosen
    for name, _ in overrides:
        if name not in known_names:
            raise RunnerError(
                f"-p {name}: unknown parameter for notebook(s) {', '.join(selected)} "
                f"(known: {', '.join(sorted(known_names - RESERVED))})")
    running = min(jobs, len(selected))
    if in_place and (quick or build_dir):
        raise RunnerError("--in-place: only for full runs into the repository (not with --quick or --build-dir)")
    if custom and not (quick or build_dir or in_place):
        build_dir = str(paths.CUSTOM_DIR)
    for chosen in per_nb.values():
        chosen["n_jobs"] = jobs
    if build_dir:
        root = Path(build_dir).resolve()
        results_dir, executed_dir, cache_dir = root / "results", root / "notebooks", root / "cache"
        for chosen in per_nb.values():
            chosen["out_dir"], chosen["cache_dir"] = str(results_dir), str(cache_dir)
    elif quick:
        results_dir = paths.results_dir(True)
        executed_dir, cache_dir = paths.QUICK_DIR / "notebooks", paths.cache_dir(True)
    else:
        results_dir = paths.results_dir(False)
        executed_dir, cache_dir = paths.BUILD_DIR / "full" / "notebooks", paths.cache_dir(False)
    in_place = not quick and not build_dir
    if scheduler is not None and scheduler.strip():
        scheduler, source = scheduler.strip(), "--scheduler"
    else:
        scheduler, source = cluster.scheduler_from_env(), cluster.SCHEDULER_ENV
    if scheduler is not None:
        try:
            cluster.connect(scheduler, source=source)
        except cluster.SchedulerError as exc:
            raise RunnerError(str(exc)) from None
    return Plan(selected, per_nb, quick, running, results_dir, executed_dir, cache_dir, in_place,
                scheduler, at_budget=not quick and not custom)


def _execute(key: str, src: Path, dst: Path, parameters: dict[str, Any], log: bool,
             scheduler: str | None = None) -> dict[str, Any]:
    """Run one notebook with papermill (in a worker process or on a Dask worker); returns its
    outcome. With ``scheduler`` the notebook's kernel sends its seeds to that cluster."""
    import papermill
    from papermill.exceptions import PapermillExecutionError

    if not src.exists():
        return {"ok": False, "seconds": 0.0,
                "error": f"setup: {src} is not visible on host {socket.gethostname()} (Dask workers "
                         "need the repository on a shared filesystem at the same path)"}
    if log:
        logging.basicConfig(level=logging.INFO, format=f"[{key}] %(message)s", stream=sys.stderr)
    dst.parent.mkdir(parents=True, exist_ok=True)
    before = os.environ.get(cluster.SCHEDULER_ENV)
    if scheduler is not None:
        os.environ[cluster.SCHEDULER_ENV] = scheduler  # inherited by the kernel
    t0 = time.perf_counter()
    try:
        with cluster.worker_slot_released():  # its seeds may need this worker's thread
            papermill.execute_notebook(str(src), str(dst), parameters=parameters,
                                       kernel_name="python3", cwd=str(paths.NOTEBOOKS_DIR),
                                       progress_bar=False, log_output=log)
    except PapermillExecutionError as exc:
        evalue = str(exc.evalue).strip().splitlines()
        return {"ok": False, "seconds": time.perf_counter() - t0,
                "error": f"cell [{exc.exec_count}]: {exc.ename}: {evalue[0] if evalue else ''}"}
    finally:
        if scheduler is not None:
            if before is None:
                os.environ.pop(cluster.SCHEDULER_ENV, None)
            else:
                os.environ[cluster.SCHEDULER_ENV] = before
    return {"ok": True, "seconds": time.perf_counter() - t0}


def publish(executed: Path, reference: Path) -> None:
    """Copy an executed notebook over the reference one, with papermill's record of its input and
    output paths (absolute paths of the machine that ran it) as repository paths: the input is the
    reference notebook, the output the executed copy."""
    import nbformat

    nb = nbformat.read(executed, as_version=4)
    meta = nb.metadata.get("papermill")
    if meta is not None:
        meta["input_path"], meta["output_path"] = paths.relative(reference), paths.relative(executed)
    nbformat.write(nb, reference)


def cached_stages(plan: Plan, stem: str) -> int:
    """How many stages of notebook ``stem`` are cached for today's package source (0: a run computes all)."""
    if plan.cache_dir is None:
        return 0
    return sum(1 for _ in paths.stage_cache(plan.cache_dir, stem).glob("**/output.pkl"))


def clear_caches(plan: Plan) -> None:
    """Delete the cached stages of the plan's notebooks (``--fresh``); other notebooks keep theirs."""
    if plan.cache_dir is not None:
        for path in plan.notebooks.values():
            shutil.rmtree(plan.cache_dir / path.stem, ignore_errors=True)


def reproduce(plan: Plan, *, fresh: bool = False, log: bool = True) -> int:
    """Execute the plan; returns a process exit code (0 when every notebook succeeded)."""
    import joblib

    if fresh:
        clear_caches(plan)
    tasks = [(key, path, plan.executed_dir / path.name, plan.parameters[key])
             for key, path in plan.notebooks.items()]
    # longest first (by the last recorded run), so parallel notebooks finish close together
    last = _read_timings(plan.results_dir)
    tasks.sort(key=lambda t: -last.get(t[1].stem, 0.0))
    where = f"on the Dask cluster at {plan.scheduler}" if plan.scheduler else f"{plan.jobs} at a time"
    print(f"peginhole: running {len(tasks)} notebook(s) "
          f"({'quick' if plan.quick else 'full'} budgets, {where}) "
          f"-> {paths.relative(plan.results_dir)}", flush=True)
    if paths.CUSTOM_DIR in plan.results_dir.parents:
        print("peginhole: parameters differ from the committed ones, so the reference notebooks and "
              f"results/ stay as they are; output in {paths.relative(paths.CUSTOM_DIR)} "
              "(--in-place rewrites the reference)", flush=True)
    # a notebook that reuses cached stages of an earlier run is resumed, not timed
    reused = {path.stem: cached_stages(plan, path.stem) for path in plan.notebooks.values()}
    t_start = time.perf_counter()
    if plan.scheduler:
        calls = [{"key": k, "src": s, "dst": d, "parameters": p} for k, s, d, p in tasks]
        outcomes = cluster.map_calls(plan.scheduler, _execute, calls,
                                     shared={"log": log, "scheduler": plan.scheduler})
    elif plan.jobs == 1:
        outcomes = [_execute(*t, log) for t in tasks]
    else:
        outcomes = joblib.Parallel(n_jobs=plan.jobs, backend="loky")(
            joblib.delayed(_execute)(*t, log) for t in tasks)
    failed = 0
    timings: dict[str, float] = {}
    for (key, src, dst, _), out in zip(tasks, outcomes):
        if out["ok"]:
            print(f"peginhole: {src.stem} done in {out['seconds']:.0f} s", flush=True)
            if reused[src.stem]:
                print(f"peginhole: {src.stem} reused {reused[src.stem]} cached stage(s) of an earlier run, "
                      "so this is not recorded as its run time (--fresh recomputes every stage)", flush=True)
            else:
                timings[src.stem] = round(out["seconds"], 1)
            if plan.in_place:
                publish(dst, src)
        else:
            failed += 1
            print(f"error: notebook {src.stem} failed in {out['error']} (see {dst})",
                  file=sys.stderr, flush=True)
    claims_json, report = ledger.write_report(
        plan.results_dir, title="Replication report" + (" (quick budgets)" if plan.quick else ""))
    wall = time.perf_counter() - t_start
    print(f"peginhole: {len(tasks)} notebook(s) in {wall:.0f} s wall ({where})", flush=True)
    if plan.scheduler:
        workers, threads = cluster.n_workers(cluster.connect(plan.scheduler))
        machine = f"Dask cluster, {workers} workers, {threads} threads"
    else:
        machine = f"{os.cpu_count()} cores"
    if not failed and plan.at_budget and not any(reused.values()):
        # the wall time of this set of notebooks run together (the README's targets use it)
        run_key = "+".join(sorted(plan.notebooks))
        timings.setdefault("_runs", {})[run_key] = {
            "seconds": round(wall, 1), "jobs": None if plan.scheduler else plan.jobs, "machine": machine,
            "date": time.strftime("%Y-%m-%d")}
        if set(plan.notebooks) == set(discover()):  # the whole collection, and which notebooks it had
            timings["_collection"] = {"seconds": round(wall, 1), "jobs": plan.jobs,
                                      "notebooks": sorted(plan.notebooks)}
    _write_timings(plan.results_dir, timings, machine)
    print(f"peginhole: wrote {paths.relative(claims_json)} and {paths.relative(report)}", flush=True)
    if plan.in_place and not failed:
        update_readme(paths.REPO_ROOT / "README.md", plan.results_dir)
    return 1 if failed else 0


def _read_timings(results_dir: Path) -> dict[str, Any]:
    path = results_dir / "timings.json"
    return json.loads(path.read_text()) if path.exists() else {}


def _write_timings(results_dir: Path, timings: dict[str, Any], machine: str | None = None) -> None:
    """Wall-clock seconds per notebook of the latest run (merged with earlier runs), of the
    latest run of each set of notebooks run together (``_runs``, keyed ``"01+02+04"``), and of
    the latest run of the whole collection (``_collection``)."""
    path = results_dir / "timings.json"
    old = _read_timings(results_dir)
    runs = {**old.get("_runs", {}), **timings.pop("_runs", {})}
    old.update(timings)
    if runs:
        old["_runs"] = runs
    old["_machine"] = machine or f"{os.cpu_count()} cores"
    path.write_text(json.dumps(old, indent=1, sort_keys=True) + "\n")


def _measured_run(timings: dict[str, Any], needed: set[str], every: set[str]) -> tuple[str, dict] | None:
    """The recorded run (``_runs``, or ``_collection`` for every notebook) that contains the
    notebooks ``needed`` with the fewest others; ``(key, entry)``."""
    runs = dict(timings.get("_runs", {}))
    whole = _current_collection(timings, every)
    if whole and "+".join(sorted(every)) not in runs:
        runs["+".join(sorted(every))] = whole
    fits = [(len(k.split("+")), k) for k in runs if needed <= set(k.split("+"))]
    if not fits:
        return None
    key = min(fits)[1]
    return key, runs[key]


def _current_collection(timings: dict[str, Any], every: set[str]) -> dict | None:
    """The recorded whole-collection run, if it ran the notebooks the collection has now (a run
    from before a notebook was added says nothing about today's collection)."""
    whole = timings.get("_collection")
    return whole if whole and set(whole.get("notebooks", ())) == every else None


def _separate_runs(timings: dict[str, Any], needed: set[str], notebooks: dict[str, Path], limit: float) -> str:
    """The last two cells of a target row measured in no single run: the sum of the needed
    notebooks' latest separate full runs, when every one has run, with the verdict that sum
    allows (over the limit: no; within it: undecided until one run measures it)."""
    seconds = [timings.get(notebooks[k].stem) for k in sorted(needed) if k in notebooks]
    if not seconds or any(not isinstance(v, (int, float)) for v in seconds):
        return "not measured yet | – |"
    minutes = sum(seconds) / 60
    verdict = "no (by the sum)" if minutes > limit else "not measured in one run"
    return (f"not measured in one run; the notebooks' latest separate full runs add up to "
            f"{minutes:.1f} min | {verdict} |")


def targets_markdown(timings: dict[str, Any], claims: dict[str, Any] | None = None,
                     notebooks: dict[str, Path] | None = None) -> str:
    """The README's targets table: each :data:`TARGETS` entry beside the wall time of the
    latest recorded full run that contains its notebooks (from ``results/timings.json``), and
    the notebooks of that run that recorded no measurement (``results/claims.json``)."""
    notebooks = notebooks or discover()
    every = set(notebooks)
    measured = {k: 0 for k in every}
    total = {k: 0 for k in every}
    for entry in (claims or {}).get("claims", {}).values():
        nb = str(entry.get("notebook", ""))
        if nb in total:
            total[nb] += 1
            measured[nb] += entry.get("n", 0) > 0
    lines = ["Targets of a full run (`python -m peginhole reproduce`, the papers' budgets) on the project's "
             "2-core machine, beside the latest measured wall time, generated from `results/timings.json`:", "",
             "| target | limit | measured wall time | within the limit |", "|---|---|---|---|"]
    notes = []
    for t in TARGETS:
        needed = set(t.notebooks) or every
        found = _measured_run(timings, needed, every)
        if found is None:
            lines.append(f"| {t.what} | ≤ {t.minutes:g} min | {_separate_runs(timings, needed, notebooks, t.minutes)}")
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
                f"{notebooks[k].stem} ({timings.get(notebooks[k].stem, 0) / 60:.1f} min)" for k in extra if k in notebooks)
        empty = [k for k in sorted(needed) if claims is not None and total.get(k) and not measured[k]]
        verdict = "yes" if minutes <= t.minutes else "no"
        if empty:
            verdict = "not yet measured (" + ", ".join(notebooks[k].stem for k in empty) + " recorded no claims)"
        lines.append(f"| {t.what} | ≤ {t.minutes:g} min | {minutes:.1f} min ({how}) | {verdict} |")
        for k in empty:
            notes.append(f"{notebooks[k].stem} recorded none of its {total[k]} claims in the latest run: "
                         "its paper's budget is not yet part of the measured time.")
    for note in dict.fromkeys(notes):
        lines += ["", note]
    return "\n".join(lines) + "\n"


def update_readme(readme: Path, results_dir: Path) -> None:
    """Replace the README's report block with the current timings and REPORT tables, and its
    targets block (if present) with :func:`targets_markdown`."""
    if not readme.exists():
        return
    text = readme.read_text(encoding="utf-8")
    if README_START not in text or README_END not in text:
        return
    timings = _read_timings(results_dir)
    if TARGETS_START in text and TARGETS_END in text:
        claims_path = results_dir / "claims.json"
        claims = json.loads(claims_path.read_text()) if claims_path.exists() else None
        head, rest = text.split(TARGETS_START, 1)
        text = head + TARGETS_START + "\n" + targets_markdown(timings, claims) + TARGETS_END + \
            rest.split(TARGETS_END, 1)[1]
    lines = ["", "Wall-clock time of the latest full run on this machine "
             f"({timings.get('_machine', '?')}), from `results/timings.json`:", "",
             "| notebook | full run |", "|---|---|"]
    for nb in sorted(k for k in timings if not k.startswith("_")):
        lines.append(f"| `{nb}` | {timings[nb] / 60:.1f} min |")
    whole = _current_collection(timings, set(discover()))
    if whole:
        lines += ["", f"The whole collection, {whole['jobs']} notebooks at a time sharing the cores: "
                  f"**{whole['seconds'] / 60:.1f} min** wall (a notebook's time above is measured while it shared "
                  "the cores with another)."]
    else:
        lines += ["", "The whole collection as it is now has not been regenerated in one run yet; each time above "
                  "is the notebook's latest full run, measured while other work shared the cores."]
    report = (results_dir / "REPORT.md").read_text(encoding="utf-8")
    body = report.split("\n", 2)[2] if report.startswith("# ") else report
    body = re.sub(r"\]\((figures/)", r"](results/\1", body)
    block = "\n".join(lines) + "\n\n" + body.replace("\n## ", "\n### ").strip() + "\n"
    new = text.split(README_START)[0] + README_START + "\n" + block + README_END + \
        text.split(README_END, 1)[1]
    readme.write_text(new, encoding="utf-8")
