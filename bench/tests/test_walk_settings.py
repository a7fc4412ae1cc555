"""The foot-mounted walk configuration: x-io's still rule on earth-frame acceleration, and the
throw pipeline's zero-velocity machinery driven by it."""

import dataclasses
import math

import numpy as np
import pytest

from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.stationary import EarthStillSettings, detect_stationary_earth, runs
from moladis.kinematics.types import STANDARD_GRAVITY_MPS2, ImuSamples
from moladis_bench.fusion import fusion_orientation
from moladis_bench.walks import (
    WALK_CONFIGS,
    WALK_GUARD_M,
    WALK_SETTINGS,
    WALK_SETTINGS_XIO_RULES,
    default_walk_dir,
    run_walk,
)

PERIOD_S = 0.01


def test_earth_still_widens_a_burst_by_the_margins():
    acc = np.zeros((400, 3))
    acc[100:150, 1] = 4.0  # above 3 m/s^2: moving on samples 100..149
    acc[300:310, 0] = 3.0  # exactly at the threshold: still (the rule is strictly above)
    still = detect_stationary_earth(acc, PERIOD_S, EarthStillSettings(margin_before_s=0.1, margin_after_s=0.2))
    # 10 samples earlier (0.1 s), 20 later (0.2 s): moving on 90..169.
    assert runs(~still) == [(90, 169)]


def test_earth_still_drops_still_runs_shorter_than_the_minimum():
    acc = np.zeros((300, 3))
    acc[100:110, 2] = 5.0
    acc[135:145, 2] = -5.0  # gap 110..134 minus margins (5 each side): still run 115..129, 15 samples
    settings = EarthStillSettings(margin_before_s=0.05, margin_after_s=0.05)
    assert (115, 129) in runs(detect_stationary_earth(acc, PERIOD_S, settings))
    longer = EarthStillSettings(margin_before_s=0.05, margin_after_s=0.05, min_still_s=0.16)
    assert runs(~detect_stationary_earth(acc, PERIOD_S, longer)) == [(95, 149)]


def _level_slide(duration_s: float, speed_mps: float, start_s: float = 1.0, total_s: float = 3.0) -> ImuSamples:
    """A level sensor, not rotating, sliding along x with v = V (1 - cos(2 pi tau / T)) / 2.

    Displacement in closed form: V T / 2. Peak acceleration pi V / T (12.6 m/s^2 here), so
    |a| <= 3 m/s^2 only within 19 ms of the zero crossings, which the 0.1 s margins cover."""
    t = np.arange(0.0, total_s, 0.002)
    tau = t - start_s
    inside = (tau >= 0) & (tau <= duration_s)
    ax = np.where(inside, math.pi * speed_mps / duration_s * np.sin(2 * math.pi * tau / duration_s), 0.0)
    accel_g = np.column_stack([ax / STANDARD_GRAVITY_MPS2, np.zeros_like(t), np.ones_like(t)])
    return ImuSamples(t, accel_g, np.zeros((len(t), 3)), None)


@pytest.mark.parametrize("orientation", ["smoother", fusion_orientation])
def test_walk_configuration_recovers_a_closed_form_slide(orientation):
    samples = _level_slide(duration_s=0.5, speed_mps=2.0)
    result = process_moladis(samples, orientation=orientation, zupt_still=EarthStillSettings())
    assert result.position_m[-1] == pytest.approx([0.5, 0.0, 0.0], abs=2e-3)
    assert result.peak_speed_mps == pytest.approx(2.0, rel=2e-3)
    assert np.all(result.velocity_mps[samples.time_s < 0.85] == 0.0)  # still before the margin


def test_walk_configurations_run_on_the_real_short_walk():
    path = default_walk_dir() / "short_walk.csv"
    assert path.exists(), f"x-io walk data expected at {path}"
    labels = [c.label for c in WALK_CONFIGS]
    assert len(set(labels)) == len(labels)
    result = run_walk(path, WALK_SETTINGS_XIO_RULES, xio_rerun_m=0.0)
    # Regression guard, loose on purpose (bench/accuracy.md: 0.251 m; the mask is fragile).
    assert result.final_error_m < 0.5
    assert result.path_length_m == pytest.approx(23.5, abs=1.5)


def _tilted_short_still(tilt_deg: float) -> ImuSamples:
    """Level and not rotating throughout (gyro 0), but during one short still run (~0.15 s,
    between two vertical pushes) the accelerometer reads up tilted by tilt_deg, as on a foot
    that is still decelerating in stance."""
    t = np.arange(0.0, 4.0, 0.002)
    accel = np.tile([0.0, 0.0, 1.0], (len(t), 1))
    tilt = math.radians(tilt_deg)
    accel[(t >= 1.1) & (t < 1.45)] = [math.sin(tilt), 0.0, math.cos(tilt)]
    accel[((t >= 1.0) & (t < 1.1)) | ((t >= 1.45) & (t < 1.55))] = [0.0, 0.0, 1.5]
    return ImuSamples(t, accel, np.zeros((len(t), 3)), None)


def _tilt_from_start_deg(q: np.ndarray, q0: np.ndarray) -> float:
    return math.degrees(2 * math.acos(min(1.0, abs(float(np.dot(q, q0))))))


@pytest.mark.parametrize("level_min_still_s, expected_deg", [(0.0, 2.0), (0.3, 0.0)])
def test_short_still_relevels_only_when_allowed(level_min_still_s, expected_deg):
    samples = _tilted_short_still(2.0)
    result = process_moladis(samples, stationary=WALK_SETTINGS.stationary, level_min_still_s=level_min_still_s)
    q = result.quaternion_wxyz
    short_still = (samples.time_s > 1.22) & (samples.time_s < 1.33)
    angles = [_tilt_from_start_deg(qk, q[0]) for qk in q[short_still]]
    assert np.allclose(angles, expected_deg, atol=1e-6)
    assert _tilt_from_start_deg(q[-1], q[0]) == pytest.approx(0.0, abs=1e-6)  # level at the end


def test_walk_default_relevels_only_at_the_opening_and_closing_stills():
    assert WALK_SETTINGS.level_min_still_s == pytest.approx(0.3)
    path = default_walk_dir() / "long_walk.csv"
    assert path.exists(), f"x-io walk data expected at {path}"
    result = run_walk(path, WALK_SETTINGS, xio_rerun_m=0.0)
    # bench/accuracy.md: 0.138 m (x-io 0.421); loose, the still mask is fragile.
    assert result.final_error_m < 0.3


def test_still_mask_replaces_the_detector():
    """The walk probes leave stances out through `still_mask`: the pipeline must use it as given."""
    samples = _level_slide(duration_s=0.5, speed_mps=2.0)
    detected = process_moladis(samples)
    assert detected.position_m[-1][0] == pytest.approx(0.5, abs=2e-3)
    # Declaring the middle of the slide still zeroes the velocity there: less distance covered.
    t = samples.time_s
    mask = (t < 0.9) | (t > 1.6) | ((t > 1.2) & (t < 1.3))
    forced = process_moladis(samples, still_mask=mask)
    assert forced.position_m[-1][0] < 0.45


def test_stance_count_counts_still_runs_between_the_opening_and_closing_stills():
    from moladis_bench.walk_probes import stance_count
    from moladis_bench.walks import WALK_STATIONARY

    period_s = 0.0025
    t = np.arange(0.0, 6.0, period_s)
    gyro = np.zeros((len(t), 3))
    # Four swings of 0.6 s (100 dps roll) with three 0.4 s stances between them, 1 s stills around.
    for start in (1.0, 2.0, 3.0, 4.0):
        gyro[(t >= start) & (t < start + 0.6), 0] = 100.0
    accel = np.tile([0.0, 0.0, 1.0], (len(t), 1))
    samples = ImuSamples(t, accel, gyro, None)
    assert stance_count(samples, WALK_STATIONARY) == 3
    # Margins of 0.2 s each side swallow a 0.4 s stance: none left.
    wide = dataclasses.replace(WALK_STATIONARY, margin_before_s=0.2, margin_after_s=0.2)
    assert stance_count(samples, wide) == 0


@pytest.mark.parametrize("walk", ["short_walk", "long_walk"])
def test_real_walks_stay_within_their_regression_guard(walk):
    # Issue 22: x-io's published 82 mm is no longer a target; today's 168 / 133 mm are guards.
    result = run_walk(default_walk_dir() / f"{walk}.csv", WALK_SETTINGS, xio_rerun_m=0.0)
    assert result.final_error_m <= WALK_GUARD_M[walk], (
        f"{walk}: final error {result.final_error_m:.3f} m, guard {WALK_GUARD_M[walk]:.3f} m")
