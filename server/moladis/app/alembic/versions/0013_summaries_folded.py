"""summaries recounted so that each day cell's sums are left folds in (time, id) order (issue 25,
round 7)

Revision ID: 0013_summaries_folded
Revises: 0012_reads_fast
Create Date: 2026-12-24

An upload now adds its throw to the day cell's sums (speed, t, t², t·v) instead of recounting the
day. That is exact only if the stored sums are left folds in the cells' (time, id) order; cells
written before this revision hold np.add.reduceat's pairwise sums, which differ in the last bits.
The rebuild (crud/summaries.rebuild) recounts every summary table as the code at head lays them
out, so it runs in the last migration that adds a summary table, a column COUNTED reads, or a
change in how a cell is summed: this one. No schema changes.
"""
from __future__ import annotations

from alembic import op


revision = '0013_summaries_folded'
down_revision = '0012_reads_fast'
branch_labels = None
depends_on = None


def upgrade() -> None:
    from moladis.app.crud.summaries import rebuild

    rebuild(op.get_bind())


def downgrade() -> None:
    # Folded sums are valid pairwise-era values to within rounding: the older code recounts a day
    # on its next write, so nothing needs undoing.
    pass
