"""crud/fastsql.py's reads sent together (issue 25 round 4): on PostgreSQL, with
fastsql.PIPELINE on, one psycopg pipeline, one round trip; the rows must be exactly those of the
statements run one by one, and a failure must arrive as SQLAlchemy's error (so the app's 503
and 422 handlers still see it; a lost connection as a disconnect). PIPELINE is on in the app
(fastsql.py); these tests run both ways, so the one-by-one path (SQLite's, and PIPELINE off)
stays correct too."""

from __future__ import annotations

import pytest
from sqlalchemy import bindparam, literal_column, select, update
from sqlalchemy.exc import DBAPIError

from moladis.app.crud import fastsql
from moladis.app.crud.fastsql import Prebuilt, raw_together, read_only, rows_together, run_together, together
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



def test_rows_together_are_each_statement_s_processed_rows(backend, world, pipeline):
    """rows_together (the upload's summary reads, issue 25 round 10) gives what Prebuilt.rows
    gives statement by statement: the result processors applied."""
    world.user("coach")
    with backend.session() as db, read_only(db) as conn:
        together = rows_together(conn, (USERS, {"first": 1}), (BY_ID_AND_TWICE, {"n": 4, "word": "c"}))
        alone = [USERS.rows(conn, first=1), BY_ID_AND_TWICE.rows(conn, n=4, word="c")]
    assert [[tuple(r) for r in rows] for rows in together] == [[tuple(r) for r in rows] for rows in alone]
    assert together[0] and [tuple(r) for r in together[1]] == [(8, "c")]


RENAME = Prebuilt(update(User).where(User.id == bindparam("k_id")).values(full_name=bindparam("name")))


def test_writes_run_together_in_order_and_a_failure_is_sqlalchemy_s_error(backend, world, pipeline):
    """run_together (the upload's summary writes): each statement in order in the caller's
    transaction, a parameter list as executemany; a failing one raises SQLAlchemy's error."""
    coach = world.user("coach")
    with backend.session() as db:
        conn = db.connection()
        run_together(conn, [RENAME.bound(conn, {"k_id": coach.id, "name": "first"}),
                            RENAME.bound(conn, {"k_id": coach.id, "name": "second"})])
        assert db.scalar(select(User.full_name).where(User.id == coach.id)) == "second"
        sql, params = RENAME.bound(conn, {"k_id": coach.id, "name": "third"})
        run_together(conn, [(sql, [params, RENAME.bound(conn, {"k_id": coach.id, "name": "fourth"})[1]])])
        assert db.scalar(select(User.full_name).where(User.id == coach.id)) == "fourth"
        with pytest.raises(DBAPIError) as caught:
            run_together(conn, [("UPDATE users SET no_such_column = 1", {} if backend.name == "postgresql" else ())])
        assert "no_such_column" in str(caught.value)
        db.rollback()



NAME_OF = Prebuilt(select(User.full_name).where(User.id == bindparam("k_id")))


def test_steps_together_read_the_writes_before_them_in_order(backend, world, pipeline):
    """fastsql.together (a summaries recount: cells written, then read back in the same round
    trip): each read sees the writes before it and none after; an empty executemany is skipped."""
    coach = world.user("coach")
    with backend.session() as db:
        conn = db.connection()
        answers = together(conn, [("run", *RENAME.bound(conn, {"k_id": coach.id, "name": "one"})),
                                  ("rows", NAME_OF, {"k_id": coach.id}),
                                  ("run", RENAME.bound(conn, {"k_id": coach.id, "name": "x"})[0], []),
                                  ("run", *RENAME.bound(conn, {"k_id": coach.id, "name": "two"})),
                                  ("raw", NAME_OF, {"k_id": coach.id})])
        assert len(answers) == 4 and answers[0] is None and answers[2] is None  # the empty one: no step
        assert [tuple(r) for r in answers[1]] == [("one",)] and [tuple(r) for r in answers[3]] == [("two",)], answers
        db.rollback()


def test_pipelined_reads_share_a_small_pool_with_ordinary_transactions(backend, world, pipeline):
    """12 threads on a pool of 3 connections, 30 rounds each: a trend and a board read in
    autocommit (read_only), a trend inside an open transaction, a read that fails, and an
    ORM read, on whichever pooled connection comes next. Every connection is used pipelined
    and then plainly, more than psycopg's prepare threshold (5) times. Every answer must equal
    the one computed alone, no thread may wait past the deadline, and no connection stays out."""
    import datetime as dt
    from concurrent.futures import ThreadPoolExecutor

    from sqlalchemy import create_engine

    from moladis.app.core.db import make_sessionmaker
    from moladis.app.crud.stats import athlete_trends, squad_comparison

    from .helpers import add_metric_rows

    coach = world.user("coach")
    squad = world.squad(coach, "Pool")
    athletes = [world.athlete(squad, f"P{i}") for i in range(3)]
    day0 = dt.datetime(2026, 9, 1, 17, 0, tzinfo=dt.UTC)
    for i, athlete in enumerate(athletes):
        add_metric_rows(world.db, athlete, [(day0 + dt.timedelta(days=d, minutes=i), 1.0, 15.0 + i + d / 10)
                                            for d in range(6)])
    engine = create_engine(backend.url, pool_size=3, max_overflow=0, pool_timeout=20)
    sessions = make_sessionmaker(engine)
    try:
        with sessions() as db:
            expected_trends = [athlete_trends(db, athlete=a, rolling_n=3) for a in athletes]
            expected_board = squad_comparison(db, squad_id=squad.id)
        broken = Prebuilt(select(literal_column("no_such_column")))

        def rounds(thread: int) -> int:
            done = 0
            for n in range(30):
                i = (thread + n) % 3
                with sessions() as db:
                    assert athlete_trends(db, athlete=athletes[i], rolling_n=3) == expected_trends[i]
                    assert squad_comparison(db, squad_id=squad.id) == expected_board
                    db.scalar(select(User.id).where(User.id == coach.id))  # opens a transaction
                    assert athlete_trends(db, athlete=athletes[i], rolling_n=3) == expected_trends[i]
                    db.rollback()
                    if n % 5 == thread % 5:
                        with read_only(db) as conn, pytest.raises(DBAPIError):
                            raw_together(conn, (BY_ID_AND_TWICE, {"n": n, "word": "x"}), (broken, {}))
                        db.rollback()
                        assert athlete_trends(db, athlete=athletes[i], rolling_n=3) == expected_trends[i]
                done += 1
            return done

        pool = ThreadPoolExecutor(max_workers=12)
        try:
            futures = [pool.submit(rounds, t) for t in range(12)]
            finished = [f.result(timeout=120) for f in futures]  # a hang fails here (TimeoutError)
        finally:
            pool.shutdown(wait=False, cancel_futures=True)  # not `with`: its exit would wait on a hung thread
        assert finished == [30] * 12
        assert engine.pool.checkedout() == 0
    finally:
        engine.dispose()


@pytest.mark.parametrize("backend", ["postgresql"], indirect=True)
def test_a_connection_lost_under_reads_sent_together_is_a_disconnect_and_replaced(backend, pipeline):
    """The server ends the connection under a read (a restart, an administrator): the read must
    fail as the disconnect it is (OperationalError, the app's 503, with the connection
    invalidated), not as whatever ending the session trips over next, and the pool's next
    connection must be a new one that works."""
    from sqlalchemy import create_engine
    from sqlalchemy.exc import OperationalError

    from moladis.app.core.db import make_sessionmaker

    engine = create_engine(backend.url, pool_size=1, max_overflow=0, pool_timeout=5)
    sessions = make_sessionmaker(engine)
    try:
        with sessions() as db, pytest.raises(DBAPIError) as caught, read_only(db) as conn:
            lost_pid = conn.exec_driver_sql("select pg_backend_pid()").scalar()
            with backend.engine.connect() as admin:  # waits up to 5 s for the backend to be gone
                assert admin.exec_driver_sql(f"select pg_terminate_backend({lost_pid}, 5000)").scalar() is True
            raw_together(conn, (BY_ID_AND_TWICE, {"n": 1, "word": "a"}), (USERS, {"first": 1}))
        assert isinstance(caught.value, OperationalError), f"expected OperationalError, got {caught.value!r}"
        read_sql = BY_ID_AND_TWICE.bound(conn, {"n": 1, "word": "a"})[0]
        assert caught.value.statement == read_sql, f"expected the read's own error, got {caught.value!r}"
        assert caught.value.connection_invalidated, f"expected the connection invalidated: {caught.value!r}"
        with sessions() as db, read_only(db) as conn:
            assert conn.exec_driver_sql("select pg_backend_pid()").scalar() != lost_pid
            assert [tuple(r) for r in raw_together(conn, (BY_ID_AND_TWICE, {"n": 2, "word": "b"}))[0]] == [(4, "b")]
        assert engine.pool.checkedout() == 0
    finally:
        engine.dispose()
