"""The measurement-error model of paper 000's searching phase (notebooks 01 and 02): what the
paper's hardware adds to a press of the simulator, fixed from datasheets and the paper's set-up
before any run.

A collection of the training grid is one *session*: the sensor is tared once, with the tool in
the air, and the grid is then pressed point by point in the paper's raster order, one point a
second, while the sensor's offset drifts. Every press carries

1. **F/T noise, the robot's vibration included**: white noise on every reading
   (:attr:`MeasurementErrors.noise_force_n`, :attr:`MeasurementErrors.noise_torque_nm`,
   per reading; the sensor model turns them into its per-sample figures);
2. **one tare per collection, with drift over the collection's duration**: the offset a press
   reads with is the tare's residual plus the random-walk drift since the tare
   (:attr:`MeasurementErrors.drift_force_n_per_sqrt_s`); press ``(Px, Py)`` happens at the time
   the paper's 101 x 101 raster at 0.2 mm reaches that node (``seconds_per_point`` each), so a
   coarser grid is a subset of the paper's session, drift included;
3. **a per-press tilt of the tool**: the arm's position repeatability, propagated to the tool's
   attitude through the arm's Jacobian (:func:`tilt_from_repeatability`);
4. **an error in the estimated hole centre**: the grid is laid out around a centre taught with
   the peg in the hole, where it can rest anywhere within its radial play, so every press
   happens at its commanded offset plus one error of the session, and is labelled by the
   commanded offset.

A search meets the same model: the sensor is tared at its start, drifts ``seconds_per_point``
per move, and every press has its own tilt (:class:`peginhole.control.search.SimProbe`).
``scale`` multiplies every term (0: the ideal measurement; 1: the model; 2: twice it).

Units: SI (m, N, N m, s, rad).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError
from peginhole.sim.arm3d import SimSpec
from peginhole.sim.ft_sensor import FTSensorSpec, filter_gain

MM = 1e-3  # [m/mm]
SENSOR_RATE_DT = SimSpec().physics_dt  # [s] sample period of the sensor model: the simulator's physics step
SENSOR_CUTOFF_HZ = FTSensorSpec().cutoff_hz  # [Hz] the sensor model's low-pass, its default


TERMS = {"noise": ("noise_force_n", "noise_torque_nm"),
         "drift": ("drift_force_n_per_sqrt_s", "drift_torque_nm_per_sqrt_s"),
         "tilt": ("tilt_x_rad", "tilt_y_rad"),
         "centre": ("centre_radius_mm",)}
"""The model's terms by name, each with its fields: F/T noise (its tare's residual with it), the
drift after the tare, the tilt per press, the hole-centre error."""


@dataclass(frozen=True)
class MeasurementErrors:
    """The measurement-error model; every default is the model's 1x value (module docstring)."""

    scale: float = 1.0
    """magnitude of every term below (0: ideal measurement, 1: the model, 2: twice it)"""
    noise_force_n: float = math.sqrt(2.0) / 16.0
    """[N] std of one force reading (Fx, Fy, Fz), robot vibration included: the ATI Mini45
    SI-145-5's resolution of 1/16 N (ATI's Mini45 datasheet) taken as the sensor's own std
    per reading, and the powered, servoing arm's vibration taken as large again in std (no
    datasheet gives it), sqrt(2)/16 = 0.088 N in all"""
    noise_torque_nm: float = math.sqrt(2.0) / 752.0
    """[N m] std of one moment reading (Mx, My, Mz), vibration included: the Mini45's
    1/752 N m resolution the same way, sqrt(2)/752 = 1.9e-3 N m"""
    drift_force_n_per_sqrt_s: float = 0.002
    """[N/sqrt(s)] random-walk drift of the force offset after the tare: the sensor model's
    figure (docs/sim3d.md; ATI publishes no drift figure for the Mini45 or the Net F/T),
    0.2 N over the paper's 2.8-hour collection"""
    drift_torque_nm_per_sqrt_s: float = 5e-5
    """[N m/sqrt(s)] random-walk drift of the moment offset: 5e-3 N m over the collection"""
    tare_readings: int = 10
    """readings averaged by the one tare of a session (the authors' code reads the Net F/T
    through NetFT's ``tare()``, the mean of 10 readings)"""
    seconds_per_point: float = 1.0
    """[s] real time per press of a collection or move of a search (lift, 0.2-0.5 mm move,
    approach at F_d / B_d = 6 mm/s, settle, read; the paper gives no duration)"""
    session_half_range_mm: float = 10.0
    """[mm] half width of the raster whose clock the drift follows (paper: +-10 mm)"""
    session_spacing_mm: float = 0.2
    """[mm] node spacing of that raster (paper: 0.2 mm, 101 x 101 points, row by row)"""
    tilt_x_rad: float = 2.6e-5
    """[rad] std of the tool's tilt about base x at a press: the arm's repeatability of
    +-0.1 mm (Franka Panda and UR5 datasheets, ISO 9283) as equal independent joint errors
    through the Panda's Jacobian at the press pose (:func:`tilt_from_repeatability`)"""
    tilt_y_rad: float = 7.0e-5
    """[rad] std of the tilt about base y the same way (2 um across the 30 mm face)"""
    centre_radius_mm: float = 0.5
    """[mm] the estimated hole centre lies uniformly within this radius of the true one: the
    centre is taught with the peg in the hole, which it fits with a 1 mm diametral clearance
    (paper: 1 mm), so anywhere within its 0.5 mm radial play"""

    def __post_init__(self) -> None:
        for name in ("scale", "noise_force_n", "noise_torque_nm", "drift_force_n_per_sqrt_s",
                     "drift_torque_nm_per_sqrt_s", "seconds_per_point", "tilt_x_rad", "tilt_y_rad",
                     "centre_radius_mm"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ParameterError(f"{name} = {v!r} must be a finite number >= 0")
        for name in ("session_half_range_mm", "session_spacing_mm"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ParameterError(f"{name} = {v!r} must be a finite number > 0")
        if isinstance(self.tare_readings, bool) or not isinstance(self.tare_readings, int) or self.tare_readings < 1:
            raise ParameterError(f"tare_readings = {self.tare_readings!r} must be an integer >= 1")

    def only(self, term: str) -> "MeasurementErrors":
        """This model with every term but ``term`` (one of :data:`TERMS`) set to zero, at the
        same scale: the error that term alone makes. The draws of a session do not change
        (every term's unit draws are made whatever its size), so ``only(t)`` of a seed carries
        exactly the ``t`` of that seed's full model."""
        if term not in TERMS:
            raise ParameterError(f"term = {term!r} must be one of {', '.join(TERMS)}")
        return dataclasses.replace(self, **{f: 0.0 for t, fields in TERMS.items() if t != term for f in fields})

    # ---------------------------------------------------------------- derived figures
    @property
    def reading_noise(self) -> np.ndarray:
        """``(6,)`` std of one reading [N, N m] at this scale."""
        return self.scale * np.array([self.noise_force_n] * 3 + [self.noise_torque_nm] * 3)

    @property
    def drift(self) -> np.ndarray:
        """``(6,)`` random-walk intensity [N/sqrt(s), N m/sqrt(s)] at this scale."""
        return self.scale * np.array([self.drift_force_n_per_sqrt_s] * 3 + [self.drift_torque_nm_per_sqrt_s] * 3)

    @property
    def tilt(self) -> np.ndarray:
        """``(2,)`` std of the per-press tilt about base x and y [rad] at this scale."""
        return self.scale * np.array([self.tilt_x_rad, self.tilt_y_rad])

    @property
    def centre_radius(self) -> float:
        """Radius [m] of the hole-centre error at this scale."""
        return self.scale * self.centre_radius_mm * MM

    def sensor_spec(self) -> FTSensorSpec | None:
        """The sensor model's figures for this scale (``None``: the ideal sensor, scale 0).

        The per-sample noise is the per-reading std divided by the low-pass filter's gain, so
        that one filtered sample (a reading) has the model's std; the per-episode offset of the
        sensor model is kept (a tare at the episode's start removes it, or a collection hands
        the episode its own offset).
        """
        if self.scale == 0:
            return None
        g = filter_gain(SENSOR_CUTOFF_HZ, SENSOR_RATE_DT)
        n, d = self.reading_noise / g, self.drift
        return FTSensorSpec(noise_force=float(n[0]), noise_torque=float(n[3]), drift_force=float(d[0]),
                            drift_torque=float(d[3]), cutoff_hz=SENSOR_CUTOFF_HZ)

    def press_times(self, xy: np.ndarray) -> np.ndarray:
        """Time [s] after the session's tare at which the paper's raster presses each offset
        ``(n, 2)`` [m] (row by row in y, x fastest, ``seconds_per_point`` a node)."""
        xy = np.atleast_2d(np.asarray(xy, float))
        h, s = self.session_half_range_mm * MM, self.session_spacing_mm * MM
        per_row = round(2 * h / s) + 1
        col, row = (xy[:, 0] + h) / s, (xy[:, 1] + h) / s
        return (row * per_row + col) * self.seconds_per_point

    # ---------------------------------------------------------------- one session
    def draw_session(self, rng: np.random.Generator, xy: np.ndarray) -> dict[str, np.ndarray]:
        """The error draws of one collection over commanded offsets ``xy`` (n, 2) [m].

        Returns ``centre_error`` (2,) [m] (the true position of a press is its commanded offset
        plus this), ``tilt`` (n, 2) [rad] about base x and y, ``offset`` (n, 6) [N, N m] (the
        sensor offset each press reads with: the tare's residual plus the drift since the tare)
        and ``time`` (n,) [s]. The draws are the unit draws times :attr:`scale`, so the same
        generator state gives the same errors, scaled, at every scale.
        """
        xy = np.atleast_2d(np.asarray(xy, float))
        n = len(xy)
        u, phi = rng.random(), rng.uniform(0.0, 2 * math.pi)
        centre = self.centre_radius * math.sqrt(u) * np.array([math.cos(phi), math.sin(phi)])
        tilt = rng.standard_normal((n, 2)) * self.tilt
        tare = rng.standard_normal(6) * self.reading_noise / math.sqrt(self.tare_readings)
        t = self.press_times(xy)
        order = np.argsort(t, kind="stable")
        dt = np.diff(np.concatenate([[0.0], np.maximum(t[order], 0.0)]))
        walk = np.cumsum(rng.standard_normal((n, 6)) * np.sqrt(dt)[:, None], axis=0) * self.drift
        offset = np.empty((n, 6))
        offset[order] = tare + walk
        return {"centre_error": centre, "tilt": tilt, "offset": offset, "time": t}

    def draw_tilt(self, rng: np.random.Generator) -> np.ndarray:
        """One press's tilt ``(2,)`` [rad] about base x and y."""
        return rng.standard_normal(2) * self.tilt

    def rows(self) -> list[dict]:
        """The model as table rows (term, value at this scale, source), for the notebook."""
        d, n = self.drift, self.reading_noise
        session = round(2 * self.session_half_range_mm / self.session_spacing_mm + 1) ** 2 * self.seconds_per_point
        return [
            {"term": "F/T noise per reading, vibration included", "value": f"{n[0]:.3f} N, {n[3]:.2e} N m",
             "source": "ATI Mini45 SI-145-5 resolution 1/16 N, 1/752 N m (sensor), doubled in variance "
                       "for the arm's vibration (no datasheet figure)"},
            {"term": "tare", "value": f"once per collection, mean of {self.tare_readings} readings "
                                      f"(residual {n[0] / math.sqrt(self.tare_readings):.3f} N)",
             "source": "the authors' code: one bias read per run, NetFT tare() = mean of 10 readings"},
            {"term": "drift after the tare (random walk)",
             "value": f"{d[0]:.4f} N/√s, {d[3]:.1e} N m/√s: {d[0] * math.sqrt(session):.2f} N, "
                      f"{d[3] * math.sqrt(session):.4f} N m over {session / 3600:.1f} h",
             "source": "the sensor model's figure (ATI gives none); the paper's 101 x 101 raster, "
                       f"{self.seconds_per_point:g} s a point"},
            {"term": "tool tilt per press (std about x, y)",
             "value": f"{self.tilt[0]:.1e}, {self.tilt[1]:.1e} rad",
             "source": "repeatability ±0.1 mm (Panda, UR5 datasheets, ISO 9283) through the arm's Jacobian"},
            {"term": "hole-centre error", "value": f"uniform within {self.centre_radius / MM:.2f} mm",
             "source": "centre taught with the peg in the hole: its 0.5 mm radial play (paper: 1 mm clearance)"},
        ]


def tilt_from_repeatability(jacobian: np.ndarray, repeatability: float, rng: np.random.Generator, *,
                            samples: int = 100_000) -> np.ndarray:
    """Std ``(3,)`` [rad] of the tool's attitude about base x, y, z when its position repeats to
    ``repeatability`` [m] (ISO 9283's RP: mean plus three standard deviations of the distance
    from the mean position), with equal independent joint errors.

    ``jacobian`` is the ``(6, n_joints)`` geometric Jacobian (linear rows first) of the point
    the repeatability is stated for (the flange). The joint error's std is found so that the
    Monte-Carlo RP (``samples`` draws from the caller's ``rng``) of the position equals
    ``repeatability``; the attitude's std follows from the angular rows.
    """
    J = np.asarray(jacobian, float)
    if J.ndim != 2 or J.shape[0] != 6:
        raise ParameterError(f"jacobian must have shape (6, n_joints), got {J.shape}")
    if not (math.isfinite(repeatability) and repeatability > 0):
        raise ParameterError(f"repeatability = {repeatability!r} must be a finite number > 0 [m]")
    z = rng.standard_normal((int(samples), J.shape[1]))
    dist = np.linalg.norm(z @ J[:3].T, axis=1)
    sigma_q = repeatability / (dist.mean() + 3 * dist.std())
    return sigma_q * np.sqrt(np.sum(J[3:] ** 2, axis=1))


__all__ = ["TERMS", "MeasurementErrors", "tilt_from_repeatability"]
