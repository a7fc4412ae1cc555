"""Issue 24 row 5 (and 13's "reprocess all" guard): reprocessing keeps every part of a capture
(high-g included), "reprocess all" reports what it could not redo, and runs one at a time."""

from __future__ import annotations

import threading
import time
import uuid

import pytest

from moladis.app.crud import throws as throws_crud
from moladis.app.models import Throw, ThrowData
from moladis.frames import FrameError, decode_capture_log
from moladis.kinematics import PIPELINE_VERSION

from .helpers import upload_body
from .test_throws_highg import _dual_log


def _age(db, throw_id: str) -> None:  # noqa: ANN001
    """Make a stored throw look computed by an old pipeline."""
    throw = db.get(Throw, uuid.UUID(throw_id))
    throw.pipeline_version, throw.peak_speed_mps, throw.accel_source = "moladis-0.9", 1.0, None
    db.commit()


def test_a_high_g_throw_is_reprocessed_with_its_high_g_samples(client, db, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    created = client.post("/api/throws", json=upload_body(athlete.id, _dual_log(simulated[2])), headers=coach.headers)
    assert created.status_code == 201, created.text
    created = created.json()
    assert created["accel_source"] == "highg"
    _age(db, created["id"])
    res = client.post(f"/api/throws/{created['id']}/reprocess", headers=coach.headers)
    assert res.status_code == 200, res.text
    assert res.json()["peak_speed_mps"] == pytest.approx(created["peak_speed_mps"], abs=1e-9)
    assert res.json()["accel_source"] == "highg" and res.json()["pipeline_version"] == PIPELINE_VERSION


def test_reprocess_all_redoes_high_g_throws_and_names_each_it_could_not_redo(client, db, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    dual = client.post("/api/throws", json=upload_body(athlete.id, _dual_log(simulated[2])), headers=coach.headers).json()
    plain = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers).json()
    for t in (dual, plain):
        _age(db, t["id"])
    # a stored log this pipeline cannot read any more (here: cut short)
    data = db.get(ThrowData, uuid.UUID(plain["id"]))
    data.capture_log = data.capture_log[:100]
    db.commit()
    res = client.post("/api/throws/reprocess", headers=coach.headers)
    assert res.status_code == 200, res.text
    body = res.json()
    assert body["reprocessed"] == 1 and body["pipeline_version"] == PIPELINE_VERSION
    assert [f["throw_id"] for f in body["failed"]] == [plain["id"]]
    with pytest.raises(FrameError) as cut:
        decode_capture_log(data.capture_log)
    assert body["failed"][0]["code"] == cut.value.code, body["failed"]
    assert body["failed"][0]["detail"].startswith("Capture log rejected: "), body["failed"]
    db.expire_all()
    assert db.get(Throw, uuid.UUID(dual["id"])).peak_speed_mps == pytest.approx(dual["peak_speed_mps"], abs=1e-9)
    kept = db.get(Throw, uuid.UUID(plain["id"]))
    assert (kept.pipeline_version, kept.peak_speed_mps) == ("moladis-0.9", 1.0)  # left as it was, and said so


def test_reprocess_all_runs_one_at_a_time(client, world, simulated, monkeypatch):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers)
    real = throws_crud.process_session
    started = threading.Event()

    def slow(session):  # noqa: ANN001, ANN202
        started.set()
        time.sleep(1.0)
        return real(session)

    monkeypatch.setattr(throws_crud, "process_session", slow)
    answers: list = []
    first = threading.Thread(target=lambda: answers.append(
        client.post("/api/throws/reprocess?only_outdated=false", headers=coach.headers)))
    first.start()
    assert started.wait(30)
    second = client.post("/api/throws/reprocess?only_outdated=false", headers=coach.headers)
    first.join()
    assert second.status_code == 409, second.text
    assert second.json()["detail"].startswith("A reprocess run is already going (started ")
    assert answers[0].status_code == 200 and answers[0].json()["reprocessed"] == 1
    # and once it is over, the next run goes
    assert client.post("/api/throws/reprocess?only_outdated=false", headers=coach.headers).status_code == 200
