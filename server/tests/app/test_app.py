"""Health, error shape, CORS, the web app beside the API, and the OpenAPI export."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest
from fastapi.testclient import TestClient

from moladis.app.main import create_app

from .helpers import REPO_ROOT


def test_health_names_the_database(client, backend):
    res = client.get("/api/health")
    assert res.status_code == 200
    body = res.json()
    assert body["status"] == "ok" and body["database"] == backend.name
    from moladis.kinematics import PIPELINE_VERSION

    assert body["pipeline_version"] == PIPELINE_VERSION


def test_unknown_api_path_is_json_404(client):
    res = client.get("/api/nope")
    assert res.status_code == 404 and res.json() == {"detail": "Not found"}


def test_an_unexpected_error_is_a_short_json_500_without_a_trace(client, world, monkeypatch):
    coach = world.user("coach")
    from moladis.app.crud import squads

    def boom(*_a, **_k):  # noqa: ANN002, ANN003, ANN202
        raise RuntimeError("secret internals: /etc/passwd line 3")

    monkeypatch.setattr(squads, "list_squads", boom)
    res = client.get("/api/squads", headers=coach.headers)
    assert res.status_code == 500
    assert res.json() == {"detail": "Internal server error"}
    assert "secret" not in res.text and "Traceback" not in res.text


def test_cors_is_closed_by_default(client):
    res = client.options("/api/health", headers={"Origin": "https://evil.example",
                                                 "Access-Control-Request-Method": "GET"})
    assert "access-control-allow-origin" not in res.headers
    res = client.get("/api/health", headers={"Origin": "https://evil.example"})
    assert "access-control-allow-origin" not in res.headers


def test_cors_allows_only_configured_origins(backend):
    settings = dataclasses.replace(backend.settings, cors_origins=("https://coach.example",))
    app = create_app(settings, serve_web=False)
    with TestClient(app) as c:
        ok = c.get("/api/health", headers={"Origin": "https://coach.example"})
        assert ok.headers["access-control-allow-origin"] == "https://coach.example"
        other = c.get("/api/health", headers={"Origin": "https://evil.example"})
        assert "access-control-allow-origin" not in other.headers
    app.state.engine.dispose()


def test_placeholder_page_when_the_web_build_is_missing(client):
    res = client.get("/")
    assert res.status_code == 200 and "The web build is missing" in res.text


@pytest.fixture
def web_client(backend, tmp_path):  # noqa: ANN201
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>MOLADIS app</title>")
    (dist / "assets" / "app.js").write_text("console.log('moladis')")
    app = create_app(dataclasses.replace(backend.settings, web_dist=dist))
    with TestClient(app) as c:
        yield c
    app.state.engine.dispose()


def test_web_app_is_served_with_spa_fallback(web_client):
    assert "MOLADIS app" in web_client.get("/").text
    assert web_client.get("/assets/app.js").text == "console.log('moladis')"
    deep = web_client.get("/athletes/3/throws")
    assert deep.status_code == 200 and "MOLADIS app" in deep.text  # the client router handles it
    assert web_client.get("/assets/missing.js").status_code == 404
    escape = web_client.get("/..%2f..%2f..%2fetc%2fpasswd")
    assert "root:" not in escape.text and "MOLADIS app" in escape.text  # never a file outside dist
    api = web_client.get("/api/not-a-route")
    assert api.status_code == 404 and api.json() == {"detail": "Not found"}


def test_openapi_export_is_deterministic_with_readable_operation_ids():
    cmd = [sys.executable, "-m", "moladis.app.openapi"]
    first = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=REPO_ROOT).stdout
    second = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=REPO_ROOT).stdout
    assert first == second
    doc = json.loads(first)
    ops = {op["operationId"]: (method, path) for path, item in doc["paths"].items() for method, op in item.items()}
    assert ops["throws-upload_throw"] == ("post", "/api/throws")
    assert ops["auth-login"] == ("post", "/api/auth/token")
    assert ops["squads-compare_squad"] == ("get", "/api/squads/{squad_id}/comparison")
    assert all("-" in op for op in ops), ops
    assert len(ops) == sum(len(item) for item in doc["paths"].values())  # unique
    # Every documented error has the one error body the handlers write.
    for path, item in doc["paths"].items():
        for method, op in item.items():
            for status, response in op["responses"].items():
                if status[0] in "45":
                    schema = response["content"]["application/json"]["schema"]
                    assert schema == {"$ref": "#/components/schemas/ErrorPublic"}, (method, path, status)
    # Routes that send prebuilt JSON still document their body for the typed client.
    for path, model in (("/api/athletes/{athlete_id}/trends", "AthleteTrends"),
                        ("/api/squads/{squad_id}/comparison", "SquadComparison")):
        schema = doc["paths"][path]["get"]["responses"]["200"]["content"]["application/json"]["schema"]
        assert schema == {"$ref": f"#/components/schemas/{model}"}


def test_health_is_503_when_the_database_is_unreachable(tmp_path):
    from moladis.app.core.config import Settings

    url = f"postgresql+psycopg://nobody@/none?host={tmp_path}&port=1"  # no server behind this socket
    app = create_app(Settings(database_url=url, secret_key="x" * 32), serve_web=False)
    with TestClient(app) as c:
        res = c.get("/api/health")
    assert res.status_code == 503 and res.json() == {"detail": "Database unavailable; try again shortly"}
