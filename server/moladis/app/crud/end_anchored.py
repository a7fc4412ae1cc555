"""Processing an end-anchored capture (SPEC 4.7, header flags bit 2): the device sent the samples
of a detected window with no still before the wind-up in measured (forward) order and ran its
pipeline from the closing still backwards, its high-g add-on's window (when it carries one)
turned with them. The server does the same, on the same counts, so its peak and interval are the
device's, then stores and shows the result forward (kinematics/end_anchored.py).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import TypeVar

import numpy as np

from moladis.app.crud.errors import CaptureLogError
from moladis.frames import Session as CaptureSession
from moladis.kinematics.end_anchored import forward_result

P = TypeVar("P")
INT16_MIN, INT16_MAX = -(2**15), 2**15 - 1


def reversed_session(session: CaptureSession) -> CaptureSession:
    """The session played backwards in counts, exactly as the device feeds its pipeline
    (detectReverseSamples): rows in reverse order, the calibrated gyroscope rate negated (the
    count c becomes 2 * calibration.gyro_bias - c, saturated to i16: the rate is (c - b) scaled,
    SPEC 4.1, so -c would be off by 2b; bias 0: -c, -32768 saturating to 32767), each dt_us kept
    between the same two samples (the dt column moves down by one; the first step is 0). The
    high-g add-on's window turns with them (`reversed_highg`). Header and device trajectory
    unchanged."""
    fwd = np.asarray(session.raw, dtype=np.int64)
    rev = fwd[::-1].copy()
    rev[0, 0] = 0
    rev[1:, 0] = fwd[:0:-1, 0]
    bias = 2 * np.asarray(session.header.calibration.gyro_bias, dtype=np.int64)
    rev[:, 4:7] = np.clip(bias - rev[:, 4:7], INT16_MIN, INT16_MAX)
    reversed_ = dataclasses.replace(session, raw=[tuple(r) for r in rev.tolist()])
    if session.header.highg is None:
        return reversed_
    samples, frame_t_us = reversed_highg(session)
    return dataclasses.replace(reversed_, highg=samples, highg_frame_t_us=frame_t_us)


def reversed_highg(session: CaptureSession) -> tuple[list[tuple[int, int, int]], list[int]]:
    """The add-on's window on the reversed clock, as the device's HighGWindow::reversed() shows it
    to its pipeline (firmware/lib/core/src/highg.cpp): sample j is sample n-1-j; reversed frame g
    starts at T - t(n-1-per_frame*g), T the time of the IMU's last raw sample (the sum of its
    steps) and t(i) the forward time of add-on sample i (its frame's time + i mod per_frame
    periods). Inside a reversed frame the samples stay one period apart, as on the wire
    (SPEC 4.5): where a reversed frame spans two forward frames the later ones are off by the
    two frames' phase difference, tens of microseconds, on both sides alike."""
    g = session.header.highg
    assert g is not None
    n, per = len(session.highg), g.per_frame
    period_us = round(1e9 / g.odr_mhz)  # 5000 at the device's 200 Hz, an integer there
    end_us = int(sum(int(row[0]) for row in session.raw[1:]))
    times = session.highg_frame_t_us
    frame_t_us = []
    for frame in range(-(-n // per)):
        i = n - 1 - per * frame
        frame_t_us.append(end_us - (int(times[i // per]) + period_us * (i % per)))
    return list(session.highg[::-1]), frame_t_us


def process_end_anchored(session: CaptureSession, process: Callable[[CaptureSession], P]) -> P:
    """`process` (crud/throws.py process_session) on the reversed session, its result turned back
    into forward time, with the forward session kept for storage."""
    g = session.header.highg
    frames_needed = 0 if g is None or g.per_frame == 0 else -(-len(session.highg) // g.per_frame)
    if g is not None and (g.per_frame == 0 or g.odr_mhz == 0 or len(session.highg_frame_t_us) < frames_needed):
        raise CaptureLogError("Capture rejected: an end-anchored capture's high-g window cannot be reversed: expected "
                              f"one frame time per {g.per_frame} samples and a rate above 0, got "
                              f"{len(session.highg_frame_t_us)} frame times for {len(session.highg)} samples at "
                              f"{g.odr_mhz} mHz", code="unprocessable", offset=0)
    processed = process(reversed_session(session))
    return dataclasses.replace(processed, session=session, result=forward_result(processed.result))
