"""bench_arming's helpers: the turn rate a throw is credited with, and the settings it sweeps."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from moladis.detect import DEFAULT_SETTINGS
from moladis_bench.bench_arming import RATE_AFTER_S, RATE_BEFORE_S, arming_settings, throw_turn_rates


def test_a_throw_gets_the_highest_rate_of_its_span_and_nothing_outside_it():
    time_s = np.arange(0, 20, 0.01)
    rate = np.zeros_like(time_s)
    rate[(time_s > 9.0) & (time_s < 10.0)] = 450.0  # the turn before a release at 10.1 s
    rate[(time_s > 12.0) & (time_s < 12.5)] = 900.0  # a later motion, outside the span
    rate[time_s < 10.1 - RATE_BEFORE_S - 0.05] = 1000.0  # an earlier one, outside too
    (got,) = throw_turn_rates(rate, time_s, [10.1])
    assert got == 450.0
    assert RATE_AFTER_S < 12.0 - 10.1  # the premise: 12 s is after the span


def test_a_release_with_no_sample_in_its_span_is_nan():
    time_s = np.arange(0, 5, 0.01)
    (got,) = throw_turn_rates(np.ones_like(time_s), time_s, [50.0])
    assert math.isnan(got)


def test_the_sweep_changes_the_arming_threshold_only():
    s = arming_settings(350.0)
    assert s.core_peak_dps == 350.0
    assert dataclasses.replace(s, core_peak_dps=DEFAULT_SETTINGS.core_peak_dps) == DEFAULT_SETTINGS
