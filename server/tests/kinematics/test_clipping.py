import numpy as np
import pytest

from moladis.kinematics import quaternion as quat
from moladis.kinematics.clip_leverarm import LeverArmFit
from moladis.kinematics.clipping import detect_clipping
from moladis.kinematics.reconstruction import Capture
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


def reconstruct_clipped(accel_g, report, t, gyro, rot):
    """moladis-1.5's strategy alone on a capture (no stills: it needs none)."""
    capture = Capture(t, accel_g, gyro, np.zeros(len(t), dtype=bool), slice(0, 1), rot)
    return LeverArmFit().reconstruct(capture, report)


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
    fit = reconstruct_clipped(clipped, report, t, gyro, quat.to_matrix(q))
    # Exact model, exact data: only the numerical angular acceleration errs.
    assert np.max(np.abs(fit.accel_g - truth)) < 0.05
    # A spin about z cannot see r_z (it looks like pivot acceleration); x and y are exact.
    assert np.allclose(fit.diagnostics.lever_arm_m[0][:2], [0.9, 0.7], atol=2e-3)


def test_nothing_clipped_changes_nothing():
    t, q, gyro, truth, _ = _rigid_lever_arm(100.0)
    report = detect_clipping(truth, accel_range_g=100.0)
    assert not report.mask.any()
    assert np.array_equal(reconstruct_clipped(truth, report, t, gyro, quat.to_matrix(q)).accel_g, truth)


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

    # The accuracy bench's sixth speed of 24 over 12-26 m/s: this throw repeats its top count.
    samples, truth = simulate_throw(5, "highg", 12.0 + 14.0 * 5.5 / 24)
    assert truth.clipped_ms == 0
    assert "accel_clipped" not in process_imu(samples, accel_range_g=200.0).flags


def test_an_exact_simple_model_is_chosen_and_predicts_the_held_out_samples():
    t, q, gyro, truth, clipped = _rigid_lever_arm(16.0)
    report = detect_clipping(clipped, accel_range_g=16.0)
    found = reconstruct_clipped(clipped, report, t, gyro, quat.to_matrix(q))
    (fit,) = found.stretches
    # A rigid arm about a still pivot: a 6-unknown model is exact, so nothing more complex wins.
    assert fit.model.split(" ")[0] in ("arm+offset", "arm+pivot")
    assert fit.heldout_rms_g < 0.05
    assert fit.model in fit.alternatives and not found.diagnostics.fell_back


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
    found = reconstruct_clipped(noisy, report, t, gyro, quat.to_matrix(q))
    assert found.diagnostics.fell_back
    assert np.array_equal(found.accel_g[report.mask], noisy[report.mask])


def test_interval_brackets_the_peak_and_is_sensor_noise_when_nothing_clipped():
    from moladis.kinematics import process_imu, simulate_throw
    from moladis.kinematics.interval_calibration import CALIBRATION

    samples, truth = simulate_throw(3, "bmi270")
    clipped = process_imu(samples)
    assert clipped.peak_speed_reconstructed and truth.clipped_ms > 100
    assert clipped.peak_speed_low_mps < clipped.peak_speed_mps < clipped.peak_speed_high_mps
    # Coverage is a property of many throws (bench/accuracy.md); one throw: near the truth.
    assert abs(clipped.peak_speed_mps / truth.peak_speed_mps - 1) < 0.03
    samples, truth = simulate_throw(3, "highg")
    clean = process_imu(samples, accel_range_g=200.0)
    assert not clean.peak_speed_reconstructed and truth.clipped_ms == 0
    own_low, own_high = clean.own_interval_mps
    half = 0.5 * (own_high - own_low)  # the pipeline's own: sensor noise, symmetric
    assert 0 < half < 0.01 * clean.peak_speed_mps  # 0.06 g white noise integrated over ~3.7 s
    assert abs(own_high + own_low - 2 * clean.peak_speed_mps) < 1e-9
    # Reported: the unclipped class's floors (interval_calibration.py), the pipeline's own error.
    c = CALIBRATION[("closed", 0, False)]
    assert clean.peak_speed_low_mps == pytest.approx(clean.peak_speed_mps * (1 - c.floor_down), rel=1e-12)
    assert clean.peak_speed_high_mps == pytest.approx(clean.peak_speed_mps * (1 + c.floor_up), rel=1e-12)


def _process_seeing_the_fit(samples):
    """process_imu, with what the pipeline handed clip_constrained and what it got back."""
    from moladis.kinematics.clip_constrained import ConstrainedFit
    from moladis.kinematics.pipeline import process_moladis
    from moladis.kinematics.policy import ReconstructionPolicy

    seen = {}

    class Spy(ConstrainedFit):
        def reconstruct(self, capture, clip, base=None):
            out = super().reconstruct(capture, clip, base)
            seen.update(report=out, raw=capture.accel_g, out=out.accel_g, t=capture.time_s, rot=capture.rot,
                        still=capture.still)
            return out

    return process_moladis(samples, policy=ReconstructionPolicy(constrained=Spy())), seen


def test_the_soft_velocity_constraint_is_met_where_the_data_allow_and_moves_the_fit():
    """clip_constrained.solve_constrained: with the constraint weighted against the fit's own
    error, the solution meets c x = d to well within CONSTRAINT_SIGMA_MPS, unlike plain least
    squares on the same rows."""
    from moladis.kinematics.clip_constrained import CONSTRAINT_SIGMA_MPS, fit_normal_equations, solve_constrained

    rng = np.random.default_rng(5)
    a = rng.normal(size=(600, 6))
    y = a @ np.array([0.5, -0.2, 0.1, 1.0, 0.0, -0.3]) + rng.normal(scale=0.3, size=600)
    c = rng.normal(size=(3, 6)) * 10.0
    d = np.array([4.0, -2.0, 1.0])
    normal_w, rhs_w = fit_normal_equations(a, y, n_fixed=6)
    plain = np.linalg.lstsq(a, y, rcond=None)[0]
    x = solve_constrained(normal_w, rhs_w, c, d)
    assert np.linalg.norm(c @ plain - d) > 3.0
    assert np.linalg.norm(c @ x - d) < 0.5 * CONSTRAINT_SIGMA_MPS


def test_a_clipped_simulator_throw_ends_at_rest_and_its_interval_holds_the_truth():
    """The constrained fit brings the hand to rest at the closing still (what the capture with
    the clip level left there is several m/s) and the peak lands within 2 % of the truth."""
    from moladis.kinematics import simulate_throw
    from moladis.kinematics.clipping import velocity_left_at_closing_still

    samples, truth = simulate_throw(6, "bmi270", 20.0)
    result, seen = _process_seeing_the_fit(samples)
    assert truth.clipped_ms > 100
    for fit in seen["report"].stretches:
        stretch = (fit.start, fit.end)
        assert fit.model.endswith("constrained")
        raw_left = velocity_left_at_closing_still(seen["raw"], seen["rot"], seen["t"], seen["still"], stretch)
        left = velocity_left_at_closing_still(seen["out"], seen["rot"], seen["t"], seen["still"], stretch)
        assert np.linalg.norm(raw_left) > 2.0 and np.linalg.norm(left) < 0.5
    assert abs(result.peak_speed_mps / truth.peak_speed_mps - 1) < 0.02
    assert result.peak_speed_low_mps <= truth.peak_speed_mps <= result.peak_speed_high_mps


def _spec_clipping_cases():
    from pathlib import Path
    import json

    path = Path(__file__).resolve().parents[3] / "shared/frame_spec/clipping_vectors.json"
    return json.loads(path.read_text())["cases"]


def test_spec_saturation_vectors_are_what_the_pipeline_detects():
    """SPEC 4.6's cases, the ones web/src/capture/saturation.test.ts runs too: one rule."""
    cases = _spec_clipping_cases()
    assert len(cases) >= 6
    for case in cases:
        values = np.asarray(case["values_g"], dtype=float)
        accel = np.zeros((len(values), 3))
        accel[:, 1] = values
        mask = detect_clipping(accel, case["accel_range_g"]).mask
        assert np.flatnonzero(mask[:, 1]).tolist() == case["clipped"], case["name"]
        assert not mask[:, [0, 2]].any(), case["name"]
