"""Issue 12: no input ends in a 500, and nothing impossible is stored (rows 1, 8, 9, 10, 15)."""

from __future__ import annotations

import base64
import csv
import datetime as dt
import io
import json
import math
from dataclasses import replace

import pytest
from sqlalchemy import func, select

from moladis.app.models import Device, Throw
from moladis.frames import decode_capture_log, encode_capture_log

from .helpers import REPO_ROOT, add_metric_rows, upload_body

VECTORS = REPO_ROOT / "shared" / "frame_spec" / "vectors"


@pytest.fixture
def squad(world):  # noqa: ANN201
    coach = world.user("coach")
    squad = world.squad(coach)
    login = world.user("athlete")
    return coach, squad, world.athlete(squad, "Ana", login=login), login


def _with_header(log: bytes, **changes) -> bytes:  # noqa: ANN003
    """The same capture with header fields changed and a valid CRC (re-encoded)."""
    session = decode_capture_log(log)
    session = replace(session, header=replace(session.header, **changes))
    return encode_capture_log(session)


def _throw_count(db) -> int:  # noqa: ANN001
    db.expire_all()
    return db.scalar(select(func.count(Throw.id)))


# --- row 1: an impossible capture is a 422 with a code, and statistics never fail -------------
def test_a_zero_accelerometer_scale_is_refused_with_a_code_and_stores_nothing(client, db, squad, simulated):
    coach, sq, athlete, login = squad
    log = _with_header(simulated[1], accel_scale_ng=0)
    res = client.post("/api/throws", json=upload_body(athlete.id, log), headers=login.headers)
    assert res.status_code == 422, res.text
    assert res.json()["code"] == "bad_sensor_scale" and "accel_scale_ng" in res.json()["detail"]
    assert _throw_count(db) == 0
    assert client.get(f"/api/athletes/{athlete.id}/trends", headers=coach.headers).status_code == 200
    assert client.get(f"/api/squads/{sq.id}/comparison", headers=coach.headers).status_code == 200


def test_statistics_skip_stored_values_that_are_not_plausible(client, db, squad, backend):
    coach, sq, athlete, _ = squad
    day = dt.datetime(2026, 5, 1, 12, tzinfo=dt.UTC)
    bad = [math.inf, -1.0, 1e9] + ([math.nan] if backend.name == "postgresql" else [])  # SQLite keeps no NaN
    add_metric_rows(db, athlete, [(day, 1.0, 20.0)] + [(day, 1.0, v) for v in bad])
    for path in (f"/api/athletes/{athlete.id}/trends", f"/api/squads/{sq.id}/comparison",
                 f"/api/athletes/{athlete.id}/figures/trend", f"/api/squads/{sq.id}/figures/comparison",
                 f"/api/athletes/{athlete.id}/report"):
        res = client.get(path, headers=coach.headers)
        assert res.status_code == 200, (path, res.text[:300])
    trends = client.get(f"/api/athletes/{athlete.id}/trends", headers=coach.headers).json()
    assert trends["count"] == 1 and trends["personal_best"]["peak_speed_mps"] == 20.0
    board = client.get(f"/api/squads/{sq.id}/comparison", headers=coach.headers).json()["leaderboard"]
    assert [e["best_peak_speed_mps"] for e in board] == [20.0]


# --- row 8: the spec's valid logs, zero dt and far-future start times are answered, not 500 ---
def _valid_log_vectors() -> list[dict]:
    # A vector's own "expect" says whether it is valid: the index lists the valid sections first,
    # but its "valid" count also counts the signature checks ("verify" vectors whose answer is ok)
    # listed among the invalid ones, so a slice by that count took in log_empty.
    index = json.loads((VECTORS / "index.json").read_text())
    vectors = [json.loads((VECTORS / f"{n}.json").read_text()) for n in index["vectors"]]
    return [v for v in vectors if v["kind"] == "log" and v["expect"]["ok"]]


def test_every_valid_spec_log_is_stored_or_refused_with_a_code(client, db, squad):
    coach, _, athlete, _ = squad
    answers = {}
    for vector in _valid_log_vectors():
        log = bytes.fromhex(vector["hex"])
        res = client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers)
        answers[vector["name"]] = res.status_code
        assert res.status_code in (201, 422), (vector["name"], res.status_code, res.text[:300])
        if res.status_code == 422:
            assert res.json().get("code"), (vector["name"], res.text[:400])
    stored = sum(1 for s in answers.values() if s == 201)
    assert _throw_count(db) == stored
    assert answers["log_complete_capture"] == 201


@pytest.mark.parametrize("change, code", [
    ("zero_dt", "bad_timing"),
    ("year_10000", "bad_start_time"),
])
def test_zero_sample_intervals_and_impossible_start_times_are_422(client, db, squad, simulated, change, code):
    coach, _, athlete, _ = squad
    session = decode_capture_log(simulated[2])
    if change == "zero_dt":
        session = replace(session, raw=[(0, *row[1:]) for row in session.raw])
    else:
        session = replace(session, header=replace(session.header, start_unix_ms=253_402_300_800_000 + 1))
    res = client.post("/api/throws", json=upload_body(athlete.id, encode_capture_log(session)), headers=coach.headers)
    assert res.status_code == 422, res.text
    assert res.json()["code"] == code
    assert _throw_count(db) == 0


# --- row 9: CSV cells that a spreadsheet would run as formulas are escaped --------------------
@pytest.mark.parametrize("notes", ["=HYPERLINK(\"http://x\")", "+1+1", "-2+3", "@SUM(A1)", "\tx", "\rx"])
def test_export_escapes_formula_cells(client, squad, simulated, notes):
    coach, _, athlete, _ = squad
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1], notes=notes), headers=coach.headers)
    assert res.status_code == 201, res.text
    text = client.get(f"/api/athletes/{athlete.id}/throws.csv", headers=coach.headers).text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert rows[0]["notes"] == "'" + notes
    assert float(rows[0]["peak_speed_mps"]) > 0  # numbers stay numbers


# --- row 10: out-of-range ids, dates and strings are 404/422/401, never 500 -------------------
BIG = (2**31, 2**63, 2**64)


def test_out_of_range_path_ids_are_404(client, squad):
    coach = squad[0]
    for big in BIG:
        for path in ("/api/squads/{}", "/api/athletes/{}", "/api/sessions/{}", "/api/devices/{}",
                     "/api/athletes/{}/trends", "/api/squads/{}/comparison", "/api/athletes/{}/report"):
            res = client.get(path.format(big), headers=coach.headers)
            assert res.status_code == 404, (path, big, res.status_code)


def test_out_of_range_query_and_body_ids_are_422(client, squad, simulated):
    coach, sq, athlete, _ = squad
    for big in BIG:
        for path in (f"/api/throws?athlete_id={big}", f"/api/throws?squad_id={big}", f"/api/throws?session_id={big}",
                     f"/api/athletes?squad_id={big}", f"/api/sessions?squad_id={big}", f"/api/throws?offset={big}"):
            res = client.get(path, headers=coach.headers)
            assert res.status_code == 422, (path, res.status_code)
        for path, body in (
            ("/api/athletes", {"squad_id": big, "name": "X"}),
            ("/api/athletes", {"squad_id": sq.id, "name": "X", "user_id": big}),
            ("/api/sessions", {"squad_id": big, "date": "2026-01-01"}),
            ("/api/squads", {"name": "X", "coach_id": big}),
            ("/api/throws", upload_body(big, simulated[1])),
            ("/api/throws", upload_body(athlete.id, simulated[1], session_id=big)),
        ):
            res = client.post(path, json=body, headers=coach.headers)
            assert res.status_code == 422, (path, body.get("name"), big, res.status_code, res.text[:200])
        res = client.patch(f"/api/athletes/{athlete.id}", json={"squad_id": big}, headers=coach.headers)
        assert res.status_code == 422, res.text


def test_the_last_day_of_the_calendar_is_a_valid_filter(client, squad):
    coach, sq, athlete, _ = squad
    for path in (f"/api/throws?date_to=9999-12-31", f"/api/athletes/{athlete.id}/trends?date_to=9999-12-31",
                 f"/api/squads/{sq.id}/comparison?date_to=9999-12-31&date_from=0001-01-01",
                 f"/api/athletes/{athlete.id}/throws.csv?date_to=9999-12-31"):
        assert client.get(path, headers=coach.headers).status_code == 200, path


def test_a_u32_calibration_id_is_stored(client, squad, simulated):
    coach, _, athlete, _ = squad
    device = client.post("/api/devices", json={"ble_id": "a1b2c3d4e5f6"}, headers=coach.headers).json()
    cal = {"calibration_id": 2**32 - 1, "values": {"accel_bias": [1, 2, 3], "accel_gain_ppm": [0, 0, 0],
           "gyro_bias": [0, 0, 0], "gyro_gain_ppm": [0, 0, 0], "mag_hard_iron": [0, 0, 0],
           "mag_soft_iron_ppm": [1000000, 0, 0, 0, 1000000, 0, 0, 0, 1000000]}}
    res = client.post(f"/api/devices/{device['id']}/calibrations", json=cal, headers=coach.headers)
    assert res.status_code == 201, res.text
    assert res.json()["calibration_id"] == 2**32 - 1
    assert client.post(f"/api/devices/{device['id']}/calibrations", json={**cal, "calibration_id": 2**32},
                       headers=coach.headers).status_code == 422
    # ...and the same id reported by a capture header
    log = _with_header(simulated[1], calibration=replace(decode_capture_log(simulated[1]).header.calibration,
                                                        id=2**32 - 1))
    assert client.post("/api/throws", json=upload_body(athlete.id, log), headers=coach.headers).status_code == 201


def test_a_500_character_username_is_a_plain_failed_login(client):
    res = client.post("/api/auth/token", data={"username": "x" * 500 + "@example.org", "password": "whatever1"})
    assert res.status_code == 401, res.text


# --- row 15: a 409 does not say whether the id is someone else's -----------------------------
def test_conflict_texts_are_the_same_for_own_and_foreign_ids(client, world, simulated):
    coach_a, coach_b = world.user("coach"), world.user("coach")
    a = world.athlete(world.squad(coach_a), "A")
    b = world.athlete(world.squad(coach_b), "B")
    body = {"ble_id": "0badc0ffee00"}
    assert client.post("/api/devices", json=body, headers=coach_a.headers).status_code == 201
    own = client.post("/api/devices", json=body, headers=coach_a.headers)
    foreign = client.post("/api/devices", json=body, headers=coach_b.headers)
    assert own.status_code == foreign.status_code == 409
    assert own.json() == foreign.json()
    assert "0badc0ffee00" not in foreign.text

    first = upload_body(a.id, simulated[1])
    assert client.post("/api/throws", json=first, headers=coach_a.headers).status_code == 201
    own = client.post("/api/throws", json=upload_body(a.id, simulated[2], id=first["id"]), headers=coach_a.headers)
    foreign = client.post("/api/throws", json=upload_body(b.id, simulated[2], id=first["id"]), headers=coach_b.headers)
    assert own.status_code == foreign.status_code == 409
    assert own.json() == foreign.json()


def test_text_the_database_cannot_hold_is_a_422_not_a_500(client, squad, simulated):
    """PostgreSQL text cannot contain NUL; the answer says so instead of failing."""
    coach, sq, athlete, _ = squad
    for path, body in (("/api/squads", {"name": "A\u0000B"}),
                       ("/api/sessions", {"squad_id": sq.id, "date": "2026-01-01", "place": "x\u0000"}),
                       ("/api/throws", upload_body(athlete.id, simulated[1], notes="n\u0000"))):
        res = client.post(path, json=body, headers=coach.headers)
        assert res.status_code in (201, 422), (path, res.status_code, res.text[:200])
    res = client.post("/api/auth/token", data={"username": "a\u0000@example.org", "password": "whatever1"})
    assert res.status_code in (401, 422), res.text
