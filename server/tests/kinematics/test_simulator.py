import numpy as np
import pytest

from moladis.kinematics import SENSOR_MODELS, simulate_throw
from moladis.kinematics import quaternion as quat
from moladis.kinematics.integration import integrate_position
from moladis.kinematics.types import STANDARD_GRAVITY_MPS2


@pytest.fixture(scope="module")
def ideal_throw():
    return simulate_throw(7, "highg", 22.0, ideal=True)


def test_gyro_integrates_to_true_orientation(ideal_throw):
    samples, truth = ideal_throw
    dt = np.diff(samples.time_s, prepend=samples.time_s[0])
    q = quat.integrate_gyro(truth.quaternion_wxyz[0], np.radians(samples.gyro_dps), dt)
    err = quat.to_rotation_vector(quat.multiply(quat.conjugate(truth.quaternion_wxyz), q))
    assert np.degrees(np.linalg.norm(err, axis=1)).max() < 0.2


def test_accelerometer_reads_specific_force(ideal_throw):
    samples, truth = ideal_throw
    accel_earth = quat.rotate(truth.quaternion_wxyz, samples.accel_g) - [0.0, 0.0, 1.0]
    accel_earth *= STANDARD_GRAVITY_MPS2
    t = samples.time_s
    v = np.zeros_like(accel_earth)
    v[1:] = np.cumsum(0.5 * (accel_earth[1:] + accel_earth[:-1]) * np.diff(t)[:, None], axis=0)
    assert np.abs(v - truth.velocity_mps).max() < 0.05  # m/s, over the whole 6 s
    p = integrate_position(v, t)
    assert np.abs(p - truth.position_m).max() < 0.05  # m
    still = t < 0.5
    assert np.allclose(np.linalg.norm(samples.accel_g[still], axis=1), 1.0, atol=0.005)


def test_requested_release_speed_and_shape(ideal_throw):
    samples, truth = ideal_throw
    assert abs(truth.peak_speed_mps - 22.0) < 0.05
    assert len(samples) == 2856
    assert 2.0 < truth.peak_time_s < 4.5
    assert truth.speed_mps[-100:].max() < 0.05  # still again at the end


@pytest.mark.parametrize("sensor", list(SENSOR_MODELS))
def test_capture_is_quantised_and_saturated(sensor):
    samples, truth = simulate_throw(11, sensor, 24.0)
    model = SENSOR_MODELS[sensor]
    counts = samples.accel_g / model.accel_g_per_lsb
    assert np.allclose(counts, np.rint(counts), atol=1e-6)
    assert np.abs(np.rint(counts)).max() <= model.accel_clip_counts
    gyro_counts = samples.gyro_dps / model.gyro_dps_per_lsb
    assert np.allclose(gyro_counts, np.rint(gyro_counts), atol=1e-6)
    assert (samples.mag_uT is not None) == model.has_mag
    assert np.all(np.diff(samples.time_s) > 0)
    clipped = model.accel_clip_g < 40  # a 24 m/s throw loads 30-60 g
    assert (truth.clipped_ms > 0) == clipped


def test_same_seed_same_throw_across_sensors():
    _, a = simulate_throw(4, "bmi270")
    _, b = simulate_throw(4, "highg")
    assert np.array_equal(a.position_m, b.position_m)
