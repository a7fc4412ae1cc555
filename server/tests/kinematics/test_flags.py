import json

import numpy as np
import pytest

from moladis.kinematics import (
    FLAG_MESSAGES,
    Calibration,
    ImuSamples,
    flag_message,
    process_imu,
    simulate_throw,
)


@pytest.fixture(scope="module")
def throw():
    return simulate_throw(9, "bmi270", 21.0)


def _cut(samples: ImuSamples, keep: slice) -> ImuSamples:
    mag = None if samples.mag_uT is None else samples.mag_uT[keep]
    return ImuSamples(samples.time_s[keep], samples.accel_g[keep], samples.gyro_dps[keep], mag)


def test_clean_capture_has_only_the_clip_flag(throw):
    samples, truth = throw
    result = process_imu(samples)
    assert truth.clipped_ms > 0
    assert result.flags == ["accel_clipped"]


def test_missing_still_periods_are_flagged(throw):
    samples, truth = throw
    late_start = _cut(samples, slice(int(truth.params["still_start_s"] * 476) + 20, None))
    assert "no_still_start" in process_imu(late_start).flags
    early_end = _cut(samples, slice(0, truth.peak_index + 100))
    flags = process_imu(early_end).flags
    assert "no_still_end" in flags and "no_still_start" not in flags


def test_magnet_near_the_sensor_is_flagged(throw):
    samples, _ = throw
    mag = samples.mag_uT.copy()
    mag[1500:1700] += [60.0, 0.0, 0.0]  # a steel rail next to the circle
    disturbed = ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps, mag)
    assert "mag_disturbed" in process_imu(disturbed).flags
    assert "mag_disturbed" not in process_imu(samples).flags


def test_gyro_over_range_is_flagged(throw):
    samples, _ = throw
    fast = ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps * 4.0, samples.mag_uT)
    assert "gyro_over_range" in process_imu(fast).flags


def test_motionless_capture_gives_zero_speed():
    t = np.arange(0, 2, 1 / 476)
    still = ImuSamples(t, np.tile([0.0, 0.0, 1.0], (len(t), 1)), np.zeros((len(t), 3)))
    result = process_imu(still)
    assert result.peak_speed_mps == 0.0 and result.release_angle_deg == 0.0
    assert np.all(result.position_m == 0)
    assert result.flags == []


def test_every_flag_has_a_sentence_and_summary_is_json(throw):
    samples, _ = throw
    summary = process_imu(samples).summary()
    json.dumps(summary)
    assert summary["messages"] == [flag_message(code, clipped_ms=summary["clipped_ms"])
                                   for code in summary["flags"]]
    assert flag_message("accel_clipped", clipped_ms=140.2) == \
        "accelerometer clipped for 140 ms: the pull of the turn went past what the sensor reads, so the speed in that stretch is estimated and shown as a range"
    for code in ("accel_clipped", "gyro_over_range", "no_still_start", "no_still_end",
                 "mag_disturbed", "clip_fit_poor"):
        assert FLAG_MESSAGES[code]


def test_calibration_is_applied_first(throw):
    samples, _ = throw
    cal = Calibration(accel_offset_g=(0.02, -0.01, 0.03), accel_slope=(1.01, 0.99, 1.0),
                      gyro_offset_dps=(0.5, -0.4, 0.2), gyro_slope=(1.1, 1.0, 0.95),
                      mag_hard_iron_uT=(3.0, -2.0, 10.0))
    # Undo the calibration on the data, then let process_imu apply it: same answer.
    raw = ImuSamples(
        samples.time_s,
        samples.accel_g / np.array(cal.accel_slope) + np.array(cal.accel_offset_g),
        samples.gyro_dps / np.array(cal.gyro_slope) + np.array(cal.gyro_offset_dps),
        samples.mag_uT + np.array(cal.mag_hard_iron_uT),
    )
    ours = process_imu(raw, calibration=cal)
    reference = process_imu(samples)
    assert abs(ours.peak_speed_mps - reference.peak_speed_mps) < 1e-6


def test_unknown_method_is_rejected(throw):
    with pytest.raises(ValueError, match="unknown method 'kalman': expected one of moladis, thesis"):
        process_imu(throw[0], method="kalman")


def test_long_clipped_stretch_is_flagged_uncertain():
    samples, truth = simulate_throw(6, "lsm9ds1_8g", 24.0)
    assert truth.clipped_ms > 600
    assert process_imu(samples, accel_range_g=8.0).flags == ["accel_clipped", "clip_fit_poor"]


def test_calibration_apply_closed_form_with_a_soft_iron_matrix():
    soft = ((1.1, 0.05, 0.0), (0.05, 0.9, 0.02), (0.0, 0.02, 1.0))
    cal = Calibration(accel_offset_g=(0.1, 0.0, -0.1), accel_slope=(2.0, 1.0, 0.5),
                      gyro_offset_dps=(1.0, 2.0, 3.0), gyro_slope=(1.0, 0.5, 2.0),
                      mag_hard_iron_uT=(10.0, -5.0, 2.0), mag_soft_iron=soft)
    raw = ImuSamples(np.array([0.0, 0.01]), np.array([[1.1, 1.0, 0.9], [0.1, 0.0, -0.1]]),
                     np.array([[2.0, 4.0, 6.0], [1.0, 2.0, 3.0]]), np.array([[20.0, 5.0, 4.0], [10.0, -5.0, 2.0]]))
    out = cal.apply(raw)
    assert np.allclose(out.accel_g, [[2.0, 1.0, 0.5], [0.0, 0.0, 0.0]])
    assert np.allclose(out.gyro_dps, [[1.0, 1.0, 6.0], [0.0, 0.0, 0.0]])
    # soft @ (raw - hard): (10, 10, 2) -> (11.5, 9.54, 2.2); the hard-iron point maps to zero.
    assert np.allclose(out.mag_uT, [[11.5, 9.54, 2.2], [0.0, 0.0, 0.0]])


def test_without_a_magnetometer_the_speed_is_the_same_and_only_heading_is_lost(throw):
    samples, truth = throw
    with_mag = process_imu(samples)
    no_mag = process_imu(ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps, None))
    assert "mag_disturbed" not in no_mag.flags and no_mag.flags == with_mag.flags
    assert abs(no_mag.peak_speed_mps / truth.peak_speed_mps - 1) < 0.02
    assert abs(no_mag.peak_speed_mps - with_mag.peak_speed_mps) < 0.01 * with_mag.peak_speed_mps
    assert abs(no_mag.release_height_m - with_mag.release_height_m) < 0.02
    # Horizontal distance from the start is heading-free too.
    k = with_mag.peak_index
    assert abs(np.hypot(*no_mag.position_m[k, :2]) - np.hypot(*with_mag.position_m[k, :2])) < 0.05


def test_a_number_from_the_smooth_refit_alone_is_marked_reconstructed(throw, monkeypatch):
    """Every lever-arm stretch falls back (model "none") and only the smoothest excess (clip_smooth,
    ALGORITHM.md step 13) gives the number: it is still a reconstructed number, the one the coach must read as
    "≈" (issue 22: peak_speed_reconstructed from the strategy that gave the number)."""
    from dataclasses import replace

    from moladis.kinematics import pipeline
    from moladis.kinematics.clipping import merged_stretches
    from moladis.kinematics.policy import POLICY
    from moladis.kinematics.reconstruction import Reconstruction, StretchFit

    class FallBack:
        """A lever-arm strategy whose every candidate failed: stretches at the clip level."""

        name = "fall_back"

        def reconstruct(self, capture, clip, base=None, only=None):
            stretches = [StretchFit(start=s, end=e, model="none", heldout_rms_g=float("nan"))
                         for s, e in (only or merged_stretches(clip.mask, capture.time_s))]
            out = Reconstruction(self.name, (capture.accel_g if base is None else base.accel_g).copy(), stretches)
            out.diagnostics.fell_back = True
            return out

    policy = replace(POLICY, constrained=FallBack(), unconstrained=FallBack())
    samples, _truth = throw
    result = pipeline.process_moladis(samples, policy=policy)
    left_alone = pipeline.process_moladis(samples, reconstruct=False)
    assert abs(result.peak_speed_mps - left_alone.peak_speed_mps) > 0.1  # the smooth refit moved it
    assert result.peak_speed_reconstructed is True
    assert result.number_from == "smooth_refit" and left_alone.number_from == "none"
