import math

import numpy as np

from moladis.kinematics import quaternion as quat


def test_constant_rate_rotation_matches_closed_form():
    # 90 dps about a tilted axis for 2 s at an uneven 476 Hz: the angle is exactly 180 degrees.
    rng = np.random.default_rng(1)
    dt = 1 / 476 + rng.uniform(-2e-4, 2e-4, 953)
    dt[0] = 0.0
    t = np.cumsum(dt)
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    rate = math.radians(90.0)
    gyro = np.tile(axis * rate, (len(t), 1))
    q = quat.integrate_gyro(np.array([1.0, 0, 0, 0]), gyro, dt)
    expected = quat.from_rotation_vector(axis[None, :] * rate * t[:, None])
    assert np.allclose(np.abs(np.sum(q * expected, axis=1)), 1.0, atol=1e-12)


def test_rotate_and_inverse_are_inverse():
    q = quat.from_rotation_vector(np.array([0.3, -1.2, 0.7]))
    v = np.array([0.1, 2.0, -3.0])
    assert np.allclose(quat.rotate_inverse(q, quat.rotate(q, v)), v)
    # 90 degrees about z takes x to y
    assert np.allclose(quat.rotate(quat.about_z(math.pi / 2), np.array([1.0, 0, 0])), [0, 1, 0])


def test_from_two_vectors_maps_a_onto_b():
    a, b = np.array([0.2, -0.9, 0.4]), np.array([0.0, 0.0, 1.0])
    q = quat.from_two_vectors(a, b)
    assert np.allclose(quat.rotate(q, a / np.linalg.norm(a)), b)


def test_prefix_product_equals_the_firmware_loop():
    rng = np.random.default_rng(3)
    n = 2856
    gyro = rng.normal(0.0, 10.0, (n, 3))  # rad/s, much wilder than a throw
    dt = rng.uniform(0.0015, 0.0027, n)
    q0 = quat.from_rotation_vector(np.array([0.2, -0.5, 1.0]))
    fast = quat.integrate_gyro(q0, gyro, dt)
    loop = quat.integrate_gyro_loop(q0, gyro, dt)
    assert np.abs(fast - loop).max() < 1e-10
