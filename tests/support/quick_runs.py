"""Quick reproduce runs of the notebooks for the tests: ``python -m peginhole reproduce --quick`` in
a subprocess, into its own build directory and with its own temporary directory."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path


def notebook_jobs() -> int:
    """``--jobs`` of the tests' quick runs: the cores shared out among pytest's workers, so that
    pytest workers x processes per notebook stays within the cores (``make test`` runs
    ``pytest -n 2``: one process per notebook on a 2-core machine)."""
    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    return max(1, (os.cpu_count() or 1) // workers)


@dataclass(frozen=True)
class QuickRun:
    """One ``python -m peginhole reproduce --quick`` into its own build directory."""

    build: Path
    """its notebooks/, results/ and cache/"""
    returncode: int
    output: str
    """its stdout and stderr"""
    temp_left: tuple[str, ...]
    """what the run left in its temporary directory (``TMPDIR``: ``<build>/tmp``, empty before)"""

    @property
    def claims(self) -> dict:
        return json.loads((self.build / "results" / "claims.json").read_text())

    def claims_of(self, key: str) -> str:
        """Notebook ``key``'s claim entries and run parameters in ``claims.json``, as canonical JSON."""
        return claims_of(self.claims, key)


def claims_of(merged: dict, key: str) -> str:
    """Notebook ``key``'s claim entries and run parameters in a ``claims.json``, as canonical JSON."""
    stems = [stem for stem in merged["runs"] if stem.startswith(key)]
    return json.dumps({"runs": {s: merged["runs"][s] for s in stems},
                       "claims": {c: e for c, e in merged["claims"].items() if e["notebook"] == key}},
                      sort_keys=True)


def reproduce_quick(build: Path, *args: str, timeout: float = 1800) -> QuickRun:
    """A quick reproduce (``--quick --quiet``, :func:`notebook_jobs` unless ``args`` set ``--jobs``)
    into ``build``, with its own temporary directory."""
    tmp = build / "tmp"
    tmp.mkdir(parents=True)
    jobs = [] if "--jobs" in args else ["--jobs", str(notebook_jobs())]
    out = subprocess.run([sys.executable, "-m", "peginhole", "reproduce", "--quick", "--quiet", *jobs,
                          "--build-dir", str(build), *args], capture_output=True, text=True, timeout=timeout,
                         env={**os.environ, "TMPDIR": str(tmp)})
    left = tuple(sorted(os.listdir(tmp)))
    return QuickRun(build, out.returncode, out.stdout + out.stderr, left)


def digest(files) -> dict[str, str]:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}


@dataclass(frozen=True)
class QuickBuild(QuickRun):
    """The session's quick build, with what it did to the repository."""

    committed_changed: tuple[str, ...] = ()
    """committed notebooks whose bytes the run changed"""
    results_changed: tuple[str, ...] = ()
    """files under results/ the run added, removed or changed"""


QUICK_PARTS = {"a": ("00", "03"), "b": ("01", "02", "04")}
"""The session's quick build in two parts of about equal cost (each notebook's quick time inside
make test is in the README), each built by the first test worker that needs it, so that the two
workers build them at the same time; part b's worker then reruns notebook 04 on a Dask cluster
(tests/test_cluster.py)."""


@dataclass(frozen=True)
class QuickCollection:
    """The whole collection at its quick budgets, from the parts of :data:`QUICK_PARTS`."""

    parts: tuple[QuickBuild, ...]

    @property
    def claims(self) -> dict:
        """``claims.json`` of the whole collection: each claim from the part that ran its notebook."""
        merged: dict = {"runs": {}, "claims": {}}
        for part in self.parts:
            own = part.claims
            merged["runs"].update(own["runs"])
            keys = {stem.split("_")[0] for stem in own["runs"]}
            for cid, entry in own["claims"].items():
                if entry["notebook"] in keys or cid not in merged["claims"]:
                    merged["claims"][cid] = entry
        return merged

    @property
    def reports(self) -> list[str]:
        return [(p.build / "results" / "REPORT.md").read_text() for p in self.parts]

    def _union(self, name: str) -> tuple[str, ...]:
        return tuple(sorted({f for p in self.parts for f in getattr(p, name)}))

    @property
    def committed_changed(self) -> tuple[str, ...]:
        return self._union("committed_changed")

    @property
    def results_changed(self) -> tuple[str, ...]:
        return self._union("results_changed")

    @property
    def temp_left(self) -> tuple[str, ...]:
        return self._union("temp_left")
