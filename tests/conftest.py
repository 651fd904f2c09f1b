"""Shared fixtures.

- No GUI backend anywhere in the tests, and one BLAS thread per process (notebook kernels and loky
  workers inherit both).
- A temporary directory of this test process: for the whole session ``TMPDIR`` and
  ``tempfile.gettempdir()`` point to a folder under pytest's own ``basetemp``, so every library's
  temporary files land there instead of the system's ``/tmp`` (shared with other users). Each test
  must leave it as it found it: a test that leaves something there (a log folder, a scratch
  directory) errors at its teardown with the names; what a wider-scoped fixture leaves is reported
  at the end of the session. Dask's scratch space (every ``LocalCluster`` makes one, whatever its
  ``local_directory``) and torch's compiler cache (``TORCHINDUCTOR_CACHE_DIR``) have folders of
  their own beside it.
- ``quick_build``: the one quick reproduce of the whole collection of a test session, in two parts
  that the two test workers build at the same time (see :func:`_quick_part`).
"""

from __future__ import annotations

import fcntl
import gc
import json
import os
import sys
import tempfile
from pathlib import Path

import pytest

from support.quick_runs import QUICK_PARTS, QuickBuild, QuickCollection, digest, reproduce_quick

os.environ.setdefault("MPLBACKEND", "Agg")
# One BLAS/OpenMP thread per process (set before numpy loads; inherited by the notebook kernels): the
# tests run in parallel processes, and a second BLAS thread spinning on a busy core makes small matrix
# work many times slower (sklearn's MLP of test_direction_mlp: 17 s of CPU instead of 1 s).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def pytest_collection_modifyitems(items):
    """The quick runs of the notebooks first: they are the longest chains of the session (each
    xdist worker starts with one part of the quick build, then takes the rest)."""
    items.sort(key=lambda item: item.get_closest_marker("notebooks") is None)


# ----------------------------------------------------------------------------- temporary files
def _entries(path: Path) -> set[str]:
    return set(os.listdir(path))


@pytest.fixture(scope="session", autouse=True)
def temp_dir(tmp_path_factory):
    """This process's temporary directory (module docstring); checked empty at the session's end."""
    path = tmp_path_factory.mktemp("tmpdir")
    saved_env, saved = os.environ.get("TMPDIR"), tempfile.tempdir
    os.environ["TMPDIR"] = tempfile.tempdir = str(path)
    dask_dir = str(tmp_path_factory.mktemp("dask-temp"))
    os.environ["DASK_TEMPORARY_DIRECTORY"] = dask_dir  # read when dask is imported (also by subprocesses)
    if "dask" in sys.modules:  # imported while the test modules were collected
        sys.modules["dask"].config.set({"temporary-directory": dask_dir})
    # torch's determinism switch creates its compiler cache folder, by default in the temp dir; a
    # test that reaches it before any seed_everything (which sets it) would leave it there
    os.environ["TORCHINDUCTOR_CACHE_DIR"] = str(tmp_path_factory.mktemp("torch-cache"))
    yield path
    if saved_env is None:
        del os.environ["TMPDIR"]
    else:
        os.environ["TMPDIR"] = saved_env
    tempfile.tempdir = saved
    gc.collect()
    left = sorted(_entries(path))
    if left:
        pytest.fail(f"left in the temporary directory by a module- or session-scoped fixture: {left}",
                    pytrace=False)


@pytest.fixture(autouse=True)
def _test_leaves_the_temp_dir_as_found(temp_dir):
    before = _entries(temp_dir)
    yield
    new = _entries(temp_dir) - before
    if new:  # an object that owns a TemporaryDirectory removes it when it is collected
        gc.collect()
        new = _entries(temp_dir) - before
    if new:
        pytest.fail(f"the test left files in the temporary directory ({tempfile.gettempdir()}): "
                    f"{sorted(new)}", pytrace=False)


# ----------------------------------------------------------------------------- quick notebook runs
def _repository_state() -> tuple[dict[str, str], dict[str, str]]:
    from peginhole import paths
    from peginhole.runner import discover

    return digest(discover().values()), digest(p for p in paths.RESULTS_DIR.rglob("*") if p.is_file())


def _changed(before: dict[str, str], after: dict[str, str]) -> tuple[str, ...]:
    return tuple(sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k)))


def _quick_part(tmp_path_factory, part: str) -> QuickBuild:
    """Part ``part`` of the collection (:data:`QUICK_PARTS`) at its quick budgets, run once per test
    session.

    Under xdist every worker has its own session, so the build lives in the run's shared
    ``basetemp`` behind a file lock: whichever worker needs it first builds it, any other reads
    the recorded outcome; module order and xdist grouping cannot run it twice.
    """
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the controller's basetemp, shared by this run's workers
    build, outcome = root / f"quick_build_{part}", root / f"quick_build_{part}.json"
    with open(root / f"quick_build_{part}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not outcome.exists():
            committed, results = _repository_state()
            run = reproduce_quick(build, "--only", *QUICK_PARTS[part])
            committed_after, results_after = _repository_state()
            outcome.write_text(json.dumps({
                "returncode": run.returncode, "output": run.output, "temp_left": run.temp_left,
                "committed_changed": _changed(committed, committed_after),
                "results_changed": _changed(results, results_after)}))
    done = json.loads(outcome.read_text())
    quick = QuickBuild(build, done["returncode"], done["output"], tuple(done["temp_left"]),
                       tuple(done["committed_changed"]), tuple(done["results_changed"]))
    assert quick.returncode == 0, quick.output
    return quick


@pytest.fixture(scope="session")
def quick_part_a(tmp_path_factory) -> QuickBuild:
    """Notebooks 00 and 03 at their quick budgets (:func:`_quick_part`)."""
    return _quick_part(tmp_path_factory, "a")


@pytest.fixture(scope="session")
def quick_part_b(tmp_path_factory) -> QuickBuild:
    """Notebooks 01, 02 and 04 at their quick budgets (:func:`_quick_part`)."""
    return _quick_part(tmp_path_factory, "b")


@pytest.fixture(scope="session")
def quick_build(quick_part_a, quick_part_b) -> QuickCollection:
    """The whole collection at its quick budgets: the two parts, built by whichever workers need
    them first (tests/test_notebooks.py starts one on each worker)."""
    return QuickCollection((quick_part_a, quick_part_b))
