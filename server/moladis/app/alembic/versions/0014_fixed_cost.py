"""PostgreSQL: a throw's blobs compressed with lz4, not pglz (issue 25, round 9)

Revision ID: 0014_fixed_cost
Revises: 0013_summaries_folded
Create Date: 2026-12-24

Each upload stores its capture log, raw samples and trajectories in throw_data (hundreds of kB).
PostgreSQL compresses every value over ~2 kB before it TOASTs it, with pglz by default, in the
server process, inside the upload's INSERT: that is server CPU our process never sees, and it
was most of the upload's wall-over-CPU gap on PostgreSQL (bench/server.md: 64 ms wall, 42 ms
CPU). On the bench's machine one upload's INSERT of blobs of these sizes took 9.8-11.4 ms with
pglz, 2.5-3.5 ms with lz4 and 2.1-3.0 ms stored uncompressed (EXTERNAL), and lz4's table was the
smallest (191 kB a row against 196: pglz barely shrinks these blobs; bench_blob_compression.py).
The PostgreSQL server's CPU per upload fell from 16-17 ms to 6-10 ms (bench_upload_pg_cpu.py;
test_blob_compression.py checks the column setting). Values already stored keep pglz and stay readable (each
value records its own method); SQLite stores blobs as they are and has nothing to change.

A PostgreSQL built without lz4 refuses the setting; the upgrade then keeps pglz (and says so in
the log) rather than failing to start the server.
"""
from __future__ import annotations

import logging

from alembic import op
from sqlalchemy.exc import DBAPIError

revision = '0014_fixed_cost'
down_revision = '0013_summaries_folded'
branch_labels = None
depends_on = None

BLOB_COLUMNS = ("capture_log", "raw_samples", "device_trajectory", "server_trajectory")
log = logging.getLogger("alembic.runtime.migration")


def _set_compression(method: str) -> None:
    bind = op.get_bind()
    if bind.dialect.name != "postgresql":
        return
    columns = ", ".join(f"ALTER COLUMN {c} SET COMPRESSION {method}" for c in BLOB_COLUMNS)
    try:
        with bind.begin_nested():  # a refused method must not abort the migration's transaction
            bind.exec_driver_sql(f"ALTER TABLE throw_data {columns}")
    except DBAPIError as error:
        if method == "default":
            raise
        log.warning("throw_data keeps PostgreSQL's default compression: %s refused (%s)", method, error.orig)


def upgrade() -> None:
    _set_compression("lz4")


def downgrade() -> None:
    _set_compression("default")
