"""Each role sees exactly its own data; a denial never tells whether the thing exists."""

from __future__ import annotations

import pytest

from .helpers import upload_body


@pytest.fixture
def two_squads(client, world, simulated):  # noqa: ANN201
    """Coach A with athletes Ana (has a login) and Bea; coach B with Cy. One throw each."""
    coach_a, coach_b, admin = world.user("coach"), world.user("coach"), world.user("admin")
    ana_login, cy_login = world.user("athlete"), world.user("athlete")
    squad_a, squad_b = world.squad(coach_a, "A"), world.squad(coach_b, "B")
    ana = world.athlete(squad_a, "Ana", login=ana_login)
    bea = world.athlete(squad_a, "Bea")
    cy = world.athlete(squad_b, "Cy", login=cy_login)
    throws = {}
    for athlete, coach, seed in ((ana, coach_a, 1), (bea, coach_a, 2), (cy, coach_b, 3)):
        res = client.post("/api/throws", json=upload_body(athlete.id, simulated[seed]), headers=coach.headers)
        assert res.status_code == 201, res.text
        throws[athlete.name] = res.json()["id"]
    return dict(coach_a=coach_a, coach_b=coach_b, admin=admin, ana_login=ana_login, cy_login=cy_login,
                squad_a=squad_a, squad_b=squad_b, ana=ana, bea=bea, cy=cy, throws=throws)


THROW_VIEWS = ("/api/throws/{id}", "/api/throws/{id}/export.csv", "/api/throws/{id}/figures/speed")
ATHLETE_VIEWS = ("/api/athletes/{id}", "/api/athletes/{id}/trends", "/api/athletes/{id}/throws.csv",
                 "/api/athletes/{id}/figures/trend", "/api/athletes/{id}/report")
SQUAD_VIEWS = ("/api/squads/{id}", "/api/squads/{id}/comparison", "/api/squads/{id}/figures/comparison")


def _all_denied(client, headers, views, ident, message):  # noqa: ANN001
    for view in views:
        res = client.get(view.format(id=ident), headers=headers)
        assert res.status_code == 404, (view, res.status_code)
        assert res.json() == {"detail": message}, view


def test_another_coachs_throw_athlete_and_squad_are_404(client, two_squads):
    w = two_squads
    _all_denied(client, w["coach_b"].headers, THROW_VIEWS, w["throws"]["Ana"], "Throw not found")
    _all_denied(client, w["coach_b"].headers, ATHLETE_VIEWS, w["ana"].id, "Athlete not found")
    _all_denied(client, w["coach_b"].headers, SQUAD_VIEWS, w["squad_a"].id, "Squad not found")


def test_a_denied_throw_looks_exactly_like_a_missing_one(client, two_squads):
    w = two_squads
    denied = client.get(f"/api/throws/{w['throws']['Ana']}", headers=w["coach_b"].headers)
    missing = client.get("/api/throws/00000000-0000-4000-8000-000000000000", headers=w["coach_b"].headers)
    assert (denied.status_code, denied.json()) == (missing.status_code, missing.json())


def test_an_athlete_sees_only_their_own_throws(client, two_squads):
    w = two_squads
    ana = w["ana_login"].headers
    assert client.get(f"/api/throws/{w['throws']['Ana']}", headers=ana).status_code == 200
    # Bea is in the same squad, yet her throw is not Ana's to see.
    _all_denied(client, ana, THROW_VIEWS, w["throws"]["Bea"], "Throw not found")
    _all_denied(client, ana, ATHLETE_VIEWS, w["bea"].id, "Athlete not found")
    _all_denied(client, ana, THROW_VIEWS, w["throws"]["Cy"], "Throw not found")
    listed = client.get("/api/throws", headers=ana).json()
    assert [t["id"] for t in listed] == [w["throws"]["Ana"]]
    assert [a["name"] for a in client.get("/api/athletes", headers=ana).json()] == ["Ana"]
    assert [s["name"] for s in client.get("/api/squads", headers=ana).json()] == ["A"]


def test_an_athlete_reads_but_does_not_change(client, two_squads):
    w = two_squads
    ana = w["ana_login"].headers
    forbidden = {"detail": "Only the squad's coach or an admin can change this"}
    res = client.delete(f"/api/throws/{w['throws']['Ana']}", headers=ana)
    assert res.status_code == 403 and res.json() == forbidden
    res = client.patch(f"/api/athletes/{w['ana'].id}", json={"name": "X"}, headers=ana)
    assert res.status_code == 403 and res.json() == forbidden
    res = client.post("/api/squads", json={"name": "Mine"}, headers=ana)
    assert res.status_code == 403 and res.json() == {"detail": "This needs the coach or admin role"}
    assert client.post("/api/throws/reprocess", headers=ana).status_code == 403


def test_an_athlete_may_upload_their_own_throw_only(client, two_squads, simulated):
    w = two_squads
    own = client.post("/api/throws", json=upload_body(w["ana"].id, simulated[2]), headers=w["ana_login"].headers)
    assert own.status_code == 201
    other = client.post("/api/throws", json=upload_body(w["bea"].id, simulated[2]), headers=w["ana_login"].headers)
    assert other.status_code == 404 and other.json() == {"detail": "Athlete not found"}


def test_a_coach_sees_their_squads_only(client, two_squads):
    w = two_squads
    a = w["coach_a"].headers
    assert {t["id"] for t in client.get("/api/throws", headers=a).json()} == {w["throws"]["Ana"], w["throws"]["Bea"]}
    assert [s["name"] for s in client.get("/api/squads", headers=a).json()] == ["A"]
    assert sorted(x["name"] for x in client.get("/api/athletes", headers=a).json()) == ["Ana", "Bea"]
    # Reprocess-all is scoped too: coach A's two throws, not coach B's.
    assert client.post("/api/throws/reprocess?only_outdated=false", headers=a).json()["reprocessed"] == 2


def test_coach_cannot_move_an_athlete_into_another_coachs_squad(client, two_squads):
    w = two_squads
    res = client.patch(f"/api/athletes/{w['ana'].id}", json={"squad_id": w["squad_b"].id}, headers=w["coach_a"].headers)
    assert res.status_code == 422 and res.json() == {"detail": f"squad_id {w['squad_b'].id} is not a squad you can see"}


def test_an_admin_sees_everything(client, two_squads):
    w = two_squads
    admin = w["admin"].headers
    assert len(client.get("/api/throws", headers=admin).json()) == 3
    assert len(client.get("/api/squads", headers=admin).json()) == 2
    for name in ("Ana", "Bea", "Cy"):
        assert client.get(f"/api/throws/{w['throws'][name]}", headers=admin).status_code == 200
    assert client.post("/api/throws/reprocess?only_outdated=false", headers=admin).json()["reprocessed"] == 3


def test_devices_are_visible_to_their_owner_only(client, two_squads):
    w = two_squads
    mine = client.get("/api/devices", headers=w["coach_a"].headers).json()
    assert len(mine) == 2  # the two devices of coach A's uploads, registered on first sight
    device_id = mine[0]["id"]
    res = client.get(f"/api/devices/{device_id}", headers=w["coach_b"].headers)
    assert res.status_code == 404 and res.json() == {"detail": "Device not found"}
    res = client.get(f"/api/devices/{device_id}/calibrations", headers=w["coach_b"].headers)
    assert res.status_code == 404


def test_reusing_someone_elses_throw_id_is_a_conflict_not_a_leak_of_its_content(client, two_squads, simulated):
    w = two_squads
    body = upload_body(w["cy"].id, simulated[3], id=w["throws"]["Ana"])
    res = client.post("/api/throws", json=body, headers=w["coach_b"].headers)
    assert res.status_code == 409 and res.json() == {"detail": "Throw id is already used by a different capture"}


def test_squad_csv_holds_only_the_throws_the_caller_may_see(client, two_squads):
    import csv
    import io

    w = two_squads
    path = f"/api/squads/{w['squad_a'].id}/throws.csv"
    coach_rows = list(csv.DictReader(io.StringIO(client.get(path, headers=w["coach_a"].headers).text)))
    assert sorted(r["throw_id"] for r in coach_rows) == sorted([w["throws"]["Ana"], w["throws"]["Bea"]])
    # Ana may see her squad, but in its CSV only her own throw, never Bea's.
    ana = client.get(path, headers=w["ana_login"].headers)
    assert ana.status_code == 200
    assert [r["throw_id"] for r in csv.DictReader(io.StringIO(ana.text))] == [w["throws"]["Ana"]]
    other = client.get(path, headers=w["coach_b"].headers)
    assert other.status_code == 404 and other.json() == {"detail": "Squad not found"}
    admin_rows = list(csv.DictReader(io.StringIO(client.get(path, headers=w["admin"].headers).text)))
    assert len(admin_rows) == 2
