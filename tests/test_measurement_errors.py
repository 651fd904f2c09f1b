"""The measurement-error model of the search (paper 000): each term, its scale, and that the
collection and the sensor carry it as stated (one tare per collection, drift since the tare,
a tilt per press the arm holds, the press moved by the hole-centre error but labelled by its
commanded offset)."""

import math

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control import collection
from peginhole.control import force_loop as fl
from peginhole.control.measurement import MeasurementErrors, tilt_from_repeatability
from peginhole.envs.insert import search_env
from peginhole.experiments import measurement_sensitivity
from peginhole.learn import direction_mlp as dm
from peginhole.sim.ft_sensor import FTSensorModel, FTSensorSpec

MM = 1e-3  # [m]
PAPER_GRID = dm.grid_offsets(10 * MM, 0.2 * MM)


def test_drift_accumulates_over_a_collection():
    """Over the paper's 101 x 101 raster (one press a second) a session's sensor offset is the
    tare's residual plus a random walk since the tare: its variance grows linearly with the
    press's time, to 0.2 N (force) after the 10 201 s of the whole grid."""
    errors = MeasurementErrors()
    nodes = PAPER_GRID[[0, 5100, 10200]]  # first, middle and last press of the raster
    t = errors.press_times(nodes)
    np.testing.assert_allclose(t, [0.0, 5100.0, 10200.0])
    rng = np.random.default_rng(0)
    offsets = np.array([errors.draw_session(rng, nodes)["offset"] for _ in range(3000)])  # (sessions, 3, 6)
    tare = errors.reading_noise / math.sqrt(errors.tare_readings)
    expect = np.sqrt(tare ** 2 + errors.drift ** 2 * t[:, None])
    np.testing.assert_allclose(offsets.std(axis=0), expect, rtol=0.06)
    assert offsets[:, 2, 0].std() == pytest.approx(0.2, rel=0.06)  # [N] after the whole grid
    # the drift's increments are independent: first-to-middle and middle-to-last uncorrelated
    a, b = offsets[:, 1] - offsets[:, 0], offsets[:, 2] - offsets[:, 1]
    assert abs(np.corrcoef(a[:, 0], b[:, 0])[0, 1]) < 0.08


def test_a_coarser_grid_is_a_subset_of_the_papers_session():
    """A press's time is its node's time in the paper's raster, whatever the grid's spacing."""
    errors = MeasurementErrors()
    coarse = dm.grid_offsets(10 * MM, 0.5 * MM)
    fine_index = {tuple(np.round(p / MM, 6)): i for i, p in enumerate(PAPER_GRID)}
    on_both = [p for p in coarse if tuple(np.round(p / MM, 6)) in fine_index]
    assert len(on_both) == 21 * 21
    t_coarse = errors.press_times(np.array(on_both))
    t_fine = np.array([fine_index[tuple(np.round(p / MM, 6))] for p in on_both]) * errors.seconds_per_point
    np.testing.assert_allclose(t_coarse, t_fine, atol=1e-6)


def test_a_tare_removes_only_the_offset_at_its_time():
    """Tared once, the sensor reads zero at the tare; after a while without samples it reads the
    drift since the tare and nothing else (noise and filter off, to see the offset alone)."""
    spec = FTSensorSpec(noise_force=0.0, noise_torque=0.0, drift_force=0.01, drift_torque=1e-4, cutoff_hz=0.0)
    s = FTSensorModel(spec, 1e-3, enabled=True, rng=np.random.default_rng(1))
    s.reset(np.zeros(6))
    s.tare(np.array([s.raw(np.zeros(6)).copy()]))
    at_tare = s.bias.copy()
    np.testing.assert_allclose(s.value, 0.0, atol=1e-15)
    s.idle(3600.0)
    reading = s.update(np.zeros(6)).copy()
    np.testing.assert_allclose(reading, s.bias - at_tare, atol=1e-15)
    assert np.all(np.abs(reading[:3]) > 1e-3)  # an hour's drift is not removed by the old tare
    # a second tare removes the offset at its own time only: the next sample reads one step's drift
    s.tare(np.array([s.raw(np.zeros(6)).copy()]))
    at_second = s.bias.copy()
    np.testing.assert_allclose(s.value, 0.0, atol=1e-15)
    np.testing.assert_allclose(s.update(np.zeros(6)), s.bias - at_second, atol=1e-15)


def test_an_episode_handed_an_offset_reads_with_it_and_is_not_tared():
    """The env's reset tares the sensor, unless it is handed the offset an earlier tare left."""
    env = search_env(sensor=None)  # the ideal sensor: the offset alone
    try:
        offset = np.array([0.3, -0.2, 0.1, 0.004, -0.003, 0.001])
        _, info = env.reset(seed=0, options={"offset_mm": (5.0, 5.0), "tilt_deg": (0.0, 0.0), "sensor_offset": offset})
        np.testing.assert_allclose(info["wrench"], offset, atol=1e-6)  # in the air: the offset alone
        _, info = env.reset(seed=0, options={"offset_mm": (5.0, 5.0), "tilt_deg": (0.0, 0.0)})
        np.testing.assert_allclose(info["wrench"], 0.0, atol=1e-6)
        with pytest.raises(ParameterError, match="sensor_offset"):
            env.reset(seed=0, options={"sensor_offset": [0.1, 0.2]})
    finally:
        env.close()


def test_the_sensor_spec_gives_each_reading_the_models_noise():
    errors = MeasurementErrors()
    spec = errors.sensor_spec()
    s = FTSensorModel(FTSensorSpec(**{**spec.__dict__, "bias_force": 0.0, "bias_torque": 0.0, "drift_force": 0.0,
                                      "drift_torque": 0.0}), 1e-3, enabled=True, rng=np.random.default_rng(2))
    s.reset(np.zeros(6))
    y = np.array([s.update(np.zeros(6)).copy() for _ in range(60000)])[100::8]  # one reading per 8 ms period
    np.testing.assert_allclose(y.std(axis=0), errors.reading_noise, rtol=0.05)
    assert errors.reading_noise[0] == pytest.approx(math.sqrt(2) / 16)  # Mini45 resolution, vibration doubling the variance
    assert MeasurementErrors(scale=0.0).sensor_spec() is None


def test_scale_multiplies_every_term_of_the_same_draws():
    xy = dm.grid_offsets(2 * MM, 1 * MM)
    one = MeasurementErrors().draw_session(np.random.default_rng(5), xy)
    two = MeasurementErrors(scale=2.0).draw_session(np.random.default_rng(5), xy)
    zero = MeasurementErrors(scale=0.0).draw_session(np.random.default_rng(5), xy)
    for key in ("centre_error", "tilt", "offset"):
        np.testing.assert_allclose(two[key], 2 * one[key], rtol=1e-12, atol=1e-18)
        np.testing.assert_array_equal(zero[key], 0.0)
    np.testing.assert_allclose(MeasurementErrors(scale=0.5).reading_noise, 0.5 * MeasurementErrors().reading_noise)


def test_the_hole_centre_error_is_uniform_within_the_radial_play():
    errors = MeasurementErrors()
    rng = np.random.default_rng(3)
    e = np.array([errors.draw_session(rng, np.zeros((1, 2)))["centre_error"] for _ in range(20000)])
    r = np.hypot(*e.T)
    assert r.max() <= 0.5 * MM
    assert r.mean() == pytest.approx(2 / 3 * 0.5 * MM, rel=0.02)  # uniform over the disc
    assert abs(e.mean(axis=0)).max() < 0.01 * MM


def test_tilt_from_repeatability_has_the_known_answer_of_one_joint():
    """One joint at lever L: the position error is L dq along one axis (a half-normal distance,
    RP = L sigma (sqrt(2/pi) + 3 sqrt(1 - 2/pi))) and the attitude error dq about the joint."""
    L = 0.5
    J = np.zeros((6, 1))
    J[1, 0], J[5, 0] = L, 1.0  # a vertical joint, the point L along x
    rp = 1e-4
    std = tilt_from_repeatability(J, rp, np.random.default_rng(0), samples=400_000)
    sigma = rp / (L * (math.sqrt(2 / math.pi) + 3 * math.sqrt(1 - 2 / math.pi)))
    np.testing.assert_allclose(std, [0.0, 0.0, sigma], rtol=0.01, atol=1e-12)
    with pytest.raises(ParameterError, match="jacobian"):
        tilt_from_repeatability(np.zeros((3, 7)), rp, np.random.default_rng(0))


def test_the_models_tilt_is_the_arms_repeatability_through_its_jacobian():
    """The model's per-press tilt constants are what the Panda's flange Jacobian at a press of
    the search scene gives for a +-0.1 mm repeatability."""
    from peginhole.experiments import search_mlp as sm

    check = measurement_sensitivity.tilt_check(sm.Config())
    assert check["from the Jacobian, about x [rad]"] == pytest.approx(MeasurementErrors().tilt_x_rad, rel=0.15)
    assert check["about y [rad]"] == pytest.approx(MeasurementErrors().tilt_y_rad, rel=0.15)


def test_bad_error_model_values_are_one_line_errors():
    with pytest.raises(ParameterError, match="scale"):
        MeasurementErrors(scale=-1.0)
    with pytest.raises(ParameterError, match="tare_readings"):
        MeasurementErrors(tare_readings=0)
    with pytest.raises(ParameterError, match="session_spacing_mm"):
        MeasurementErrors(session_spacing_mm=0.0)


@pytest.fixture(scope="module")
def tiny_session():
    """A 3 x 3 collection with every error term enlarged to be seen above the simulator's own
    compliance: tilts of a few milliradians, a 2 mm centre error, a strong drift, no noise."""
    errors = MeasurementErrors(noise_force_n=0.0, noise_torque_nm=0.0, drift_force_n_per_sqrt_s=0.02,
                               drift_torque_nm_per_sqrt_s=5e-4, tilt_x_rad=2e-3, tilt_y_rad=4e-3,
                               centre_radius_mm=2.0)
    out = collection.collect_dataset(4, 4 * MM, 4 * MM, fl.PressSettings(), search_env, errors=errors,
                                     progress=False)
    return errors, out


def test_the_arm_holds_each_presss_tilt(tiny_session):
    _, out = tiny_session
    assert np.abs(out["tilt"]).max() > 1e-3
    np.testing.assert_allclose(out["tilt_measured"], out["tilt"], atol=2e-4)  # the servo's give under 5 N


def test_a_press_happens_at_its_true_offset_and_is_labelled_by_its_commanded_one(tiny_session):
    errors, out = tiny_session
    ds = out["dataset"]
    commanded = np.column_stack([ds.column("Px"), ds.column("Py")])
    np.testing.assert_allclose(commanded, dm.grid_offsets(4 * MM, 4 * MM))
    np.testing.assert_array_equal(ds.labels, dm.direction_labels(commanded[:, 0], commanded[:, 1]))
    assert 0 < np.hypot(*out["centre_error"]) <= errors.centre_radius
    np.testing.assert_allclose(out["measured_xy"], commanded + out["centre_error"], atol=0.05 * MM)
    assert ds.meta["centre_error_x_m"] == pytest.approx(out["centre_error"][0])


def test_every_press_reads_with_the_offset_of_its_time_in_the_session(tiny_session):
    """One tare for the whole collection: each reading is the true wrench plus the session's
    offset at that press (noise off here)."""
    _, out = tiny_session
    # (the drift over the press's own 0.1 s of simulated time is a few mN here)
    np.testing.assert_allclose(out["wrench"] - out["true_wrench"], out["sensor_offset"], atol=0.02)
    assert np.abs(out["sensor_offset"][:, 0]).max() > 0.3  # [N] the drift is there to be seen


def test_one_term_alone_carries_exactly_that_term_of_the_full_models_session():
    xy = dm.grid_offsets(2 * MM, 1 * MM)
    full = MeasurementErrors().draw_session(np.random.default_rng(11), xy)
    drift = MeasurementErrors().only("drift").draw_session(np.random.default_rng(11), xy)
    centre = MeasurementErrors().only("centre").draw_session(np.random.default_rng(11), xy)
    tilt = MeasurementErrors().only("tilt").draw_session(np.random.default_rng(11), xy)
    # the drift alone: the full offset less the tare's residual, one constant vector for every press
    residual = full["offset"] - drift["offset"]
    np.testing.assert_allclose(residual, np.broadcast_to(residual[0], residual.shape), atol=1e-15)
    assert np.all(residual[0] != 0) and np.all(drift["tilt"] == 0) and np.all(drift["centre_error"] == 0)
    np.testing.assert_array_equal(centre["centre_error"], full["centre_error"])
    assert np.all(centre["offset"] == 0) and np.all(centre["tilt"] == 0)
    np.testing.assert_array_equal(tilt["tilt"], full["tilt"])
    assert MeasurementErrors().only("noise").sensor_spec().drift_force == 0.0
    assert MeasurementErrors(scale=2.0).only("centre").centre_radius == 2 * MeasurementErrors().centre_radius


def test_an_unknown_term_is_a_one_line_error():
    with pytest.raises(ParameterError, match="term = 'bias' must be one of noise, drift, tilt, centre"):
        MeasurementErrors().only("bias")
