"""web fields: throw tags, the athlete's standing wrist height

Revision ID: 0004_web_fields
Revises: 0001
Create Date: 2026-12-16
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0004_web_fields'
down_revision = '0003_peak_interval'
branch_labels = None
depends_on = None


def upgrade() -> None:
    # server_default: existing throws get an empty tag list, not NULL.
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.add_column(sa.Column('tags', sa.JSON(), server_default='[]', nullable=False))
    with op.batch_alter_table('athletes', schema=None) as batch_op:
        batch_op.add_column(sa.Column('standing_wrist_height_m', sa.Float(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table('athletes', schema=None) as batch_op:
        batch_op.drop_column('standing_wrist_height_m')
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.drop_column('tags')
