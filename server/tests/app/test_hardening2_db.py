"""Issue 24 rows 3, 6 and 12: a stuck database answers 503 before the request timeout while
health and static files answer at once; `%00` paths are 404; SQLite files are 0600."""

from __future__ import annotations

import re
import socket
import sqlite3
import stat
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import text
from sqlalchemy.exc import OperationalError

from moladis.app.core.config import Settings, SettingsError, get_settings
from moladis.app.core.db import make_engine, settings_timeouts
from moladis.app.main import create_app

from .helpers import PASSWORD, REPO_ROOT, SECRET


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dist(tmp_path: Path) -> Path:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>MOLADIS app</title>")
    (dist / "assets" / "app-1234.js").write_text("console.log('app')")
    return dist


class Served:
    """`moladis serve` in a process of its own (as deployed: the test's client threads do not
    share its interpreter), on a free loopback port."""

    def __init__(self, settings: Settings) -> None:
        self.port = _free_port()
        self.env = {
            **os.environ,
            "MOLADIS_DATABASE_URL": settings.database_url,
            "MOLADIS_SECRET_KEY": settings.secret_key,
            "MOLADIS_DATA_DIR": str(settings.data_dir),
            "MOLADIS_WEB_DIST": str(settings.web_dist),
            "MOLADIS_REQUEST_TIMEOUT_S": str(settings.request_timeout_s),
            "MOLADIS_DB_LOCK_TIMEOUT_S": str(settings.db_lock_timeout_s),
            "MOLADIS_DB_POOL_TIMEOUT_S": str(settings.db_pool_timeout_s),
            "MOLADIS_DB_STATEMENT_TIMEOUT_S": str(settings.db_statement_timeout_s),
        }

    def __enter__(self) -> str:
        self.proc = subprocess.Popen([sys.executable, "-c", "from moladis.cli import main; main()", "serve", "--host", "127.0.0.1",
                                      "--port", str(self.port), "--log-level", "critical"],
                                     env=self.env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        base = f"http://127.0.0.1:{self.port}"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                if httpx.get(base + "/api/health", timeout=2).status_code == 200:
                    return base
            except httpx.HTTPError:
                time.sleep(0.2)
        self.proc.kill()
        raise AssertionError("moladis serve did not answer /api/health within 120 s")

    def __exit__(self, *_exc) -> None:  # noqa: ANN002
        self.proc.terminate()
        self.proc.wait(20)


class HeldLock:
    """Another connection holding the lock a login's first write needs."""

    def __init__(self, backend) -> None:  # noqa: ANN001
        self.backend = backend

    def __enter__(self) -> None:
        if self.backend.name == "sqlite":
            self.raw = sqlite3.connect(self.backend.url.split("///", 1)[1], isolation_level=None)
            self.raw.execute("BEGIN IMMEDIATE")
        else:
            self.conn = self.backend.engine.connect()
            self.conn.execute(text("LOCK TABLE login_attempts IN ACCESS EXCLUSIVE MODE"))

    def __exit__(self, *_exc) -> None:  # noqa: ANN002
        if self.backend.name == "sqlite":
            self.raw.rollback()
            self.raw.close()
        else:
            self.conn.rollback()
            self.conn.close()


def _timed(fn):  # noqa: ANN001, ANN202
    t0 = time.perf_counter()
    res = fn()
    return res, time.perf_counter() - t0


def test_a_held_lock_is_a_503_before_the_request_timeout_and_health_and_static_never_wait(backend, world, tmp_path):
    world.user("coach", "c@example.org")
    settings = replace(backend.settings, web_dist=_dist(tmp_path), request_timeout_s=20, db_lock_timeout_s=4,
                       db_pool_timeout_s=4, db_statement_timeout_s=8)
    waiting = 45  # more than the 40 worker threads the audit filled

    def login():  # noqa: ANN202
        res = logins_client.post(f"{base}/api/auth/token", data={"username": "c@example.org", "password": PASSWORD})
        return res, time.monotonic()

    # Clients built first, shared by the threads: building one per request loads a CA bundle
    # each time, and 45 of them at once starve this process (not the server) for seconds.
    logins_client = httpx.Client(timeout=settings.request_timeout_s + 10, limits=httpx.Limits(max_connections=waiting))
    quick_client = httpx.Client(timeout=settings.request_timeout_s)
    with Served(settings) as base, HeldLock(backend), logins_client, quick_client:
        started = time.monotonic()
        with ThreadPoolExecutor(waiting) as pool:
            logins = [pool.submit(login) for _ in range(waiting)]
            time.sleep(1.0)  # every worker thread is now waiting on the lock or the pool
            quick = {}
            for path in ("/api/health", "/", "/assets/app-1234.js"):
                sent = time.monotonic()
                res = quick_client.get(base + path)
                quick[path] = (res.status_code, time.monotonic() - sent)
            answers = [f.result() for f in logins]
    first_login_s = min(at for _, at in answers) - started
    slowest_s = max(at for _, at in answers) - started
    for path, (status, took_s) in quick.items():
        # not queued behind the logins: before this change each waited for a worker thread,
        # held by a login for up to SQLite's 30 s busy timeout
        assert status == 200 and took_s < settings.db_lock_timeout_s, (path, status, took_s)
    statuses = [res.status_code for res, _ in answers]
    assert statuses == [503] * waiting, statuses
    assert all(res.headers["retry-after"] == "5" for res, _ in answers)
    assert slowest_s < settings.request_timeout_s
    print(f"\n[issue 24 row 3, {backend.name}] {waiting} logins behind a held lock: {statuses.count(503)} x 503 "
          f"between {first_login_s:.1f} and {slowest_s:.1f} s (lock timeout {settings.db_lock_timeout_s} s, request "
          f"timeout {settings.request_timeout_s} s); meanwhile " + ", ".join(
              f"{path} {took_s * 1000:.0f} ms" for path, (_, took_s) in quick.items()))


def test_a_statement_running_past_its_timeout_is_stopped(backend):
    settings = replace(backend.settings, db_statement_timeout_s=1)
    engine = make_engine(backend.url, timeouts=settings_timeouts(settings))
    endless = ("WITH RECURSIVE r(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM r) SELECT count(*) FROM r"
               if backend.name == "sqlite" else "SELECT pg_sleep(30)")
    t0 = time.perf_counter()
    try:
        with engine.connect() as conn, pytest.raises(OperationalError):
            conn.execute(text(endless))
        elapsed_s = time.perf_counter() - t0
        assert elapsed_s < 4, elapsed_s
        with engine.connect() as conn:  # the connection is usable again afterwards
            assert conn.execute(text("SELECT 1")).scalar() == 1
    finally:
        engine.dispose()


def test_every_database_wait_is_below_the_request_timeout_the_proxy_applies():
    settings = get_settings({"MOLADIS_SECRET_KEY": SECRET, "MOLADIS_DATA_DIR": "/nonexistent"})
    site = (REPO_ROOT / "deploy" / "moladis-site.caddy").read_text()
    proxy = re.search(r"response_header_timeout (\d+)s", site)
    assert proxy is not None, "deploy/moladis-site.caddy sets no response_header_timeout"
    assert int(proxy.group(1)) == settings.request_timeout_s == 30
    assert max(settings.db_lock_timeout_s, settings.db_statement_timeout_s, settings.db_pool_timeout_s) < 30
    with pytest.raises(SettingsError, match=r"MOLADIS_DB_LOCK_TIMEOUT_S must be below MOLADIS_REQUEST_TIMEOUT_S \(30\), got 30"):
        get_settings({"MOLADIS_SECRET_KEY": SECRET, "MOLADIS_DB_LOCK_TIMEOUT_S": "30"})


# --- row 6 -----------------------------------------------------------------------------------
@pytest.mark.parametrize("path", ["/%00", "/assets/app-1234.js%00", "/a%00b", "/assets/%00/x", "/" + "a" * 5000 + ".js"])
def test_a_path_with_a_nul_byte_or_too_long_a_name_is_a_404(backend, tmp_path, path):
    app = create_app(replace(backend.settings, web_dist=_dist(tmp_path)))
    with TestClient(app, raise_server_exceptions=False) as client:
        res = client.get(path)
        assert res.status_code == 404, (path, res.status_code, res.text[:200])
        assert res.json() == {"detail": "Not found"}
        assert client.get("/assets/app-1234.js").status_code == 200


# --- row 12 ----------------------------------------------------------------------------------
def test_the_sqlite_database_and_its_wal_and_shm_files_are_private(tmp_path):
    old = tmp_path / "old.db"
    sqlite3.connect(old).close()
    old.chmod(0o644)  # as an install before this change left it
    for path in (tmp_path / "new" / "moladis.db", old):
        engine = make_engine(f"sqlite:///{path}")
        with engine.begin() as conn:
            conn.execute(text("CREATE TABLE IF NOT EXISTS t (x INTEGER)"))
            conn.execute(text("INSERT INTO t VALUES (1)"))
            modes = {p.name: stat.S_IMODE(p.stat().st_mode) for p in path.parent.iterdir()
                     if p.name.startswith(path.name)}
        engine.dispose()
        assert set(modes) >= {path.name, path.name + "-wal", path.name + "-shm"}, modes
        assert set(modes.values()) == {0o600}, {k: oct(v) for k, v in modes.items()}
