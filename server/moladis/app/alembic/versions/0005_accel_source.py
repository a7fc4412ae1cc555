"""which accelerometer measured the peak: "highg" (the add-on) or "imu" (issue 14)

Revision ID: 0005_accel_source
Revises: 0001
Create Date: 2026-12-16

Nullable: rows computed before the add-on existed have no source until the reprocess path
(POST /api/throws/reprocess, `moladis reprocess`) recomputes them.
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0005_accel_source'
down_revision = '0004_web_fields'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.add_column(sa.Column('accel_source', sa.String(length=8), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.drop_column('accel_source')
