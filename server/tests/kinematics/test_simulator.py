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


def test_any_motion_goes_through_the_same_sensor_stage():
    """A hand on a 1.2 m circle at 10 rad/s, sensor x axis pointing outwards: the adapter's
    accelerometer reads the centripetal 122 m/s^2 (12.2 g, inwards = -x) plus gravity on z."""
    import numpy as np

    from moladis.kinematics.sensor_stage import Motion, fine_grid, simulate_from_motion

    t, n = fine_grid(1.0 / 476.0)
    angle = 10.0 * t
    hand = np.stack((1.2 * np.cos(angle), 1.2 * np.sin(angle), np.full_like(t, 1.5)), -1)
    c, s, z, o = np.cos(angle), np.sin(angle), np.zeros_like(t), np.ones_like(t)
    rot = np.stack((np.stack((c, -s, z), -1), np.stack((s, c, z), -1), np.stack((z, z, o), -1)), -2)
    motion = Motion(t, hand, rot, release_time_s=3.0)
    ideal, truth = simulate_from_motion(motion, "highg", seed=1, ideal=True)
    assert len(ideal) == n == 2856
    assert np.allclose(ideal.accel_g[5:-5], [-1.2 * 100 / 9.80665, 0.0, 1.0], atol=1e-3)
    assert np.allclose(ideal.gyro_dps[5:-5], [0.0, 0.0, np.degrees(10.0)], atol=1e-6)
    assert abs(truth.peak_speed_mps - 12.0) < 1e-4  # second-order differences at the ends
    real, _ = simulate_from_motion(motion, "bmi270", seed=1)
    assert np.abs(real.accel_g).max() <= 16.0 + 1e-9  # the sensor model's saturation applies
    assert np.unique(np.round(real.accel_g / (1 / 2048), 6) % 1).size == 1  # int16 counts
