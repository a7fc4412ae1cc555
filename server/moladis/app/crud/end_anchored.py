"""Processing an end-anchored capture (SPEC 4.7, header flags bit 2): the device sent the samples
of a detected window with no still before the wind-up in measured (forward) order and ran its
pipeline from the closing still backwards. The server does the same, on the same counts, so its
peak and interval are the device's, then stores and shows the result forward
(kinematics/end_anchored.py).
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
    between the same two samples (the dt column moves down by one; the first step is 0). Header
    and device trajectory unchanged."""
    fwd = np.asarray(session.raw, dtype=np.int64)
    rev = fwd[::-1].copy()
    rev[0, 0] = 0
    rev[1:, 0] = fwd[:0:-1, 0]
    bias = 2 * np.asarray(session.header.calibration.gyro_bias, dtype=np.int64)
    rev[:, 4:7] = np.clip(bias - rev[:, 4:7], INT16_MIN, INT16_MAX)
    return dataclasses.replace(session, raw=[tuple(r) for r in rev.tolist()])


def process_end_anchored(session: CaptureSession, process: Callable[[CaptureSession], P]) -> P:
    """`process` (crud/throws.py process_session) on the reversed session, its result turned back
    into forward time, with the forward session kept for storage."""
    if session.header.highg is not None:
        # The device's continuous mode collects no add-on samples (firmware/VAULT.md); reversing
        # the add-on's per-frame clocks is not defined by the spec.
        raise CaptureLogError("Capture rejected: an end-anchored capture (flags bit 2) with high-g samples; "
                              "expected none: end-anchored captures carry the IMU only",
                              code="unprocessable", offset=0)
    processed = process(reversed_session(session))
    return dataclasses.replace(processed, session=session, result=forward_result(processed.result))
