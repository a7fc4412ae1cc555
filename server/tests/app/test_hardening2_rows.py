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
