"""Issue 24 rows 8 and 9: the squad CSV's athlete names are formula-escaped; POST /api/users
answers the same for an email that has an account and one that has not."""

from __future__ import annotations

import csv
import datetime as dt
import io

import pytest
from sqlalchemy import func, select

from moladis.app.models import User

from .helpers import add_metric_rows


@pytest.mark.parametrize("name", ["=HYPERLINK(\"http://x.example\",\"Ana\")", "+1+2", "-3", "@SUM(A1)", "\tTab"])
def test_the_squad_csv_escapes_a_name_a_spreadsheet_would_run(client, world, db, name):
    coach = world.user("coach")
    squad = world.squad(coach)
    athlete = world.athlete(squad, name)
    add_metric_rows(db, athlete, [(dt.datetime(2026, 12, 1, tzinfo=dt.UTC), 2.0, 20.0)])
    res = client.get(f"/api/squads/{squad.id}/throws.csv", headers=coach.headers)
    assert res.status_code == 200, res.text
    rows = list(csv.DictReader(io.StringIO(res.text)))
    assert [r["athlete_name"] for r in rows] == ["'" + name]


def test_a_plain_name_is_written_as_it_is(client, world, db):
    coach = world.user("coach")
    squad = world.squad(coach)
    add_metric_rows(db, world.athlete(squad, "Ana O'Neil"), [(dt.datetime(2026, 12, 1, tzinfo=dt.UTC), 2.0, 20.0)])
    rows = list(csv.DictReader(io.StringIO(client.get(f"/api/squads/{squad.id}/throws.csv", headers=coach.headers).text)))
    assert [r["athlete_name"] for r in rows] == ["Ana O'Neil"]


def test_creating_a_login_does_not_tell_whether_the_email_has_an_account(client, world, db):
    world.user("coach", "taken@example.org")
    coach = world.user("coach")
    new = {"password": "long enough", "role": "athlete"}
    unknown = client.post("/api/users", json={**new, "email": "fresh@example.org"}, headers=coach.headers)
    known = client.post("/api/users", json={**new, "email": "Taken@example.org"}, headers=coach.headers)
    assert unknown.status_code == known.status_code == 202, (unknown.text, known.text)
    assert unknown.json() == known.json() == {"detail": "If this email has no account yet, a login was created for it"}
    db.expire_all()
    # the known account is untouched (its role and password stay), the new one exists once
    taken = db.scalars(select(User).where(User.email == "taken@example.org")).one()
    assert taken.role == "coach"
    assert db.scalar(select(func.count(User.id)).where(User.email == "fresh@example.org")) == 1


def test_a_coach_creates_an_athlete_login_linked_to_their_athlete(client, world, db):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    res = client.post("/api/users", json={"email": "ana@example.org", "password": "long enough", "role": "athlete",
                                          "athlete_id": athlete.id}, headers=coach.headers)
    assert res.status_code == 202, res.text
    db.expire_all()
    created = db.scalars(select(User).where(User.email == "ana@example.org")).one()
    assert created.created_by_id == coach.id
    linked = client.get(f"/api/athletes/{athlete.id}", headers=coach.headers).json()
    assert linked["user_id"] == created.id
    # another coach's athlete cannot be named, whatever the email
    other = world.user("coach")
    res = client.post("/api/users", json={"email": "x@example.org", "password": "long enough", "role": "athlete",
                                          "athlete_id": athlete.id}, headers=other.headers)
    assert res.status_code == 404 and res.json() == {"detail": "Athlete not found"}


# --- row 7: a capture longer than any throw is refused with a code, before the pipeline runs --
def _repeated_log(k: int) -> bytes:
    import numpy as np

    from moladis.frames import capture_log_from_imu
    from moladis.kinematics import ImuSamples, simulate_throw

    one, _truth = simulate_throw(1)
    span_s = float(one.time_s[-1] - one.time_s[0]) + float(np.median(np.diff(one.time_s)))
    tile = lambda a: None if a is None else np.concatenate([a] * k)  # noqa: E731
    samples = ImuSamples(time_s=np.concatenate([one.time_s + i * span_s for i in range(k)]), accel_g=tile(one.accel_g),
                         gyro_dps=tile(one.gyro_dps), mag_uT=tile(one.mag_uT))
    return capture_log_from_imu(samples, sensor_model="LSM9DS1", mtu=23)


def test_more_samples_than_the_longest_capture_is_a_422_with_a_code(client, world, monkeypatch):
    from moladis.app.crud import bounds, throws as throws_crud
    from .helpers import upload_body

    assert bounds.MAX_IMU_SAMPLES == 4 * 2856
    ran = []
    monkeypatch.setattr(throws_crud, "process_imu", lambda *a, **kw: ran.append(1))
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    log = _repeated_log(5)  # 14,280 samples: 5 x the spec's 6 s capture
    assert len(log) <= bounds.MAX_CAPTURE_LOG_BYTES
    res = client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers)
    assert res.status_code == 422, res.text
    assert res.json() == {"detail": "Capture rejected: 14280 IMU samples; the longest capture accepted has 11424 "
                                    "(4 x the spec's 6 s, 476 Hz capture)", "code": "too_many_samples", "offset": 0}
    assert ran == []  # the pipeline never ran


def test_a_capture_log_longer_than_the_longest_capture_is_a_413_with_a_code_before_decoding(
        backend, world, db, monkeypatch):
    from dataclasses import replace

    from fastapi.testclient import TestClient

    from moladis.app.crud import bounds, throws as throws_crud
    from moladis.app.main import create_app
    from .helpers import upload_body

    decoded = []
    monkeypatch.setattr(throws_crud, "decode_capture_log", lambda log: decoded.append(1))
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    log = bytes(bounds.MAX_CAPTURE_LOG_BYTES + 1)
    app = create_app(replace(backend.settings, max_upload_bytes=4 * 1024 * 1024), serve_web=False)
    with TestClient(app, raise_server_exceptions=False) as client:
        res = client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers)
        assert res.status_code == 413, res.text
        assert res.json()["code"] == "capture_too_large"
        assert res.json()["detail"] == (f"Capture rejected: the capture log is {len(log)} bytes; the longest capture "
                                        f"accepted is {bounds.MAX_CAPTURE_LOG_BYTES} bytes (11424 IMU samples)")
        # and a body over the server's limit says so with a code too
        big = client.post("/api/throws", content=b"x" * (4 * 1024 * 1024 + 1), headers={
            **coach.headers, "Content-Type": "application/json"})
        assert big.status_code == 413 and big.json()["code"] == "body_too_large"
    assert decoded == []


def test_the_longest_accepted_capture_fits_the_byte_cap_at_the_costliest_framing():
    from moladis.app.crud import bounds

    log = _repeated_log(4)  # 11,424 samples, MTU 23: the most bytes per sample the spec's framing costs
    assert len(log) <= bounds.MAX_CAPTURE_LOG_BYTES, (len(log), bounds.MAX_CAPTURE_LOG_BYTES)


# --- row 10: a device is its registering owner's; an id first seen in an upload is released ---
def test_a_device_id_squatted_by_an_upload_is_released_to_the_coach_who_registers_it(client, world, db, simulated):
    from moladis.app.models import Device
    from moladis.frames import decode_capture_log
    from .helpers import upload_body

    coach_a, coach_b = world.user("coach"), world.user("coach")
    b_login = world.user("athlete")
    world.athlete(world.squad(coach_b), "Squatter", login=b_login)
    cy = db.scalars(select(User).where(User.id == b_login.id)).one()
    athlete_b = client.get("/api/users/me", headers=b_login.headers).json()["athlete_id"]
    assert cy is not None and athlete_b is not None
    # B's athlete uploads a capture naming A's wristband before A registered it
    res = client.post("/api/throws", json=upload_body(athlete_b, simulated[1]), headers=b_login.headers)
    assert res.status_code == 201, res.text
    ble_id = decode_capture_log(simulated[1]).header.device_id
    squatted = db.scalars(select(Device).where(Device.ble_id == ble_id)).one()
    assert squatted.owner_id == coach_b.id and squatted.registered is False
    # A registers it: A's now (not a 409), registered; B no longer lists it
    res = client.post("/api/devices", json={"ble_id": ble_id, "name": "A's band"}, headers=coach_a.headers)
    assert res.status_code == 201, res.text
    assert res.json()["owner_id"] == coach_a.id and res.json()["registered"] is True and res.json()["name"] == "A's band"
    assert ble_id not in [d["ble_id"] for d in client.get("/api/devices", headers=coach_b.headers).json()]
    # a registered device is not taken from its owner
    res = client.post("/api/devices", json={"ble_id": ble_id}, headers=coach_b.headers)
    assert res.status_code == 409 and res.json() == {"detail": "This BLE id is already registered"}
    # the squatter's throw is still stored
    assert client.get(f"/api/throws?athlete_id={athlete_b}", headers=b_login.headers).json() != []


def test_a_device_a_coach_used_first_is_not_taken_by_another_registering_it(client, world, simulated):
    from moladis.frames import decode_capture_log
    from .helpers import upload_body

    coach_a, coach_b = world.user("coach"), world.user("coach")
    ana = world.athlete(world.squad(coach_a), "Ana")
    assert client.post("/api/throws", json=upload_body(ana.id, simulated[1]), headers=coach_a.headers).status_code == 201
    ble_id = decode_capture_log(simulated[1]).header.device_id
    res = client.post("/api/devices", json={"ble_id": ble_id}, headers=coach_b.headers)
    assert res.status_code == 409 and res.json() == {"detail": "This BLE id is already registered"}
    [mine] = client.get("/api/devices", headers=coach_a.headers).json()
    assert mine["ble_id"] == ble_id and mine["registered"] is True
