"""A throw's blobs on PostgreSQL are compressed with lz4, not pglz (migration 0014_fixed_cost):
pglz ran in the server process inside every upload's INSERT, most of the upload's wall time
that our own CPU figures never showed (issue 25, round 9). SQLite has no such setting."""

from __future__ import annotations

import pytest
from alembic import command
from sqlalchemy import select, text

from moladis.app import schemas
from moladis.app.core.db import alembic_config
from moladis.app.crud.throws import create_throw
from moladis.app.models import ThrowData

from .helpers import upload_body

BLOB_COLUMNS = ("capture_log", "raw_samples", "device_trajectory", "server_trajectory")


def _column_methods(conn) -> dict[str, str]:  # noqa: ANN001
    rows = conn.execute(text(
        "SELECT attname, attcompression FROM pg_attribute WHERE attrelid = 'throw_data'::regclass "
        "AND attname = ANY(:names)"), {"names": list(BLOB_COLUMNS)}).all()
    return {name: method for name, method in rows}


def test_an_uploads_blobs_are_stored_with_lz4_and_read_back_unchanged(backend, world, simulated):
    if backend.name != "postgresql":
        # Not a skip counted as a pass: SQLite has no compression setting, and the blob's round
        # trip is test_throws_write's; here only the schema's statement that there is none.
        with backend.engine.connect() as conn:
            assert "COMPRESSION" not in conn.scalar(text("SELECT sql FROM sqlite_master WHERE name = 'throw_data'"))
        return
    with backend.engine.connect() as conn:
        assert _column_methods(conn) == {c: "l" for c in BLOB_COLUMNS}, \
            "expected every blob column of throw_data set to lz4 ('l'), got the methods shown"
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    log = simulated[1]
    with backend.session() as db:
        user = db.get(type(coach.user), coach.id)
        throw, created = create_throw(db, user=user, payload=schemas.ThrowCreate(**upload_body(athlete.id, log)))
        assert created
        throw_id = throw.id
    with backend.engine.connect() as conn:
        # pg_column_compression: how each stored value was compressed (NULL: stored as it is, too
        # small or incompressible). The capture log compresses; every compressed value is lz4.
        methods = conn.execute(text(
            "SELECT pg_column_compression(capture_log), pg_column_compression(raw_samples), "
            "pg_column_compression(device_trajectory), pg_column_compression(server_trajectory) "
            "FROM throw_data WHERE throw_id = :id"), {"id": throw_id}).one()
        assert methods[0] == "lz4", f"expected the capture log compressed with lz4, got {methods[0]!r}"
        assert {m for m in methods if m is not None} == {"lz4"}, f"expected only lz4, got {methods}"
        assert conn.scalar(select(ThrowData.capture_log).where(ThrowData.throw_id == throw_id)) == log


def test_downgrade_restores_the_default_method_and_upgrade_sets_lz4_again(backend):
    if backend.name != "postgresql":
        command.downgrade(alembic_config(backend.url), "0013_summaries_folded")
        command.upgrade(alembic_config(backend.url), "head")  # a no-op on SQLite, and it must not fail
        return
    command.downgrade(alembic_config(backend.url), "0013_summaries_folded")
    with backend.engine.connect() as conn:
        # '' : the column follows default_toast_compression (pglz unless configured)
        assert _column_methods(conn) == {c: "" for c in BLOB_COLUMNS}
    command.upgrade(alembic_config(backend.url), "head")
    with backend.engine.connect() as conn:
        assert _column_methods(conn) == {c: "l" for c in BLOB_COLUMNS}


@pytest.mark.parametrize("column", BLOB_COLUMNS)
def test_every_blob_column_is_a_model_column(column):
    # The migration names the columns by hand: a renamed one would make its ALTER fail on upgrade
    assert column in ThrowData.__table__.columns
