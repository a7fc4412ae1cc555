"""Issue 12 row 7: `moladis demo seed` writes a known login only into the default local SQLite
unless told `--force-demo`; `moladis demo remove` takes the demo data out again."""

from __future__ import annotations

import datetime as dt
import subprocess

from sqlalchemy import create_engine, func, select

from moladis.app.demo import Plan, remove_demo, seed_demo
from moladis.app.models import Athlete, Device, Squad, Throw, TrainingSession, User

from .helpers import SECRET, upload_body
from .test_cli import MOLADIS, _env


def test_demo_seed_refuses_a_configured_database(tmp_path, postgres_cluster):
    for url in (postgres_cluster.url, f"sqlite:///{tmp_path / 'prod.db'}"):
        env = _env(tmp_path, MOLADIS_DATABASE_URL=url, MOLADIS_SECRET_KEY=SECRET)
        done = subprocess.run([*MOLADIS, "demo", "seed"], capture_output=True, text=True, env=env, cwd=tmp_path,
                              timeout=120)
        assert done.returncode == 2, done.stdout + done.stderr
        assert "--force-demo" in done.stderr and "demo login" not in done.stdout
    engine = create_engine(postgres_cluster.url.replace("postgresql://", "postgresql+psycopg://", 1))
    try:
        with engine.connect() as conn:
            from sqlalchemy import inspect

            if "users" in inspect(conn).get_table_names():
                assert conn.execute(select(func.count()).select_from(User).where(User.is_demo.is_(True))).scalar() == 0
    finally:
        engine.dispose()


def test_demo_remove_takes_out_demo_rows_only(client, db, world, simulated):
    coach = world.user("coach", "real@example.org")
    squad = world.squad(coach)
    athlete = world.athlete(squad, "Real")
    assert client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers).status_code == 201
    seed_demo(db, Plan(weeks=1, sessions_per_week=1, pool_size=2), now=dt.datetime(2026, 12, 1, 18, 0, tzinfo=dt.UTC))
    assert db.scalar(select(func.count(Throw.id))) == 25
    report = remove_demo(db)
    assert "24 throws" in report
    db.expire_all()
    assert db.scalar(select(func.count(Throw.id))) == 1
    assert db.scalars(select(User.email)).all() == ["real@example.org"]
    assert db.scalar(select(func.count(Squad.id))) == 1 and db.scalar(select(func.count(Athlete.id))) == 1
    assert db.scalar(select(func.count(TrainingSession.id))) == 0
    assert db.scalar(select(func.count(Device.id))) == 1  # the real coach's device stays
    assert "0 throws" in remove_demo(db)  # and a second run finds nothing
