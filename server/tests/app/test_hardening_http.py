"""Issue 12 rows 11, 12, 13: a 500 keeps the connection, a database that cannot be reached is
503 everywhere, and the app and report carry security headers."""

from __future__ import annotations

import hashlib
import base64
import http.client
import re
import socket
import threading
import time
from dataclasses import replace

import pytest
import uvicorn
from fastapi.testclient import TestClient

from moladis.app.core.security import create_access_token
from moladis.app.main import create_app

from .helpers import PASSWORD, SECRET, upload_body


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# --- row 11 ----------------------------------------------------------------------------------
def test_a_500_answers_json_and_keeps_the_connection_open(backend):
    app = create_app(backend.settings, serve_web=False)

    def boom() -> None:
        raise RuntimeError("a bug")

    app.add_api_route("/api/test-boom", boom)
    port = _free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="critical"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    try:
        for _ in range(200):
            if server.started:
                break
            time.sleep(0.02)
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        conn.request("GET", "/api/test-boom")
        res = conn.getresponse()
        body = res.read()
        assert res.status == 500 and body == b'{"detail":"Internal server error"}'
        assert (res.getheader("connection") or "").lower() != "close"
        sock = conn.sock
        conn.request("GET", "/api/health")
        res = conn.getresponse()
        res.read()
        assert res.status == 200 and conn.sock is sock  # the same connection served the next request
        conn.close()
    finally:
        server.should_exit = True
        thread.join(10)


# --- row 12 ----------------------------------------------------------------------------------
def test_every_route_answers_503_with_retry_after_when_the_database_is_down(backend):
    url = f"postgresql+psycopg://moladis:x@127.0.0.1:{_free_port()}/moladis?connect_timeout=2"
    app = create_app(replace(backend.settings, database_url=url), serve_web=False)
    token = create_access_token(subject="00000000-0000-4000-8000-000000000000",
                                session_id="00000000-0000-4000-8000-000000000002", secret_key=SECRET, expire_minutes=5)
    headers = {"Authorization": f"Bearer {token}"}
    uuid0 = "00000000-0000-4000-8000-000000000001"
    with TestClient(app, raise_server_exceptions=False) as client:
        checked = 0
        for path, operations in app.openapi()["paths"].items():
            if "get" not in operations:
                continue
            concrete = re.sub(r"\{throw_id\}", uuid0, path)
            concrete = re.sub(r"\{[a-z_]+\}", "1", concrete)
            res = client.get(concrete, headers=headers)
            assert res.status_code == 503, (path, res.status_code, res.text[:200])
            assert res.json() == {"detail": "Database unavailable; try again shortly"}
            assert int(res.headers["Retry-After"]) > 0
            checked += 1
        assert checked >= 15
        res = client.post("/api/auth/token", data={"username": "a@example.org", "password": PASSWORD})
        assert res.status_code == 503 and "Retry-After" in res.headers


# --- row 13 ----------------------------------------------------------------------------------
COMMON = {
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
    "x-frame-options": "DENY",
}


def _csp(res) -> dict[str, str]:  # noqa: ANN001
    out = {}
    for part in res.headers["content-security-policy"].split(";"):
        name, _, value = part.strip().partition(" ")
        out[name] = value
    return out


def test_api_and_app_answers_carry_security_headers(client, world, tmp_path):
    coach = world.user("coach")
    for path in ("/api/health", "/api/users/me", "/api/squads/999", "/"):
        res = client.get(path, headers=coach.headers)
        for name, value in COMMON.items():
            assert res.headers.get(name) == value, (path, name)
        csp = _csp(res)
        assert csp["default-src"] == "'self'" and csp["frame-ancestors"] == "'none'"
        assert "'unsafe-inline'" not in csp["script-src"] and "'unsafe-eval'" not in csp["script-src"]
        assert "strict-transport-security" not in res.headers  # plain http: no HSTS


def test_hsts_is_sent_over_https_only(app):
    with TestClient(app, base_url="https://testserver") as client:
        res = client.get("/api/health")
        assert res.headers["strict-transport-security"].startswith("max-age=")


def test_the_reports_inline_scripts_are_allowed_by_hash_only(client, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    assert client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers).status_code == 201
    res = client.get(f"/api/athletes/{athlete.id}/report", headers=coach.headers)
    assert res.status_code == 200
    scripts = re.findall(r"<script(?![^>]*src=)[^>]*>(.*?)</script>", res.text, flags=re.S)
    assert scripts
    allowed = _csp(res)["script-src"].split()
    assert "'unsafe-inline'" not in allowed
    for body in scripts:
        digest = base64.b64encode(hashlib.sha256(body.encode()).digest()).decode()
        assert f"'sha256-{digest}'" in allowed


# --- build 8: the web app's session is an HttpOnly cookie, unsafe methods need the CSRF header
def test_login_sets_an_httponly_strict_cookie_and_cookie_writes_need_the_csrf_header(client, world):
    world.user("coach", "c@example.org")
    res = client.post("/api/auth/token", data={"username": "c@example.org", "password": PASSWORD})
    assert res.status_code == 200
    cookie = res.headers["set-cookie"]
    assert "moladis_session=" in cookie and "HttpOnly" in cookie and "SameSite=strict" in cookie.replace("Strict", "strict")
    assert "Path=/api" in cookie
    # The cookie alone authenticates reads...
    assert client.get("/api/users/me").status_code == 200
    # ...but a write without the header a cross-site form cannot send is refused.
    res = client.post("/api/squads", json={"name": "S"})
    assert res.status_code == 403 and res.json() == {"detail": "Missing X-MOLADIS-CSRF header"}
    assert client.post("/api/squads", json={"name": "S"}, headers={"X-MOLADIS-CSRF": "1"}).status_code == 201
    # Logging out ends the cookie.
    assert client.post("/api/auth/logout", headers={"X-MOLADIS-CSRF": "1"}).status_code == 204
    assert client.get("/api/users/me").status_code == 401
