"""The speed gate after the pipeline (round 8, issue 20): a practice swing whose last sweep is a
core (nothing answers it, so the counter-swing rule cannot) is measured right, at 8-11 m/s, and
must not be a throw; a throw of 12 m/s or more must be, even read low, while its interval holds
it. One sweep from a still to a still is the cleanest such swing: the pipeline reads it within
0.1 % (closing still, nothing clipped), so only the gate decides."""

from __future__ import annotations

import numpy as np
import pytest

from moladis.detect import DEFAULT_SETTINGS, accepts, detect_throws
from moladis.kinematics import KinematicsResult

from . import streams as st


def _one_sweep(hand_speed_mps: float):
    sweep = st.swings(1, 0.7, hand_speed_mps, radius_m=1.0)
    half = len(sweep[0]) // 2  # one sweep, one sense, from rest to rest
    return st.stitch([st.still(3.0), (sweep[0][:half], sweep[1][:half]), st.still(3.0)])


@pytest.mark.parametrize("hand_speed_mps", [10.5, 11.0])
def test_a_swing_measured_right_above_the_point_gate_is_not_a_throw(hand_speed_mps):
    samples = _one_sweep(hand_speed_mps)
    (cut,) = detect_throws(samples, keep_rejected=True)
    r = cut.result
    # The premise: the window is cut and measured right, above the 9 m/s point gate.
    assert abs(r.peak_speed_mps - hand_speed_mps) < 0.02 * hand_speed_mps, r.peak_speed_mps
    assert r.peak_speed_mps >= DEFAULT_SETTINGS.min_peak_speed_mps
    assert r.peak_speed_high_mps < DEFAULT_SETTINGS.min_peak_high_mps, (
        f"expected the swing's interval to end under the {DEFAULT_SETTINGS.min_peak_high_mps} m/s "
        f"floor, got [{r.peak_speed_low_mps:.2f}, {r.peak_speed_high_mps:.2f}]")
    found = detect_throws(samples)
    assert found == [], f"expected no throw for a {hand_speed_mps} m/s swing, got {[t.line() for t in found]}"


def test_the_same_sweep_at_a_slow_throws_speed_is_a_throw():
    (found,) = detect_throws(_one_sweep(12.5))
    assert found.accepted and abs(found.result.peak_speed_mps - 12.5) < 0.25


def _result(peak: float, low: float, high: float) -> KinematicsResult:
    z = np.zeros(1)
    return KinematicsResult(time_s=z, position_m=np.zeros((1, 3)), velocity_mps=np.zeros((1, 3)),
                            speed_mps=z, peak_speed_mps=peak, peak_time_s=0.0, release_height_m=0.0,
                            release_angle_deg=0.0, clipped_ms=0.0, peak_speed_low_mps=low,
                            peak_speed_high_mps=high)


def test_the_rule_keys_on_the_interval_and_keeps_the_point_gate():
    floor = DEFAULT_SETTINGS.min_peak_high_mps
    # A 12 m/s throw read 11 % low with an honest interval is kept (blind's long reversed windows).
    assert accepts(_result(10.7, 8.0, 15.0))
    assert accepts(_result(12.0, 11.9, floor))  # the floor itself is a throw
    assert not accepts(_result(10.9, 10.5, floor - 0.01))  # a swing measured right
    assert not accepts(_result(8.9, 6.0, 14.0))  # under the point gate, whatever the interval
    assert not accepts(_result(float("nan"), float("nan"), float("nan")))
