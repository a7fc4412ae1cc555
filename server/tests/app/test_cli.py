"""`moladis users create`, `moladis demo seed`, `moladis serve` (on SQLite), and the settings."""

from __future__ import annotations

import datetime as dt
import os
import sqlite3
import subprocess
import sys
import time

import httpx
import numpy as np
import pytest
from sqlalchemy import func, select

from moladis.app.core.config import SettingsError, get_settings
from moladis.app.demo import DEMO_EMAIL, Plan, seed_demo
from moladis.app.models import Athlete, Squad, Throw, ThrowData, TrainingSession, User, unix_ms
from moladis.frames import decode_capture_log

from moladis.app import pgcluster as pg

MOLADIS = [sys.executable, "-m", "moladis.cli"]


def _env(tmp_path, **extra) -> dict:  # noqa: ANN001, ANN003
    env = {k: v for k, v in os.environ.items() if not k.startswith("MOLADIS_")}
    env.update({"MOLADIS_DATA_DIR": str(tmp_path / "data"), **extra})
    return env


def test_default_database_is_sqlite_in_data_and_a_local_key_is_kept(tmp_path):
    s = get_settings({"MOLADIS_DATA_DIR": str(tmp_path / "data")})
    assert s.database_url == f"sqlite:///{tmp_path / 'data' / 'moladis.db'}"
    again = get_settings({"MOLADIS_DATA_DIR": str(tmp_path / "data")})
    assert again.secret_key == s.secret_key and len(s.secret_key) >= 32
    assert oct((tmp_path / "data" / "secret_key").stat().st_mode & 0o777) == "0o600"


def test_default_url_is_relative_to_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert get_settings({}).database_url == "sqlite:///data/moladis.db"
    assert (tmp_path / "data" / "secret_key").exists()


def test_settings_errors_name_the_variable():
    with pytest.raises(SettingsError, match="MOLADIS_SECRET_KEY is required"):
        get_settings({"MOLADIS_DATABASE_URL": "postgresql://db/moladis"})
    with pytest.raises(SettingsError, match="MOLADIS_MAX_UPLOAD_BYTES must be an integer, got 'lots'"):
        get_settings({"MOLADIS_DATABASE_URL": "postgresql://db/m", "MOLADIS_SECRET_KEY": "k" * 40,
                      "MOLADIS_MAX_UPLOAD_BYTES": "lots"})
    s = get_settings({"MOLADIS_DATABASE_URL": "postgresql://u@db/m", "MOLADIS_SECRET_KEY": "k" * 40,
                      "MOLADIS_CORS_ORIGINS": "https://a.example, https://b.example"})
    assert s.database_url == "postgresql+psycopg://u@db/m"  # psycopg 3, not psycopg2
    assert s.cors_origins == ("https://a.example", "https://b.example")


def test_users_create_command(tmp_path):
    env = _env(tmp_path)
    cmd = [*MOLADIS, "users", "create", "--email", "Coach@Example.org", "--password", "long enough", "--role", "coach"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("created coach coach@example.org (id 1)")
    again = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=60)
    assert again.returncode == 1
    assert "A user with this email already exists: Coach@Example.org" in again.stderr
    bad = subprocess.run([*cmd[:-1], "boss"], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=60)
    assert bad.returncode == 2 and "invalid choice: 'boss'" in bad.stderr


def test_demo_seed_is_marked_and_idempotent(db, backend):
    plan = Plan(weeks=1, sessions_per_week=2, pool_size=3)  # the command uses 13 weeks
    # Run at 17:20 UTC: the day's session (17:00 by default) would end in the future.
    now = dt.datetime(2026, 12, 1, 17, 20, 30, tzinfo=dt.UTC)
    first = seed_demo(db, plan, now=now)
    assert "6 athletes, 2 sessions, 48 throws (48 added" in first
    second = seed_demo(db, plan, now=now + dt.timedelta(days=1))
    assert "48 throws (0 added, 48 already there)" in second
    assert db.scalar(select(func.count(Throw.id))) == 48
    assert db.scalar(select(func.count(Athlete.id))) == 6
    assert db.scalar(select(func.count(Squad.id))) == 1
    assert db.scalar(select(func.count(Throw.id)).where(Throw.is_demo.is_(False))) == 0
    coach = db.scalars(select(User).where(User.email == DEMO_EMAIL)).one()
    assert coach.role == "coach" and coach.is_demo
    # Every stored demo capture is a distinct log that decodes to the stored header.
    data = db.scalars(select(ThrowData)).all()
    assert len({d.capture_log for d in data}) == 48
    throws = {t.id: t for t in db.scalars(select(Throw))}
    for d in data:
        decoded = decode_capture_log(d.capture_log)  # header and SessionEnd CRC re-stamped per throw
        assert decoded.header.to_canonical() == d.header
        assert decoded.end.crc32 == throws[d.throw_id].crc32
        assert decoded.header.start_unix_ms == unix_ms(throws[d.throw_id].captured_at)
    # Every throw is in the past of the moment the seed ran, the latest within the hour before.
    latest = max(t.captured_at for t in throws.values())
    assert now - dt.timedelta(hours=1) < latest < now, latest
    assert db.scalar(select(func.count(TrainingSession.id)).where(TrainingSession.date > now.date())) == 0


def test_demo_seed_command_prints_both_logins(tmp_path):
    from moladis.app.demo import DEMO_ATHLETE_EMAIL, DEMO_PASSWORD

    env = _env(tmp_path)
    done = subprocess.run([*MOLADIS, "demo", "seed"], capture_output=True, text=True, env=env, cwd=tmp_path,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert "624 throws (624 added, 0 already there) in " in done.stdout
    assert f"coach   {DEMO_EMAIL} / {DEMO_PASSWORD}" in done.stdout
    assert f"athlete {DEMO_ATHLETE_EMAIL} / {DEMO_PASSWORD}" in done.stdout


def test_serve_runs_migrations_and_serves_api_and_placeholder(tmp_path):
    port = pg.free_port()
    env = _env(tmp_path, MOLADIS_WEB_DIST=str(tmp_path / "no-dist"))
    proc = subprocess.Popen([*MOLADIS, "serve", "--port", str(port)], env=env, cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        body = _wait_health(f"http://127.0.0.1:{port}", proc)
        assert body["database"] == "sqlite"
        assert (tmp_path / "data" / "moladis.db").exists()
        # The schema is there at the head revision before the first request: migrations ran on start.
        with sqlite3.connect(tmp_path / "data" / "moladis.db") as conn:
            assert sorted(conn.execute("SELECT version_num FROM alembic_version").fetchall()) == _head_revisions()
            tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        assert {"users", "squads", "athletes", "throws"} <= tables
        page = httpx.get(f"http://127.0.0.1:{port}/squads/1")
        assert "The web build is missing" in page.text
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def _wait_health(base: str, proc: subprocess.Popen, timeout_s: float = 60.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"server exited with {proc.returncode}: {proc.stdout.read()}")
        try:
            res = httpx.get(f"{base}/api/health", timeout=2)
            if res.status_code == 200:
                return res.json()
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise AssertionError("server did not become healthy")


def _head_revisions() -> list[tuple[str]]:
    """The heads of the migration scripts: one, as the migrations form one chain."""
    from alembic.script import ScriptDirectory

    from moladis.app.core.db import alembic_config

    return sorted((h,) for h in ScriptDirectory.from_config(alembic_config("sqlite://")).get_heads())


def test_shipped_demo_pool_is_the_simulators_output():
    """demo_pool.json.xz holds what `pool_log` makes today (re-make it with
    `python -m moladis.app.demo --write-pool` after a simulator change). Counts may differ by one
    LSB where another CPU's floating point rounds a quantisation step the other way."""
    from moladis.app.demo import pool_log, pool_speeds, shipped_pool_logs

    plan = Plan()
    shipped = shipped_pool_logs(plan)
    assert shipped is not None and len(shipped) == plan.pool_size
    for index in (0, plan.pool_size // 2, plan.pool_size - 1):  # ends and middle: ~0.8 s of simulation
        mine = decode_capture_log(pool_log(index, pool_speeds(plan)[index]))
        theirs = decode_capture_log(shipped[index])
        assert mine.header.to_canonical() == theirs.header.to_canonical()
        diff = np.abs(np.asarray(mine.raw, dtype=np.int64) - np.asarray(theirs.raw, dtype=np.int64))
        assert diff.max() <= 1, f"pool throw {index}: counts differ by up to {diff.max()}: re-make the pool"
