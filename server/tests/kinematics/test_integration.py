import numpy as np

from moladis.kinematics.integration import integrate_position, zupt_velocity


def test_linear_drift_is_removed_exactly():
    # Still 1 s, moving 2 s with a true velocity bump plus a constant 0.2 m/s^2 bias, still 1 s.
    t = np.arange(0, 4, 1 / 476)
    still = (t < 1) | (t > 3)
    bump = np.where(still, 0.0, np.sin(np.pi * (t - 1) / 2))  # integrates to 0 over the stretch
    true_accel = np.stack((np.pi / 2 * np.where(still, 0, np.cos(np.pi * (t - 1) / 2)), 0 * t, 0 * t), 1)
    biased = true_accel + np.where(still, 0.0, 0.2)[:, None] * np.array([1.0, -1.0, 0.5])
    v = zupt_velocity(biased, t, still)
    # A constant bias integrates to a linear ramp, which the drift removal takes out exactly;
    # what remains is the trapezoid error of the true signal.
    assert np.max(np.abs(v[:, 0] - bump)) < 2e-3
    assert np.max(np.abs(v[:, 1:])) < 1e-9 + 2e-3
    assert np.all(v[still] == 0)


def test_position_of_constant_velocity():
    t = np.linspace(0, 2, 101)
    v = np.tile([1.0, -2.0, 0.5], (101, 1))
    p = integrate_position(v, t)
    assert np.allclose(p[-1], [2.0, -4.0, 1.0])
    assert np.allclose(p[0], 0)
