"""One notebook executed by papermill in a process of its own, which ends together with its
kernel and the kernel's worker processes.

:func:`run` starts ``python -m peginhole.jobs <stage>/job.json`` in a new session, so a Ctrl-C
in the terminal reaches the runner alone (not the kernel, whose joblib/loky workers would each
print a traceback), and waits for it. When the caller's ``stop()`` turns true, or the job's
parent process dies (even by SIGKILL: the job watches it), the job's whole process tree is
killed: the papermill process, the kernel (jupyter_client starts it in a session of its own)
and the kernel's loky workers (in the kernel's process group, so killed with it even if they
were started a moment ago).

A job writes everything into its stage folder: the executed notebook ``<stage>/<name>.ipynb``,
the notebook's results under ``<stage>/results`` (the kernel's :class:`peginhole.run.Run` finds
it through :data:`peginhole.paths.STAGE_ENV`) and the outcome ``<stage>/outcome.json``. What the
job's processes write to their standard error below Python's logging (the kernel's shutdown
messages, a crash's traceback) goes to ``<stage>/process.err``, not to the terminal; its last line
is the error of a job that ended without an outcome. The job's temporary files (the kernel's
connection file, any library's scratch files) go to ``<stage>/tmp`` (``TMPDIR``), so a killed job
leaves nothing in the system temp directory.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from peginhole import cluster, paths, seeding

ERR = "process.err"  # the job's standard error, in its stage folder
TMP = "tmp"  # the job's temporary directory (TMPDIR), in its stage folder
POLL = 0.2  # [s] how often a waiting job checks stop() and a job checks its parent
KILL_WAIT = 10.0  # [s] for killed processes to be gone


@dataclass(frozen=True)
class Job:
    """One notebook to execute."""

    key: str
    """the notebook's number, e.g. ``"04"``"""
    src: str
    """the notebook (``notebooks/04_passive_compliance.ipynb``)"""
    stage: str
    """the job's own folder: everything it writes goes here"""
    results_dir: str
    """the results folder the stage's ``results/`` stands in for"""
    parameters: dict[str, Any] = field(default_factory=dict)
    """papermill parameters"""
    log: bool = True
    """stream the notebook's output to stderr, each line prefixed ``[key]``"""
    scheduler: str | None = None
    """Dask scheduler address the kernel sends its seeds to; None: this machine"""

    @property
    def stem(self) -> str:
        return Path(self.src).stem

    @property
    def notebook(self) -> Path:
        """the executed notebook papermill writes (cell by cell, as it runs)"""
        return Path(self.stage) / Path(self.src).name

    @property
    def stage_results(self) -> Path:
        return Path(self.stage) / "results"


def run(job: Job, stop: Callable[[], bool] = lambda: False) -> dict[str, Any]:
    """Execute ``job`` in a process of its own and wait for it; returns its outcome:
    ``{"ok": True, "seconds": s}``, ``{"ok": False, "seconds": s, "error": one line}``, or
    ``{"ok": False, "stopped": True}`` when ``stop()`` turned true and the job was killed."""
    if not Path(job.src).exists():
        return {"ok": False, "seconds": 0.0,
                "error": f"setup: {job.src} is not visible on host {socket.gethostname()} (Dask workers "
                         "need the repository on a shared filesystem at the same path)"}
    stage = Path(job.stage)
    shutil.rmtree(stage, ignore_errors=True)
    stage.mkdir(parents=True)
    (stage / "job.json").write_text(json.dumps(asdict(job)))
    (stage / TMP).mkdir()
    env = {**os.environ, **seeding.pinned_kernels_env(), paths.STAGE_ENV: str(job.stage_results),
           paths.STAGE_FOR_ENV: job.results_dir, "TMPDIR": str(stage / TMP)}
    if job.scheduler is not None:
        env[cluster.SCHEDULER_ENV] = job.scheduler
    if stop():
        return {"ok": False, "stopped": True}
    proc = subprocess.Popen([sys.executable, "-m", "peginhole.jobs", str(stage / "job.json")],
                            env=env, start_new_session=True)
    try:
        while True:
            try:
                code = proc.wait(timeout=POLL)
                break
            except subprocess.TimeoutExpired:
                if stop():
                    kill_tree(proc.pid)
                    return {"ok": False, "stopped": True}
    except BaseException:
        kill_tree(proc.pid)
        raise
    outcome = stage / "outcome.json"
    if not outcome.exists():
        return {"ok": False, "seconds": 0.0,
                "error": f"the notebook's process ended with exit code {code}{_last_line(stage / ERR)}"}
    return json.loads(outcome.read_text())


def _last_line(path: Path) -> str:
    """``": <the last non-empty line of path>"``, or "" when there is none."""
    try:
        lines = [line.strip() for line in path.read_text(encoding="utf-8", errors="replace").splitlines()]
    except OSError:
        return ""
    lines = [line for line in lines if line]
    return f": {lines[-1]}" if lines else ""


def kill_tree(pid: int) -> None:
    """Kill process ``pid`` and every process below it, and wait until they are gone. Each of
    their process groups is killed as a whole (a group other than this process's own), so a
    worker a kernel starts while this runs dies with its group."""
    import psutil

    try:
        root = psutil.Process(pid)
        procs = [root, *root.children(recursive=True)]
    except psutil.NoSuchProcess:
        return
    own = os.getpgid(0)
    groups = set()
    for p in procs:
        try:
            groups.add(os.getpgid(p.pid))
        except ProcessLookupError:
            pass
    for group in groups - {own}:
        try:
            os.killpg(group, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    for p in procs:
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass
    psutil.wait_procs(procs, timeout=KILL_WAIT)


def cell_at_stop(notebook: Path) -> str:
    """Where an executed notebook stopped, from papermill's record of its cells: ``in cell [12]
    (`first line`)`` for the cell that was running (its number as in the executed notebook),
    ``before its first cell`` or ``between two cells``."""
    try:
        nb = json.loads(Path(notebook).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "before its first cell"
    count = 0
    for cell in nb.get("cells", []):
        if cell.get("cell_type") != "code":
            continue
        count += 1
        if cell.get("metadata", {}).get("papermill", {}).get("status") == "running":
            source = "".join(cell.get("source", "")).strip().splitlines()
            first = source[0].strip() if source else ""
            first = first if len(first) <= 60 else first[:57] + "..."
            return f"in cell [{cell.get('execution_count') or count}]" + (f" (`{first}`)" if first else "")
    return "between two cells"


def _watch_parent(parent: int) -> None:
    """End this job and everything below it as soon as its parent (the runner) is gone."""
    while os.getppid() == parent:
        time.sleep(POLL)
    for child in _children():
        kill_tree(child)
    os._exit(1)


def _children() -> list[int]:
    import psutil

    return [p.pid for p in psutil.Process().children()]


def _main(job_file: str) -> int:
    """The job process: execute the notebook into its stage, write ``outcome.json``."""
    import papermill
    from papermill.exceptions import PapermillExecutionError

    from peginhole import staging

    job = Job(**json.loads(Path(job_file).read_text()))
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()
    terminal = os.fdopen(os.dup(2), "w", buffering=1)  # the log's stream: the runner's stderr
    with open(Path(job.stage) / ERR, "ab") as err:  # the rest (the kernel inherits it): module docstring
        os.dup2(err.fileno(), 2)
    sys.stderr = os.fdopen(2, "w", buffering=1, closefd=False)
    if job.log:
        logging.basicConfig(level=logging.INFO, format=f"[{job.key}] %(message)s", stream=terminal)
    t0 = time.perf_counter()
    outcome: dict[str, Any] = {"ok": True}
    try:
        papermill.execute_notebook(job.src, str(job.notebook), parameters=job.parameters,
                                   kernel_name="python3", cwd=str(paths.NOTEBOOKS_DIR),
                                   progress_bar=False, log_output=job.log)
    except PapermillExecutionError as exc:
        evalue = str(exc.evalue).strip().splitlines()
        outcome = {"ok": False, "error": f"cell [{exc.exec_count}]: {exc.ename}: {evalue[0] if evalue else ''}"}
    except Exception as exc:  # the kernel died, papermill could not start it, ...: one line
        first = str(exc).strip().splitlines()
        outcome = {"ok": False, "error": f"{type(exc).__name__}: {first[0] if first else ''}"}
    outcome["seconds"] = time.perf_counter() - t0
    staging.write_atomic(Path(job.stage) / "outcome.json", json.dumps(outcome))
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1]))
