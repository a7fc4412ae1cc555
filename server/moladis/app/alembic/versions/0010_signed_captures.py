"""signed_captures: device signing keys, each throw's verification, and the coach's inclusion
of unverified throws (issue 24 row 11, SPEC 13)

Revision ID: 0010_signed_captures
Revises: 0009_throw_media
Create Date: 2026-12-24

Throws stored before this revision could not be signed: they get verification
"before_signing" and stay counted (include_unverified true), so boards and bests read the same
after the upgrade; a coach can exclude any of them. include_unverified defaults to true for any
writer; the upload path sets it false for an athlete's upload. COUNTED reads the new columns, so the
summaries are recounted here (0008 skips its own recount when a COUNTED column is missing).
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa

revision = '0010_signed_captures'
down_revision = '0009_throw_media'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        'device_keys',
        sa.Column('id', sa.Integer(), primary_key=True),
        sa.Column('device_id', sa.Integer(), sa.ForeignKey('devices.id', ondelete='CASCADE'), nullable=False),
        sa.Column('key_id', sa.BigInteger(), nullable=False),
        sa.Column('secret_sealed', sa.LargeBinary(), nullable=False),
        sa.Column('created_by', sa.Integer(), sa.ForeignKey('users.id', ondelete='SET NULL'), nullable=True),
        sa.Column('created_at', sa.DateTime(), nullable=False),
        sa.UniqueConstraint('device_id', 'key_id', name='uq_device_keys_device_key'),
    )
    with op.batch_alter_table('throws') as batch:
        batch.add_column(sa.Column('verification', sa.String(length=16), nullable=False,
                                   server_default='before_signing'))
        batch.add_column(sa.Column('signature_key_id', sa.BigInteger(), nullable=True))
        batch.add_column(sa.Column('include_unverified', sa.Boolean(), nullable=False, server_default=sa.true()))
    # New rows get "unsigned" (the upload path names its verdict); only existing rows keep this.
    with op.batch_alter_table('throws') as batch:
        batch.alter_column('verification', server_default='unsigned')
    # The summaries are recounted with the new COUNTED rule by 0011_reads, the last revision
    # that adds something the rebuild writes or reads.


def downgrade() -> None:
    with op.batch_alter_table('throws') as batch:
        batch.drop_column('include_unverified')
        batch.drop_column('signature_key_id')
        batch.drop_column('verification')
    op.drop_table('device_keys')
