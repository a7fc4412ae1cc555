"""Engine and sessions. Engines are built by functions, never at import time."""

from __future__ import annotations

from collections.abc import Iterator
import math
import os
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.orm import Session, sessionmaker

PACKAGE_DIR = Path(__file__).resolve().parents[1]
ALEMBIC_INI = PACKAGE_DIR / "alembic.ini"


@dataclass(frozen=True)
class DbTimeouts:
    """How long any one database wait may last (Settings; all below the request timeout)."""

    lock_s: int
    statement_s: int
    pool_s: int


SQLITE_FILE_MODE = 0o600
SQLITE_SUFFIXES = ("", "-wal", "-shm", "-journal")


def private_sqlite_files(path: Path) -> None:
    """The database, its WAL and shared-memory files readable by this user only (issue 24, row
    12). SQLite creates -wal and -shm with the database file's own mode, so a database created
    0600 keeps them 0600; files of an older install are narrowed here."""
    if not path.exists():
        fd = os.open(path, os.O_WRONLY | os.O_CREAT, SQLITE_FILE_MODE)
        os.close(fd)
    for suffix in SQLITE_SUFFIXES:
        file = path.with_name(path.name + suffix)
        if file.exists() and file.stat().st_mode & 0o077:
            os.chmod(file, SQLITE_FILE_MODE)


def _sqlite_statement_deadline(engine: Engine, statement_s: float) -> None:
    """SQLite has no statement timeout: a progress handler interrupts a statement still running
    `statement_s` after it started ("interrupted", an OperationalError: a 503)."""

    @event.listens_for(engine, "connect")
    def _handler(dbapi_conn, record) -> None:  # noqa: ANN001
        deadline = record.info["moladis_deadline"] = [math.inf]
        dbapi_conn.set_progress_handler(lambda: 1 if time.monotonic() > deadline[0] else 0, 10_000)

    @event.listens_for(engine, "before_cursor_execute")
    def _start(conn, *_args) -> None:  # noqa: ANN001, ANN002
        conn.connection.info["moladis_deadline"][0] = time.monotonic() + statement_s

    @event.listens_for(engine, "after_cursor_execute")
    def _end(conn, *_args) -> None:  # noqa: ANN001, ANN002
        conn.connection.info["moladis_deadline"][0] = math.inf


# psycopg prepares a statement on its 5th run, and PostgreSQL then plans it once for any athlete
# (a generic plan). For a trend's latest throws at 10,000 throws per athlete that plan took 2.33 ms
# where the plan for the athlete at hand takes 0.92 (issue 25 round 13, bench/server-profile.md):
# plan every run for its values, still without parsing it again.
PG_PLAN_OPTIONS = "-c plan_cache_mode=force_custom_plan"


def make_engine(url: str, *, pool_size: int = 10, timeouts: DbTimeouts | None = None) -> Engine:
    """`timeouts` for the server (a request must never wait longer); the command line's
    migrations and demo seed run without them (SQLite then waits up to 30 s for a lock)."""
    if url.startswith("sqlite"):
        path = url.split("///", 1)[1] if "///" in url else ""
        if path and path != ":memory:":
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            private_sqlite_files(Path(path))
        busy_ms = timeouts.lock_s * 1000 if timeouts else 30_000
        pooled = {"pool_timeout": timeouts.pool_s} if timeouts and path not in ("", ":memory:") else {}
        engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": busy_ms / 1000}, **pooled)

        @event.listens_for(engine, "connect")
        def _sqlite_pragmas(dbapi_conn, _record) -> None:  # noqa: ANN001
            # Foreign keys are off by default in SQLite; WAL lets readers run beside one writer.
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.execute(f"PRAGMA busy_timeout={busy_ms}")
            cur.close()

        if timeouts:
            _sqlite_statement_deadline(engine, timeouts.statement_s)
        return engine
    if timeouts is None:
        return _ping_when_idle(create_engine(url, pool_size=pool_size, max_overflow=20,
                                             connect_args={"options": PG_PLAN_OPTIONS}))
    options = (f"{PG_PLAN_OPTIONS} -c lock_timeout={timeouts.lock_s * 1000} "
               f"-c statement_timeout={timeouts.statement_s * 1000} "
               f"-c idle_in_transaction_session_timeout={max(60, 2 * timeouts.statement_s) * 1000}")
    return _ping_when_idle(create_engine(url, pool_size=pool_size, max_overflow=20, pool_timeout=timeouts.pool_s,
                                         connect_args={"options": options, "connect_timeout": timeouts.pool_s}))


# A pooled PostgreSQL connection idle longer than this is pinged before use (SQLAlchemy's
# "pessimistic" disconnect handling, done by hand): pool_pre_ping pinged on EVERY checkout, a
# round trip of its own, and a read checks a connection out twice (deps.release_connection), so
# two of a trend's eleven round trips were pings (issue 25 round 3). A connection returned
# moments ago was working moments ago; one that failed since (the server restarted) makes that
# one request a 503 and SQLAlchemy then replaces every connection of the pool.
IDLE_PING_S = 5.0


def _ping_when_idle(engine: Engine) -> Engine:
    from sqlalchemy import exc

    @event.listens_for(engine, "checkin")
    def _returned(_dbapi_conn, record) -> None:  # noqa: ANN001
        record.info["moladis_idle_since"] = time.monotonic()

    @event.listens_for(engine, "checkout")
    def _check(dbapi_conn, record, _proxy) -> None:  # noqa: ANN001
        since = record.info.get("moladis_idle_since")
        if since is None or time.monotonic() - since <= IDLE_PING_S:
            return  # new, or returned moments ago
        try:
            engine.dialect.do_ping(dbapi_conn)
        except Exception as error:  # noqa: BLE001 - any failure: the pool tries a new connection
            raise exc.DisconnectionError(f"pooled connection failed its ping: {error}") from error

    return engine


def make_probe_engine(url: str, *, timeouts: DbTimeouts) -> Engine:
    """For /api/health alone: a connection of its own each time (no pool to wait on behind
    stuck requests), bounded by the same timeouts."""
    from sqlalchemy.pool import NullPool

    if url.startswith("sqlite"):
        return create_engine(url, poolclass=NullPool, connect_args={"check_same_thread": False, "timeout": timeouts.lock_s})
    return create_engine(url, poolclass=NullPool, connect_args={
        "options": f"-c statement_timeout={timeouts.statement_s * 1000}", "connect_timeout": timeouts.pool_s})


def settings_timeouts(settings) -> DbTimeouts:  # noqa: ANN001 - core.config.Settings
    return DbTimeouts(settings.db_lock_timeout_s, settings.db_statement_timeout_s, settings.db_pool_timeout_s)


def make_sessionmaker(engine: Engine) -> sessionmaker[Session]:
    return sessionmaker(bind=engine, expire_on_commit=False, autoflush=False)


@contextmanager
def session_scope(factory: sessionmaker[Session]) -> Iterator[Session]:
    session = factory()
    try:
        yield session
        session.commit()
    except BaseException:
        session.rollback()
        raise
    finally:
        session.close()


def alembic_config(url: str):  # noqa: ANN201 - alembic.config.Config, imported lazily
    from alembic.config import Config

    cfg = Config(str(ALEMBIC_INI))
    cfg.set_main_option("script_location", str(PACKAGE_DIR / "alembic"))
    cfg.attributes["database_url"] = url
    return cfg


def run_migrations(url: str) -> None:
    """Bring the schema to head. Called once by `moladis serve` before workers start."""
    from alembic import command

    if url.startswith("sqlite"):
        make_engine(url).dispose()  # creates the data directory
    command.upgrade(alembic_config(url), "head")


# --- a database that cannot be reached -------------------------------------------------------
UNAVAILABLE_DETAIL = "Database unavailable; try again shortly"
RETRY_AFTER_S = 5


def unavailable_errors() -> tuple[type[Exception], ...]:
    """What SQLAlchemy raises when the database cannot answer at all (refused or dropped
    connection, server shutting down, pool exhausted, SQLite locked past its busy timeout): the
    client should retry (503), not report a bug (500)."""
    from sqlalchemy import exc

    return (exc.OperationalError, exc.InterfaceError, exc.DisconnectionError, exc.TimeoutError)
