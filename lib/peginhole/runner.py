"""Batch regeneration of the notebooks with papermill.

``python -m peginhole reproduce [--quick] [--only NN ...] [--jobs N] [-p name value ...] [--fresh]``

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
- ``--fresh`` deletes the selected notebooks' caches first, so every stage is recomputed.
"""

from __future__ import annotations

import json
import logging
import os
import re
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from peginhole import ledger, paths
from peginhole.config import RUN_SETTINGS

README_START = "<!-- report:start -->"
README_END = "<!-- report:end -->"
RESERVED = {"quick", *RUN_SETTINGS}


class RunnerError(RuntimeError):
    """A bad command line (one-line message)."""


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


def make_plan(*, quick: bool = False, only: list[str] | None = None, jobs: int | None = None,
              params: list[tuple[str, str]] | None = None, build_dir: str | None = None,
              in_place: bool = False) -> Plan:
    """Check the command line against the notebooks and work out what to run.

    The committed notebooks and ``results/`` are the reference: a full run rewrites them only at
    the committed parameters. A run with a ``-p`` value that differs from a notebook's committed
    one goes to :data:`paths.CUSTOM_DIR` (or ``build_dir``) unless ``in_place`` is set.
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
    for key, path in selected.items():
        nb_params = notebook_parameters(path)
        known_names |= set(nb_params)
        chosen = {n: v for n, v in overrides if n in nb_params}
        if quick:
            chosen["quick"] = True
        per_nb[key] = chosen
    for name, _ in overrides:
        if name not in known_names:
            raise RunnerError(
                f"-p {name}: unknown parameter for notebook(s) {', '.join(selected)} "
                f"(known: {', '.join(sorted(known_names - RESERVED))})")
    running = min(jobs, len(selected))
    custom = any(v != parse_value(str(notebook_parameters(selected[key]).get(n)))
                 for key in selected for n, v in per_nb[key].items() if n != "quick")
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
    return Plan(selected, per_nb, quick, running, results_dir, executed_dir, cache_dir, in_place)


def _execute(key: str, src: Path, dst: Path, parameters: dict[str, Any], log: bool) -> dict[str, Any]:
    """Run one notebook with papermill (in a worker process); returns its outcome."""
    import papermill
    from papermill.exceptions import PapermillExecutionError

    if log:
        logging.basicConfig(level=logging.INFO, format=f"[{key}] %(message)s", stream=sys.stderr)
    dst.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        papermill.execute_notebook(str(src), str(dst), parameters=parameters,
                                   kernel_name="python3", cwd=str(paths.NOTEBOOKS_DIR),
                                   progress_bar=False, log_output=log)
    except PapermillExecutionError as exc:
        evalue = str(exc.evalue).strip().splitlines()
        return {"ok": False, "seconds": time.perf_counter() - t0,
                "error": f"cell [{exc.exec_count}]: {exc.ename}: {evalue[0] if evalue else ''}"}
    return {"ok": True, "seconds": time.perf_counter() - t0}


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
    print(f"peginhole: running {len(tasks)} notebook(s) "
          f"({'quick' if plan.quick else 'full'} budgets, {plan.jobs} at a time) "
          f"-> {paths.relative(plan.results_dir)}", flush=True)
    if paths.CUSTOM_DIR in plan.results_dir.parents:
        print("peginhole: parameters differ from the committed ones, so the reference notebooks and "
              f"results/ stay as they are; output in {paths.relative(paths.CUSTOM_DIR)} "
              "(--in-place rewrites the reference)", flush=True)
    t_start = time.perf_counter()
    if plan.jobs == 1:
        outcomes = [_execute(*t, log) for t in tasks]
    else:
        outcomes = joblib.Parallel(n_jobs=plan.jobs, backend="loky")(
            joblib.delayed(_execute)(*t, log) for t in tasks)
    failed = 0
    timings: dict[str, float] = {}
    for (key, src, dst, _), out in zip(tasks, outcomes):
        if out["ok"]:
            timings[src.stem] = round(out["seconds"], 1)
            print(f"peginhole: {src.stem} done in {out['seconds']:.0f} s", flush=True)
            if plan.in_place:
                shutil.copyfile(dst, src)
        else:
            failed += 1
            print(f"error: notebook {src.stem} failed in {out['error']} (see {dst})",
                  file=sys.stderr, flush=True)
    claims_json, report = ledger.write_report(
        plan.results_dir, title="Replication report" + (" (quick budgets)" if plan.quick else ""))
    wall = time.perf_counter() - t_start
    print(f"peginhole: {len(tasks)} notebook(s) in {wall:.0f} s wall ({plan.jobs} at a time)", flush=True)
    if not failed and set(plan.notebooks) == set(discover()):
        timings["_collection"] = {"seconds": round(wall, 1), "jobs": plan.jobs}  # the whole collection
    _write_timings(plan.results_dir, timings)
    print(f"peginhole: wrote {paths.relative(claims_json)} and {paths.relative(report)}", flush=True)
    if plan.in_place and not failed:
        update_readme(paths.REPO_ROOT / "README.md", plan.results_dir)
    return 1 if failed else 0


def _read_timings(results_dir: Path) -> dict[str, Any]:
    path = results_dir / "timings.json"
    return json.loads(path.read_text()) if path.exists() else {}


def _write_timings(results_dir: Path, timings: dict[str, Any]) -> None:
    """Wall-clock seconds per notebook of the latest run (merged with earlier runs), and of the
    latest run of the whole collection (``_collection``)."""
    path = results_dir / "timings.json"
    old = _read_timings(results_dir)
    old.update(timings)
    old["_machine"] = f"{os.cpu_count()} cores"
    path.write_text(json.dumps(old, indent=1, sort_keys=True) + "\n")


def update_readme(readme: Path, results_dir: Path) -> None:
    """Replace the README's report block with the current timings and REPORT tables."""
    if not readme.exists():
        return
    text = readme.read_text(encoding="utf-8")
    if README_START not in text or README_END not in text:
        return
    timings = _read_timings(results_dir)
    lines = ["", "Wall-clock time of the latest full run on this machine "
             f"({timings.get('_machine', '?')}), from `results/timings.json`:", "",
             "| notebook | full run |", "|---|---|"]
    for nb in sorted(k for k in timings if not k.startswith("_")):
        lines.append(f"| `{nb}` | {timings[nb] / 60:.1f} min |")
    whole = timings.get("_collection")
    if whole:
        lines += ["", f"The whole collection, {whole['jobs']} notebooks at a time sharing the cores: "
                  f"**{whole['seconds'] / 60:.1f} min** wall (a notebook's time above is measured while it shared "
                  "the cores with another)."]
    report = (results_dir / "REPORT.md").read_text(encoding="utf-8")
    body = report.split("\n", 2)[2] if report.startswith("# ") else report
    body = re.sub(r"\]\((figures/)", r"](results/\1", body)
    block = "\n".join(lines) + "\n\n" + body.replace("\n## ", "\n### ").strip() + "\n"
    new = text.split(README_START)[0] + README_START + "\n" + block + README_END + \
        text.split(README_END, 1)[1]
    readme.write_text(new, encoding="utf-8")
