"""crud/fastsql.py's reads sent together (issue 25 round 4): on PostgreSQL, with
fastsql.PIPELINE on, one psycopg pipeline, one round trip; the rows must be exactly those of the
statements run one by one, and a failure must arrive as SQLAlchemy's error (so the app's 503
and 422 handlers still see it). PIPELINE is off in the app (see fastsql.py); these tests run
both ways so the pipelined path stays correct for whoever turns it back on."""

from __future__ import annotations

import pytest
from sqlalchemy import bindparam, literal_column, select
from sqlalchemy.exc import DBAPIError

from moladis.app.crud import fastsql
from moladis.app.crud.fastsql import Prebuilt, raw_together, read_only
from moladis.app.models import User

BY_ID_AND_TWICE = Prebuilt(select(bindparam("n") * 2, bindparam("word")))
USERS = Prebuilt(select(User.id, User.email).where(User.id >= bindparam("first")).order_by(User.id))


@pytest.fixture(params=[False, True], ids=["one-by-one", "pipelined"])
def pipeline(request, monkeypatch):
    monkeypatch.setattr(fastsql, "PIPELINE", request.param)
    return request.param


def test_reads_sent_together_return_each_statement_s_own_rows(backend, pipeline):
    with backend.session() as db, read_only(db) as conn:
        together = raw_together(conn, (BY_ID_AND_TWICE, {"n": 21, "word": "a"}), (USERS, {"first": 1}),
                                (BY_ID_AND_TWICE, {"n": 5, "word": "b"}))
        alone = [BY_ID_AND_TWICE.raw(conn, n=21, word="a"), USERS.raw(conn, first=1), BY_ID_AND_TWICE.raw(conn, n=5, word="b")]
    assert [[tuple(r) for r in rows] for rows in together] == [[tuple(r) for r in rows] for rows in alone]
    assert [tuple(r) for r in together[0]] == [(42, "a")] and [tuple(r) for r in together[2]] == [(10, "b")]


def test_a_failing_read_sent_together_is_sqlalchemy_s_error(backend, pipeline):
    broken = Prebuilt(select(literal_column("no_such_column")))
    with backend.session() as db, read_only(db) as conn, pytest.raises(DBAPIError) as caught:
        raw_together(conn, (BY_ID_AND_TWICE, {"n": 1, "word": "a"}), (broken, {}))
    assert "no_such_column" in str(caught.value)
