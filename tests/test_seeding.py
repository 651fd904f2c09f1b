import random

import numpy as np
import pytest
import torch

from peginhole import jobs, seeding
from peginhole.seeding import seed_everything, spawn_seeds


def _draws(seed):
    rng = seed_everything(seed)
    return (rng.random(5).tolist(), np.random.rand(3).tolist(), random.random(),
            torch.rand(3).tolist())


def test_same_seed_same_draws_everywhere():
    assert _draws(7) == _draws(7)


def test_different_seeds_differ():
    a, b = _draws(1), _draws(2)
    assert all(x != y for x, y in zip(a, b))


def test_torch_is_single_threaded_and_deterministic():
    seed_everything(0)
    assert torch.get_num_threads() == 1
    assert torch.are_deterministic_algorithms_enabled()


@pytest.mark.parametrize("bad", [-1, 1.5, "3", True])
def test_bad_seed_is_rejected(bad):
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        seed_everything(bad)


def test_spawn_seeds_reproducible_and_distinct():
    s = spawn_seeds(123, 8)
    assert s == spawn_seeds(123, 8)
    assert len(set(s)) == 8
    assert s != spawn_seeds(124, 8)


def test_blas_kernels_are_pinned_only_on_a_cpu_that_has_them_and_never_over_the_users_choice(tmp_path):
    assert seeding.pinned_kernels_env({}, {"avx2", "fma", "sse2"}) == {"OPENBLAS_CORETYPE": "Haswell"}
    assert seeding.pinned_kernels_env({}, {"avx", "sse2"}) == {}  # Haswell kernels would crash there
    assert seeding.pinned_kernels_env({"OPENBLAS_CORETYPE": "Zen"}, {"avx2", "fma"}) == {}
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nflags\t\t: fpu sse2 avx2 fma\n")
    assert seeding.cpu_flags(info) == {"fpu", "sse2", "avx2", "fma"}
    assert seeding.cpu_flags(tmp_path / "none") == set()



def test_a_notebook_job_process_starts_with_the_pinned_kernels(tmp_path, monkeypatch):
    seen = {}

    class Started(Exception):
        pass

    def popen(args, env, **kw):  # the job's process is not started: only its environment is read
        seen.update(env)
        raise Started

    monkeypatch.delenv("OPENBLAS_CORETYPE", raising=False)
    monkeypatch.setattr(seeding, "cpu_flags", lambda: {"avx2", "fma"})
    monkeypatch.setattr(jobs.subprocess, "Popen", popen)
    nb = tmp_path / "90_x.ipynb"
    nb.write_text("{}")
    with pytest.raises(Started):
        jobs.run(jobs.Job("90", str(nb), str(tmp_path / "stage"), str(tmp_path / "results"), log=False))
    assert seen["OPENBLAS_CORETYPE"] == seeding.BLAS_CORE
