"""per-athlete summaries: the day cells and the all-time cells trends and boards read (issue 25)

Revision ID: 0008_athlete_summaries
Revises: 0007_coach_numbers
Create Date: 2026-12-23

Filled from the throws already stored by 0011_reads (crud/summaries.rebuild), so an upgraded
install serves the same numbers at once. The rebuild reads the throws' columns the COUNTED rule
names and writes every summary table: it runs in the last migration that adds either.
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0008_athlete_summaries'
down_revision = '0007_coach_numbers'
branch_labels = None
depends_on = None


def _cell_columns() -> list[sa.Column]:
    return [
        sa.Column('throw_count', sa.Integer(), nullable=False),
        sa.Column('speed_sum_mps', sa.Float(), nullable=False),
        sa.Column('speed_min_mps', sa.Float(), nullable=False),
        sa.Column('best_mps', sa.Float(), nullable=False),
        sa.Column('best_throw_id', sa.Uuid(), nullable=False),
        sa.Column('best_unix_ms', sa.BigInteger(), nullable=False),
        sa.Column('best_low_mps', sa.Float(), nullable=True),
        sa.Column('best_high_mps', sa.Float(), nullable=True),
        sa.Column('best_accel_source', sa.String(length=8), nullable=True),
        sa.Column('t_sum_d', sa.Float(), nullable=False),
        sa.Column('t2_sum_d2', sa.Float(), nullable=False),
        sa.Column('tv_sum_d_mps', sa.Float(), nullable=False),
        sa.Column('first_unix_ms', sa.BigInteger(), nullable=False),
        sa.Column('last_unix_ms', sa.BigInteger(), nullable=False),
        sa.Column('hist_first_bin', sa.Integer(), nullable=False),
        sa.Column('hist_counts', sa.LargeBinary(), nullable=False),
    ]


def upgrade() -> None:
    op.create_table(
        'athlete_day_summaries',
        sa.Column('athlete_id', sa.Integer(), sa.ForeignKey('athletes.id', ondelete='CASCADE'), nullable=False),
        sa.Column('day', sa.Integer(), nullable=False),
        sa.Column('implement_g', sa.Integer(), nullable=False),
        sa.Column('source', sa.String(length=16), nullable=False),
        *_cell_columns(),
        sa.PrimaryKeyConstraint('athlete_id', 'day', 'implement_g', 'source'),
    )
    op.create_table(
        'athlete_summaries',
        sa.Column('athlete_id', sa.Integer(), sa.ForeignKey('athletes.id', ondelete='CASCADE'), nullable=False),
        sa.Column('implement_g', sa.Integer(), nullable=False),
        sa.Column('source', sa.String(length=16), nullable=False),
        *_cell_columns(),
        sa.PrimaryKeyConstraint('athlete_id', 'implement_g', 'source'),
    )
    # Filled by 0011_reads: the rebuild writes every summary table with the code's COUNTED
    # rule, so it runs in the last migration that adds a table or a column it needs.


def downgrade() -> None:
    op.drop_table('athlete_summaries')
    op.drop_table('athlete_day_summaries')
