"""moladis-1.7's smooth-excess step (clip_smooth.py) on real pipeline inputs."""

import numpy as np
import pytest

from moladis.kinematics import clip_smooth, pipeline
from moladis_bench import generator_bench as bench
from moladis.kinematics.clipping import merged_stretches, velocity_left_at_closing_still
from moladis.kinematics.policy import ReconstructionPolicy

# A fast torque_chain throw on the BMI270 (one long stretch, +-16 g) and a slower one.
FAST = ("torque_chain", 20, "bmi270", 24.0)


def _inputs(generator, seed, sensor, speed, monkeypatch, cut_end_s=0.0):
    """What process_moladis hands the smooth refit (clip_smooth.SmoothRefit), and its result."""
    samples, truth = bench.throw_capture(generator, bench.available_generators()[generator], seed, sensor, speed)
    if cut_end_s:
        keep = samples.time_s <= samples.time_s[-1] - cut_end_s
        samples = type(samples)(samples.time_s[keep], samples.accel_g[keep], samples.gyro_dps[keep],
                                None if samples.mag_uT is None else samples.mag_uT[keep], 0)
    seen = {}

    class Spy(clip_smooth.SmoothRefit):
        def reconstruct(self, capture, clip, base=None):
            out = super().reconstruct(capture, clip, base)
            seen["args"] = (base.accel_g, capture.accel_g, clip, capture.time_s, capture.gyro_rps, capture.rot,
                            capture.still)
            seen["out"] = (out.accel_g, out.diagnostics.refitted_runs)
            return out

    result = pipeline.process_moladis(samples, accel_range_g=16.0, policy=ReconstructionPolicy(smooth=Spy()))
    return seen, result, truth


def _velocity_left_mps(accel_g, rot, t, still, stretch):
    """|earth velocity| at the still closing the stretch's run, integrating accel_g as is."""
    return float(np.linalg.norm(velocity_left_at_closing_still(accel_g, rot, t, still, stretch)))


def test_the_refit_lets_the_athlete_stop_and_never_reads_below_the_level(monkeypatch):
    seen, result, truth = _inputs(*FAST, monkeypatch)
    fixed16, raw, clip, t, gyro, rot, still = seen["args"]
    smooth, refitted = seen["out"]
    assert refitted == 1 and clip.mask.sum() > 100
    # At the clip level the athlete would not stop; the refit leaves about the drift.
    stretch = merged_stretches(clip.mask, t)[0]
    assert _velocity_left_mps(raw, rot, t, still, stretch) > 5.0
    assert _velocity_left_mps(smooth, rot, t, still, stretch) < clip_smooth.DRIFT_MPS * np.sqrt(3.0)
    # Clipped samples read at least the level; nothing else moved.
    rows, axes = np.nonzero(clip.mask)
    level = np.abs(clip.level_g[axes, (raw[rows, axes] > 0).astype(int)])
    assert np.all(np.abs(smooth[rows, axes]) >= level - 1e-9)
    assert np.array_equal(smooth[~clip.mask], fixed16[~clip.mask])
    # The number is the refit's and the range holds it (1.6's range widened to include it).
    assert result.peak_speed_low_mps <= result.peak_speed_mps <= result.peak_speed_high_mps
    assert abs(result.peak_speed_mps / truth.peak_speed_mps - 1.0) < 0.05


def test_without_a_closing_still_the_lever_arm_fit_stays(monkeypatch):
    # Cut the capture right after the throw: no closing still, nothing to pin the excess.
    seen, result, _ = _inputs(*FAST, monkeypatch, cut_end_s=1.9)  # the stretch ends at 3.81 s of 5.98
    assert "no_still_end" in result.flags
    smooth, refitted = seen["out"]
    assert refitted == 0
    assert np.array_equal(smooth, seen["args"][0])


@pytest.mark.parametrize("speed", [18.0, 24.0])
def test_the_excess_has_the_sign_of_the_reading(monkeypatch, speed):
    seen, _, _ = _inputs("segment_chain", 3, "lsm9ds1_16g", speed, monkeypatch)
    fixed16, raw, clip, *_ = seen["args"]
    smooth, _ = seen["out"]
    rows, axes = np.nonzero(clip.mask)
    assert len(rows) > 0
    # Outward from the level on every clipped sample (>= 0 excess, in the reading's direction).
    assert np.all(np.sign(smooth[rows, axes]) == np.sign(raw[rows, axes]))
    assert np.all(np.abs(smooth[rows, axes]) >= np.abs(raw[rows, axes]) - 1e-9)
