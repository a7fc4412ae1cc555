"""The high-g add-on from the wire to ImuSamples.highg_g (SPEC 4.5): units, rotation, resampling."""

from __future__ import annotations

import numpy as np
import pytest

from moladis.frames import FrameError, capture_log_from_imu, decode_capture_log, session_to_imu
from moladis.kinematics import ImuSamples

ROT_Z90_PPM = (0, -1000000, 0, 1000000, 0, 0, 0, 0, 1000000)  # x_imu = -y_highg, y_imu = x_highg


def _imu(n: int = 400, rate_hz: float = 476.0) -> ImuSamples:
    t = np.arange(n) / rate_hz
    accel = np.column_stack([10 * np.sin(7 * t), 5 * np.cos(3 * t), 1 + 0 * t])
    return ImuSamples(time_s=t, accel_g=accel, gyro_dps=np.zeros((n, 3)))


def _highg_truth(t: np.ndarray) -> np.ndarray:
    """A specific force in the IMU frame reaching 40 g, beyond the IMU's 16 g."""
    return np.column_stack([40 * np.sin(7 * t), 25 * np.cos(3 * t), 1 + 0 * t])


def test_highg_samples_arrive_in_g_rotated_into_the_imu_frame_on_imu_times():
    imu = _imu()
    th = np.arange(0, imu.time_s[-1] + 0.002, 1 / 800)
    truth_imu_axes = _highg_truth(th)
    r = np.asarray(ROT_Z90_PPM).reshape(3, 3) * 1e-6
    own_axes = truth_imu_axes @ r  # v_highg = R^T v_imu
    log = capture_log_from_imu(imu, highg={"highg_g": own_axes, "time_s": th, "rotation_ppm": ROT_Z90_PPM})
    session = decode_capture_log(log)
    assert session.header.spec_version == 2 and session.header.highg.sample_count == len(th)
    out = session_to_imu(session)
    assert out.highg_g.shape == (len(imu.time_s), 3)
    expected = _highg_truth(imu.time_s)
    # 49 mg quantisation plus linear interpolation between 1.25 ms samples of a 7 rad/s, 40 g wave.
    assert np.abs(out.highg_g - expected).max() < 0.06
    # Without the rotation, x and y would be swapped: the check above would fail by tens of g.
    assert np.abs(out.highg_g[:, 0] - expected[:, 1]).max() > 10


def test_highg_start_offset_shifts_the_resampling():
    imu = _imu()
    th = np.arange(0, imu.time_s[-1] + 0.002, 1 / 800) + 0.010  # the add-on starts 10 ms late
    log = capture_log_from_imu(imu, highg={"highg_g": _highg_truth(th), "time_s": th})
    session = decode_capture_log(log)
    assert session.highg_frame_t_us[0] == 10000
    out = session_to_imu(session)
    inside = imu.time_s >= th[0]
    assert np.abs(out.highg_g[inside] - _highg_truth(imu.time_s[inside])).max() < 0.06


def test_rows_outside_the_add_on_window_are_not_recorded():
    """The device keeps a window of add-on samples around the IMU's clipping (highg.h): the IMU
    rows outside it are NaN (no measurement), not the window's first or last sample held."""
    imu = _imu()
    th = np.arange(0.30, 0.60, 1 / 800)  # a 0.3 s window in a 0.84 s capture
    log = capture_log_from_imu(imu, highg={"highg_g": _highg_truth(th), "time_s": th})
    out = session_to_imu(decode_capture_log(log))
    t = out.time_s - out.time_s[0]
    inside = (t >= th[0]) & (t <= th[-1])
    assert np.all(np.isfinite(out.highg_g[inside])) and inside.sum() > 100
    assert np.abs(out.highg_g[inside] - _highg_truth(t[inside])).max() < 0.06
    far = (t < th[0] - 1 / 800) | (t > th[-1] + 1 / 800)
    assert far.sum() > 200 and np.all(np.isnan(out.highg_g[far]))


def test_v1_capture_has_no_highg():
    log = capture_log_from_imu(_imu())
    session = decode_capture_log(log)
    assert session.header.spec_version == 1 and session.header.highg is None
    assert session_to_imu(session).highg_g is None


def test_unknown_part_or_range_is_refused_by_name():
    imu = _imu(10)
    with pytest.raises(FrameError, match="high-g part and range") as exc:
        capture_log_from_imu(imu, highg={"highg_g": np.zeros((4, 3)), "time_s": np.arange(4) / 800, "range_g": 16})
    assert exc.value.code == "value_out_of_range"
