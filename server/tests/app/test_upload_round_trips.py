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
