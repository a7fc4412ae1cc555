"""Windows with no still at either end (issue 20 round 14): the release from the turn's whip."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from moladis.detect import DEFAULT_SETTINGS, open_end, process_window
from moladis.detect.features import compute_features, whip_peak
from moladis.detect.machine import Window
from moladis.kinematics import simulate_throw


def test_the_whip_peak_is_the_highest_averaged_turn_rate_of_the_core():
    samples, _ = simulate_throw(5)
    f = compute_features(samples.accel_g, samples.gyro_dps, DEFAULT_SETTINGS)
    for first, last in ((300, 2500), (1000, 1400), (0, 50)):
        k = whip_peak(samples.gyro_dps, first, last, DEFAULT_SETTINGS)
        assert first <= k <= last
        assert k == first + int(np.argmax(f.turn_dps[first:last + 1])), (first, last)


def _throw_window(seed: int, before_s: float, after_s: float):  # noqa: ANN202
    samples, truth = simulate_throw(seed)
    t = samples.time_s
    start, end = np.searchsorted(t, [truth.peak_time_s - before_s, truth.peak_time_s + after_s])
    f = compute_features(samples.accel_g, samples.gyro_dps, DEFAULT_SETTINGS)
    hot = np.flatnonzero(f.hot[start:end + 1]) + start  # the turn: its first to last hot sample
    return samples, truth, Window(int(start), int(end), int(hot[0]), int(hot[-1]), None, False)


def test_a_window_with_no_still_at_either_end_keeps_a_peak_near_the_whip_and_replaces_one_far_from_it():
    samples, truth, w = _throw_window(3, 1.5, 0.5)
    d = process_window(samples, w)
    assert {"no_still_start", "no_still_end"} <= set(d.result.flags), d.result.flags
    whip = whip_peak(samples.gyro_dps, w.core_start, w.core_end, DEFAULT_SETTINGS)
    peak = w.start + (w.end - w.start - d.result.peak_index)  # reversed: back on the stream's clock
    s = DEFAULT_SETTINGS
    assert whip - s.whip_peak_before_n <= peak <= whip + s.whip_peak_after_n  # this one reads true
    assert d.release_index == peak
    assert abs(d.release_s - truth.peak_time_s) < 0.02
    # A peak outside the span around the whip (here: a span of one sample) gives way to the whip's
    # release, sample for sample.
    narrow = dataclasses.replace(s, whip_peak_before_n=0, whip_peak_after_n=0)
    far = process_window(samples, w, narrow)
    assert peak != whip and far.release_index == whip + s.whip_release_n
    assert far.release_s == pytest.approx(samples.time_s[far.release_index])
    assert abs(far.release_s - truth.peak_time_s) < 0.1


def test_a_window_with_a_still_keeps_the_pipelines_peak_as_its_release():
    samples, truth = simulate_throw(3)
    n = len(samples) - 1
    f = compute_features(samples.accel_g, samples.gyro_dps, DEFAULT_SETTINGS)
    hot = np.flatnonzero(f.hot)
    d = process_window(samples, Window(0, n, int(hot[0]), int(hot[-1]), (0, 100), True))
    assert not open_end(d.result), d.result.flags
    assert d.release_index == d.result.peak_index


def test_a_window_with_one_still_missing_takes_the_whips_release_when_its_peak_is_far_from_it():
    """Round 15: the whip check runs whenever a still is missing at an end (open_end), not only
    at both: a clipped end-anchored window read its speed peak 0.24-0.51 s off (blind2)."""
    samples, truth = simulate_throw(3)
    t = samples.time_s
    end = int(np.searchsorted(t, truth.peak_time_s + 0.5))  # cut in the follow-through
    f = compute_features(samples.accel_g, samples.gyro_dps, DEFAULT_SETTINGS)
    hot = np.flatnonzero(f.hot[:end + 1])
    w = Window(0, end, int(hot[0]), int(hot[-1]), (0, 100), False)
    d = process_window(samples, w)
    assert open_end(d.result) and "no_still_start" not in d.result.flags, d.result.flags
    assert d.release_index == d.result.peak_index  # near the whip: kept
    s = DEFAULT_SETTINGS
    narrow = dataclasses.replace(s, whip_peak_before_n=0, whip_peak_after_n=0)
    far = process_window(samples, w, narrow)
    whip = whip_peak(samples.gyro_dps, w.core_start, w.core_end, s)
    assert d.release_index != whip and far.release_index == whip + s.whip_release_n
    assert abs(far.release_s - truth.peak_time_s) < 0.1
