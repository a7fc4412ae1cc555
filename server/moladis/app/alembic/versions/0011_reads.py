"""month summary cells (the date-ranged board and trend read whole months), a covering index
for a trend's per-day list, and the summaries' rebuild moved here from 0008 (issue 25)

Revision ID: 0011_reads
Revises: 0009_throw_media
Create Date: 2026-12-24

The rebuild (crud/summaries.rebuild) recounts every summary table from the throws with the
code's COUNTED rule, so it must run in the LAST migration that adds a column COUNTED reads or a
table rebuild writes: it ran here until 0012_reads_fast added the per-day totals, and runs
there now (0008 and this one only create their tables; on a database that ran them when they
rebuilt, 0012 recounts again, which changes no number).
"""
from __future__ import annotations

import importlib

from alembic import op
import sqlalchemy as sa


revision = '0011_reads'
down_revision = '0010_signed_captures'
branch_labels = None
depends_on = None


def upgrade() -> None:
    cells = importlib.import_module("moladis.app.alembic.versions.0008_athlete_summaries")._cell_columns
    op.create_table(
        'athlete_month_summaries',
        sa.Column('athlete_id', sa.Integer(), sa.ForeignKey('athletes.id', ondelete='CASCADE'), nullable=False),
        sa.Column('month', sa.Integer(), nullable=False),
        sa.Column('implement_g', sa.Integer(), nullable=False),
        sa.Column('source', sa.String(length=16), nullable=False),
        *cells(),
        sa.PrimaryKeyConstraint('athlete_id', 'month', 'implement_g', 'source'),
    )
    op.create_index('ix_day_summaries_totals', 'athlete_day_summaries',
                    ['athlete_id', 'day', 'implement_g', 'source', 'throw_count', 'speed_sum_mps', 'best_mps'])
    # The rebuild that was here runs in 0012_reads_fast, the last migration adding a table it writes.


def downgrade() -> None:
    op.drop_index('ix_day_summaries_totals', table_name='athlete_day_summaries')
    op.drop_table('athlete_month_summaries')
