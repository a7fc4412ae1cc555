"""POST /api/throws with a spec_version 2 capture (the high-g add-on, SPEC 4.5)."""

from __future__ import annotations

import uuid

import numpy as np
import pytest

from moladis.app.models import ThrowData
from moladis.frames import decode_capture_log, encode_capture_log, session_to_imu
from moladis.frames.highg import add_highg
from moladis.kinematics import process_imu
from moladis.kinematics.clipping import detect_clipping

from .helpers import upload_body


def _dual_log(v1_log: bytes) -> bytes:
    """The same capture with an ADXL375 beside the IMU: its accelerometer, unclipped, at 800 Hz."""
    session = decode_capture_log(v1_log)
    imu = session_to_imu(session)
    t = np.arange(0.0, imu.time_s[-1] - imu.time_s[0], 1 / 800)
    g = np.column_stack([np.interp(t, imu.time_s - imu.time_s[0], imu.accel_g[:, k]) for k in range(3)])
    add_highg(session, g, t)
    return encode_capture_log(session)


def test_dual_capture_is_stored_whole_and_processed_with_its_highg_samples(client, db, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    log = _dual_log(simulated[2])
    res = client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers)
    assert res.status_code == 201, res.text
    body = res.json()
    session = decode_capture_log(log)
    assert session.header.spec_version == 2
    imu = session_to_imu(session)
    assert imu.highg_g is not None and imu.highg_g.shape == imu.accel_g.shape
    expected = process_imu(imu, accel_range_g=16, gyro_range_dps=2000)
    assert body["peak_speed_mps"] == pytest.approx(expected.peak_speed_mps, abs=1e-9)
    assert body["crc32"] == session.end.crc32
    data = db.get(ThrowData, uuid.UUID(body["id"]))
    assert data.capture_log == log  # byte for byte, high-g frames included
    assert data.header["highg"]["part"] == "ADXL375" and data.header["spec_version"] == 2
    # Idempotent: the same upload again is the same throw.
    again = client.post("/api/throws", json=upload_body(athlete.id, log, id=body["id"]), headers=coach.headers)
    assert again.status_code in (200, 201), again.text
    assert again.json()["id"] == body["id"]


def _saturating_log(v1_log: bytes) -> bytes:
    """An H3LIS331DL at +-100 g that saturates exactly where the IMU clips (both rails at once):
    nothing measured that peak, so the add-on must not be used (ALGORITHM.md 4b.1)."""
    session = decode_capture_log(v1_log)
    imu = session_to_imu(session)
    t = imu.time_s - imu.time_s[0]
    g = imu.accel_g.copy()
    clipped = detect_clipping(g, 16.0).mask
    g[clipped] = np.sign(g[clipped]) * 120.0  # add_highg saturates the counts at the part's +-100 g
    add_highg(session, g, t, part="H3LIS331DL", range_g=100, odr_mhz=round(1e9 / np.median(np.diff(imu.time_s * 1e6))))
    return encode_capture_log(session)


def test_the_highg_range_comes_from_the_session_header(client, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    log = _saturating_log(simulated[2])
    imu = session_to_imu(decode_capture_log(log))
    at_header_range = process_imu(imu, accel_range_g=16, gyro_range_dps=2000, highg_range_g=100)
    at_default_range = process_imu(imu, accel_range_g=16, gyro_range_dps=2000)
    # The test means something only if the range changes the answer.
    assert (at_header_range.accel_source, at_default_range.accel_source) == ("imu", "highg")
    res = client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers)
    assert res.status_code == 201, res.text
    body = res.json()
    assert body["accel_source"] == "imu"
    assert body["peak_speed_mps"] == pytest.approx(at_header_range.peak_speed_mps, abs=1e-9)
