"""Reversing an end-anchored window with a gyro calibration in its header (issue 20): the body
rate played backwards is the CALIBRATED rate negated. `moladis detect` negates calibrated values
(window_samples); the server reverses counts (crud/end_anchored.reversed_session) and must land
on the same rates, as the device does (detectReverseSamples, firmware/tests/detect_test.cpp):
a count c becomes 2b - c. Negating the counts instead reads -(c - b) - 2b."""

from __future__ import annotations

import numpy as np

from moladis.app.crud.end_anchored import reversed_session
from moladis.detect import window_samples
from moladis.detect.machine import Window
from moladis.frames import Calibration, Session, session_to_imu
from moladis.frames.model import SessionHeader

BIAS = (143, -61, 9)


def _session() -> Session:
    cal = Calibration(gyro_bias=BIAS, gyro_gain_ppm=(2500, -1200, 0))
    raw = [(0 if i == 0 else 2101, 10 * i, 0, 1366, 100 * i, -37 * i, gz)
           for i, gz in enumerate((0, 900, -4000, 32700, -32760))]
    return Session(header=SessionHeader(sample_count=len(raw), calibration=cal), raw=raw)


def test_the_server_and_detect_negate_the_calibrated_rate():
    s = _session()
    fwd = session_to_imu(s)
    server = session_to_imu(reversed_session(s))
    detect = window_samples(fwd, Window(0, len(s.raw) - 1, 0, 0, None, False), reverse=True)
    ok = np.ones((5, 3), bool)
    ok[0, 2] = False  # 2 * 9 + 32760 does not fit an i16: saturated
    expected = -fwd.gyro_dps[::-1]
    np.testing.assert_allclose(detect.gyro_dps, expected)
    np.testing.assert_allclose(server.gyro_dps[ok], expected[ok], atol=1e-9,
                               err_msg="server's reversed counts do not read as the negated calibrated rate")
    np.testing.assert_allclose(server.accel_g, fwd.accel_g[::-1])
    rev = reversed_session(s).raw
    assert [r[6] for r in rev] == [32767, 18 - 32700, 18 + 4000, 18 - 900, 18]
    assert rev[4][4] == 2 * 143 and [r[0] for r in rev] == [0, 2101, 2101, 2101, 2101]
