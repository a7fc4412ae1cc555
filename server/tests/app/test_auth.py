"""Login (OAuth2 password flow), tokens, the database-backed rate limit, user creation."""

from __future__ import annotations

import jwt
from sqlalchemy import func, select

from moladis.app.core.security import create_access_token
from moladis.app.models import LoginAttempt

from .helpers import PASSWORD, SECRET


def login(client, email: str, password: str):  # noqa: ANN001, ANN201
    return client.post("/api/auth/token", data={"username": email, "password": password})


def test_login_returns_a_working_expiring_bearer_token(client, world):
    coach = world.user("coach", "Coach@Example.org")
    res = login(client, "coach@example.org", PASSWORD)
    assert res.status_code == 200, res.text
    body = res.json()
    assert body["token_type"] == "bearer"
    assert body["expires_in_s"] == 14 * 3600  # a training day (issue 23)
    claims = jwt.decode(body["access_token"], SECRET, algorithms=["HS256"])
    assert claims["sub"] == coach.user.token_key and claims["exp"] > claims["iat"]
    me = client.get("/api/users/me", headers={"Authorization": f"Bearer {body['access_token']}"})
    assert me.status_code == 200
    assert me.json()["email"] == "coach@example.org" and me.json()["role"] == "coach"


def test_bad_password_and_unknown_email_get_the_same_answer(client, world):
    world.user("coach", "c@example.org")
    wrong = login(client, "c@example.org", "wrong password")
    unknown = login(client, "nobody@example.org", PASSWORD)
    for res in (wrong, unknown):
        assert res.status_code == 401
        assert res.json() == {"detail": "Incorrect email or password"}


def test_login_attempts_are_limited_per_email_and_address_in_the_database(client, world, db):
    world.user("coach", "c@example.org")
    world.user("coach", "other@example.org")
    for _ in range(5):
        assert login(client, "c@example.org", "nope nope").status_code == 401
    # The limit is stored as rows, so every worker process sees the same count.
    assert db.scalar(select(func.count(LoginAttempt.id))) == 5
    blocked = login(client, "c@example.org", PASSWORD)
    assert blocked.status_code == 429
    assert blocked.json() == {"detail": "Too many login attempts; try again later"}
    assert int(blocked.headers["Retry-After"]) > 0
    # Another account from the same address is unaffected.
    assert login(client, "other@example.org", PASSWORD).status_code == 200


def test_missing_expired_and_forged_tokens_are_rejected(client, world):
    coach = world.user("coach")
    assert client.get("/api/users/me").json() == {"detail": "Not authenticated"}
    sid = jwt.decode(coach.headers["Authorization"].split()[1], SECRET, algorithms=["HS256"])["sid"]
    expired = create_access_token(subject=coach.user.token_key, session_id=sid, secret_key=SECRET, expire_minutes=-1)
    forged = create_access_token(subject=coach.user.token_key, session_id=sid,
                                 secret_key="another-secret-0123456789abcdefghijkl", expire_minutes=5)
    unknown_session = create_access_token(subject=coach.user.token_key, session_id="00000000-0000-4000-8000-00000000000f",
                                          secret_key=SECRET, expire_minutes=5)
    no_session = jwt.encode({"sub": coach.user.token_key, "exp": 2_000_000_000}, SECRET, algorithm="HS256")
    for token in (expired, forged, unknown_session, no_session, "not-a-jwt"):
        res = client.get("/api/users/me", headers={"Authorization": f"Bearer {token}"})
        assert res.status_code == 401
        assert res.json() == {"detail": "Could not validate credentials"}


def test_me_reports_the_linked_athlete(client, world):
    coach = world.user("coach")
    login_user = world.user("athlete")
    athlete = world.athlete(world.squad(coach), "Ana", login=login_user)
    me = client.get("/api/users/me", headers=login_user.headers).json()
    assert me["role"] == "athlete" and me["athlete_id"] == athlete.id


def test_who_may_create_logins(client, world):
    admin, coach, athlete = world.user("admin"), world.user("coach"), world.user("athlete")
    new = {"email": "new@example.org", "password": "long enough", "role": "coach"}
    res = client.post("/api/users", json=new, headers=admin.headers)
    assert res.status_code == 202
    # the same answer again: it does not say the email now has an account (issue 24, row 9)
    assert client.post("/api/users", json=new, headers=admin.headers).json() == res.json()
    res = client.post("/api/users", json={**new, "email": "x@example.org"}, headers=coach.headers)
    assert res.status_code == 403 and res.json() == {"detail": "Coaches can only create athlete logins"}
    res = client.post("/api/users", json={**new, "email": "a@example.org", "role": "athlete"}, headers=coach.headers)
    assert res.status_code == 202
    res = client.post("/api/users", json={**new, "email": "b@example.org"}, headers=athlete.headers)
    assert res.status_code == 403 and res.json() == {"detail": "This needs the admin or coach role"}
    assert client.get("/api/users", headers=coach.headers).status_code == 403
    emails = [u["email"] for u in client.get("/api/users", headers=admin.headers).json()]
    assert "new@example.org" in emails and "a@example.org" in emails


def test_short_password_is_a_short_validation_error(client, world):
    admin = world.user("admin")
    res = client.post("/api/users", json={"email": "n@example.org", "password": "short", "role": "coach"},
                      headers=admin.headers)
    assert res.status_code == 422
    assert res.json()["detail"] == "Invalid request: password: String should have at least 8 characters"
