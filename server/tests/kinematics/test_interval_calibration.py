"""The interval's class calibration (issue 22): the pure function, and the firmware's copy of the table."""

import re
from pathlib import Path

import numpy as np
import pytest

from moladis.kinematics import interval_calibration as ic
from moladis.kinematics.interval_calibration import CALIBRATION, ClassCalibration, calibrated_interval

FIRMWARE = Path(__file__).resolve().parents[3] / "firmware/lib/core/src/interval_calibration.cpp"


def test_each_side_is_the_larger_of_the_scaled_spread_and_the_floor():
    table = {key: ClassCalibration(2.0, 3.0, 0.01, 0.05) for key in CALIBRATION}
    # spread 0.1 below, 0.2 above a 20 m/s peak: 2 x 0.1 = 0.2 beats 1 % (0.2 tie), 5 % (1.0) beats 3 x 0.2
    assert calibrated_interval(20.0, 19.9, 20.2, 1, False, table) == pytest.approx((19.8, 21.0))
    assert calibrated_interval(20.0, 19.0, 20.0, 1, False, table) == pytest.approx((18.0, 21.0))
    assert calibrated_interval(1.0, 0.0, 1.0, 3, True, {**table, ("closed", 3, True): ClassCalibration(5.0, 1.0, 0, 0)})[0] == 0.0
    # The ends pick the row: the same spread, another class.
    wide = {**table, ("long_open", 1, False): ClassCalibration(1.0, 1.0, 0.2, 0.3)}
    assert calibrated_interval(20.0, 19.9, 20.2, 1, False, wide, ends="long_open") == pytest.approx((16.0, 26.0))


def test_a_class_out_of_range_is_refused_with_what_arrived():
    with pytest.raises(ValueError, match="clipped axes: need 0..3, got 4"):
        calibrated_interval(20.0, 19.0, 21.0, 4, False)
    with pytest.raises(ValueError, match="interval ends: need one of closed, short_open, long_open, unanchored, got 'open'"):
        calibrated_interval(20.0, 19.0, 21.0, 1, False, ends="open")


def test_the_ends_come_from_the_closing_still_and_the_time_from_the_anchoring_still_to_the_peak():
    assert ic.interval_ends(True, 5.0) == "closed"
    assert ic.interval_ends(True, 0.2) == "closed"
    assert ic.interval_ends(False, ic.SHORT_OPEN_MAX_S) == "short_open"
    assert ic.interval_ends(False, 0.4) == "short_open"
    assert ic.interval_ends(False, ic.SHORT_OPEN_MAX_S + 0.01) == "long_open"
    # No still at either end (issue 20 round 14): unanchored, whatever the time; a closing still wins.
    assert ic.interval_ends(False, 0.4, has_opening_still=False) == "unanchored"
    assert ic.interval_ends(False, 5.0, has_opening_still=False) == "unanchored"
    assert ic.interval_ends(True, 5.0, has_opening_still=False) == "closed"


def test_every_class_has_constants_and_none_narrows_the_interval():
    assert set(CALIBRATION) == {(e, a, f) for e in ic.ENDS for a in range(4) for f in (False, True)}
    for c in CALIBRATION.values():
        assert c.scale_down >= 1.0 and c.scale_up >= 1.0 and c.floor_down >= 0.0 and c.floor_up >= 0.0


def test_a_capture_with_no_closing_still_is_never_held_tighter_than_one_with():
    """Without a closing still nothing removes the drift: the floors never shrink (the bench's
    fit is free to choose; this is the physics it must respect)."""
    for e in ("short_open", "long_open", "unanchored"):
        for a in range(4):
            for f in (False, True):
                open_, closed = CALIBRATION[(e, a, f)], CALIBRATION[("closed", a, f)]
                assert open_.floor_down >= closed.floor_down and open_.floor_up >= closed.floor_up, (e, a, f)


def test_the_firmware_table_is_this_table():
    """interval_calibration.cpp's kIntervalCalibration[ends][fused][axes], in the same order, and
    the class boundary in its header."""
    text = FIRMWARE.read_text()
    body = text[text.index("kIntervalCalibration[4][2][4] = {"):]
    body = body[:body.index("};\n// clang-format on")]
    body = re.sub(r"//[^\n]*", "", body)
    rows = re.findall(r"\{([-\d.ef, ]+)\}", body)
    numbers = [[float(x.strip().rstrip("f")) for x in row.split(",")] for row in rows]
    assert len(numbers) == 32, f"expected 32 classes in {FIRMWARE.name}, found {len(numbers)}"
    keys = [(e, a, f) for e in ic.ENDS for f in (False, True) for a in range(4)]
    for i, key in enumerate(keys):
        c = CALIBRATION[key]
        assert numbers[i] == pytest.approx([c.scale_down, c.scale_up, c.floor_down, c.floor_up], abs=1e-6), key
    header = (FIRMWARE.parent / "moladis/core/interval_calibration.h").read_text()
    found = re.search(r"kIntervalShortOpenMaxS = ([\d.]+)f", header)
    assert found, "kIntervalShortOpenMaxS not found in interval_calibration.h"
    assert float(found.group(1)) == ic.SHORT_OPEN_MAX_S


def test_the_module_is_pure_numbers_and_one_function():
    """The device runs the same function: no numpy, no I/O in the module."""
    source = Path(ic.__file__).read_text()
    assert "import numpy" not in source and "open(" not in source


def test_the_pipeline_reports_its_own_interval_widened_by_the_class_and_it_holds_unclipped_throws():
    """Unclipped, moladis-1.7's interval was sensor noise alone (~0.1 % wide) while the peak is
    0.1-1 % off: it missed most throws (bench/interval.md, "own cover"). Issue 22's class floor holds them."""
    from moladis.kinematics import process_imu, simulate_throw

    own_missed = 0
    for seed in range(4):
        samples, truth = simulate_throw(seed, "highg", 14.0 + 3.0 * seed)
        r = process_imu(samples, accel_range_g=200.0)
        assert (r.clipped_axes, r.highg_fused) == (0, False)
        assert (r.peak_speed_low_mps, r.peak_speed_high_mps) == pytest.approx(
            calibrated_interval(r.peak_speed_mps, *r.own_interval_mps, 0, False), abs=1e-12)
        assert r.peak_speed_low_mps <= truth.peak_speed_mps <= r.peak_speed_high_mps, seed
        own_missed += not (r.own_interval_mps[0] <= truth.peak_speed_mps <= r.own_interval_mps[1])
    assert own_missed >= 1  # the case this calibration exists for


def test_a_window_cut_in_the_follow_through_and_an_end_anchored_one_get_their_own_class():
    """The pipeline keys the ends on what it knows: no closing still, and how long after the
    anchoring still the peak came. A forward cut 0.5 s after the release integrated the wind-up
    and the turn; the same throw run backwards from its closing still only the follow-through."""
    from moladis.detect import window_samples
    from moladis.detect.machine import Window
    from moladis.kinematics import process_imu, simulate_throw
    from moladis.kinematics.pipeline import process_moladis

    samples, truth = simulate_throw(3, "bmi270")
    whole = process_imu(samples)
    assert whole.interval_ends == "closed" and "no_still_end" not in whole.flags
    keep = samples.time_s <= truth.peak_time_s + 0.5
    n = int(keep.sum())
    cut = process_imu(window_samples(samples, Window(0, n - 1, 0, 0, None, False)))
    assert "no_still_end" in cut.flags and cut.interval_ends == "long_open"
    assert cut.anchor_to_peak_s > ic.SHORT_OPEN_MAX_S
    # Played backwards from the closing still, starting 0.4 s before the release (no still there).
    start = int(np.searchsorted(samples.time_s, truth.peak_time_s - 0.4))
    back = process_imu(window_samples(samples, Window(start, len(samples) - 1, start, start, None, True),
                                      reverse=True))
    assert "no_still_end" in back.flags and back.interval_ends == "short_open"
    assert 0.0 < back.anchor_to_peak_s <= ic.SHORT_OPEN_MAX_S
    # No still at either end (issue 20 round 14): from 0.4 s before the release to 0.5 s after it.
    stop = int(np.searchsorted(samples.time_s, truth.peak_time_s + 0.5))
    neither = process_imu(window_samples(samples, Window(start, stop, start, start, None, True), reverse=True))
    assert {"no_still_start", "no_still_end"} <= set(neither.flags) and neither.interval_ends == "unanchored"
    assert neither.peak_speed_low_mps <= (1 - ic.UNANCHORED_FLOOR_DOWN) * neither.peak_speed_mps + 1e-9
    assert neither.peak_speed_high_mps >= (1 + ic.UNANCHORED_FLOOR_UP) * neither.peak_speed_mps - 1e-9
    # The reported interval is the class's calibration of the own one.
    for r in (cut, back, neither):
        assert (r.peak_speed_low_mps, r.peak_speed_high_mps) == pytest.approx(calibrated_interval(
            r.peak_speed_mps, *r.own_interval_mps, r.clipped_axes, r.highg_fused, ends=r.interval_ends), abs=1e-12)
    raw = process_moladis(window_samples(samples, Window(0, n - 1, 0, 0, None, False)), calibrate_interval=False)
    assert raw.interval_ends == "long_open"  # the class is known even when the calibration is off
