"""The Dask backend: addresses checked at the boundary in one line, the environment variable
picked up by the runner and by Run, seeds mapped on a cluster in order, and a quick notebook run
on a two-worker LocalCluster giving byte-identical claims to the session's local quick build (the
part of it with that notebook)."""

import json
import os
import subprocess
import sys

import pytest

distributed = pytest.importorskip("distributed")

from peginhole import cluster  # noqa: E402
from peginhole.config import NotebookConfig  # noqa: E402
from peginhole.run import Run  # noqa: E402
from peginhole.runner import RunnerError, make_plan  # noqa: E402
from support.quick_runs import reproduce_quick  # noqa: E402

REFUSED = "tcp://127.0.0.1:1"  # nothing listens on port 1


@pytest.fixture(scope="module")
def threads_cluster(tmp_path_factory):
    """A one-process cluster (threads): cheap, for the API checks."""
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0",
                                  local_directory=str(tmp_path_factory.mktemp("dask"))) as lc:
        yield lc.scheduler_address


def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "peginhole", "reproduce", "--only", "03", "--quick", *args],
                          capture_output=True, text=True, env=env, timeout=120)


@pytest.mark.parametrize("address, reason", [
    (REFUSED, "cannot reach a Dask scheduler"),
    ("nonsense", "not a scheduler address"),
    ("http://127.0.0.1:8786", "unknown address scheme 'http'"),
])
def test_a_bad_scheduler_address_is_one_line_naming_it(address, reason):
    out = _cli("--scheduler", address)
    assert out.returncode == 2
    err = out.stderr.strip().splitlines()
    assert len(err) == 1, out.stderr
    assert err[0].startswith(f"error: --scheduler {address!r}: {reason}"), err[0]


def test_the_environment_variable_is_the_default_and_named_in_errors(monkeypatch, threads_cluster):
    env = {**os.environ, cluster.SCHEDULER_ENV: REFUSED}
    out = _cli(env=env)
    assert out.returncode == 2
    assert out.stderr.strip() == (f"error: {cluster.SCHEDULER_ENV} {REFUSED!r}: cannot reach a Dask "
                                  "scheduler (Connection refused)")
    monkeypatch.setenv(cluster.SCHEDULER_ENV, threads_cluster)
    assert make_plan(only=["03"], quick=True).scheduler == threads_cluster
    with pytest.raises(RunnerError, match=r"^--scheduler 'tcp://127.0.0.1:1': cannot reach"):
        make_plan(only=["03"], quick=True, scheduler=REFUSED)  # an explicit --scheduler wins
    monkeypatch.setenv(cluster.SCHEDULER_ENV, "")
    assert make_plan(only=["03"], quick=True).scheduler is None  # empty: this machine


def _where(seed, offset):
    return seed * seed + offset[0], distributed.get_worker().address


def test_run_sends_seeds_to_the_cluster_in_order(monkeypatch, tmp_path, threads_cluster):
    cfg = NotebookConfig.create(out_dir=str(tmp_path), cache_dir=str(tmp_path / "c"))
    monkeypatch.setenv(cluster.SCHEDULER_ENV, threads_cluster)
    run = Run("01_search_mlp", cfg)
    assert run.scheduler == threads_cluster
    out = run.map_seeds(_where, [3, 1, 2], offset=[1])  # a list: shared, sent once
    assert [v for v, _ in out] == [10, 2, 5]
    assert all(addr.startswith("inproc://") or addr.startswith("tcp://") for _, addr in out)
    monkeypatch.setenv(cluster.SCHEDULER_ENV, REFUSED)
    with pytest.raises(cluster.SchedulerError, match=r"^PEGINHOLE_SCHEDULER 'tcp://127.0.0.1:1': cannot reach"):
        Run("01_search_mlp", cfg)


def test_a_failing_seed_raises_its_own_error(threads_cluster):
    with pytest.raises(ZeroDivisionError):
        cluster.map_calls(threads_cluster, lambda seed: 1 / seed, [{"seed": 1}, {"seed": 0}])


def _notebook_like(address):
    """A task that, like a notebook run on the cluster, waits for seed tasks on the same cluster."""
    with cluster.worker_slot_released():
        return cluster.map_calls(address, _double, [{"seed": s} for s in range(3)])


def _double(seed):
    return 2 * seed


def test_a_task_waiting_for_its_seeds_does_not_hold_the_only_worker_thread(tmp_path):
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0",
                                  local_directory=str(tmp_path)) as lc:
        task = cluster.connect(lc.scheduler_address).submit(_notebook_like, lc.scheduler_address)
        assert task.result(timeout=60) == [0, 2, 4]  # without secede: a timeout (one thread, taken)


CLUSTER_NOTEBOOK, SEED_TASK = "04", "train_and_evaluate_seed"
"""the notebook run again on the cluster (the shortest quick run, README) and a function its seeds
run"""


@pytest.mark.notebooks
@pytest.mark.xdist_group("notebooks_b")
def test_a_quick_notebook_on_a_two_worker_cluster_gives_the_claims_of_the_local_build(quick_part_b, tmp_path):
    """The notebook and its seeds run as tasks on two worker processes (one thread each, so the seeds
    are spread over both); its claims are byte-identical to the session's local build, where the seeds
    ran one after another in the notebook's own process. This is also the test that the same
    parameters and seeds give byte-identical claims: a second run, in other processes and another
    order, of a notebook whose every per-seed value is compared bit for bit."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  silence_logs=50, local_directory=str(tmp_path / "dask")) as lc:
        run = reproduce_quick(tmp_path / "build", "--only", CLUSTER_NOTEBOOK, "--scheduler", lc.scheduler_address,
                              timeout=900)
        ran = set(lc.scheduler.task_prefixes)
    assert run.returncode == 0, run.output
    assert "on the Dask cluster at" in run.output
    assert {"execute", SEED_TASK} <= ran, ran  # the notebook (_execute) and its seeds ran there
    assert not run.temp_left, run.temp_left
    first = quick_part_b.claims_of(CLUSTER_NOTEBOOK)
    assert json.loads(first)["claims"], f"notebook {CLUSTER_NOTEBOOK} recorded nothing to compare"
    assert run.claims_of(CLUSTER_NOTEBOOK) == first
