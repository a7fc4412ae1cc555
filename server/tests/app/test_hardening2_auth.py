"""Issue 24 rows 2 and 13: login and logout refuse cross-site requests; a session ends on the
server at logout; API answers are not cached."""

from __future__ import annotations

import pytest

from moladis.app.api.deps import SESSION_COOKIE

from .helpers import PASSWORD


def _login(client, headers=None):  # noqa: ANN001, ANN202
    return client.post("/api/auth/token", data={"username": "c@example.org", "password": PASSWORD},
                       headers=headers or {})


CROSS_SITE = [
    ({"Origin": "https://attacker.example"}, "Cross-site request refused: Origin https://attacker.example is not this site"),
    ({"Origin": "null"}, "Cross-site request refused: Origin null is not this site"),
    ({"Sec-Fetch-Site": "cross-site"}, "Cross-site request refused: Sec-Fetch-Site is cross-site"),
    ({"Sec-Fetch-Site": "same-site", "Origin": "http://testserver"}, "Cross-site request refused: Sec-Fetch-Site is same-site"),
    ({"Origin": "http://testserver.attacker.example"},
     "Cross-site request refused: Origin http://testserver.attacker.example is not this site"),
]


@pytest.mark.parametrize(("headers", "detail"), CROSS_SITE)
def test_a_login_from_another_site_is_refused_and_sets_no_cookie(client, world, headers, detail):
    world.user("coach", "c@example.org")
    res = _login(client, headers)
    assert res.status_code == 403, res.text
    assert res.json() == {"detail": detail}
    assert "set-cookie" not in res.headers
    assert SESSION_COOKIE not in client.cookies


@pytest.mark.parametrize("headers", [
    {},  # an API client (curl, the CLI): no browser headers at all
    {"Origin": "http://testserver", "Sec-Fetch-Site": "same-origin"},  # the web app itself
    {"Sec-Fetch-Site": "none"},  # typed by the user (no initiating site)
])
def test_a_login_from_this_site_or_an_api_client_works(client, world, headers):
    world.user("coach", "c@example.org")
    res = _login(client, headers)
    assert res.status_code == 200, res.text
    assert SESSION_COOKIE in client.cookies


def test_a_cross_site_logout_is_refused_and_keeps_the_session(client, world):
    world.user("coach", "c@example.org")
    assert _login(client).status_code == 200
    res = client.post("/api/auth/logout", headers={"Sec-Fetch-Site": "cross-site"})
    assert res.status_code == 403
    assert "set-cookie" not in res.headers
    assert client.get("/api/users/me").status_code == 200


def test_logout_ends_the_token_on_the_server(client, world):
    world.user("coach", "c@example.org")
    token = _login(client).json()["access_token"]
    bearer = {"Authorization": f"Bearer {token}"}
    assert client.get("/api/users/me", headers=bearer).status_code == 200
    assert client.post("/api/auth/logout", headers={"X-MOLADIS-CSRF": "1"}).status_code == 204
    # the same token, kept from the login body, no longer works: the session is gone
    res = client.get("/api/users/me", headers=bearer)
    assert res.status_code == 401 and res.json() == {"detail": "Could not validate credentials"}


def test_logout_with_a_bearer_token_ends_that_session_only(client, world):
    world.user("coach", "c@example.org")
    first = _login(client).json()["access_token"]
    client.cookies.clear()
    second = _login(client).json()["access_token"]
    client.cookies.clear()
    assert client.post("/api/auth/logout", headers={"Authorization": f"Bearer {first}"}).status_code == 204
    assert client.get("/api/users/me", headers={"Authorization": f"Bearer {first}"}).status_code == 401
    assert client.get("/api/users/me", headers={"Authorization": f"Bearer {second}"}).status_code == 200


def test_api_answers_are_not_cached(client, world):
    coach = world.user("coach", "c@example.org")
    for res in (client.get("/api/users/me", headers=coach.headers), _login(client), client.get("/api/health"),
                client.get("/api/nothing-here")):
        assert res.headers.get("cache-control") == "no-store", (res.request.url, res.headers)
