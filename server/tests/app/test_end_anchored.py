"""End-anchored captures (SPEC 4.7): the server runs them from the closing still backwards, as the
device does, and stores and shows the result forward (crud/end_anchored.py,
kinematics/end_anchored.py). The over-the-wire check with the device core's own held streams is
bench/tests/test_held_streams_end_anchored.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from moladis.app.crud.end_anchored import reversed_session
from moladis.app.crud.throws import decode_and_process
from moladis.frames import decode_capture_log, encode_capture_log
from moladis.frames.imu import capture_log_from_imu
from moladis.frames.model import Session, SessionHeader
from moladis.kinematics import process_imu, simulate_throw
from moladis.kinematics.end_anchored import forward_result, reverse_samples


def _flagged(log: bytes) -> bytes:
    session = decode_capture_log(log)
    session.header.end_anchored = True
    return encode_capture_log(session)


def test_the_session_is_reversed_in_counts_as_the_device_does():
    raw = [(0, 1, 2, 3, 10, -20, -32768), (2100, 4, 5, 6, 32767, 0, 7), (2200, 7, 8, 9, -1, 1, 2)]
    s = reversed_session(Session(header=SessionHeader(sample_count=3), raw=raw))
    # Rows backwards, each step kept between the same two samples, gyro negated, -32768 saturating.
    assert s.raw == [(0, 7, 8, 9, 1, -1, -2), (2200, 4, 5, 6, -32767, 0, -7), (2100, 1, 2, 3, -10, 20, 32767)]


def test_an_end_anchored_result_comes_back_forward_and_agrees_with_the_forward_run():
    samples, _ = simulate_throw(3)
    forward = process_imu(samples)
    anchored = forward_result(process_imu(reverse_samples(samples)))
    t = anchored.time_s
    assert np.all(np.diff(t) > 0), "forward time"
    np.testing.assert_allclose(t, forward.time_s, atol=1e-9)
    # The same throw anchored at either still: the release at the same instant, the same speed.
    assert abs(anchored.peak_time_s - forward.peak_time_s) < 0.02, (anchored.peak_time_s, forward.peak_time_s)
    assert anchored.peak_time_s == pytest.approx(t[anchored.peak_index])
    assert anchored.speed_mps[anchored.peak_index] == pytest.approx(anchored.peak_speed_mps)
    assert anchored.peak_speed_mps == pytest.approx(forward.peak_speed_mps, rel=0.05)
    # The velocity points forward: the same way as the forward run's, and as the path moves.
    k = anchored.peak_index
    assert float(np.dot(anchored.velocity_mps[k], forward.velocity_mps[forward.peak_index])) > 0
    step = anchored.position_m[k + 1] - anchored.position_m[k - 1]
    assert float(np.dot(step, anchored.velocity_mps[k])) > 0
    assert np.sign(anchored.release_angle_deg) == np.sign(forward.release_angle_deg)
    # Anchored at the closing still: the path ends at the origin.
    np.testing.assert_allclose(anchored.position_m[-1], 0.0, atol=1e-9)


def test_decode_and_process_runs_a_flagged_capture_end_anchored_and_keeps_it_forward():
    samples, _ = simulate_throw(3)
    log = capture_log_from_imu(samples)
    plain = decode_and_process(log)
    flagged_log = _flagged(log)
    anchored = decode_and_process(flagged_log)
    assert anchored.session.header.end_anchored
    assert anchored.session.raw == decode_capture_log(flagged_log).raw, "stored as measured, forward"
    by_hand = forward_result(process_imu(reverse_samples(plain_samples(log))))
    assert anchored.result.peak_speed_mps == pytest.approx(by_hand.peak_speed_mps, rel=1e-6)
    assert anchored.result.peak_time_s == pytest.approx(by_hand.peak_time_s, abs=1e-6)
    assert abs(anchored.result.peak_time_s - plain.result.peak_time_s) < 0.02
    assert np.all(np.diff(anchored.result.time_s) > 0)


def plain_samples(log: bytes):
    from moladis.frames import session_to_imu

    return session_to_imu(decode_capture_log(log))


def test_the_add_on_window_turns_with_the_samples_as_the_device_shows_it():
    """crud/end_anchored.reversed_highg against the device's HighGWindow::reversed rule worked by
    hand: 5 samples in frames of 2 (t_first 100, 10100, 20100 us, 5 ms apart), IMU steps summing
    to T = 25000 us. Reversed frame g starts at T - t(n-1-2g): t(4) = 20100, t(2) = 10100,
    t(0) = 100."""
    from moladis.frames.model import HighGHeader

    raw = [(0, 0, 0, 1000, 0, 0, 0), (12000, 0, 0, 1000, 5, 0, 0), (13000, 0, 0, 1000, 0, 0, 0)]
    samples = [(1, 2, 3), (4, 5, 6), (7, 8, 9), (10, 11, 12), (13, 14, 15)]
    header = SessionHeader(capture_id=1, sample_count=3, spec_version=2, end_anchored=True,
                           highg=HighGHeader(part="ADXL375", per_frame=2, range_g=200, scale_ng=49000000,
                                             odr_mhz=200000, sample_count=5))
    session = Session(header=header, raw=raw, highg=samples, highg_frame_t_us=[100, 10100, 20100])
    turned = reversed_session(session)
    assert turned.highg == samples[::-1]
    assert turned.highg_frame_t_us == [25000 - 20100, 25000 - 10100, 25000 - 100]
    assert reversed_session(dataclasses.replace(session, raw=raw)).raw[1][0] == 13000  # IMU as before


def test_an_end_anchored_capture_with_high_g_samples_is_processed_with_the_add_on_turned():
    """Until round 6 this was refused (422: "end-anchored capture (flags bit 2) with high-g
    samples"). A clipped throw with the add-on at 200 Hz, flagged end-anchored: processed from
    its closing still with the add-on fused, as the same capture forward is."""
    samples, _ = simulate_throw(2, "lsm9ds1_16g+adxl375")
    th = np.arange(samples.time_s[0], samples.time_s[-1], 0.005)
    highg = np.column_stack([np.interp(th, samples.time_s, samples.highg_g[:, k]) for k in range(3)])
    log = capture_log_from_imu(samples, highg={"highg_g": highg, "time_s": th, "odr_mhz": 200000})
    forward = decode_and_process(log)
    assert forward.result.highg_fused and forward.result.clipped_ms > 0, "a clipped throw the add-on covers"
    anchored = decode_and_process(_flagged(log))
    assert anchored.session.header.end_anchored and anchored.session.highg == forward.session.highg
    r = anchored.result
    assert r.highg_fused, "the add-on's window turned with the IMU's samples is fused"
    assert r.peak_speed_mps == pytest.approx(forward.result.peak_speed_mps, rel=0.03)
    assert (r.peak_speed_high_mps - r.peak_speed_low_mps) / r.peak_speed_mps < 0.08
    assert abs(r.peak_time_s - forward.result.peak_time_s) < 0.02
    assert np.all(np.diff(r.time_s) > 0)
