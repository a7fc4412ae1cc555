"""Physical bounds on a capture and on what the pipeline makes of it, checked before anything is
stored: an impossible capture is a 422 with a code (CaptureLogError), never a stored row, so the
statistics never meet a NaN or an absurd speed (issue 12, row 1).

The limits are generous on purpose: they catch broken headers and numeric blow-ups, not unusual
throws. A discus thrower's hand peaks near 25 m/s; 100 m/s is beyond any human arm.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import math

import numpy as np

from moladis.app.crud.errors import CaptureLogError, CaptureTooLargeError
from moladis.frames import Session as CaptureSession
from moladis.frames.imu import raw_counts

MAX_SPEED_MPS = 100.0
MAX_HEIGHT_M = 20.0  # release height above the start position
MAX_ANGLE_DEG = 90.0  # of the velocity to the horizontal
# The last instant a datetime (and so the database and JSON) can hold.
MAX_UNIX_MS = int((dt.datetime(9999, 12, 31, 23, 59, 59, tzinfo=dt.UTC) - dt.datetime(1970, 1, 1, tzinfo=dt.UTC))
                  .total_seconds() * 1000)
MIN_SAMPLES = 16  # the pipeline's own minimum (kinematics.process_imu)

# The longest capture (issue 24, row 7): the spec's capture is 6 s at 476 Hz, 2,856 IMU samples
# (SPEC section 12; the firmware's capture_store.h kCaptureSamples). Four times that leaves room
# for a device with twice the buffer at twice the rate; anything longer is not one throw, and
# would cost the pipeline seconds of CPU for nothing. The high-g add-on: the same 12 s at its
# fastest rate in the spec (ADXL375, 3,200 Hz).
SPEC_CAPTURE_SAMPLES = 2856
MAX_IMU_SAMPLES = 4 * SPEC_CAPTURE_SAMPLES
MAX_HIGHG_SAMPLES = 12 * 3200
# A capture log's bytes at the most per sample the spec's framing costs (MTU 23, magnetometer,
# every sample in the trajectory: 42 B per IMU sample in SPEC section 12's table; a high-g sample
# is 6 B plus framing): a longer log is refused before it is decoded.
MAX_CAPTURE_LOG_BYTES = MAX_IMU_SAMPLES * 48 + MAX_HIGHG_SAMPLES * 10


def check_log_size(log: bytes) -> None:
    if len(log) > MAX_CAPTURE_LOG_BYTES:
        raise CaptureTooLargeError(
            f"Capture rejected: the capture log is {len(log)} bytes; the longest capture accepted is "
            f"{MAX_CAPTURE_LOG_BYTES} bytes ({MAX_IMU_SAMPLES} IMU samples)", code="capture_too_large", offset=0)


def _reject(code: str, detail: str) -> CaptureLogError:
    return CaptureLogError(f"Capture rejected: {detail}", code=code, offset=0)


def check_capture(session: CaptureSession) -> None:
    """What the header and samples must be for the pipeline to mean anything."""
    h = session.header
    for name in ("accel_scale_ng", "gyro_scale_udps"):
        if getattr(h, name) <= 0:
            raise _reject("bad_sensor_scale", f"{name} is {getattr(h, name)}; expected a positive sensor scale")
    if h.has_mag and h.mag_scale_pT <= 0:
        raise _reject("bad_sensor_scale", f"mag_scale_pT is {h.mag_scale_pT} with a magnetometer; expected > 0")
    if not 0 <= h.start_unix_ms <= MAX_UNIX_MS:
        raise _reject("bad_start_time", f"start_unix_ms {h.start_unix_ms} is after 9999-12-31")
    if len(session.raw) > MAX_IMU_SAMPLES:
        raise _reject("too_many_samples", f"{len(session.raw)} IMU samples; the longest capture accepted has "
                      f"{MAX_IMU_SAMPLES} (4 x the spec's 6 s, 476 Hz capture)")
    if len(getattr(session, "highg", None) or ()) > MAX_HIGHG_SAMPLES:
        raise _reject("too_many_samples", f"{len(session.highg)} high-g samples; the longest capture accepted "
                      f"has {MAX_HIGHG_SAMPLES} (12 s at 3,200 Hz)")
    if len(session.raw) < MIN_SAMPLES:
        raise _reject("too_short", f"{len(session.raw)} samples; the pipeline needs at least {MIN_SAMPLES}")
    # The decoder's wire bytes when it kept them (frames.imu.raw_counts), else the tuples.
    dt_us = (raw_counts(session)[:, 0] if session.decoded_raw is not None
             else np.asarray([row[0] for row in session.raw], dtype=np.int64))
    if int(dt_us[1:].sum()) <= 0:
        raise _reject("bad_timing", "every sample interval dt_us is 0; expected time to pass between samples")


def _limits(name: str, duration_s: float) -> tuple[float, float] | None:
    if name.endswith("_mps"):
        return (0.0, MAX_SPEED_MPS)
    if name == "peak_time_s":
        return (0.0, duration_s + 1.0)
    if name == "release_height_m":
        return (-MAX_HEIGHT_M, MAX_HEIGHT_M)
    if name == "release_angle_deg":
        return (-MAX_ANGLE_DEG, MAX_ANGLE_DEG)
    if name == "clipped_ms":
        return (0.0, duration_s * 1000.0 + 1.0)
    return None


def check_result(result: object) -> None:
    """Every number the pipeline returns is finite and, where its unit says what it is, within
    its physical range (new float fields are checked for finiteness without a change here)."""
    time_s = np.asarray(result.time_s, dtype=np.float64)
    duration_s = float(time_s[-1] - time_s[0]) if len(time_s) and np.isfinite(time_s).all() else 0.0
    for f in dataclasses.fields(result):
        value = getattr(result, f.name)
        if isinstance(value, np.ndarray):
            if value.dtype.kind == "f" and not np.isfinite(value).all():
                raise _reject("implausible_result", f"the pipeline's {f.name} is not finite")
            continue
        if isinstance(value, bool) or not isinstance(value, (float, int, np.floating, np.integer)):
            continue
        value = float(value)
        if not math.isfinite(value):
            raise _reject("implausible_result", f"the pipeline's {f.name} is {value}")
        limits = _limits(f.name, duration_s)
        if limits is not None and not limits[0] <= value <= limits[1]:
            raise _reject("implausible_result",
                          f"the pipeline's {f.name} is {value:.6g}, outside {limits[0]:g}..{limits[1]:g}")
