"""throws.simulated: the throw came from the web app's simulated device (issue 23)

Revision ID: 0007_coach_numbers
Revises: 0006_hardening_round2
Create Date: 2026-12-23

Set at upload from the capture log's header: the simulated device writes SPEC 4.1's reserved
device_id ffffffffffff. Rows stored before this revision cannot be told apart (the simulated
device used the real rig's id then), so they stay false; a coach finds and deletes them with the
history page's "simulated?" filter and bulk delete (POST /api/throws/bulk-delete).
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0007_coach_numbers'
down_revision = '0006_hardening_round2'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.add_column(sa.Column('simulated', sa.Boolean(), nullable=False, server_default=sa.false()))


def downgrade() -> None:
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.drop_column('simulated')
