"""A read's authentication and access check as one statement (issue 25 round 9, api/deps.py
_user_and_visible, crud/access.visible_with_user), and nothing about who may see what taken
from memory: a logout, a revoked or expired session, a deactivated user, a changed role or a
squad given to another coach is refused on the very next request, whatever the process."""

from __future__ import annotations

import datetime as dt

import pytest
from sqlalchemy import event, update

from moladis.app.models import AuthSession, Squad, User


@pytest.fixture
def statements(app):  # noqa: ANN001, ANN201
    """The SQL the app's engine runs, as a list a test clears and reads."""
    seen: list[str] = []

    def record(_conn, _cursor, statement, *_rest) -> None:  # noqa: ANN001, ANN002
        seen.append(statement)

    event.listen(app.state.engine, "before_cursor_execute", record)
    yield seen
    event.remove(app.state.engine, "before_cursor_execute", record)


def _set(db, model, row_id, **values) -> None:  # noqa: ANN001
    db.execute(update(model).where(model.id == row_id).values(**values))
    db.commit()


def test_a_known_logins_read_is_one_statement_and_answers_the_same(client, world, statements):
    coach = world.user("coach")
    squad = world.squad(coach, "Mine")
    first = client.get(f"/api/squads/{squad.id}", headers=coach.headers)
    assert first.status_code == 200, first.text
    statements.clear()
    again = client.get(f"/api/squads/{squad.id}", headers=coach.headers)
    assert again.status_code == 200 and again.json() == first.json() == {**first.json(), "name": "Mine"}
    selects = [s for s in statements if s.lstrip().upper().startswith("SELECT")]
    assert len(selects) == 1, f"expected the authentication and the access check in one SELECT, got {selects}"


@pytest.mark.parametrize("path", ["athletes", "sessions", "devices", "throws"])
def test_every_visible_row_takes_the_one_statement_path(client, world, statements, path, simulated):
    from .helpers import upload_body

    coach = world.user("coach")
    squad = world.squad(coach)
    athlete = world.athlete(squad, "Ana")
    if path == "athletes":
        url = f"/api/athletes/{athlete.id}"
    elif path == "sessions":
        res = client.post("/api/sessions", json={"squad_id": squad.id, "date": "2026-12-01"}, headers=coach.headers)
        assert res.status_code == 201, res.text
        url = f"/api/sessions/{res.json()['id']}"
    else:
        res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers)
        assert res.status_code == 201, res.text
        url = (f"/api/throws/{res.json()['id']}?max_points=10" if path == "throws"
               else f"/api/devices/{res.json()['device_id']}")
    first = client.get(url, headers=coach.headers)
    assert first.status_code == 200, first.text
    statements.clear()
    again = client.get(url, headers=coach.headers)
    assert again.status_code == 200 and again.json() == first.json()
    table = {"athletes": "athletes", "sessions": "training_sessions", "devices": "devices", "throws": "throws"}[path]
    auth = [s for s in statements if "auth_sessions" in s]
    assert len(auth) == 1 and table in auth[0], f"expected one statement with the login and {table}, got {auth}"
    # A stranger (a coach of nothing) sees none of it, on the first request and on the next
    other = world.user("coach")
    for _ in range(2):
        assert client.get(url, headers=other.headers).status_code == 404


def test_a_changed_role_is_seen_on_the_very_next_read(client, world, db):
    coach = world.user("coach")
    squad = world.squad(coach)
    url = f"/api/squads/{squad.id}"
    for _ in range(2):
        assert client.get(url, headers=coach.headers).status_code == 200
    _set(db, User, coach.id, role="athlete")  # an athlete of no squad: sees no squad
    assert client.get(url, headers=coach.headers).status_code == 404
    assert client.get(url, headers=coach.headers).status_code == 404
    _set(db, User, coach.id, role="coach")
    assert client.get(url, headers=coach.headers).status_code == 200
    # A role that grants more is seen at once too
    stranger = world.user("coach")
    for _ in range(2):
        assert client.get(url, headers=stranger.headers).status_code == 404
    _set(db, User, stranger.id, role="admin")
    assert client.get(url, headers=stranger.headers).status_code == 200


def test_a_squad_given_to_another_coach_is_gone_on_the_next_read(client, world, db):
    coach, successor = world.user("coach"), world.user("coach")
    squad = world.squad(coach)
    url = f"/api/squads/{squad.id}"
    for _ in range(2):
        assert client.get(url, headers=coach.headers).status_code == 200
    _set(db, Squad, squad.id, coach_id=successor.id)
    assert client.get(url, headers=coach.headers).status_code == 404
    assert client.get(url, headers=successor.headers).status_code == 200


@pytest.mark.parametrize("how", ["revoked", "expired", "deactivated", "new token key"])
def test_an_ended_login_is_refused_on_the_very_next_read(client, world, db, how):
    coach = world.user("coach")
    squad = world.squad(coach)
    url = f"/api/squads/{squad.id}"
    for _ in range(2):
        assert client.get(url, headers=coach.headers).status_code == 200
    # Written straight to the database, as another worker process would: nothing in this
    # process hears of it, and the next request must still be refused
    now = dt.datetime.now(dt.UTC)
    if how == "revoked":
        db.execute(update(AuthSession).where(AuthSession.user_id == coach.id).values(revoked_at=now))
        db.commit()
    elif how == "expired":
        db.execute(update(AuthSession).where(AuthSession.user_id == coach.id).values(
            expires_at=now - dt.timedelta(seconds=1)))
        db.commit()
    elif how == "deactivated":
        _set(db, User, coach.id, is_active=False)
    else:
        _set(db, User, coach.id, token_key="00000000-0000-4000-8000-000000000000")
    res = client.get(url, headers=coach.headers)
    assert res.status_code == 401 and res.json() == {"detail": "Could not validate credentials"}, res.text


def test_logout_ends_the_read_at_once(client, world):
    coach = world.user("coach")
    squad = world.squad(coach)
    url = f"/api/squads/{squad.id}"
    for _ in range(2):
        assert client.get(url, headers=coach.headers).status_code == 200
    assert client.post("/api/auth/logout", headers=coach.headers).status_code == 204
    assert client.get(url, headers=coach.headers).status_code == 401


def test_a_bad_token_is_a_401_before_a_missing_row_is_a_404(client, world):
    coach = world.user("coach")
    squad = world.squad(coach)
    assert client.get(f"/api/squads/{squad.id}", headers=coach.headers).status_code == 200
    for row_id in (squad.id, squad.id + 1000, 2**31):
        res = client.get(f"/api/squads/{row_id}", headers={"Authorization": "Bearer not-a-token"})
        assert res.status_code == 401, (row_id, res.text)
    for row_id in (squad.id + 1000, 2**31):
        res = client.get(f"/api/squads/{row_id}", headers=coach.headers)
        assert res.status_code == 404 and res.json() == {"detail": "Squad not found"}, (row_id, res.text)
