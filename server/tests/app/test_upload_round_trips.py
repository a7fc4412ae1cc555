"""The upload's INSERTs (issue 25 round 11): on PostgreSQL the throw and its data go out in one
psycopg pipeline, one round trip instead of two (bench_split's phase wall: the INSERT's wait on
the server was ~5 ms of an upload at load); on SQLite one by one, as before. Still all or
nothing, and a repeated id still answers the stored throw."""

from __future__ import annotations

import pytest
from sqlalchemy import event, func, select

from moladis.app import schemas
from moladis.app.crud import fastsql
from moladis.app.crud import throws as crud
from moladis.app.models import Throw, ThrowData

from .helpers import upload_body


@pytest.fixture
def insert_calls(backend, monkeypatch):  # noqa: ANN001, ANN201
    """Each database call inside crud.throws._insert_rows: a statement run through SQLAlchemy
    (its first words), or a psycopg pipeline as the list of its statements' first words."""
    calls: list[object] = []
    inside = [False]
    insert_rows, pipelined = crud._insert_rows, fastsql._pipelined

    def counted_insert_rows(*args, **kw):  # noqa: ANN002, ANN003, ANN202
        inside[0] = True
        try:
            return insert_rows(*args, **kw)
        finally:
            inside[0] = False

    def counted_pipeline(conn, bound, fetch=True):  # noqa: ANN001, ANN202
        if inside[0]:
            calls.append([" ".join(sql.split()[:3]) for sql, _ in bound])
        return pipelined(conn, bound, fetch)

    def statement(_conn, _cursor, sql, *_rest) -> None:  # noqa: ANN001, ANN002
        if inside[0]:
            calls.append(" ".join(sql.split()[:3]))

    monkeypatch.setattr(crud, "_insert_rows", counted_insert_rows)
    monkeypatch.setattr(fastsql, "_pipelined", counted_pipeline)
    event.listen(backend.engine, "before_cursor_execute", statement)
    yield calls
    event.remove(backend.engine, "before_cursor_execute", statement)


def _upload(backend, coach, athlete, log: bytes, **extra) -> tuple[Throw, bool]:  # noqa: ANN001
    with backend.session() as db:
        user = db.get(type(coach.user), coach.id)
        payload = schemas.ThrowCreate(**upload_body(athlete.id, log, **extra))
        throw, created = crud.create_throw(db, user=user, payload=payload)
        return throw, created


def _counts(backend) -> tuple[int, int]:  # noqa: ANN001
    with backend.session() as db:
        return db.scalar(select(func.count()).select_from(Throw)), db.scalar(select(func.count()).select_from(ThrowData))


def test_the_throw_and_its_data_go_in_together(backend, world, simulated, insert_calls):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    throw, created = _upload(backend, coach, athlete, simulated[1])
    assert created
    if backend.name == "postgresql":
        assert insert_calls == [["INSERT INTO throws", "INSERT INTO throw_data"]], \
            f"expected one pipeline of both INSERTs, got {insert_calls}"
    else:
        assert insert_calls == ["INSERT INTO throws", "INSERT INTO throw_data"], insert_calls
    with backend.session() as db:
        data = db.get(ThrowData, throw.id)
        assert data.capture_log == simulated[1] and len(data.server_trajectory) > 0
    assert _counts(backend) == (1, 1)


def test_a_failing_data_insert_stores_nothing(backend, world, simulated, monkeypatch):
    """The data's INSERT fails after the throw's went out (a NOT NULL column left empty): the
    error arrives as SQLAlchemy's IntegrityError and neither row is stored."""
    from sqlalchemy.exc import IntegrityError

    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    row_values = crud._row_values

    def no_pipeline_version(obj, table):  # noqa: ANN001, ANN202
        values = row_values(obj, table)
        if table is ThrowData.__table__:
            values["pipeline_version"] = None
        return values

    monkeypatch.setattr(crud, "_row_values", no_pipeline_version)
    with pytest.raises(IntegrityError):
        _upload(backend, coach, athlete, simulated[1])
    assert _counts(backend) == (0, 0)


def test_an_id_stored_by_a_racing_upload_answers_the_stored_throw(backend, world, simulated, monkeypatch):
    """The id check saw nothing (a concurrent upload of the same id committed after it): the
    throw's INSERT fails on the primary key, and the upload answers the stored throw, not
    created, with nothing written twice."""
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    first, created = _upload(backend, coach, athlete, simulated[2], id="6f1c1c58-9d8e-4a57-8f0e-5a3f2b1e0c11")
    assert created
    existing = crud._existing
    missed = [0]

    def misses_once(db, **kw):  # noqa: ANN001, ANN003, ANN202
        if not missed[0]:
            missed[0] = 1
            return None
        return existing(db, **kw)

    monkeypatch.setattr(crud, "_existing", misses_once)
    again, created = _upload(backend, coach, athlete, simulated[2], id="6f1c1c58-9d8e-4a57-8f0e-5a3f2b1e0c11")
    assert not created and again.id == first.id and missed[0] == 1
    assert _counts(backend) == (1, 1)


def test_the_id_check_and_the_athlete_are_read_together(backend, world, simulated, monkeypatch):
    """Before the pipeline an upload reads whether its id is taken and its athlete: on
    PostgreSQL one pipeline of both (one round trip, not two), on SQLite the two statements."""
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    calls: list[object] = []
    before = [False]  # inside create_throw, before the pipeline
    create, decode, pipelined = crud.create_throw, crud.decode_and_process, fastsql._pipelined

    def marked_create(*args, **kw):  # noqa: ANN002, ANN003, ANN202
        before[0] = True
        return create(*args, **kw)

    def marked_decode(log):  # noqa: ANN001, ANN202
        before[0] = False
        return decode(log)

    def counted_pipeline(conn, bound, fetch=True):  # noqa: ANN001, ANN202
        if before[0]:
            calls.append([" ".join(sql.split()[:2] + sql.split()[-6:-5]) for sql, _ in bound])
        return pipelined(conn, bound, fetch)

    def statement(_conn, _cursor, sql, *_rest) -> None:  # noqa: ANN001, ANN002
        if before[0]:
            calls.append(" ".join(sql.split()[:2]))

    monkeypatch.setattr(crud, "create_throw", marked_create)
    monkeypatch.setattr(crud, "decode_and_process", marked_decode)
    monkeypatch.setattr(fastsql, "_pipelined", counted_pipeline)
    event.listen(backend.engine, "before_cursor_execute", statement)
    try:
        _, created = _upload(backend, coach, athlete, simulated[1])
    finally:
        event.remove(backend.engine, "before_cursor_execute", statement)
    assert created
    if backend.name == "postgresql":
        assert len(calls) == 1 and len(calls[0]) == 2, f"expected one pipeline of two reads, got {calls}"
        assert calls[0][0].startswith("SELECT throws.id") and calls[0][1].startswith("SELECT athletes.id"), calls
    else:
        assert calls == ["SELECT throws.id", "SELECT athletes.id,"], calls


def test_a_taken_id_is_answered_before_an_athlete_the_uploader_cannot_see(client, world, simulated):
    """The id taken by another coach's capture: 409 whatever the athlete named (one the
    uploader cannot see too), never a 404 that would tell ids apart; an unseen athlete with a
    new id is a 404."""
    coach, other = world.user("coach"), world.user("coach")
    mine = world.athlete(world.squad(coach), "Ana")
    theirs = world.athlete(world.squad(other), "Eva")
    body = upload_body(theirs.id, simulated[1])
    assert client.post("/api/throws", json=body, headers=other.headers).status_code == 201
    for athlete_id in (mine.id, theirs.id):
        taken = client.post("/api/throws", json={**body, "athlete_id": athlete_id,
                                                  "capture_log_b64": upload_body(0, simulated[2])["capture_log_b64"]},
                            headers=coach.headers)
        assert taken.status_code == 409 and taken.json()["detail"] == crud.ID_TAKEN, taken.text
    unseen = client.post("/api/throws", json=upload_body(theirs.id, simulated[2]), headers=coach.headers)
    assert unseen.status_code == 404 and unseen.json()["detail"] == "Athlete not found", unseen.text
