import random

import numpy as np
import pytest
import torch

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
