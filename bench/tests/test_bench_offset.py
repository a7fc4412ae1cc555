"""bench_offset: the field offset reaches the samples the IMU did not clip, and the fitted floor
covers what the offset records need."""

import numpy as np

from moladis.kinematics.types import ImuSamples
from moladis_bench.bench_interval import FLOOR_MARGIN, IntervalRecord
from moladis_bench.bench_offset import BEFORE, fit_offset_floors, offset_of, with_offset


def test_the_offset_moves_every_sample_but_those_at_the_rail():
    accel = np.array([[0.0, 0.0, 1.0], [16.0, -3.0, 0.5], [15.99, -16.0, 2.0]])
    s = ImuSamples(np.arange(3) * 0.0021, accel, np.zeros((3, 3)))
    moved = with_offset(s, np.array([0.02, -0.01, 0.03]), 16.0).accel_g
    assert np.allclose(moved[0], [0.02, -0.01, 1.03])
    assert moved[1, 0] == 16.0 and np.isclose(moved[1, 1], -3.01)  # the railed axis stays at the rail
    assert moved[2, 0] == 16.0 and moved[2, 1] == -16.0  # pushed over the rail: clipped there, as the IMU would
    b = offset_of("simulator", 300, "bmi270")
    assert np.all(np.abs(b) <= 0.030) and not np.allclose(b, offset_of("simulator", 301, "bmi270"))


def _records(errors_pct):
    """Closed-still 0-axes records of one generator whose reading is off by each error (%)."""
    return [IntervalRecord("simulator", "bmi270", 300 + i, 12.0, 12.0 * (1 + e / 100), 12.0 * (1 + e / 100),
                           12.0 * (1 + e / 100), 0.0, 0.0, 0, False, "whole", True, 1.0)
            for i, e in enumerate(errors_pct)]


def test_the_floor_rises_to_hold_the_offset_records_and_no_further_than_needed():
    # 40 records reading 0-3.9 % high: the truth is below them, the lower floor must reach ~3.9 %.
    rows = fit_offset_floors(_records([0.1 * i for i in range(40)]))
    down = rows[("closed", "0 axes")].floor_down
    need = 3.9 / 4.0 * 3.9 / 100  # 2.5 % of 40 may miss: the 39th largest of 0..3.9 % (3.8 %)
    assert need <= down <= FLOOR_MARGIN * 0.039 + 1e-4
    assert rows[("closed", "0 axes")].floor_up == BEFORE[("closed", "0 axes")].floor_up  # nothing needed above
    assert rows[("long_open", "0 axes")] == BEFORE[("long_open", "0 axes")]  # no records: the row as it was
