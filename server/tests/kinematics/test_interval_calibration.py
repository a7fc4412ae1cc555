"""The interval's class calibration (issue 22): the pure function, and the firmware's copy of the table."""

import re
from pathlib import Path

import pytest

from moladis.kinematics import interval_calibration as ic
from moladis.kinematics.interval_calibration import CALIBRATION, ClassCalibration, calibrated_interval

FIRMWARE = Path(__file__).resolve().parents[3] / "firmware/lib/core/src/interval_calibration.cpp"


def test_each_side_is_the_larger_of_the_scaled_spread_and_the_floor():
    table = {key: ClassCalibration(2.0, 3.0, 0.01, 0.05) for key in CALIBRATION}
    # spread 0.1 below, 0.2 above a 20 m/s peak: 2 x 0.1 = 0.2 beats 1 % (0.2 tie), 5 % (1.0) beats 3 x 0.2
    assert calibrated_interval(20.0, 19.9, 20.2, 1, False, table) == pytest.approx((19.8, 21.0))
    assert calibrated_interval(20.0, 19.0, 20.0, 1, False, table) == pytest.approx((18.0, 21.0))
    assert calibrated_interval(1.0, 0.0, 1.0, 3, True, {**table, (3, True): ClassCalibration(5.0, 1.0, 0, 0)})[0] == 0.0


def test_a_class_out_of_range_is_refused_with_what_arrived():
    with pytest.raises(ValueError, match="clipped axes: need 0..3, got 4"):
        calibrated_interval(20.0, 19.0, 21.0, 4, False)


def test_every_class_has_constants_and_none_narrows_the_interval():
    assert set(CALIBRATION) == {(a, f) for a in range(4) for f in (False, True)}
    for c in CALIBRATION.values():
        assert c.scale_down >= 1.0 and c.scale_up >= 1.0 and c.floor_down >= 0.0 and c.floor_up >= 0.0


def test_the_firmware_table_is_this_table():
    """interval_calibration.cpp's kIntervalCalibration[fused][axes], in the same order."""
    text = FIRMWARE.read_text()
    body = text[text.index("kIntervalCalibration[2][4] = {"):]
    body = body[:body.index("};")]
    rows = re.findall(r"\{([-\d.ef, ]+)\}", body)
    numbers = [[float(x.strip().rstrip("f")) for x in row.split(",")] for row in rows]
    assert len(numbers) == 8, f"expected 8 classes in {FIRMWARE.name}, found {len(numbers)}"
    for i, (fused, axes) in enumerate((f, a) for f in (False, True) for a in range(4)):
        c = CALIBRATION[(axes, fused)]
        assert numbers[i] == pytest.approx([c.scale_down, c.scale_up, c.floor_down, c.floor_up], abs=1e-6), (axes, fused)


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
