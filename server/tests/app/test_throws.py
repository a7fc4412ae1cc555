"""POST /api/throws: decode, check, process, store in one transaction; idempotent by UUID."""

from __future__ import annotations

import base64
import datetime as dt
import uuid

import numpy as np
import pytest
from sqlalchemy import func, select

from moladis.app.models import Device, DeviceCalibration, Throw, ThrowData
from moladis.frames import FrameError, decode_capture_log, encode_capture_log, session_to_imu
from moladis.kinematics import PIPELINE_VERSION, process_imu

from moladis.app import schemas
from moladis.app.crud.throws import unpack_raw

from .helpers import upload_body


@pytest.fixture
def squad_setup(world):  # noqa: ANN201
    coach = world.user("coach")
    squad = world.squad(coach)
    return coach, squad, world.athlete(squad, "Ana")


def count(db, model) -> int:  # noqa: ANN001
    db.expire_all()
    return db.scalar(select(func.count()).select_from(model))


def test_upload_stores_log_raw_samples_and_pipeline_result(client, db, squad_setup, simulated):
    coach, _, athlete = squad_setup
    log = simulated[1]
    res = client.post("/api/throws", json=upload_body(athlete.id, log, implement_kg=1.5, notes="first"),
                      headers=coach.headers)
    assert res.status_code == 201, res.text
    body = res.json()
    session = decode_capture_log(log)
    expected = process_imu(session_to_imu(session), accel_range_g=16, gyro_range_dps=2000)
    assert body["peak_speed_mps"] == pytest.approx(expected.peak_speed_mps, abs=1e-9)
    assert body["release_angle_deg"] == pytest.approx(expected.release_angle_deg, abs=1e-9)
    assert body["flags"] == expected.flags
    assert body["peak_speed_low_mps"] == pytest.approx(expected.peak_speed_low_mps, abs=1e-9)
    assert body["peak_speed_high_mps"] == pytest.approx(expected.peak_speed_high_mps, abs=1e-9)
    assert body["peak_speed_low_mps"] < body["peak_speed_mps"] < body["peak_speed_high_mps"]
    assert body["peak_speed_reconstructed"] is expected.peak_speed_reconstructed
    assert body["accel_source"] == expected.accel_source == "imu"  # a single-IMU capture
    assert body["pipeline_version"] == PIPELINE_VERSION
    assert body["sample_count"] == len(session.raw) == 2856
    assert body["sensor_model"] == "LSM9DS1"
    assert body["crc32"] == session.end.crc32
    assert body["implement_kg"] == 1.5 and body["notes"] == "first"
    captured = dt.datetime.fromisoformat(body["captured_at"])
    assert captured == dt.datetime.fromtimestamp(session.header.start_unix_ms / 1000, dt.UTC)

    data = db.get(ThrowData, uuid.UUID(body["id"]))
    assert data.capture_log == log  # byte for byte as uploaded
    assert unpack_raw(data) == [tuple(s) for s in session.raw]
    assert min(s[1] for s in session.raw) < 0  # negative counts survive the 2-byte packing
    assert data.header == session.header.to_canonical()
    assert data.pipeline_version == PIPELINE_VERSION
    device = db.get(Device, body["device_id"])
    assert device.ble_id == session.header.device_id and device.owner_id == coach.id


def test_same_uuid_again_returns_the_stored_throw_without_a_copy(client, db, squad_setup, simulated):
    coach, _, athlete = squad_setup
    payload = upload_body(athlete.id, simulated[1])
    first = client.post("/api/throws", json=payload, headers=coach.headers)
    again = client.post("/api/throws", json=payload, headers=coach.headers)
    assert first.status_code == 201 and again.status_code == 200
    assert again.json() == first.json()
    assert count(db, Throw) == 1 and count(db, ThrowData) == 1


def test_same_uuid_with_a_different_capture_is_a_conflict(client, db, squad_setup, simulated):
    coach, _, athlete = squad_setup
    payload = upload_body(athlete.id, simulated[1])
    assert client.post("/api/throws", json=payload, headers=coach.headers).status_code == 201
    other = {**payload, "capture_log_b64": base64.b64encode(simulated[2]).decode()}
    res = client.post("/api/throws", json=other, headers=coach.headers)
    assert res.status_code == 409
    assert res.json() == {"detail": "Throw id is already used by a different capture"}
    assert count(db, Throw) == 1


def _codec_error(log: bytes) -> FrameError:
    with pytest.raises(FrameError) as info:
        decode_capture_log(log)
    return info.value


@pytest.mark.parametrize("damage", ["flip_crc_byte", "cut_tail", "drop_record", "empty"])
def test_a_corrupt_log_is_422_with_the_codec_code_and_offset_and_nothing_is_stored(
    client, db, squad_setup, simulated, damage
):
    coach, _, athlete = squad_setup
    log = bytearray(simulated[1])
    if damage == "flip_crc_byte":
        log[-1] ^= 0xFF
    elif damage == "cut_tail":
        log = log[: len(log) - 300]
    elif damage == "drop_record":
        first_len = int.from_bytes(log[0:2], "little")
        second = 2 + first_len
        second_len = int.from_bytes(log[second:second + 2], "little")
        log = log[:second] + log[second + 2 + second_len:]
    else:
        log = bytearray()
    log = bytes(log)
    expected = _codec_error(log)
    body = upload_body(athlete.id, log)
    if damage == "empty":
        body["capture_log_b64"] = "AA=="  # one zero byte; an empty string fails validation first
        expected = _codec_error(b"\x00")
    res = client.post("/api/throws", json=body, headers=coach.headers)
    assert res.status_code == 422
    got = res.json()
    schemas.ErrorPublic.model_validate(got)
    assert got["code"] == expected.code and got["offset"] == expected.offset
    assert got["detail"] == f"Capture log rejected: {expected.detail}"
    assert count(db, Throw) == 0 and count(db, ThrowData) == 0 and count(db, Device) == 0


def test_known_codec_codes_for_typical_damage(simulated):
    """The parametrised test above compares with the codec; this pins what the damage is."""
    log = simulated[1]
    assert _codec_error(log[:-1] + bytes([log[-1] ^ 0xFF])).code == "crc_mismatch"
    assert _codec_error(log[:-300]).code in ("incomplete", "truncated")


def test_bad_base64_is_422_with_its_own_code(client, db, squad_setup):
    coach, _, athlete = squad_setup
    body = upload_body(athlete.id, b"x")
    body["capture_log_b64"] = "not base64!"
    res = client.post("/api/throws", json=body, headers=coach.headers)
    assert res.status_code == 422
    assert res.json() == {"detail": "capture_log_b64 is not valid base64", "code": "bad_base64", "offset": 0}
    assert count(db, Throw) == 0


def test_upload_over_the_size_limit_is_413_json(client, squad_setup):
    coach, _, athlete = squad_setup
    body = upload_body(athlete.id, bytes(800_000))  # ~1.07 MB as base64, limit 1 MB in the tests
    res = client.post("/api/throws", json=body, headers=coach.headers)
    assert res.status_code == 413
    assert res.json() == {"detail": "Upload too large: the limit is 1000000 bytes", "code": "body_too_large"}


def test_streamed_upload_without_a_length_is_cut_off_at_the_limit(client, db, squad_setup):
    """A chunked body declares no Content-Length: the limit is enforced while reading."""
    import json

    coach, _, athlete = squad_setup
    body = json.dumps(upload_body(athlete.id, bytes(800_000))).encode()

    def chunks():
        for start in range(0, len(body), 64_000):
            yield body[start:start + 64_000]

    res = client.post("/api/throws", content=chunks(), headers={**coach.headers, "Content-Type": "application/json"})
    assert res.request.headers.get("transfer-encoding") == "chunked" and "content-length" not in res.request.headers
    assert res.status_code == 413
    assert res.json() == {"detail": "Upload too large: the limit is 1000000 bytes", "code": "body_too_large"}
    assert count(db, Throw) == 0


def test_invalid_metadata_gets_a_short_message(client, squad_setup, simulated):
    coach, _, athlete = squad_setup
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1], implement_kg=0), headers=coach.headers)
    assert res.status_code == 422
    assert res.json()["detail"] == "Invalid request: implement_kg: Input should be greater than 0"
    bad_id = {**upload_body(athlete.id, simulated[1]), "id": "not-a-uuid"}
    res = client.post("/api/throws", json=bad_id, headers=coach.headers)
    assert res.json()["detail"].startswith("Invalid request: id: Input should be a valid UUID")


def test_upload_for_an_athlete_of_another_coach_is_404(client, world, squad_setup, simulated, db):
    _, _, athlete = squad_setup
    stranger = world.user("coach")
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=stranger.headers)
    assert res.status_code == 404 and res.json() == {"detail": "Athlete not found"}
    assert count(db, Throw) == 0


def test_session_must_belong_to_the_athletes_squad(client, world, squad_setup, simulated):
    coach, squad, athlete = squad_setup
    other_squad = world.squad(coach, "Other")
    own = client.post("/api/sessions", json={"squad_id": squad.id, "date": "2026-11-02"}, headers=coach.headers).json()
    other = client.post("/api/sessions", json={"squad_id": other_squad.id, "date": "2026-11-02"},
                        headers=coach.headers).json()
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1], session_id=other["id"]),
                      headers=coach.headers)
    assert res.status_code == 422
    assert res.json() == {"detail": "The session belongs to another squad than the athlete"}
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1], session_id=own["id"]),
                      headers=coach.headers)
    assert res.status_code == 201 and res.json()["session_id"] == own["id"]


def test_calibration_reported_by_a_capture_joins_the_device_history_once(client, db, squad_setup, simulated):
    coach, _, athlete = squad_setup
    session = decode_capture_log(simulated[1])
    session.header.calibration.id = 7
    session.header.calibration.accel_bias = (3, -2, 1)
    log = encode_capture_log(session)
    for _ in range(2):  # two different throws with the same calibration
        assert client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers).status_code == 201
    rows = db.scalars(select(DeviceCalibration)).all()
    assert len(rows) == 1 and rows[0].calibration_id == 7 and rows[0].values["accel_bias"] == [3, -2, 1]
    listed = client.get(f"/api/devices/{rows[0].device_id}/calibrations", headers=coach.headers).json()
    assert [c["calibration_id"] for c in listed] == [7] and listed[0]["source"] == "capture"


def test_detail_has_server_and_device_trajectories(client, squad_setup, simulated):
    coach, _, athlete = squad_setup
    session = decode_capture_log(simulated[2])
    result = process_imu(session_to_imu(session))
    stride = 8
    traj = np.column_stack([result.position_m, result.velocity_mps, result.speed_mps])[::stride]
    session.header.traj_stride = stride
    session.trajectory = [tuple(int(round(v * 1000)) for v in row) for row in traj]
    log = encode_capture_log(session)
    created = client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers).json()
    device_peak_mps = float(traj[:, 6].max())  # the strided rows miss the exact peak
    assert created["device_peak_speed_mps"] == pytest.approx(device_peak_mps, abs=1e-3)
    detail = client.get(f"/api/throws/{created['id']}", headers=coach.headers).json()
    server = detail["server_trajectory"]
    assert len(server["time_s"]) == len(server["speed_mps"]) == 2856
    assert max(server["speed_mps"]) == pytest.approx(created["peak_speed_mps"], rel=1e-5)
    device = detail["device_trajectory"]
    assert len(device["speed_mps"]) == len(traj)
    assert device["time_s"][1] == pytest.approx(server["time_s"][stride], abs=1e-6)
    assert max(device["speed_mps"]) == pytest.approx(device_peak_mps, abs=1e-3)
    thin = client.get(f"/api/throws/{created['id']}?max_points=100", headers=coach.headers).json()
    assert len(thin["server_trajectory"]["speed_mps"]) == 100


def test_flags_come_with_their_messages(client, squad_setup, simulated, db):
    coach, _, athlete = squad_setup
    created = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers).json()
    throw = db.get(Throw, uuid.UUID(created["id"]))
    throw.flags = ["no_still_end"]
    db.commit()
    detail = client.get(f"/api/throws/{created['id']}", headers=coach.headers).json()
    assert detail["flag_messages"] == [{
        "code": "no_still_end", "message": "no still period at the end — velocity drift could not be removed"
    }]


def test_reprocess_recomputes_from_stored_raw_samples(client, db, squad_setup, simulated):
    coach, _, athlete = squad_setup
    created = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers).json()
    throw = db.get(Throw, uuid.UUID(created["id"]))
    throw.peak_speed_mps, throw.pipeline_version, throw.flags = 0.0, "moladis-0.9", ["gyro_over_range"]
    throw.peak_speed_low_mps = throw.peak_speed_high_mps = throw.peak_speed_reconstructed = None  # a 1.4 row
    db.commit()
    assert client.get(f"/api/throws/{created['id']}", headers=coach.headers).json()["peak_speed_low_mps"] is None
    res = client.post(f"/api/throws/{created['id']}/reprocess", headers=coach.headers)
    assert res.status_code == 200
    assert res.json()["peak_speed_mps"] == created["peak_speed_mps"]
    for key in ("peak_speed_low_mps", "peak_speed_high_mps", "peak_speed_reconstructed"):
        assert res.json()[key] == created[key] is not None
    assert res.json()["pipeline_version"] == PIPELINE_VERSION and res.json()["flags"] == created["flags"]


def test_reprocess_all_only_touches_outdated_throws_by_default(client, db, squad_setup, simulated):
    coach, _, athlete = squad_setup
    ids = [client.post("/api/throws", json=upload_body(athlete.id, simulated[s]), headers=coach.headers).json()["id"]
           for s in (1, 2)]
    stale = db.get(Throw, uuid.UUID(ids[0]))
    stale.pipeline_version, stale.peak_speed_mps = "moladis-0.9", 1.0
    db.commit()
    res = client.post("/api/throws/reprocess", headers=coach.headers)
    assert res.json() == {"reprocessed": 1, "pipeline_version": PIPELINE_VERSION, "failed": []}
    db.expire_all()
    assert db.get(Throw, uuid.UUID(ids[0])).peak_speed_mps > 5
    assert client.post("/api/throws/reprocess?only_outdated=false", headers=coach.headers).json()["reprocessed"] == 2


def test_patch_and_delete_a_throw(client, db, squad_setup, simulated):
    coach, _, athlete = squad_setup
    created = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers).json()
    res = client.patch(f"/api/throws/{created['id']}", json={"measured_distance_m": 41.5, "notes": "windy"},
                       headers=coach.headers)
    assert res.status_code == 200
    assert res.json()["measured_distance_m"] == 41.5 and res.json()["notes"] == "windy"
    assert client.delete(f"/api/throws/{created['id']}", headers=coach.headers).status_code == 204
    assert count(db, Throw) == 0 and count(db, ThrowData) == 0
    res = client.get(f"/api/throws/{created['id']}", headers=coach.headers)
    assert res.status_code == 404 and res.json() == {"detail": "Throw not found"}


def test_list_throws_filters(client, squad_setup, simulated):
    coach, _, athlete = squad_setup
    for seed, kg in ((1, 1.0), (2, 2.0), (3, 2.0)):
        client.post("/api/throws", json=upload_body(athlete.id, simulated[seed], implement_kg=kg), headers=coach.headers)
    listed = client.get(f"/api/throws?athlete_id={athlete.id}", headers=coach.headers).json()
    assert len(listed) == 3
    times = [t["captured_at"] for t in listed]
    assert times == sorted(times, reverse=True)  # newest first
    assert len(client.get("/api/throws?implement_kg=2", headers=coach.headers).json()) == 2
    assert len(client.get("/api/throws?limit=1", headers=coach.headers).json()) == 1
