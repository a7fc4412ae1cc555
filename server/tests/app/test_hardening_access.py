"""Issue 12: no crossing between coaches (rows 4, 5, 6, 14) and the rules behind them."""

from __future__ import annotations

from dataclasses import replace

import pytest
from sqlalchemy import delete, func, select

from moladis.app.models import Device, DeviceCalibration, User
from moladis.frames import decode_capture_log, encode_capture_log

from .helpers import SECRET, upload_body


@pytest.fixture
def coaches(world):  # noqa: ANN201
    coach_a, coach_b = world.user("coach"), world.user("coach")
    cy_login = world.user("athlete")
    squad_a, squad_b = world.squad(coach_a, "A"), world.squad(coach_b, "B")
    ana_login = world.user("athlete")
    ana = world.athlete(squad_a, "Ana", login=ana_login)
    cy = world.athlete(squad_b, "Cy", login=cy_login)
    return dict(coach_a=coach_a, coach_b=coach_b, squad_a=squad_a, squad_b=squad_b, ana=ana, cy=cy,
                ana_login=ana_login, cy_login=cy_login)


# --- row 4: a capture from someone else's device changes nothing of that device -------------
def test_a_foreign_device_id_in_a_capture_leaves_that_device_alone(client, db, coaches, simulated):
    w = coaches
    assert client.post("/api/throws", json=upload_body(w["ana"].id, simulated[1]),
                       headers=w["coach_a"].headers).status_code == 201
    db.expire_all()
    device = db.scalars(select(Device)).one()
    before = (device.owner_id, device.firmware, device.sensor_model)
    session = decode_capture_log(simulated[1])
    injected = replace(session.header.calibration, id=4242, gyro_gain_ppm=(5, 5, 5))
    forged = replace(session, header=replace(session.header, firmware="6.6.6", calibration=injected, capture_id=9))
    res = client.post("/api/throws", json=upload_body(w["cy"].id, encode_capture_log(forged)),
                      headers=w["cy_login"].headers)
    assert res.status_code == 201, res.text  # the throw itself is stored...
    assert res.json()["firmware"] == "6.6.6" and res.json()["device_id"] is None
    db.expire_all()
    device = db.get(Device, device.id)
    assert (device.owner_id, device.firmware, device.sensor_model) == before  # ...the device is not touched
    assert db.scalar(select(func.count(DeviceCalibration.id)).where(DeviceCalibration.calibration_id == 4242)) == 0


def test_a_device_first_seen_in_an_athletes_upload_belongs_to_their_coach(client, db, coaches, simulated):
    w = coaches
    res = client.post("/api/throws", json=upload_body(w["cy"].id, simulated[2]), headers=w["cy_login"].headers)
    assert res.status_code == 201, res.text
    db.expire_all()
    assert db.get(Device, res.json()["device_id"]).owner_id == w["coach_b"].id
    # The athlete's own coach device is used again by the athlete: it is theirs to report on.
    again = client.post("/api/throws", json=upload_body(w["cy"].id, simulated[2]), headers=w["cy_login"].headers)
    assert again.status_code == 201 and again.json()["device_id"] == res.json()["device_id"]


def test_registration_and_calibration_are_for_device_owners(client, coaches):
    w = coaches
    res = client.post("/api/devices", json={"ble_id": "aabbccddeeff"}, headers=w["ana_login"].headers)
    assert res.status_code == 403
    device = client.post("/api/devices", json={"ble_id": "aabbccddeeff"}, headers=w["coach_a"].headers).json()
    cal = {"calibration_id": 1, "values": {"accel_bias": [0, 0, 0], "accel_gain_ppm": [0, 0, 0],
           "gyro_bias": [0, 0, 0], "gyro_gain_ppm": [0, 0, 0], "mag_hard_iron": [0, 0, 0],
           "mag_soft_iron_ppm": [0] * 9}}
    assert client.post(f"/api/devices/{device['id']}/calibrations", json=cal,
                       headers=w["coach_b"].headers).status_code == 404


# --- row 5: a token names its user by a key that is never reused ------------------------------
def test_a_deleted_users_token_does_not_authenticate_the_next_user(client, db, world):
    gone = world.user("coach", "gone@example.org")
    headers = gone.headers
    assert client.get("/api/users/me", headers=headers).status_code == 200
    db.execute(delete(User).where(User.id == gone.id))
    db.commit()
    admin = world.user("admin", "next@example.org")  # SQLite hands out the freed rowid again
    res = client.get("/api/users/me", headers=headers)
    assert res.status_code == 401, (admin.id, gone.id, res.text)


def test_a_token_naming_only_a_row_id_is_refused(client, world):
    coach = world.user("coach")
    import jwt
    import datetime as dt

    now = dt.datetime.now(dt.UTC)
    bare = jwt.encode({"sub": str(coach.id), "exp": now + dt.timedelta(minutes=5)}, SECRET, algorithm="HS256")
    assert client.get("/api/users/me", headers={"Authorization": f"Bearer {bare}"}).status_code == 401


def test_deactivating_a_user_ends_their_tokens_at_once(client, db, world):
    admin, coach = world.user("admin"), world.user("coach")
    assert client.get("/api/users/me", headers=coach.headers).status_code == 200
    res = client.patch(f"/api/users/{coach.id}", json={"is_active": False}, headers=admin.headers)
    assert res.status_code == 200 and res.json()["is_active"] is False
    assert client.get("/api/users/me", headers=coach.headers).status_code == 401
    # Reactivated, the old token stays dead: it named the key the deactivation replaced.
    client.patch(f"/api/users/{coach.id}", json={"is_active": True}, headers=admin.headers)
    assert client.get("/api/users/me", headers=coach.headers).status_code == 401
    other = world.user("coach")
    assert client.patch(f"/api/users/{admin.id}", json={"is_active": False},
                        headers=other.headers).status_code == 403


# --- row 6: a coach links only logins that are theirs to link --------------------------------
def test_a_coach_cannot_take_over_another_coachs_athlete_login(client, db, world, coaches):
    w = coaches
    res = client.post("/api/users", json={"email": "bnew@example.org", "password": "long enough", "role": "athlete"},
                      headers=w["coach_b"].headers)
    assert res.status_code == 202  # the answer names no id (issue 24 row 9): look it up
    b_login = db.scalars(select(User.id).where(User.email == "bnew@example.org")).one()
    for login_id in (b_login, w["cy_login"].id):
        res = client.patch(f"/api/athletes/{w['ana'].id}", json={"user_id": login_id}, headers=w["coach_a"].headers)
        assert res.status_code == 422, res.text
        assert res.json() == {"detail": f"user_id {login_id} is not an athlete login you can link"}
        res = client.post("/api/athletes", json={"squad_id": w["squad_a"].id, "name": "X", "user_id": login_id},
                          headers=w["coach_a"].headers)
        assert res.status_code == 422
    # Coach B links the login B created.
    assert client.patch(f"/api/athletes/{w['cy'].id}", json={"user_id": b_login},
                        headers=w["coach_b"].headers).status_code == 200
    # A login the operator made (`moladis users create`: no creator) is free for a coach to link.
    operators = world.user("athlete")
    assert client.post("/api/athletes", json={"squad_id": w["squad_a"].id, "name": "Op", "user_id": operators.id},
                       headers=w["coach_a"].headers).status_code == 201
    # A login coach A created is A's to link.
    client.post("/api/users", json={"email": "anew@example.org", "password": "long enough", "role": "athlete"},
                headers=w["coach_a"].headers)
    mine = db.scalars(select(User.id).where(User.email == "anew@example.org")).one()
    assert client.patch(f"/api/athletes/{w['ana'].id}", json={"user_id": mine},
                        headers=w["coach_a"].headers).status_code == 200


# --- row 14 / build 5: athletes see the squad comparison only when the coach allows it -------
SQUAD_STATS = ("/api/squads/{id}/comparison", "/api/squads/{id}/figures/comparison")


def test_athletes_see_the_leaderboard_only_when_the_coach_turns_it_on(client, coaches):
    w = coaches
    squad_id = w["squad_a"].id
    assert client.get(f"/api/squads/{squad_id}", headers=w["ana_login"].headers).json()[
        "athletes_see_leaderboard"] is False
    for path in SQUAD_STATS:
        res = client.get(path.format(id=squad_id), headers=w["ana_login"].headers)
        assert res.status_code == 403, path
        assert client.get(path.format(id=squad_id), headers=w["coach_a"].headers).status_code == 200
    # Only the coach may change it.
    assert client.patch(f"/api/squads/{squad_id}", json={"athletes_see_leaderboard": True},
                        headers=w["ana_login"].headers).status_code == 403
    res = client.patch(f"/api/squads/{squad_id}", json={"athletes_see_leaderboard": True}, headers=w["coach_a"].headers)
    assert res.status_code == 200 and res.json()["athletes_see_leaderboard"] is True
    for path in SQUAD_STATS:
        assert client.get(path.format(id=squad_id), headers=w["ana_login"].headers).status_code == 200, path
    # Another squad's athlete still sees nothing of it.
    assert client.get(SQUAD_STATS[0].format(id=squad_id), headers=w["cy_login"].headers).status_code == 404
