"""throw_media: one video clip per throw, its place in the media store and its offset to the
capture's time axis (issue 21)

Revision ID: 0009_throw_media
Revises: 0008_athlete_summaries
Create Date: 2026-12-23
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa

revision = '0009_throw_media'
down_revision = '0008_athlete_summaries'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        'throw_media',
        sa.Column('throw_id', sa.Uuid(), nullable=False),
        sa.Column('storage_key', sa.String(length=200), nullable=False),
        sa.Column('content_type', sa.String(length=40), nullable=False),
        sa.Column('size_bytes', sa.BigInteger(), nullable=False),
        sa.Column('sha256', sa.String(length=64), nullable=False),
        sa.Column('offset_s', sa.Float(), nullable=False),
        sa.Column('duration_s', sa.Float(), nullable=False),
        sa.Column('width', sa.Integer(), nullable=False),
        sa.Column('height', sa.Integer(), nullable=False),
        sa.Column('frame_rate_hz', sa.Float(), nullable=False),
        sa.Column('sync_method', sa.String(length=20), nullable=False),
        sa.Column('uploaded_by', sa.Integer(), nullable=True),
        sa.Column('uploaded_at', sa.DateTime(), nullable=False),
        sa.ForeignKeyConstraint(['throw_id'], ['throws.id'], ondelete='CASCADE'),
        sa.ForeignKeyConstraint(['uploaded_by'], ['users.id'], ondelete='SET NULL'),
        sa.PrimaryKeyConstraint('throw_id'),
    )


def downgrade() -> None:
    op.drop_table('throw_media')
