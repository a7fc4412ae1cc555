"""Editing a throw from the web page: move it to the right athlete, tag it, and the athlete's
standing wrist height (issue 13)."""

from __future__ import annotations

from .helpers import upload_body


def _upload(client, coach, athlete_id, log, **extra):  # noqa: ANN001, ANN003, ANN202
    res = client.post("/api/throws", json=upload_body(athlete_id, log, **extra), headers=coach.headers)
    assert res.status_code == 201, res.text
    return res.json()


def _session(client, coach, squad_id):  # noqa: ANN001, ANN202
    res = client.post("/api/sessions", json={"squad_id": squad_id, "date": "2026-12-16", "place": "Track"},
                      headers=coach.headers)
    assert res.status_code == 201, res.text
    return res.json()["id"]


def test_a_throw_saved_to_the_wrong_athlete_moves_with_its_tags(client, world, simulated):
    coach = world.user("coach")
    squad = world.squad(coach)
    ana, ben = world.athlete(squad, "Ana"), world.athlete(squad, "Ben")
    created = _upload(client, coach, ana.id, simulated[1])
    assert created["tags"] == []
    res = client.patch(f"/api/throws/{created['id']}",
                       json={"athlete_id": ben.id, "tags": [" wind ", "new technique", "wind"]}, headers=coach.headers)
    assert res.status_code == 200, res.text
    assert res.json()["athlete_id"] == ben.id
    assert res.json()["tags"] == ["wind", "new technique"]  # trimmed, the repeat dropped, order kept
    listed = client.get(f"/api/throws?athlete_id={ben.id}", headers=coach.headers).json()
    assert [t["id"] for t in listed] == [created["id"]]
    assert client.get(f"/api/throws?athlete_id={ana.id}", headers=coach.headers).json() == []
    # tags: null leaves them as they are; [] clears them
    res = client.patch(f"/api/throws/{created['id']}", json={"tags": None, "notes": "x"}, headers=coach.headers)
    assert res.json()["tags"] == ["wind", "new technique"]
    assert client.patch(f"/api/throws/{created['id']}", json={"tags": []}, headers=coach.headers).json()["tags"] == []


def test_moving_to_an_athlete_of_another_coach_is_refused_and_nothing_changes(client, world, simulated):
    coach, other = world.user("coach"), world.user("coach")
    ana = world.athlete(world.squad(coach), "Ana")
    stranger = world.athlete(world.squad(other, "Other"), "Zoe")
    created = _upload(client, coach, ana.id, simulated[1])
    res = client.patch(f"/api/throws/{created['id']}", json={"athlete_id": stranger.id, "notes": "moved"},
                       headers=coach.headers)
    assert res.status_code == 422
    assert f"athlete_id {stranger.id}" in res.text
    kept = client.get(f"/api/throws/{created['id']}", headers=coach.headers).json()
    assert kept["athlete_id"] == ana.id and kept["notes"] == ""


def test_a_move_across_squads_must_say_what_becomes_of_the_session(client, world, simulated):
    coach = world.user("coach")
    first, second = world.squad(coach, "A"), world.squad(coach, "B")
    ana, ben = world.athlete(first, "Ana"), world.athlete(second, "Ben")
    session_a, session_b = _session(client, coach, first.id), _session(client, coach, second.id)
    created = _upload(client, coach, ana.id, simulated[1], session_id=session_a)
    res = client.patch(f"/api/throws/{created['id']}", json={"athlete_id": ben.id}, headers=coach.headers)
    assert res.status_code == 422
    assert "send session_id" in res.text
    res = client.patch(f"/api/throws/{created['id']}", json={"athlete_id": ben.id, "session_id": session_b},
                       headers=coach.headers)
    assert res.status_code == 200, res.text
    assert (res.json()["athlete_id"], res.json()["session_id"]) == (ben.id, session_b)


def test_tags_are_checked(client, world, simulated):
    coach = world.user("coach")
    ana = world.athlete(world.squad(coach), "Ana")
    created = _upload(client, coach, ana.id, simulated[1])
    res = client.patch(f"/api/throws/{created['id']}", json={"tags": ["x" * 41]}, headers=coach.headers)
    assert res.status_code == 422
    res = client.patch(f"/api/throws/{created['id']}", json={"tags": [f"t{i}" for i in range(21)]}, headers=coach.headers)
    assert res.status_code == 422


def test_standing_wrist_height_is_an_optional_athlete_field(client, world):
    coach = world.user("coach")
    squad = world.squad(coach)
    res = client.post("/api/athletes", json={"squad_id": squad.id, "name": "Ana", "standing_wrist_height_m": 0.82},
                      headers=coach.headers)
    assert res.status_code == 201, res.text
    assert res.json()["standing_wrist_height_m"] == 0.82
    athlete_id = res.json()["id"]
    res = client.patch(f"/api/athletes/{athlete_id}", json={"standing_wrist_height_m": 3.0}, headers=coach.headers)
    assert res.status_code == 422  # nobody's wrist is 3 m up
    res = client.patch(f"/api/athletes/{athlete_id}", json={"standing_wrist_height_m": None}, headers=coach.headers)
    assert res.json()["standing_wrist_height_m"] is None
