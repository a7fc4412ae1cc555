import math

import numpy as np

from moladis.kinematics import process_imu, simulate_throw
from moladis.kinematics.thesis import highpass, highpass_coefficients


def test_libfilter_highpass_blocks_dc_and_passes_nyquist():
    j0, j1, j2, k1, k2 = highpass_coefficients()
    assert abs(j0 + j1 + j2) < 1e-12  # zero gain at DC
    # Gain at z = -1 (Nyquist): (j0 - j1 + j2) / (1 + k1 - k2)
    assert abs((j0 - j1 + j2) / (1 + k1 - k2) - 1.0) < 1e-3
    # 50 Hz designed at ts = 1e-5 s: at 476 Hz the corner is 50 * 1e-5 * 476 = 0.238 Hz.
    step = highpass(np.ones((4000, 1)))[:, 0]
    assert step[0] > 0.99 and abs(step[-1]) < 1e-3


def test_thesis_chain_underestimates_a_clipped_throw():
    samples, truth = simulate_throw(3)
    result = process_imu(samples, method="thesis")
    assert result.peak_speed_mps < 0.95 * truth.peak_speed_mps
    assert result.method == "thesis"
    assert math.isfinite(result.release_angle_deg)


def _madgwick_reference_step(q, gyro_rps, accel, mag, dt, beta=0.1):
    """One step from the algorithm's definition, with a numerical Jacobian: the gradient of
    F(q) = [R(q)^T g - a; R(q)^T b - m] for unit a, m, g = (0, 0, 1), and b the field's earth
    direction h = R(q) m folded into the x-z plane and halved (what Madgwick's code and the
    SensorFusion library use: `_2bx = sqrt(hx^2 + hy^2)`)."""
    from moladis.kinematics import quaternion as quat

    a = accel / np.linalg.norm(accel)
    if mag is not None:
        m = mag / np.linalg.norm(mag)
        h = quat.to_matrix(q) @ m
        b = 0.5 * np.array([math.hypot(h[0], h[1]), 0.0, h[2]])

    def objective(qv):
        # R(q) for a not-quite-unit q, as the closed-form expressions in the code evaluate it.
        w, x, y, z = qv
        rt = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)],
            [2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)],
            [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)],
        ])  # R(q)^T
        gravity = rt @ [0.0, 0.0, 1.0] - a
        return gravity if mag is None else np.concatenate([gravity, rt @ b - m])

    eps = 1e-7
    jac = np.column_stack([(objective(q + eps * e) - objective(q - eps * e)) / (2 * eps) for e in np.eye(4)])
    step = jac.T @ objective(q)
    qdot = 0.5 * quat.multiply(q, np.array([0.0, *gyro_rps])) - beta * step / np.linalg.norm(step)
    out = q + qdot * dt
    return out / np.linalg.norm(out)


def test_madgwick_step_matches_its_definition_with_the_reference_code_field():
    from moladis.kinematics.thesis import madgwick

    rng = np.random.default_rng(31)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        gyro = rng.normal(0, 3, size=3)
        accel = rng.normal(size=3) + [0, 0, 1]
        mag = rng.normal(0, 30, size=3)
        got = madgwick(q, gyro[None], accel[None], mag[None], np.array([1 / 476]))[0]
        want = _madgwick_reference_step(q, gyro, accel, mag, 1 / 476)
        assert np.allclose(got, want, atol=1e-9), (got, want)


def test_madgwick_without_magnetometer_is_the_gravity_only_update():
    from moladis.kinematics.thesis import madgwick

    rng = np.random.default_rng(5)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    accel = np.array([[0.3, -0.2, 0.9]])
    gyro = np.array([[0.1, -0.4, 0.2]])
    # A zero field is "no magnetometer" in the library; the gravity rows alone give the step.
    no_mag = madgwick(q, gyro, accel, None, np.array([0.01]))[0]
    zero_mag = madgwick(q, gyro, accel, np.zeros((1, 3)), np.array([0.01]))[0]
    assert np.array_equal(no_mag, zero_mag)
    assert np.allclose(no_mag, _madgwick_reference_step(q, gyro[0], accel[0], None, 0.01), atol=1e-9)


def test_ewma_alpha_0_1_closed_form_step_response():
    from moladis.kinematics.thesis import ewma

    x = np.zeros((50, 1))
    x[10:] = 1.0
    y = ewma(x)[:, 0]
    assert np.all(y[:10] == 0.0)
    k = np.arange(40)
    assert np.allclose(y[10:], 1 - 0.9 ** (k + 1), atol=1e-15)
    assert ewma(np.full((3, 2), 7.0))[0].tolist() == [7.0, 7.0]  # first output is the first input


def test_zero_velocity_after_60_quiet_samples_per_axis():
    from moladis.kinematics.thesis import zero_quiet_velocity

    n = 200
    velocity = np.ones((n, 3))
    accel = np.full((n, 3), 5.0)
    accel[1:61, 0] = 0.5  # x: exactly 60 quiet samples from sample 1 -> zero samples 0..60
    accel[100:159, 1] = -0.9  # y: 59 quiet samples -> nothing
    accel[100:160, 2] = 1.0  # z: |a| = 1 is not inside the open window (-1, 1) -> nothing
    out = zero_quiet_velocity(velocity, accel)
    assert np.all(out[:61, 0] == 0.0) and np.all(out[61:, 0] == 1.0)
    assert np.all(out[:, 1] == 1.0) and np.all(out[:, 2] == 1.0)
    # 130 quiet samples: zeroed at the 60th and 120th, the last 10 are counted but not enough.
    accel = np.full((n, 3), 5.0)
    accel[20:150] = 0.0
    out = zero_quiet_velocity(velocity, accel)[:, 0]
    assert np.all(out[19:140] == 0.0) and out[18] == 1.0 and np.all(out[140:] == 1.0)
    assert np.array_equal(velocity, np.ones((n, 3)))  # the input is not modified
