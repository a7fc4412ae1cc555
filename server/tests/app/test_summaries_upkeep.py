"""What an upload's summary upkeep asks of the database (issue 25 round 10): a throw that sorts
last in its day cell costs the same few calls whatever the athlete's history (PostgreSQL: two
round trips, the athlete lock with both reads in one psycopg pipeline and every write in
another; SQLite: the same statements one by one), and the cells still equal a rebuild."""

from __future__ import annotations

import datetime as dt

import pytest
from sqlalchemy import event

from moladis.app.crud import fastsql, summaries

from .helpers import add_metric_rows
from .test_summaries import assert_summaries_equal_a_rebuild

DAY0 = dt.datetime(2026, 9, 1, 17, 0, tzinfo=dt.UTC)
# PostgreSQL: lock + reads, then writes. SQLite: 2 reads, then the day cell, the day's totals
# (one upsert), the month cell, the all-time cell.
EXPECTED_CALLS = {"postgresql": 2, "sqlite": 6}


@pytest.fixture
def upkeep_calls(backend, monkeypatch):  # noqa: ANN001, ANN201
    """The database calls made inside summaries.refresh, one list per refresh: each statement
    run through SQLAlchemy, and each psycopg pipeline as one ("pipeline: n statements")."""
    calls: list[list[str]] = []
    inside = [False]
    refresh, pipelined = summaries.refresh, getattr(fastsql, "_pipelined", None)

    def counted_refresh(*args, **kw):  # noqa: ANN002, ANN003, ANN202
        calls.append([])
        inside[0] = True
        try:
            return refresh(*args, **kw)
        finally:
            inside[0] = False

    def counted_pipeline(conn, bound, fetch=True):  # noqa: ANN001, ANN202
        if inside[0]:
            calls[-1].append(f"pipeline: {len(bound)} statements")
        return pipelined(conn, bound, fetch)

    def statement(_conn, _cursor, sql, *_rest) -> None:  # noqa: ANN001, ANN002
        if inside[0]:
            calls[-1].append(" ".join(sql.split()))

    monkeypatch.setattr(summaries, "refresh", counted_refresh)
    monkeypatch.setattr(fastsql, "_pipelined", counted_pipeline, raising=False)  # absent before round 10
    event.listen(backend.engine, "before_cursor_execute", statement)
    yield calls
    event.remove(backend.engine, "before_cursor_execute", statement)


def test_an_in_order_throw_costs_the_same_few_calls_whatever_the_history(backend, world, upkeep_calls):
    """Two athletes, one with 4 throws of history and one with 600 over 30 days of the month
    and four implements: the next throw of each (later than everything on its day) is added
    with the same calls, as few as EXPECTED_CALLS, and the cells equal a rebuild."""
    coach = world.user("coach")
    squad = world.squad(coach)
    small, large = world.athlete(squad, "Small"), world.athlete(squad, "Large")
    kgs = (0.75, 1.0, 1.5, 2.0)
    add_metric_rows(world.db, small, [(DAY0 + dt.timedelta(minutes=m), 1.0, 20.0 + m / 10) for m in range(4)])
    add_metric_rows(world.db, large, [(DAY0 + dt.timedelta(days=-d, minutes=m), kgs[m % 4], 18.0 + (d * 20 + m) % 7)
                                      for d in range(30) for m in range(20)])
    later = DAY0 + dt.timedelta(minutes=30)
    per_athlete = {}
    for athlete in (small, large):
        upkeep_calls.clear()
        add_metric_rows(world.db, athlete, [(later, 1.0, 21.5)])
        assert len(upkeep_calls) == 1, upkeep_calls
        per_athlete[athlete.name] = upkeep_calls[0]
    expected = EXPECTED_CALLS[backend.name]
    assert len(per_athlete["Small"]) == expected, f"expected {expected} calls, got {per_athlete['Small']}"
    assert len(per_athlete["Large"]) == expected, f"expected {expected} calls, got {per_athlete['Large']}"
    if backend.name == "postgresql":  # the lock and two reads, then the day, totals, month, all-time
        assert per_athlete["Large"] == ["pipeline: 3 statements", "pipeline: 4 statements"]
    _, _, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert sum(r["throw_count"] for r in all_time) == 4 + 600 + 2


def test_a_throw_earlier_than_its_day_s_last_is_recounted_after_the_locked_reads(backend, world, upkeep_calls):
    """The add's first round trip holds the lock on PostgreSQL; when the throw does not sort last
    the day is recounted under that lock (no second lock statement) and still equals a rebuild."""
    coach = world.user("coach")
    ana = world.athlete(world.squad(coach), "Ana")
    add_metric_rows(world.db, ana, [(DAY0 + dt.timedelta(minutes=m), 1.0, 20.0 + m / 10) for m in range(5)])
    upkeep_calls.clear()
    add_metric_rows(world.db, ana, [(DAY0 + dt.timedelta(minutes=2, seconds=30), 1.0, 23.0)])
    calls = upkeep_calls[0]
    locks = [c for c in calls if "FOR NO KEY UPDATE" in c]
    assert locks == [], f"the lock went out with the reads, yet was taken again: {calls}"
    if backend.name == "postgresql":
        assert calls[0] == "pipeline: 3 statements", calls
        # then the recount: the day's throws and cells; its writes with the month's reads; the
        # month's writes with the all-time reads; the all-time writes: one pipeline each
        assert len(calls) == 5 and all(c.startswith("pipeline") for c in calls), f"expected 5 pipelines, got {calls}"
    _, _, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert [r["throw_count"] for r in all_time] == [6]
    assert max(r["best_mps"] for r in all_time) == 23.0
