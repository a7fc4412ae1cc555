import numpy as np

from moladis.kinematics import quaternion as quat
from moladis.kinematics.clipping import detect_clipping, reconstruct_clipped
from moladis.kinematics.types import STANDARD_GRAVITY_MPS2


def _rigid_lever_arm(clip_g):
    """Sensor at r = 1.2 m on a body spinning up about the earth z axis, 476 Hz."""
    t = np.arange(0, 1.0, 1 / 476)
    rate = 4.0 + 16.0 * np.sin(np.pi * t) ** 2  # rad/s, peaks at 20 rad/s (49 g at 1.2 m)
    angle = np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))))
    q = quat.from_rotation_vector(np.outer(angle, [0.0, 0.0, 1.0]))
    gyro = np.outer(rate, [0.0, 0.0, 1.0])
    alpha = np.outer(16.0 * np.pi * np.sin(2 * np.pi * t), [0.0, 0.0, 1.0])
    r = np.array([0.9, 0.7, 0.3])
    centripetal = np.cross(gyro, np.cross(gyro, r)) + np.cross(alpha, r)
    up_body = quat.rotate_inverse(q, np.array([0.0, 0.0, 1.0]))
    truth = centripetal / STANDARD_GRAVITY_MPS2 + up_body
    clipped = np.clip(truth, -clip_g, clip_g)
    return t, q, gyro, truth, clipped


def test_flat_tops_are_detected_as_clipping():
    _, _, _, truth, clipped = _rigid_lever_arm(16.0)
    report = detect_clipping(clipped, accel_range_g=16.0)
    assert np.all(report.mask[np.abs(truth) >= 16.0])
    # Within the 0.01 % tolerance of the flat top, and nowhere else.
    assert np.array_equal(report.mask, np.abs(clipped) >= 16.0 * (1 - 1e-4))
    assert report.level_g[0, 0] == 16.0


def test_rigid_lever_arm_is_recovered():
    t, q, gyro, truth, clipped = _rigid_lever_arm(16.0)
    report = detect_clipping(clipped, accel_range_g=16.0)
    assert report.mask.sum() > 100
    fixed = reconstruct_clipped(clipped, report, t, gyro, quat.to_matrix(q))
    # Exact model, exact data: only the numerical angular acceleration errs.
    assert np.max(np.abs(fixed - truth)) < 0.05
    # A spin about z cannot see r_z (it looks like pivot acceleration); x and y are exact.
    assert np.allclose(report.lever_arm_m[0][:2], [0.9, 0.7], atol=2e-3)


def test_nothing_clipped_changes_nothing():
    t, q, gyro, truth, _ = _rigid_lever_arm(100.0)
    report = detect_clipping(truth, accel_range_g=100.0)
    assert not report.mask.any()
    assert np.array_equal(reconstruct_clipped(truth, report, t, gyro, quat.to_matrix(q)), truth)


def test_flat_top_found_even_with_the_wrong_range():
    # An 8 g sensor processed as if it were 16 g: its flat tops are still saturation.
    from moladis.kinematics import process_imu, simulate_throw

    samples, truth = simulate_throw(2, "lsm9ds1_8g", 20.0)
    right = process_imu(samples, accel_range_g=8.0)
    wrong = process_imu(samples, accel_range_g=16.0)
    assert wrong.flags == right.flags and "accel_clipped" in right.flags
    assert wrong.clipped_ms == right.clipped_ms
    assert abs(wrong.clipped_ms - truth.clipped_ms) < 5


def test_coarse_high_g_peak_is_not_clipping():
    from moladis.kinematics import process_imu, simulate_throw

    from moladis.kinematics.bench_accuracy import release_speeds

    samples, truth = simulate_throw(5, "highg", release_speeds(24)[5])  # repeats its top count
    assert truth.clipped_ms == 0
    assert "accel_clipped" not in process_imu(samples, accel_range_g=200.0).flags


def test_an_exact_simple_model_is_chosen_and_predicts_the_held_out_samples():
    t, q, gyro, truth, clipped = _rigid_lever_arm(16.0)
    report = detect_clipping(clipped, accel_range_g=16.0)
    reconstruct_clipped(clipped, report, t, gyro, quat.to_matrix(q))
    (fit,) = report.stretches
    # A rigid arm about a still pivot: a 6-unknown model is exact, so nothing more complex wins.
    assert fit.model.split(" ")[0] in ("arm+offset", "arm+pivot")
    assert fit.heldout_rms_g < 0.05
    assert fit.model in fit.alternatives and not report.fell_back


def test_nothing_predicts_so_the_clip_level_is_kept():
    """Noise where the lever-arm physics should be: no candidate predicts held-out samples,
    so the clipped samples stay at the clip level (fall back rather than invent)."""
    t, q, gyro, truth, clipped = _rigid_lever_arm(16.0)
    rng = np.random.default_rng(4)
    noisy = clipped.copy()
    free = np.abs(clipped) < 16.0
    noisy[free] += rng.normal(0.0, 8.0, clipped.shape)[free]
    noisy[free] = np.clip(noisy[free], -15.9, 15.9)
    report = detect_clipping(noisy, accel_range_g=16.0)
    fixed = reconstruct_clipped(noisy, report, t, gyro, quat.to_matrix(q))
    assert report.fell_back
    assert np.array_equal(fixed[report.mask], noisy[report.mask])


def test_interval_brackets_the_peak_and_is_sensor_noise_when_nothing_clipped():
    from moladis.kinematics import process_imu, simulate_throw

    samples, truth = simulate_throw(3, "bmi270")
    clipped = process_imu(samples)
    assert clipped.peak_speed_reconstructed and truth.clipped_ms > 100
    assert clipped.peak_speed_low_mps < clipped.peak_speed_mps < clipped.peak_speed_high_mps
    # Coverage is a property of many throws (bench/accuracy.md); one throw: near the truth.
    assert abs(clipped.peak_speed_mps / truth.peak_speed_mps - 1) < 0.03
    samples, truth = simulate_throw(3, "highg")
    clean = process_imu(samples, accel_range_g=200.0)
    assert not clean.peak_speed_reconstructed and truth.clipped_ms == 0
    half = 0.5 * (clean.peak_speed_high_mps - clean.peak_speed_low_mps)
    assert 0 < half < 0.01 * clean.peak_speed_mps  # 0.06 g white noise integrated over ~3.7 s
    assert abs(clean.peak_speed_high_mps + clean.peak_speed_low_mps - 2 * clean.peak_speed_mps) < 1e-9


def test_when_no_lever_arm_predicts_the_smooth_excess_stops_the_athlete_and_says_so():
    """A held-out generator's throw where no lever-arm model predicts held-out samples: the
    smallest smooth excess that brings the hand to rest is used, flagged, with a wide range."""
    from moladis.kinematics import pipeline, process_imu
    from moladis.kinematics.generator_bench import available_generators, throw_capture

    samples, truth = throw_capture("perturbed_turn", available_generators()["perturbed_turn"], 4, "bmi270", 22.0)
    seen = {}
    original = pipeline.reconstruct_clipped

    def spy(accel, report, *rest):
        seen["report"] = report
        return original(accel, report, *rest)

    pipeline.reconstruct_clipped = spy
    try:
        result = process_imu(samples)
    finally:
        pipeline.reconstruct_clipped = original
    (fit,) = seen["report"].stretches
    assert min(fit.scores.values()) > 2.0  # no lever-arm model predicts here
    assert fit.model == "smooth excess (parabola)" and fit.unexplained_mps > 0
    assert result.peak_speed_reconstructed and "clip_fit_poor" in result.flags
    assert process_imu(samples).peak_speed_mps == result.peak_speed_mps  # deterministic
    assert result.peak_speed_high_mps - result.peak_speed_low_mps > 0.1 * result.peak_speed_mps
