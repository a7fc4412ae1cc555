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
