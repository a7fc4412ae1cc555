import math

import numpy as np

from moladis.kinematics import quaternion as quat
from moladis.kinematics.orientation import initial_orientation, smooth_orientation, tilt_correction
from moladis.kinematics.stationary import detect_stationary, runs


def test_still_motion_still_with_margins():
    period = 1 / 476
    t = np.arange(0, 3, period)
    moving = (t >= 1.0) & (t < 2.0)
    gyro = np.where(moving[:, None], [0.0, 0.0, 200.0], 0.0)
    accel = np.tile([0.0, 0.0, 1.0], (len(t), 1))
    still = detect_stationary(accel, gyro, period)
    (a0, a1), (b0, b1) = runs(still)
    assert a0 == 0 and b1 == len(t) - 1
    # Margins: 0.1 s before the motion, 0.2 s after it.
    assert abs(t[a1] - 0.9) < 2 * period
    assert abs(t[b0] - 2.2) < 2 * period


def test_initial_orientation_levels_and_points_north():
    true_q = quat.from_rotation_vector(np.array([0.4, -0.3, 1.1]))
    accel = quat.rotate_inverse(true_q, np.array([0.0, 0.0, 1.0]))
    field = quat.rotate_inverse(true_q, np.array([20.0, 0.0, -40.0]))  # north and down
    q = initial_orientation(accel, field)
    assert np.allclose(quat.to_matrix(q), quat.to_matrix(true_q), atol=1e-9)


def test_tilt_error_spread_by_angle_turned():
    # A gyro-only track that picks up a 2 degree tilt error linearly with the angle turned.
    n = 400
    still = [(0, 99), (300, 399)]
    turn = np.zeros(n)
    turn[100:300] = np.linspace(0, 1, 200)
    turn[300:] = 1.0
    error_axis = np.array([1.0, 0.0, 0.0]) * math.radians(2.0)
    truth = quat.from_rotation_vector(np.outer(np.linspace(0, 3, n), [0, 0, 1.0]))
    raw = quat.multiply(quat.from_rotation_vector(np.outer(turn, error_axis)), truth)
    accel = quat.rotate_inverse(truth, np.array([0.0, 0.0, 1.0]))  # what a still sensor reads
    gyro = np.zeros((n, 3))
    gyro[100:300, 2] = 1.0  # the weight is the angle turned, only during the motion
    fixed = smooth_orientation(raw, accel, gyro, np.full(n, 0.01), still)
    err = quat.to_rotation_vector(quat.multiply(fixed, quat.conjugate(truth)))
    assert np.degrees(np.abs(err)).max() < 0.02
    assert np.allclose(tilt_correction(raw[350], accel[350]), -error_axis, atol=1e-9)
