"""The upload's write path (issue 25 round 8): the throw and its data go in as Core INSERTs, not
through the ORM's unit of work, and the row stored, the object the route answers with and the
summaries are what the ORM's flush gave."""

from __future__ import annotations

import datetime as dt

from sqlalchemy import event, select
from sqlalchemy.orm import Session

from moladis.app import schemas
from moladis.app.crud.throws import create_throw
from moladis.app.models import Device, Throw, ThrowData
from moladis.frames import decode_capture_log, encode_capture_log

from .helpers import upload_body
from .test_summaries import assert_summaries_equal_a_rebuild


def _log(base: bytes, *, capture_id: int, start_unix_ms: int) -> bytes:
    session = decode_capture_log(base)
    session.header.capture_id = capture_id
    session.header.start_unix_ms = start_unix_ms
    return encode_capture_log(session)


def test_an_upload_stores_its_rows_without_an_orm_flush_and_as_the_orm_would(backend, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    seen: list[object] = []

    def before_flush(session: Session, _context, _instances) -> None:  # noqa: ANN001
        seen.extend(obj for obj in session.new if isinstance(obj, Throw))

    event.listen(Session, "before_flush", before_flush)
    try:
        start_ms = 1_780_000_000_000
        logs = [_log(simulated[1], capture_id=700 + i, start_unix_ms=start_ms + i * 60_000) for i in range(3)]
        stored = []
        for log in logs:
            with backend.session() as db:
                user = db.get(type(coach.user), coach.id)
                payload = schemas.ThrowCreate(**upload_body(athlete.id, log, implement_kg=1.0, notes="first"))
                throw, created = create_throw(db, user=user, payload=payload)
                assert created
                # The route answers with this object: every column set, the defaults included
                public = schemas.ThrowPublic.model_validate(throw)
                assert public.tags == [] and public.is_demo is False and public.uploaded_at is not None
                # A later change of it in the same session is an UPDATE of the stored row
                throw.notes = "changed"
                db.commit()
                stored.append((payload.id, log, public))
    finally:
        event.remove(Session, "before_flush", before_flush)
    assert seen == [], "the upload's throw went through an ORM flush"
    with backend.session() as db:
        for throw_id, log, public in stored:
            row = db.get(Throw, throw_id)
            assert row.notes == "changed"
            assert schemas.ThrowPublic.model_validate(row).model_dump(exclude={"notes"}) == public.model_dump(
                exclude={"notes"})
            assert row.captured_unix_ms == round(row.captured_at.timestamp() * 1000)
            assert row.uploaded_at.tzinfo is not None and row.uploaded_at <= dt.datetime.now(dt.UTC)
            data = db.get(ThrowData, throw_id)
            assert data.capture_log == log
            assert data.header["capture_id"] == row.capture_id
            assert data.raw_columns in (7, 10) and len(data.raw_samples) == row.sample_count * data.raw_columns * 2
            assert len(data.server_trajectory) > 0 and data.pipeline_version == row.pipeline_version
    _, _, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert sum(r["throw_count"] for r in all_time) == len(stored)


def test_a_real_devices_uploads_count_and_equal_a_rebuild(backend, world, simulated):
    """The same path with a counted throw (a real device's id): each upload is added to its
    cells at commit, as when the ORM's flush noted it, and the device is registered once."""
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    base = decode_capture_log(simulated[1])
    ids = []
    for i in range(3):
        base.header.device_id = "a1b2c3d4e5f6"
        base.header.capture_id = 800 + i
        base.header.start_unix_ms = 1_780_000_000_000 + i * 60_000
        log = encode_capture_log(base)
        with backend.session() as db:
            user = db.get(type(coach.user), coach.id)
            payload = schemas.ThrowCreate(**upload_body(athlete.id, log, implement_kg=1.0))
            throw, created = create_throw(db, user=user, payload=payload)
            assert created and throw.device_id is not None
            ids.append(throw.device_id)
    assert len(set(ids)) == 1
    with backend.session() as db:
        assert [d.ble_id for d in db.scalars(select(Device))] == ["a1b2c3d4e5f6"]
    _, _, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert sum(r["throw_count"] for r in all_time) == 3


def test_an_upload_is_two_thread_pool_jobs_and_answers_the_stored_throw(client, world, simulated, monkeypatch):
    """The authentication's job and the route's (writes keep their own authentication job:
    api/deps._defer). Before round 8 FastAPI validated the route's answer again in a third."""
    import anyio.to_thread

    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    jobs: list[str] = []
    original = anyio.to_thread.run_sync

    async def run_sync(func, *args, **kw):  # noqa: ANN001, ANN002, ANN003, ANN202
        inner = getattr(func, "func", func)
        jobs.append(getattr(inner, "__name__", type(inner).__name__))
        return await original(func, *args, **kw)

    monkeypatch.setattr(anyio.to_thread, "run_sync", run_sync)
    body = upload_body(athlete.id, simulated[2], implement_kg=1.5)
    first = client.post("/api/throws", json=body, headers=coach.headers)
    assert first.status_code == 201, first.text
    assert len(jobs) == 2, f"expected two thread-pool jobs, got {len(jobs)}: {jobs}"
    assert first.headers["content-type"] == "application/json"
    again = client.post("/api/throws", json=body, headers=coach.headers)
    assert again.status_code == 200 and again.json() == first.json()
    listed = client.get(f"/api/throws?athlete_id={athlete.id}", headers=coach.headers)
    assert listed.json() == [first.json()]  # what FastAPI writes for the same model
    assert first.json()["id"] == body["id"] and first.json()["implement_kg"] == 1.5
