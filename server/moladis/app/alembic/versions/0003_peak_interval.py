"""peak-speed interval and reconstruction flag on throws (moladis-1.5)

Revision ID: 0003_peak_interval
Revises: 0001
Create Date: 2026-12-16

Nullable: rows computed before moladis-1.5 have no interval until the reprocess path
(POST /api/throws/reprocess, `moladis reprocess`) recomputes them.
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0003_peak_interval'
down_revision = '0001'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.add_column(sa.Column('peak_speed_low_mps', sa.Float(), nullable=True))
        batch_op.add_column(sa.Column('peak_speed_high_mps', sa.Float(), nullable=True))
        batch_op.add_column(sa.Column('peak_speed_reconstructed', sa.Boolean(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.drop_column('peak_speed_reconstructed')
        batch_op.drop_column('peak_speed_high_mps')
        batch_op.drop_column('peak_speed_low_mps')
