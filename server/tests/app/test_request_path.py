"""The fixed cost of a request (issue 25 round 6): how many thread-pool jobs a read takes, and
that running the dependencies' checks in the route's own job keeps which error answers first."""

from __future__ import annotations

import anyio.to_thread
import pytest

from moladis.app import schemas


@pytest.fixture
def jobs(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The name of every function Starlette or FastAPI hands to anyio's thread pool."""
    seen: list[str] = []
    original = anyio.to_thread.run_sync

    async def run_sync(func, *args, **kw):  # noqa: ANN001, ANN002, ANN003, ANN202
        inner = getattr(func, "func", func)  # functools.partial: the function it calls
        seen.append(getattr(inner, "__name__", type(inner).__name__))
        return await original(func, *args, **kw)

    monkeypatch.setattr(anyio.to_thread, "run_sync", run_sync)
    return seen


@pytest.fixture
def squad_world(world):  # noqa: ANN201
    coach, other = world.user("coach"), world.user("coach")
    squad = world.squad(coach, "Throwers")
    athlete = world.athlete(squad, "Ana")
    return coach, other, squad, athlete


@pytest.mark.parametrize("path", ["/api/squads/{squad}", "/api/athletes/{athlete}", "/api/athletes/{athlete}/trends",
                                  "/api/athletes/{athlete}/trends?implement_kg=1&date_from=2026-01-01",
                                  "/api/squads/{squad}/comparison", "/api/squads/{squad}/figures/comparison",
                                  "/api/athletes/{athlete}/figures/trend", "/api/squads"])
def test_an_authenticated_read_is_one_thread_pool_job(client, squad_world, jobs, path):
    """Before round 6 a read was a job per sync dependency (authentication and access check), one
    for the route, and for a response model a third, FastAPI's second validation (3 for a squad, 2
    for a trend)."""
    coach, _, squad, athlete = squad_world
    jobs.clear()
    res = client.get(path.format(squad=squad.id, athlete=athlete.id), headers=coach.headers)
    assert res.status_code == 200, res.text
    assert len(jobs) == 1, f"expected one thread-pool job, got {len(jobs)}: {jobs}"


def test_a_response_model_is_written_as_fastapi_would(client, squad_world):
    coach, _, squad, athlete = squad_world
    res = client.get(f"/api/squads/{squad.id}", headers=coach.headers)
    assert res.headers["content-type"] == "application/json"
    expected = schemas.SquadPublic.model_validate(squad).model_dump(mode="json", by_alias=True)
    assert res.json() == expected
    listed = client.get("/api/squads", headers=coach.headers)
    assert listed.status_code == 200 and listed.json() == [expected]
    res = client.get(f"/api/athletes/{athlete.id}", headers=coach.headers)
    assert res.json()["name"] == "Ana" and res.json()["squad_id"] == squad.id


BAD_QUERY = "/api/athletes/{athlete}/trends?rolling_n=0"  # rolling_n >= 1: a 422 once allowed in


def test_a_bad_token_answers_401_before_a_bad_parameter(client, squad_world):
    _, _, _, athlete = squad_world
    res = client.get(BAD_QUERY.format(athlete=athlete.id), headers={"Authorization": "Bearer not-a-token"})
    assert (res.status_code, res.json()["detail"]) == (401, "Could not validate credentials")
    res = client.get(BAD_QUERY.format(athlete=athlete.id))
    assert (res.status_code, res.json()["detail"]) == (401, "Not authenticated")


def test_a_row_the_user_may_not_see_answers_404_before_a_bad_parameter(client, squad_world):
    _, other, squad, athlete = squad_world
    res = client.get(BAD_QUERY.format(athlete=athlete.id), headers=other.headers)
    assert (res.status_code, res.json()["detail"]) == (404, "Athlete not found")
    res = client.get(f"/api/squads/{squad.id}/comparison?date_from=not-a-date", headers=other.headers)
    assert (res.status_code, res.json()["detail"]) == (404, "Squad not found")


def test_a_bad_parameter_of_a_visible_row_is_a_422(client, squad_world):
    coach, _, _, athlete = squad_world
    res = client.get(BAD_QUERY.format(athlete=athlete.id), headers=coach.headers)
    assert res.status_code == 422
    assert res.json()["detail"].startswith("Invalid request: rolling_n:")


def test_a_cookie_write_without_the_csrf_header_is_403_before_a_bad_body(client, squad_world):
    coach, _, squad, _ = squad_world
    token = coach.headers["Authorization"].removeprefix("Bearer ")
    client.cookies.set("moladis_session", token)
    try:
        res = client.patch(f"/api/squads/{squad.id}", json={"name": 12345678})
        assert (res.status_code, res.json()["detail"]) == (403, "Missing X-MOLADIS-CSRF header")
        res = client.patch(f"/api/squads/{squad.id}", json={"name": "Renamed"}, headers={"X-MOLADIS-CSRF": "1"})
        assert res.status_code == 200 and res.json()["name"] == "Renamed"
    finally:
        client.cookies.clear()


def test_the_flat_api_router_documents_exactly_what_included_routers_did(backend, monkeypatch):
    """api/main.py puts every module's routes in one router (FastAPI walks each included router
    on every request); the OpenAPI document, and so the web app's generated types, is the one
    the modules' routers included under a "/api" router gave."""
    from fastapi import APIRouter

    import moladis.app.main as app_main
    from moladis.app.api import main as api_main
    from moladis.app.main import create_app

    flat = create_app(backend.settings, serve_web=False)
    included = APIRouter(prefix="/api", responses=api_main.ERRORS)
    for module in api_main.MODULES:
        included.include_router(module.router)
    monkeypatch.setattr(app_main, "api_router", included)
    monkeypatch.setattr(app_main, "API_PREFIX", "")
    monkeypatch.setattr(app_main, "ERRORS", None)
    nested = create_app(backend.settings, serve_web=False)
    try:
        assert [type(r).__name__ for r in flat.router.routes].count("_IncludedRouter") == 1
        assert flat.openapi() == nested.openapi()
        assert len(flat.openapi()["paths"]) > 30  # every module's routes are there (34 paths)
    finally:
        flat.state.engine.dispose()
        nested.state.engine.dispose()


def test_a_deferred_value_used_outside_a_route_says_what_it_is():
    from moladis.app.api.deps import Deferred

    deferred = Deferred(lambda: 42)
    with pytest.raises(TypeError, match=r"expected a resolved dependency value, got a Deferred \(asked for \.id\)"):
        _ = deferred.id
    assert deferred.result() == 42 and deferred.result() == 42
