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
