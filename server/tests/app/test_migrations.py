"""The Alembic migrations build exactly the models' schema on both backends."""

from __future__ import annotations

from alembic import command
from sqlalchemy import inspect

from moladis.app.core.db import alembic_config, make_engine, run_migrations
from moladis.app.models import Base


def test_migrated_schema_matches_the_models(backend):
    # `alembic check` fails if autogenerate would emit any operation: no drift between the two.
    command.check(alembic_config(backend.url))
    tables = set(inspect(backend.engine).get_table_names())
    assert {t.name for t in Base.metadata.sorted_tables} <= tables
    assert "alembic_version" in tables


def test_fresh_database_upgrades_downgrades_and_upgrades_again(tmp_path):
    url = f"sqlite:///{tmp_path / 'nested' / 'fresh.db'}"  # the directory is created too
    run_migrations(url)
    command.downgrade(alembic_config(url), "base")
    engine = make_engine(url)
    assert set(inspect(engine).get_table_names()) == {"alembic_version"}
    engine.dispose()
    run_migrations(url)
    run_migrations(url)  # idempotent: a restart runs it again
    engine = make_engine(url)
    assert "throws" in inspect(engine).get_table_names()
    engine.dispose()


def test_the_last_migration_recounts_summaries_written_by_older_code(backend, world):
    """0013_summaries_folded recounts every cell: a day cell's sums written the pairwise way (here:
    off in the last bits) are left folds after the upgrade, which is what an upload extends."""
    import datetime as dt

    from sqlalchemy import select, update

    from moladis.app.models import AthleteDaySummary

    from .helpers import add_metric_rows

    coach = world.user("coach")
    ana = world.athlete(world.squad(coach), "Ana")
    day0 = dt.datetime(2026, 9, 1, 17, 0, tzinfo=dt.UTC)
    add_metric_rows(world.db, ana, [(day0 + dt.timedelta(minutes=i), 1.0, 17.0 + 0.1 * i) for i in range(7)])
    with backend.engine.begin() as conn:
        kept = conn.scalar(select(AthleteDaySummary.speed_sum_mps))
        conn.execute(update(AthleteDaySummary).values(speed_sum_mps=AthleteDaySummary.speed_sum_mps + 1e-9))
    command.downgrade(alembic_config(backend.url), "0012_reads_fast")
    command.upgrade(alembic_config(backend.url), "head")
    with backend.engine.begin() as conn:
        assert conn.scalar(select(AthleteDaySummary.speed_sum_mps)) == kept
