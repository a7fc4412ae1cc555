"""per-day totals (a trend's per-day line, one row a day for any filter), and the summaries'
rebuild moved here from 0011 (issue 25, round 3)

Revision ID: 0012_reads_fast
Revises: 0011_reads
Create Date: 2026-12-24

The rebuild (crud/summaries.rebuild) that ran here moved to 0013_summaries_folded: it writes every
summary table as the code at head lays them out, so it runs in the last migration only.
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0012_reads_fast'
down_revision = '0011_reads'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        'athlete_day_totals',
        sa.Column('athlete_id', sa.Integer(), sa.ForeignKey('athletes.id', ondelete='CASCADE'), nullable=False),
        sa.Column('implement_g', sa.Integer(), nullable=False),
        sa.Column('measured_only', sa.Boolean(), nullable=False),
        sa.Column('day', sa.Integer(), nullable=False),
        sa.Column('throw_count', sa.Integer(), nullable=False),
        sa.Column('speed_sum_mps', sa.Float(), nullable=False),
        sa.Column('best_mps', sa.Float(), nullable=False),
        sa.PrimaryKeyConstraint('athlete_id', 'implement_g', 'measured_only', 'day'),
    )
    # The rebuild runs in 0013_summaries_folded (the last migration).


def downgrade() -> None:
    op.drop_table('athlete_day_totals')
