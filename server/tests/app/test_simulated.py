"""Simulated throws (issue 23): marked from the capture header, never in a statistic, found with
a filter and removed with a bulk delete."""

from __future__ import annotations

import pytest

from moladis.app.crud.throws import SIMULATED_DEVICE_ID
from moladis.frames import capture_log_from_imu
from moladis.kinematics import simulate_throw

from .helpers import REPO_ROOT, new_throw_id, upload_body


@pytest.fixture(scope="module")
def simulated_log() -> bytes:
    samples, _truth = simulate_throw(4)
    return capture_log_from_imu(samples, sensor_model="LSM9DS1", capture_id=9,
                                device_id=bytes.fromhex(SIMULATED_DEVICE_ID), start_unix_ms=1_780_000_300_000)


@pytest.fixture
def squad_with_ana(world):  # noqa: ANN201
    coach = world.user("coach")
    squad = world.squad(coach, "Throwers")
    return coach, squad, world.athlete(squad, "Ana")


def test_the_bundled_simulated_captures_carry_the_reserved_device_id():
    from moladis.frames import decode_capture_log

    logs = sorted((REPO_ROOT / "web/public/sim").glob("demo-capture*.log"))
    assert len(logs) >= 4, f"expected the simulated device's 4 captures, found {[p.name for p in logs]}"
    peaks = set()
    for path in logs:
        session = decode_capture_log(path.read_bytes())
        assert session.header.device_id == SIMULATED_DEVICE_ID, f"{path.name}: device_id {session.header.device_id}"
        peaks.add(max(t[6] for t in session.trajectory))
    assert len(peaks) == len(logs), f"two simulated throws have the same device peak: {sorted(peaks)}"


def test_a_simulated_throw_is_stored_as_such_and_kept_out_of_every_statistic(client, squad_with_ana, simulated,
                                                                             simulated_log):
    coach, squad, ana = squad_with_ana
    real = client.post("/api/throws", json=upload_body(ana.id, simulated[1]), headers=coach.headers)
    sim = client.post("/api/throws", json=upload_body(ana.id, simulated_log), headers=coach.headers)
    assert real.status_code == 201 and sim.status_code == 201, (real.text, sim.text)
    assert real.json()["simulated"] is False
    assert sim.json()["simulated"] is True
    assert sim.json()["device_id"] is None  # the simulated device is nobody's registered device
    # a simulated peak above the real one must not become the best anywhere
    assert sim.json()["peak_speed_mps"] != real.json()["peak_speed_mps"]

    trends = client.get(f"/api/athletes/{ana.id}/trends", headers=coach.headers).json()
    assert [p["throw_id"] for p in trends["per_throw"]] == [real.json()["id"]]
    assert trends["personal_best"]["throw_id"] == real.json()["id"]
    board = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    assert [(e["athlete_id"], e["best_throw_id"]) for e in board["leaderboard"]] == [(ana.id, real.json()["id"])]
    assert board["athletes"][0]["count"] == 1

    # the history still lists it, and a filter finds exactly the simulated ones
    listed = client.get(f"/api/throws?athlete_id={ana.id}", headers=coach.headers).json()
    assert {t["id"] for t in listed} == {real.json()["id"], sim.json()["id"]}
    only_sim = client.get(f"/api/throws?athlete_id={ana.id}&simulated=true", headers=coach.headers).json()
    assert [t["id"] for t in only_sim] == [sim.json()["id"]]
    only_real = client.get(f"/api/throws?athlete_id={ana.id}&simulated=false", headers=coach.headers).json()
    assert [t["id"] for t in only_real] == [real.json()["id"]]


def test_bulk_delete_is_all_or_nothing(client, world, squad_with_ana, simulated):
    coach, _squad, ana = squad_with_ana
    ids = []
    for seed in (1, 2):
        res = client.post("/api/throws", json=upload_body(ana.id, simulated[seed]), headers=coach.headers)
        assert res.status_code == 201, res.text
        ids.append(res.json()["id"])
    missing = str(new_throw_id())
    res = client.post("/api/throws/bulk-delete", json={"throw_ids": [ids[0], missing]}, headers=coach.headers)
    assert res.status_code == 404
    assert res.json()["detail"] == f"Throw not found: {missing} (nothing was deleted)"
    assert len(client.get(f"/api/throws?athlete_id={ana.id}", headers=coach.headers).json()) == 2

    other = world.user("coach")
    res = client.post("/api/throws/bulk-delete", json={"throw_ids": ids}, headers=other.headers)
    assert res.status_code == 404  # not theirs: not even visible
    res = client.post("/api/throws/bulk-delete", json={"throw_ids": []}, headers=coach.headers)
    assert res.status_code == 422

    res = client.post("/api/throws/bulk-delete", json={"throw_ids": ids}, headers=coach.headers)
    assert res.status_code == 200 and res.json() == {"deleted": 2}
    assert client.get(f"/api/throws?athlete_id={ana.id}", headers=coach.headers).json() == []
