"""The high-g add-on (issue 14): alignment, misalignment flag, fusion through the clip."""

import numpy as np
import pytest

from moladis.kinematics import ImuSamples, Calibration, process_imu, simulate_throw
from moladis.kinematics.highg import align, rigid_body_matrices
from moladis.kinematics.sensor_stage import mount_rotation


def _rot_z(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def test_shape_check_names_both_lengths():
    with pytest.raises(ValueError, match="high-g accelerometer has 4 samples, expected 5"):
        ImuSamples(np.arange(5.0), np.zeros((5, 3)), np.zeros((5, 3)), highg_g=np.zeros((4, 3)))


def test_calibration_carries_highg_through():
    s = ImuSamples(np.arange(3.0), np.ones((3, 3)), np.zeros((3, 3)), highg_g=np.full((3, 3), 2.0))
    out = Calibration(accel_offset_g=(0.5, 0.5, 0.5)).apply(s)
    assert np.array_equal(out.highg_g, s.highg_g) and np.allclose(out.accel_g, 0.5)


def test_alignment_recovers_mounting_offset_and_lever_arm():
    rng = np.random.default_rng(1)
    imu = rng.normal(0, 6, (2000, 3))
    mount = mount_rotation(rng, 3.0)  # add-on frame -> IMU frame
    scale = np.diag([1.004, 0.997, 1.001])  # what a bench calibration leaves
    t = np.arange(2000) / 476.0
    gyro = np.column_stack([20 * np.sin(2 * np.pi * f * t + f) for f in (0.7, 1.1, 1.9)])  # up to 1150 dps
    rigid_g = rigid_body_matrices(gyro, t) / 9.80665
    lever = np.array([0.004, 0.023, -0.002])
    at_addon = imu + np.einsum("nij,j->ni", rigid_g, lever)  # the add-on's point turns on a 2.3 cm arm
    assert np.abs(at_addon - imu).max() > 1.0  # that difference is g's, not noise
    highg = np.linalg.solve(scale, (at_addon @ mount).T).T + [0.04, -0.03, 0.05] + rng.normal(0, 0.1, (2000, 3))
    fit = align(imu, highg, np.ones(2000, bool), 0.1, rigid_g)
    assert fit is not None and not fit.misaligned
    assert np.allclose(fit.lever_arm_m, lever, atol=0.002)
    assert np.allclose(fit.offset_g, [-0.04, 0.03, -0.05], atol=0.02)
    assert np.allclose(fit.apply(highg, rigid_g), imu, atol=0.5)
    assert 0.08 < fit.residual_g < 0.13  # the add-on's noise, nothing else
    expected_deg = np.degrees(np.arccos((np.trace(mount) - 1) / 2))
    assert abs(fit.rotation_deg - expected_deg) < 0.2


def test_mounting_that_moved_is_flagged_and_not_used():
    samples, truth = simulate_throw(3, "lsm9ds1_16g+adxl375", 22.0)
    half = len(samples) // 2
    moved = samples.highg_g.copy()
    moved[half:] = moved[half:] @ _rot_z(12.0).T  # the breakout turned 12 degrees mid-capture
    samples.highg_g = moved
    result = process_imu(samples)
    assert "highg_misaligned" in result.flags
    assert result.accel_source == "imu" and result.highg_residual_g > 0.11  # aligned: ~0.10 (the noise)
    assert result.peak_speed_reconstructed  # back to the IMU-only reconstruction


@pytest.mark.parametrize("turn", [(90.0, 2), (180.0, 0), (120.0, 1)])
def test_a_breakout_mounted_turned_is_found_from_the_data(turn):
    """Issue 22 item 4: the header says identity, the breakout is turned. The alignment starts
    from the data's rotation (highg.data_rotation) when it is more than ROTATION_START_DEG from
    the configured one; from identity (before) the lever arm took up the rotation and the fit
    called the mounting moved (highg_misaligned, the IMU alone)."""
    samples, truth = simulate_throw(2, "lsm9ds1_16g+adxl375", 25.0)
    parallel = process_imu(samples)
    deg, axis = turn
    a = np.radians(deg)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    rot = np.eye(3)
    rot[i, i] = rot[j, j] = np.cos(a)
    rot[i, j], rot[j, i] = -np.sin(a), np.sin(a)
    turned = ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps, samples.mag_uT, 0,
                        samples.highg_g @ rot)  # v_addon = rot^T v_imu
    result = process_imu(turned)
    assert parallel.accel_source == "highg" and result.accel_source == "highg"
    assert "highg_misaligned" not in result.flags
    assert abs(result.peak_speed_mps / parallel.peak_speed_mps - 1) < 0.005
    assert result.highg_residual_g < 1.05 * parallel.highg_residual_g


def test_pair_beats_reconstruction_on_a_clipped_throw():
    with_addon, truth = simulate_throw(7, "bmi270+adxl375", 24.0)
    alone, truth_alone = simulate_throw(7, "bmi270", 24.0)
    # Same motion and the very same IMU samples: the add-on only adds columns.
    assert np.array_equal(with_addon.accel_g, alone.accel_g) and truth.peak_speed_mps == truth_alone.peak_speed_mps
    assert truth.clipped_ms > 100
    fused, recon = process_imu(with_addon), process_imu(alone)
    assert fused.accel_source == "highg" and recon.accel_source == "imu"
    err = abs(fused.peak_speed_mps / truth.peak_speed_mps - 1)
    assert err < 0.01
    assert fused.peak_speed_high_mps - fused.peak_speed_low_mps < recon.peak_speed_high_mps - recon.peak_speed_low_mps


def _window_like_the_device(samples, truth, keep_s=1.2, tail_s=0.3):
    """The add-on's samples only in the window the firmware kept before round 3 (1.2 s ending 0.3 s
    after the IMU last clipped; it keeps 4.8 s at 200 Hz now, which holds more of the motion, so
    this is the harder case); elsewhere not recorded (NaN, as frames/highg.py gives them)."""
    from moladis.kinematics.clipping import detect_clipping

    clipped = np.flatnonzero(detect_clipping(samples.accel_g, 16.0).mask.any(axis=1))
    end_s = samples.time_s[clipped[-1]] + tail_s
    outside = (samples.time_s > end_s) | (samples.time_s < end_s - keep_s)
    windowed = samples.highg_g.copy()
    windowed[outside] = np.nan
    return ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps, samples.mag_uT, 0, windowed)


def test_the_add_on_window_is_fused_where_it_recorded_and_nowhere_else():
    """Issue 22: held edge values outside the device's window were fitted as measurements
    (highg_misaligned, the IMU alone). Rows the add-on did not record are left out: the window's
    throw fuses, within 0.5 % of the same throw with the add-on recorded throughout."""
    samples, truth = simulate_throw(2, "lsm9ds1_16g+adxl375", 25.0)
    assert truth.clipped_ms > 100
    full = process_imu(samples)
    windowed = process_imu(_window_like_the_device(samples, truth))
    assert full.accel_source == "highg" and windowed.accel_source == "highg"
    assert "highg_misaligned" not in windowed.flags and not windowed.peak_speed_reconstructed
    assert abs(windowed.peak_speed_mps / full.peak_speed_mps - 1) < 0.005
    assert windowed.peak_speed_low_mps <= truth.peak_speed_mps <= windowed.peak_speed_high_mps
    # The same window with its edges held (what the server did before): not a measurement.
    held = _window_like_the_device(samples, truth)
    rows = np.flatnonzero(np.isfinite(held.highg_g[:, 0]))
    held.highg_g[: rows[0]] = held.highg_g[rows[0]]
    held.highg_g[rows[-1] + 1:] = held.highg_g[rows[-1]]
    assert "highg_misaligned" in process_imu(held).flags


def test_an_add_on_window_that_missed_the_clip_is_not_used():
    samples, truth = simulate_throw(2, "lsm9ds1_16g+adxl375", 25.0)
    late = samples.highg_g.copy()
    late[samples.time_s < samples.time_s[-1] - 0.8] = np.nan  # recorded only the closing still
    result = process_imu(ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps, samples.mag_uT, 0, late))
    assert result.accel_source == "imu" and result.highg_residual_g is None
    assert result.peak_speed_reconstructed and "highg_misaligned" not in result.flags
