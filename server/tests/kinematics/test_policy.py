"""The reconstruction policy (policy.py): which strategy gives the number, and nobody writes the
clip report or the capture (issue 22)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from moladis.kinematics import process_imu, simulate_throw
from moladis.kinematics.clipping import detect_clipping
from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.policy import POLICY, ReconstructionPolicy
from moladis.kinematics.types import ImuSamples


@pytest.fixture(scope="module")
def clipped_throw():
    samples, truth = simulate_throw(6, "bmi270", 20.0)
    assert truth.clipped_ms > 100
    return samples, truth


def _cut(samples: ImuSamples, end_s: float) -> ImuSamples:
    keep = samples.time_s <= end_s
    return ImuSamples(samples.time_s[keep], samples.accel_g[keep], samples.gyro_dps[keep],
                      None if samples.mag_uT is None else samples.mag_uT[keep], 0,
                      None if samples.highg_g is None else samples.highg_g[keep])


def test_a_clipped_throw_that_ends_still_takes_the_smooth_refit(clipped_throw):
    samples, _ = clipped_throw
    result = process_imu(samples)
    assert result.number_from == "smooth_refit" and result.peak_speed_reconstructed


def test_a_capture_that_ends_in_motion_takes_the_unconstrained_lever_arms(clipped_throw):
    samples, truth = clipped_throw
    result = process_imu(_cut(samples, truth.peak_time_s + 0.4))
    assert "no_still_end" in result.flags and "accel_clipped" in result.flags
    assert result.number_from == "lever_arm_fit" and result.peak_speed_reconstructed


def test_without_the_smooth_refit_the_constrained_fit_gives_the_number(clipped_throw):
    samples, _ = clipped_throw

    class NoRefit:
        name = "no_refit"

        def reconstruct(self, capture, clip, base=None):
            return dataclasses.replace(base, strategy=self.name)

    result = process_moladis(samples, policy=dataclasses.replace(POLICY, smooth=NoRefit()))
    assert result.number_from == "constrained_fit" and result.peak_speed_reconstructed
    assert result.peak_speed_mps != process_imu(samples).peak_speed_mps


def test_the_add_on_measures_and_nothing_is_reconstructed():
    samples, truth = simulate_throw(6, "bmi270+adxl375", 20.0)
    assert truth.clipped_ms > 100
    result = process_imu(samples, accel_range_g=16.0)
    assert result.number_from == "highg_fusion" and result.accel_source == "highg"
    assert not result.peak_speed_reconstructed and "accel_clipped" not in result.flags
    without = process_moladis(samples, use_highg=False)
    assert without.number_from == "smooth_refit"


def test_an_unclipped_throw_models_nothing():
    samples, truth = simulate_throw(0, "highg", 20.0)
    assert truth.clipped_ms == 0
    result = process_imu(samples, accel_range_g=200.0)
    assert result.number_from == "none" and not result.peak_speed_reconstructed


def test_no_strategy_writes_the_clip_report_or_the_capture(clipped_throw):
    """Every strategy reads the detection's ClipReport and the capture, none writes them: the
    report is frozen, and its arrays and the samples are as they were after a whole run."""
    samples, _ = clipped_throw
    report = detect_clipping(samples.accel_g, 16.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.mask = np.zeros_like(report.mask)
    before = samples.accel_g.copy(), samples.gyro_dps.copy()
    seen = []

    class Watch(type(POLICY.constrained)):
        def reconstruct(self, capture, clip, base=None):
            kept = clip.mask.copy(), clip.level_g.copy(), capture.accel_g.copy()
            out = super().reconstruct(capture, clip, base)
            seen.append(all(np.array_equal(a, b) for a, b in zip(kept, (clip.mask, clip.level_g, capture.accel_g))))
            return out

    process_moladis(samples, policy=ReconstructionPolicy(constrained=Watch()))
    assert seen == [True]
    assert np.array_equal(samples.accel_g, before[0]) and np.array_equal(samples.gyro_dps, before[1])
