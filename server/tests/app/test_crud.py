"""CRUD of squads, athletes, sessions and devices through the API."""

from __future__ import annotations

from sqlalchemy import func, select

from moladis.app.models import Athlete


def test_squad_lifecycle(client, world):
    coach = world.user("coach")
    res = client.post("/api/squads", json={"name": "Juniors"}, headers=coach.headers)
    assert res.status_code == 201 and res.json()["coach_id"] == coach.id
    squad_id = res.json()["id"]
    assert client.patch(f"/api/squads/{squad_id}", json={"name": "U20"}, headers=coach.headers).json()["name"] == "U20"
    assert client.get(f"/api/squads/{squad_id}", headers=coach.headers).json()["name"] == "U20"
    assert client.delete(f"/api/squads/{squad_id}", headers=coach.headers).status_code == 204
    res = client.get(f"/api/squads/{squad_id}", headers=coach.headers)
    assert res.status_code == 404 and res.json() == {"detail": "Squad not found"}


def test_admin_creates_a_squad_for_a_coach(client, world):
    admin, coach = world.user("admin"), world.user("coach")
    res = client.post("/api/squads", json={"name": "Seniors", "coach_id": coach.id}, headers=admin.headers)
    assert res.status_code == 201 and res.json()["coach_id"] == coach.id
    res = client.post("/api/squads", json={"name": "X", "coach_id": admin.id}, headers=admin.headers)
    assert res.status_code == 422 and res.json() == {"detail": f"coach_id {admin.id} is not a coach"}
    other = world.user("coach")
    res = client.post("/api/squads", json={"name": "X", "coach_id": other.id}, headers=coach.headers)
    assert res.status_code == 403 and res.json() == {"detail": "This needs the admin role"}


def test_athlete_lifecycle_and_login_link(client, world, db):
    coach = world.user("coach")
    login = world.user("athlete", created_by=coach)  # a coach links the logins they made
    squad = world.squad(coach)
    res = client.post("/api/athletes", json={"squad_id": squad.id, "name": "Ana", "birth_year": 2005,
                                             "user_id": login.id}, headers=coach.headers)
    assert res.status_code == 201, res.text
    athlete = res.json()
    assert athlete["user_id"] == login.id and athlete["birth_year"] == 2005
    # The same login cannot be linked twice.
    res = client.post("/api/athletes", json={"squad_id": squad.id, "name": "Ana 2", "user_id": login.id},
                      headers=coach.headers)
    assert res.status_code == 409 and res.json() == {"detail": "That login is already linked to another athlete"}
    # Only athlete logins can be linked.
    res = client.post("/api/athletes", json={"squad_id": squad.id, "name": "C", "user_id": coach.id},
                      headers=coach.headers)
    assert res.status_code == 422 and res.json() == {"detail": f"user_id {coach.id} is not an athlete login you can link"}
    res = client.patch(f"/api/athletes/{athlete['id']}", json={"name": "Ana R.", "user_id": None}, headers=coach.headers)
    assert res.json()["name"] == "Ana R." and res.json()["user_id"] is None
    listed = client.get(f"/api/athletes?squad_id={squad.id}", headers=coach.headers).json()
    assert [a["name"] for a in listed] == ["Ana R."]
    assert client.delete(f"/api/athletes/{athlete['id']}", headers=coach.headers).status_code == 204
    assert db.scalar(select(func.count(Athlete.id))) == 0


def test_athlete_in_an_unknown_squad_is_rejected(client, world):
    coach, other = world.user("coach"), world.user("coach")
    foreign = world.squad(other)
    res = client.post("/api/athletes", json={"squad_id": foreign.id, "name": "X"}, headers=coach.headers)
    assert res.status_code == 422 and res.json() == {"detail": f"squad_id {foreign.id} is not a squad you can see"}


def test_session_lifecycle_and_athlete_visibility(client, world):
    coach, login = world.user("coach"), world.user("athlete")
    squad = world.squad(coach)
    world.athlete(squad, "Ana", login=login)
    body = {"squad_id": squad.id, "date": "2026-10-05", "place": "Stadium", "notes": "wind 3 m/s"}
    res = client.post("/api/sessions", json=body, headers=coach.headers)
    assert res.status_code == 201
    session_id = res.json()["id"]
    assert client.get(f"/api/sessions/{session_id}", headers=login.headers).json()["place"] == "Stadium"
    res = client.patch(f"/api/sessions/{session_id}", json={"place": "Track 2"}, headers=login.headers)
    assert res.status_code == 403
    res = client.patch(f"/api/sessions/{session_id}", json={"place": "Track 2"}, headers=coach.headers)
    assert res.json()["place"] == "Track 2" and res.json()["date"] == "2026-10-05"
    assert [s["id"] for s in client.get(f"/api/sessions?squad_id={squad.id}", headers=coach.headers).json()] == [session_id]
    assert client.delete(f"/api/sessions/{session_id}", headers=coach.headers).status_code == 204
    res = client.get(f"/api/sessions/{session_id}", headers=coach.headers)
    assert res.status_code == 404 and res.json() == {"detail": "Session not found"}


def test_device_lifecycle_and_manual_calibration(client, world):
    coach = world.user("coach")
    body = {"ble_id": "a1b2c3d4e5f6", "name": "Wrist 1", "firmware": "1.0.0", "sensor_model": "LSM9DS1"}
    res = client.post("/api/devices", json=body, headers=coach.headers)
    assert res.status_code == 201
    device_id = res.json()["id"]
    res = client.post("/api/devices", json=body, headers=coach.headers)
    assert res.status_code == 409 and res.json() == {"detail": "This BLE id is already registered"}
    res = client.post("/api/devices", json={**body, "ble_id": "A1B2"}, headers=coach.headers)
    assert res.json()["errors"][0]["loc"] == ["body", "ble_id"]  # the field list beside the message
    assert res.status_code == 422 and res.json()["detail"].startswith("Invalid request: ble_id: String should match pattern")
    cal = {"calibration_id": 3, "notes": "bench", "values": {
        "accel_bias": [1, 2, 3], "accel_gain_ppm": [0, 0, 0], "gyro_bias": [4, 5, 6], "gyro_gain_ppm": [0, 0, 0],
        "mag_hard_iron": [0, 0, 0], "mag_soft_iron_ppm": [1000000, 0, 0, 0, 1000000, 0, 0, 0, 1000000]}}
    res = client.post(f"/api/devices/{device_id}/calibrations", json=cal, headers=coach.headers)
    assert res.status_code == 201 and res.json()["source"] == "manual"
    history = client.get(f"/api/devices/{device_id}/calibrations", headers=coach.headers).json()
    assert [(h["calibration_id"], h["values"]["gyro_bias"]) for h in history] == [(3, [4, 5, 6])]
    assert client.patch(f"/api/devices/{device_id}", json={"name": "Wrist A"}, headers=coach.headers).json()["name"] == "Wrist A"
    assert client.delete(f"/api/devices/{device_id}", headers=coach.headers).status_code == 204
    assert client.get("/api/devices", headers=coach.headers).json() == []


def test_deleting_a_squad_removes_its_athletes_sessions_and_throws(client, world, db, simulated):
    from moladis.app.models import Throw, ThrowData, TrainingSession

    from .helpers import upload_body

    coach = world.user("coach")
    squad = world.squad(coach)
    athlete = world.athlete(squad, "Ana")
    client.post("/api/sessions", json={"squad_id": squad.id, "date": "2026-10-05"}, headers=coach.headers)
    assert client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers).status_code == 201
    assert client.delete(f"/api/squads/{squad.id}", headers=coach.headers).status_code == 204
    db.expire_all()
    for model in (Athlete, TrainingSession, Throw, ThrowData):
        assert db.scalar(select(func.count()).select_from(model)) == 0, model.__name__
