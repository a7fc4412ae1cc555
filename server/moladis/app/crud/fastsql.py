"""Hot read statements run through the driver: compiled once per dialect, executed with
`exec_driver_sql`, values converted by the columns' own type processors.

Why: on every authenticated read SQLAlchemy built the statement (~0.9 ms), generated its cache
key and looked up the compiled form, then loaded ORM objects; for the few statements every
request runs (the login session, the access check, a trend's three reads) that was more CPU than
the database's own work (bench_cprofile.py, issue 25 round 3). The statement is still written
with SQLAlchemy (so the SQL of each dialect is SQLAlchemy's), bound values still pass the types'
bind processors and results their result processors, and execution still passes the engine's
events (SQLite's statement deadline, core/db.py). IN lists of values fixed in the statement are
expanded once; a parameter the caller gives must be a single value (no expanding IN list).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from sqlalchemy import Connection, CursorResult
from sqlalchemy.orm import Session, class_mapper, make_transient_to_detached
from sqlalchemy.orm.attributes import set_committed_value
from sqlalchemy.sql import Executable, Select


@dataclass(frozen=True)
class _Compiled:
    sql: str
    names: tuple[str, ...] | None  # positional paramstyle: the parameters' order; else None
    defaults: dict[str, Any]  # values bound inside the statement (literals, LIMIT)
    binders: dict[str, Callable[[Any], Any]]


class Prebuilt:
    """A statement with `bindparam`s, run by `rows(conn, **values)` as plain tuples."""

    def __init__(self, statement: Select | Executable) -> None:
        self.statement = statement
        # A DELETE or UPDATE selects nothing (run it with `run`)
        self.columns = tuple(c.key for c in getattr(statement, "selected_columns", ()))
        self._by_dialect: dict[str, _Compiled] = {}
        self._readers: dict[str, tuple[Callable[[Any], Any] | None, ...]] = {}

    def _compiled(self, conn: Connection) -> _Compiled:
        dialect = conn.dialect
        found = self._by_dialect.get(dialect.name)
        if found is None:
            compiled = self.statement.compile(dialect=dialect)
            # The SQL as it is run: IN lists of values fixed in the statement expanded into
            # plain parameters; a stand-in for each parameter the caller gives (replaced in _execute)
            state = compiled.construct_expanded_state({b.key: None for b in compiled.binds.values() if b.required})
            binders = {}
            for bind, name in compiled.bind_names.items():
                processor = bind.type.dialect_impl(dialect).bind_processor(dialect)
                if processor is not None:
                    binders[name] = processor
            binders.update(state.processors or {})  # those of the expanded IN lists' parameters
            binders = {name: p for name, p in binders.items() if name in state.parameters}
            names = tuple(state.positiontup) if compiled.positional else None
            found = _Compiled(state.statement, names, dict(state.parameters), binders)
            self._by_dialect[dialect.name] = found
        return found

    def bound(self, conn: Connection, values: dict[str, Any]) -> tuple[str, Sequence | Mapping]:
        """The SQL and the driver's parameters for `values`."""
        c = self._compiled(conn)
        params = {**c.defaults, **values}
        for name, processor in c.binders.items():
            params[name] = processor(params[name])
        return c.sql, tuple(params[n] for n in c.names) if c.names is not None else params

    def _execute(self, conn: Connection, values: dict[str, Any]) -> CursorResult:
        return conn.exec_driver_sql(*self.bound(conn, values))

    def run(self, conn: Connection, **values: Any) -> None:
        """Run a statement that returns no rows (a DELETE)."""
        self._execute(conn, values)

    def raw(self, conn: Connection, **values: Any) -> list[tuple]:
        """Rows as the driver returns them (no result processors: the caller knows the values)."""
        return self._execute(conn, values).fetchall()

    def rows(self, conn: Connection, **values: Any) -> list[tuple]:
        """Rows with each column's result processor applied (the values the ORM would hold)."""
        result = self._execute(conn, values)
        return self.processed(conn, result.cursor.description, result.fetchall())

    def processed(self, conn: Connection, described: Sequence, out: list) -> list[tuple]:
        """The driver's rows `out` of this statement with the result processors applied (`rows`)."""
        readers = self._readers.get(conn.dialect.name)
        if readers is None:  # the driver's column types decide some processors (PostgreSQL numbers)
            dialect = conn.dialect
            readers = tuple(c.type.dialect_impl(dialect).result_processor(dialect, d[1])
                            for c, d in zip(self.statement.selected_columns, described, strict=True))
            self._readers[dialect.name] = readers
        if not any(readers):
            return out
        return [tuple(v if r is None or v is None else r(v) for r, v in zip(readers, row, strict=True))
                for row in out]


# On. Round 4 shipped it off after test_concurrency's 200 concurrent reads on 4 workers timed out
# (25 s) with it on, twice at load 13-14. Round 5 found no pipeline fault: the reads sent together
# stay correct on a 3-connection pool shared by 12 threads with plain transactions and failing
# reads (test_fastsql.py), and in that test the slowest request is a throw detail (which never
# pipelines), within a second or two of the run's wall time, with the pipeline on or off: its
# 25 s limit is load-bound. Two real faults on the error path were fixed: a lost connection was not
# invalidated here, and read_only's commit after any error replaced a disconnect (503) with a
# PendingRollbackError (500).
PIPELINE = True


def raw_together(conn: Connection, *reads: tuple[Prebuilt, dict[str, Any]]) -> list[list[tuple]]:
    """Each (statement, values)'s rows as the driver returns them (Prebuilt.raw). On PostgreSQL
    the statements go out together in psycopg's pipeline mode, one round trip for all instead of
    one each (a trend's three reads; issue 25 round 4). psycopg's own errors become SQLAlchemy's,
    as exec_driver_sql would raise them (a database that cannot answer is a 503, app/main.py)."""
    if conn.dialect.name != "postgresql" or not PIPELINE:
        return [statement.raw(conn, **values) for statement, values in reads]
    return [rows for rows, _ in _pipelined(conn, [statement.bound(conn, values) for statement, values in reads])]


def rows_together(conn: Connection, *reads: tuple[Prebuilt, dict[str, Any]]) -> list[list[tuple]]:
    """raw_together with each column's result processor applied (Prebuilt.rows)."""
    if conn.dialect.name != "postgresql" or not PIPELINE:
        return [statement.rows(conn, **values) for statement, values in reads]
    answers = _pipelined(conn, [statement.bound(conn, values) for statement, values in reads])
    return [statement.processed(conn, described, rows)
            for (statement, _), (rows, described) in zip(reads, answers, strict=True)]


def run_together(conn: Connection, writes: Sequence[tuple[str, Sequence | Mapping | list]]) -> None:
    """Statements that return no rows, (SQL, the driver's parameters) each, in order; a list of
    parameter sets runs as executemany. On PostgreSQL in one pipeline: one round trip for all
    (an upload's summary cells, crud/summaries.py _add_throw); elsewhere one by one, as
    exec_driver_sql runs them. A failure stops the rest and arrives as SQLAlchemy's error."""
    if conn.dialect.name != "postgresql" or not PIPELINE:
        for sql, params in writes:
            conn.exec_driver_sql(sql, params)
        return
    _pipelined(conn, list(writes), fetch=False)


def together(conn: Connection, steps: Sequence[tuple]) -> list[list[tuple] | None]:
    """Reads and writes in order, on PostgreSQL in one pipeline (one round trip), elsewhere one
    by one: ("rows", Prebuilt, values) and ("raw", Prebuilt, values) answer as Prebuilt.rows and
    .raw; ("run", SQL, parameters) answers None (a list of parameter sets: executemany; an empty
    list is skipped). A statement sees the writes before it, as when they are run one by one (a
    summaries recount: the day cells written, then the month's day cells read back)."""
    steps = [s for s in steps if not (s[0] == "run" and isinstance(s[2], list) and not s[2])]
    if conn.dialect.name != "postgresql" or not PIPELINE:
        out: list[list[tuple] | None] = []
        for kind, a, b in steps:
            if kind == "run":
                conn.exec_driver_sql(a, b)
                out.append(None)
            else:
                out.append(a.rows(conn, **b) if kind == "rows" else a.raw(conn, **b))
        return out
    bound = [(a, b) if kind == "run" else a.bound(conn, b) for kind, a, b in steps]
    answers = _pipelined(conn, bound, [kind != "run" for kind, _, _ in steps])
    return [None if kind == "run" else a.processed(conn, described, rows) if kind == "rows" else rows
            for (kind, a, _), (rows, described) in zip(steps, answers, strict=True)]


def _pipelined(conn: Connection, bound: list[tuple[str, Any]],
               fetch: bool | Sequence[bool] = True) -> list[tuple[list, Any]]:
    """(rows, cursor.description) of each (SQL, parameters), sent in one psycopg pipeline;
    `fetch` False (for all, or per statement): a statement that returns no rows."""
    import psycopg
    from sqlalchemy.exc import DBAPIError

    driver = conn.connection.dbapi_connection
    try:
        cursors = []
        with driver.pipeline():
            for sql, args in bound:
                cursors.append(driver.cursor())
                if isinstance(args, list):
                    cursors[-1].executemany(sql, args)
                else:
                    cursors[-1].execute(sql, args)
        fetches = [fetch] * len(cursors) if isinstance(fetch, bool) else list(fetch)
        out = [(cursor.fetchall(), cursor.description) if f else ([], None)
               for cursor, f in zip(cursors, fetches, strict=True)]
        for cursor in cursors:
            cursor.close()
        return out
    except psycopg.Error as error:
        # As exec_driver_sql would: a lost connection is invalidated, so the pool replaces it
        lost = conn.dialect.is_disconnect(error, driver, None)
        if lost:
            conn.invalidate(error)
        raise DBAPIError.instance(bound[0][0], bound[0][1], error, psycopg.Error, connection_invalidated=lost,
                                  dialect=conn.dialect) from error


def table_columns(model: type) -> tuple:
    """Every column of a model's table, in order (what `attach` sets)."""
    return tuple(model.__table__.columns)


def attach(db: Session, model: type, keys: Sequence[str], values: Sequence[Any]) -> Any:
    """The row as a persistent instance of `model` in `db`, as if the ORM had loaded it (no
    query, no attribute events, no history: a later change flushes as an UPDATE)."""
    mapper = class_mapper(model)
    named = dict(zip(keys, values, strict=True))
    identity = mapper.identity_key_from_primary_key([named[c.key] for c in mapper.primary_key])
    known = db.identity_map.get(identity)
    if known is not None:  # already in this session: that instance (it may hold changes)
        return known
    obj = mapper.class_manager.new_instance()
    for key, value in zip(keys, values, strict=True):
        set_committed_value(obj, key, value)
    make_transient_to_detached(obj)
    db.add(obj)
    return obj


@contextmanager
def read_only(db: Session) -> Iterator[Connection]:
    """The connection for a run of statements that only read. On PostgreSQL, when `db` has no
    transaction open, they run in autocommit and the session's transaction is ended after them:
    no BEGIN and no COMMIT, two of the round trips of a read's few (issue 25 round 3). Nothing
    is lost: at READ COMMITTED each statement sees its own snapshot inside a transaction too,
    and any write after this opens a transaction of its own. SQLite already runs a SELECT
    outside a transaction (pysqlite begins one only before a write), so it is left as it is."""
    if db.in_transaction() or db.get_bind().dialect.name != "postgresql":
        yield db.connection()
        return
    conn = db.connection(execution_options=AUTOCOMMIT)
    try:
        yield conn
    except BaseException:
        # Not a commit: after a lost connection (invalidated) a commit raises PendingRollbackError,
        # which would replace the disconnect (the app's 503) with a 500 (test_fastsql.py)
        db.rollback()
        raise
    db.commit()  # nothing to commit: ends the session's transaction, gives the connection back


AUTOCOMMIT = {"isolation_level": "AUTOCOMMIT"}
