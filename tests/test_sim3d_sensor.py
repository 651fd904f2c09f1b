"""The F/T sensor model: ideal when switched off, seeded noise/bias/low-pass, tare."""

import math

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.sim.ft_sensor import FTSensorModel, FTSensorSpec

W = np.array([1.0, -2.0, 10.0, 0.1, -0.05, 0.01])


def test_noise_off_converges_to_truth_through_the_filter():
    s = FTSensorModel(FTSensorSpec(), 1e-3, enabled=False, rng=np.random.default_rng(0))
    s.reset(np.zeros(6))
    for _ in range(50):
        y = s.update(W)
    np.testing.assert_allclose(y, W, rtol=1e-9, atol=1e-12)


def test_low_pass_step_response_has_the_stated_cutoff():
    spec = FTSensorSpec(cutoff_hz=50.0)
    s = FTSensorModel(spec, 1e-4, enabled=False, rng=np.random.default_rng(0))
    s.reset(np.zeros(6))
    tau = 1 / (2 * math.pi * 50.0)
    n = int(round(tau / 1e-4))
    for _ in range(n):
        y = s.update(np.ones(6))
    assert y[0] == pytest.approx(1 - math.exp(-1), abs=0.01)


def test_noise_statistics_and_seeded_determinism():
    spec = FTSensorSpec(cutoff_hz=0.0, drift_force=0.0, drift_torque=0.0)
    a = FTSensorModel(spec, 1e-3, enabled=True, rng=np.random.default_rng(7))
    b = FTSensorModel(spec, 1e-3, enabled=True, rng=np.random.default_rng(7))
    for s in (a, b):
        s.reset(np.zeros(6))
        s.tare(np.array([s.bias]))  # a perfect tare, to look at the noise alone
    ya = np.array([a.update(W) for _ in range(4000)])
    yb = np.array([b.update(W) for _ in range(4000)])
    np.testing.assert_array_equal(ya, yb)
    sd = ya.std(axis=0)
    assert sd[:3] == pytest.approx([spec.noise_force] * 3, rel=0.1)
    assert sd[3:] == pytest.approx([spec.noise_torque] * 3, rel=0.1)
    np.testing.assert_allclose(ya.mean(axis=0), W, atol=5 * spec.noise_force / math.sqrt(4000))


def test_tare_removes_the_episode_bias_up_to_the_noise():
    spec = FTSensorSpec(bias_force=2.0)
    s = FTSensorModel(spec, 1e-3, enabled=True, rng=np.random.default_rng(3))
    s.reset(np.zeros(6))
    assert np.max(np.abs(s.bias[:3])) > 0.2  # a real offset was drawn
    raws = [s.raw(np.zeros(6)).copy() for _ in range(200)]
    s.tare(np.array(raws[-spec.tare_samples:]))
    after = np.array([s.update(np.zeros(6)) for _ in range(500)])
    assert np.all(np.abs(after.mean(axis=0)[:3]) < 0.05)


def test_bad_spec_raises():
    with pytest.raises(ParameterError, match="noise_force"):
        FTSensorSpec(noise_force=-1.0)
