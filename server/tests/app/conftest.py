"""Fixtures: every API test runs on SQLite and on a real PostgreSQL started by this session.

The schema is created once per backend by the Alembic migrations; each test then starts from
empty tables (truncated after the test), so tests are isolated without re-running migrations.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import Engine, text
from sqlalchemy.orm import Session

from moladis.app.core.config import Settings
from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
from moladis.app.core.security import hash_password
from moladis.app.main import create_app
from moladis.app.models import Base
from moladis.app import pgcluster as pg
from .helpers import PASSWORD, SECRET, World



@pytest.fixture(scope="session")
def postgres_cluster() -> Iterator[pg.PostgresCluster]:
    try:
        cluster = pg.start_cluster()
    except pg.PostgresUnavailable as exc:
        pytest.fail(str(exc), pytrace=False)
    yield cluster
    cluster.stop()


@dataclass
class Backend:
    name: str
    url: str
    engine: Engine
    settings: Settings

    def session(self) -> Session:
        return make_sessionmaker(self.engine)()


@pytest.fixture(scope="session", params=["sqlite", "postgresql"])
def backend(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Backend]:
    if request.param == "sqlite":
        url = f"sqlite:///{tmp_path_factory.mktemp('sqlite') / 'moladis.db'}"
    else:
        url = request.getfixturevalue("postgres_cluster").url
    run_migrations(url)
    settings = Settings(
        database_url=url,
        secret_key=SECRET,
        data_dir=tmp_path_factory.mktemp("data"),
        max_upload_bytes=1_000_000,
        web_dist=tmp_path_factory.mktemp("no-web") / "dist",
    )
    engine = make_engine(url)
    yield Backend(request.param, url, engine, settings)
    engine.dispose()


def truncate_all(engine: Engine) -> None:
    tables = [t.name for t in reversed(Base.metadata.sorted_tables)]
    with engine.begin() as conn:
        if engine.dialect.name == "postgresql":
            conn.execute(text(f"TRUNCATE {', '.join(tables)} RESTART IDENTITY CASCADE"))
        else:
            for name in tables:
                conn.execute(text(f"DELETE FROM {name}"))


# The audit's figures (issue 24): every request the shared app answered in this run, and how many
# were 5xx, per backend; the crossing probes add theirs. Printed at the end of the run.
AUDIT: dict[str, dict[str, int]] = {}


class CountAnswers:
    """Pure ASGI: counts each answer's status class for the run's audit line."""

    def __init__(self, app, tally: dict[str, int]) -> None:  # noqa: ANN001
        self.app, self.tally = app, tally

    async def __call__(self, scope, receive, send) -> None:  # noqa: ANN001
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def counting(message) -> None:  # noqa: ANN001
            if message["type"] == "http.response.start":
                self.tally["requests"] += 1
                if message["status"] >= 500:
                    self.tally["5xx"] += 1
            await send(message)

        await self.app(scope, receive, counting)


def audit_tally(backend_name: str) -> dict[str, int]:
    return AUDIT.setdefault(backend_name, {"requests": 0, "5xx": 0, "probes": 0, "crossings": 0})


def pytest_terminal_summary(terminalreporter) -> None:  # noqa: ANN001
    for name, t in AUDIT.items():
        terminalreporter.write_line(
            f"audit figures ({name}): {t['requests']} requests to the shared app, {t['5xx']} answered 5xx; "
            f"{t['probes']} cross-tenant probes, {t['crossings']} crossings")


@pytest.fixture(scope="session")
def app(backend: Backend):  # noqa: ANN201
    application = create_app(backend.settings)
    application.add_middleware(CountAnswers, tally=audit_tally(backend.name))
    yield application
    application.state.engine.dispose()


@pytest.fixture
def client(app, backend: Backend) -> Iterator[TestClient]:  # noqa: ANN001
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c
    truncate_all(backend.engine)


@pytest.fixture
def db(backend: Backend, client: TestClient) -> Iterator[Session]:
    """A session on the same database the app uses (tables are emptied by `client`)."""
    session = backend.session()
    yield session
    session.close()


@pytest.fixture(scope="session")
def password_hash() -> str:
    return hash_password(PASSWORD)  # argon2 is slow on purpose: hash once per session


@pytest.fixture
def world(db: Session, password_hash: str) -> World:
    return World(db, password_hash)


# --- capture logs ------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def simulated() -> dict[int, bytes]:
    """Capture logs of simulated throws (seeded), built once: simulating costs ~0.2 s each."""
    from moladis.frames import capture_log_from_imu
    from moladis.kinematics import simulate_throw

    logs = {}
    for seed in (1, 2, 3):
        samples, _truth = simulate_throw(seed)
        logs[seed] = capture_log_from_imu(
            samples, sensor_model="LSM9DS1", capture_id=seed, device_id=bytes([0xC0, 0xFF, 0xEE, 0, 0, seed]),
            start_unix_ms=1_780_000_000_000 + seed * 60_000,
        )
    return logs

