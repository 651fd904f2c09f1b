"""A seeded model of a 6-axis wrist force/torque sensor: bias, drift, noise, low-pass, tare.

The default figures are of the order of an ATI Mini45 (SI-145-5) behind a NetBox, read at
1 kHz: resolution about 1/16 N in force and 1/752 Nm in torque. We model the noise as white
Gaussian at the physics rate with the standard deviations below, an offset (bias) drawn per
episode that a tare at reset removes up to the noise of its averaging window, a slow
random-walk drift, and the sensor's first-order low-pass filter. These are modelling
choices, not a calibration of a particular sensor; ``docs/sim3d.md`` lists them. The
measurement-error model of the search (notebooks 01 and 02) sets its own figures
(:class:`peginhole.control.measurement.MeasurementErrors`), hands an episode the offset a
collection's single tare has left (``reset(..., offset=...)``) and lets the drift run on
over the real time between presses (:meth:`FTSensorModel.idle`).

The model is pure (no simulator inside): it is fed the true wrench each physics step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError


@dataclass(frozen=True)
class FTSensorSpec:
    """Figures of the modelled sensor (forces [N], torques [Nm])."""

    noise_force: float = 0.06  # [N] std per sample, each force axis
    noise_torque: float = 0.0015  # [Nm] std per sample, each torque axis
    bias_force: float = 1.0  # [N] std of the per-episode offset (removed by tare)
    bias_torque: float = 0.03  # [Nm] std of the per-episode offset (removed by tare)
    drift_force: float = 0.002  # [N/sqrt(s)] random-walk drift intensity
    drift_torque: float = 5e-5  # [Nm/sqrt(s)] random-walk drift intensity
    cutoff_hz: float = 200.0  # [Hz] first-order low-pass; 0 disables the filter
    tare_samples: int = 32  # samples averaged by a tare

    def __post_init__(self) -> None:
        for name in ("noise_force", "noise_torque", "bias_force", "bias_torque",
                     "drift_force", "drift_torque", "cutoff_hz"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v >= 0 and math.isfinite(v)):
                raise ParameterError(f"{name} = {v!r} must be a finite number >= 0")
        if self.tare_samples < 1:
            raise ParameterError(f"tare_samples = {self.tare_samples!r} must be >= 1")


def filter_gain(cutoff_hz: float, dt: float) -> float:
    """Std of one sample of the first-order low-pass ``y += a (x - y)`` per unit std of white
    noise at its input, ``sqrt(a / (2 - a))`` with ``a = dt / (RC + dt)`` (1 without a filter)."""
    if cutoff_hz == 0:
        return 1.0
    a = dt / (1.0 / (2 * math.pi * cutoff_hz) + dt)
    return math.sqrt(a / (2 - a))


class FTSensorModel:
    """Noise + bias + drift + low-pass of a 6-axis F/T sensor, with tare.

    Args:
        spec: the sensor's figures.
        dt: sample period [s] (the physics step).
        enabled: ``False`` gives the ideal sensor (no noise, bias or drift; filter kept).
        rng: the owner's ``np.random.Generator`` (the env's ``np_random``).
    """

    def __init__(self, spec: FTSensorSpec, dt: float, *, enabled: bool, rng: np.random.Generator):
        if not dt > 0:
            raise ParameterError(f"dt = {dt!r} must be > 0")
        self.spec = spec
        self.dt = float(dt)
        self.enabled = bool(enabled)
        self.rng = rng
        self._noise = np.array([spec.noise_force] * 3 + [spec.noise_torque] * 3)
        self._drift = np.array([spec.drift_force] * 3 + [spec.drift_torque] * 3) * math.sqrt(dt)
        # first-order low-pass y += a (x - y), a = dt / (RC + dt)
        self._alpha = 1.0 if spec.cutoff_hz == 0 else dt / (1.0 / (2 * math.pi * spec.cutoff_hz) + dt)
        self.reset(np.zeros(6))

    def reset(self, true_wrench: np.ndarray, offset: np.ndarray | None = None) -> None:
        """New episode: start the filter at the current wrench, clear the tare.

        Without ``offset`` a fresh offset is drawn (the episode's owner then tares it away);
        with ``offset`` (6,) [N, N m] the sensor carries exactly that offset and is not to be
        tared: what an earlier tare and the drift since then have left (a collection's one
        tare, :class:`peginhole.control.measurement.MeasurementErrors`).
        """
        s = self.spec
        if offset is not None:
            self.bias = np.array(offset, float).reshape(6)
        elif self.enabled:
            sd = np.array([s.bias_force] * 3 + [s.bias_torque] * 3)
            self.bias = self.rng.normal(0.0, 1.0, 6) * sd
        else:
            self.bias = np.zeros(6)
        self._y = np.asarray(true_wrench, float) + self.bias
        self.tare_offset = np.zeros(6)

    def idle(self, seconds: float) -> None:
        """Let the drift run for ``seconds`` [s] without samples (the real time between two
        readings that the simulation does not step through, e.g. a robot's move)."""
        if not (math.isfinite(seconds) and seconds >= 0):
            raise ParameterError(f"seconds = {seconds!r} must be a finite number >= 0")
        if self.enabled and seconds > 0:
            step = self._drift * math.sqrt(seconds / self.dt)
            drift = step * self.rng.normal(0.0, 1.0, 6)
            self.bias = self.bias + drift
            self._y = self._y + drift

    def raw(self, true_wrench: np.ndarray) -> np.ndarray:
        """One sample of the filtered reading before tare (advances drift and filter)."""
        x = np.asarray(true_wrench, float)
        if self.enabled:
            z = self.rng.normal(0.0, 1.0, 12)  # one draw: the same numbers as two draws of six
            self.bias = self.bias + self._drift * z[:6]
            x = x + self.bias + self._noise * z[6:]
        else:
            x = x + self.bias
        self._y = self._y + self._alpha * (x - self._y)
        return self._y

    def update(self, true_wrench: np.ndarray) -> np.ndarray:
        """One sample of the tared reading [N, N, N, Nm, Nm, Nm]."""
        return self.raw(true_wrench) - self.tare_offset

    def tare(self, samples: np.ndarray) -> None:
        """Zero the sensor on the mean of ``samples`` (raw readings, shape (k, 6))."""
        self.tare_offset = np.mean(np.atleast_2d(samples), axis=0)

    @property
    def value(self) -> np.ndarray:
        """Latest tared reading."""
        return self._y - self.tare_offset
