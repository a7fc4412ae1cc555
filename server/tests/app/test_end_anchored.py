"""End-anchored captures (SPEC 4.7): the server runs them from the closing still backwards, as the
device does, and stores and shows the result forward (crud/end_anchored.py,
kinematics/end_anchored.py). The over-the-wire check with the device core's own held streams is
bench/tests/test_held_streams_end_anchored.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from moladis.app.crud.end_anchored import reversed_session
from moladis.app.crud.errors import CaptureLogError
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


def test_an_end_anchored_capture_with_high_g_samples_is_refused_with_a_reason():
    session = decode_capture_log(capture_log_from_imu(simulate_throw(3)[0]))
    session = dataclasses.replace(session, header=dataclasses.replace(session.header, end_anchored=True,
                                                                      spec_version=2))
    object.__setattr__(session.header, "highg", object())  # any add-on block: refused before use
    from moladis.app.crud.end_anchored import process_end_anchored

    with pytest.raises(CaptureLogError) as err:
        process_end_anchored(session, lambda s: pytest.fail("processed"))
    assert err.value.code == "unprocessable"
    assert "end-anchored capture (flags bit 2) with high-g samples" in str(err.value)
