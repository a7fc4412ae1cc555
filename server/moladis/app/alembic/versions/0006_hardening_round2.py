"""hardening round 2 (issue 24): login outcomes for the throttle, server-side sessions, run locks, devices.registered

Revision ID: 0006_hardening_round2
Revises: 0005_accel_source
Create Date: 2026-12-23

login_attempts.outcome: rows written before this revision were all failures, hence the server
default. auth_sessions: tokens issued before this revision name no session and stop working
(everyone logs in once more).
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0006_hardening_round2'
down_revision = '0005_accel_source'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('login_attempts', schema=None) as batch_op:
        batch_op.add_column(sa.Column('outcome', sa.String(length=8), server_default='failed', nullable=False))
    with op.batch_alter_table('devices', schema=None) as batch_op:
        batch_op.add_column(sa.Column('registered', sa.Boolean(), server_default=sa.true(), nullable=False))
    op.create_table('run_locks',
        sa.Column('name', sa.String(length=40), nullable=False),
        sa.Column('started_at', sa.DateTime(), nullable=False),
        sa.PrimaryKeyConstraint('name'),
    )
    op.create_table('auth_sessions',
        sa.Column('id', sa.String(length=36), nullable=False),
        sa.Column('user_id', sa.Integer(), nullable=False),
        sa.Column('created_at', sa.DateTime(), nullable=False),
        sa.Column('expires_at', sa.DateTime(), nullable=False),
        sa.Column('revoked_at', sa.DateTime(), nullable=True),
        sa.ForeignKeyConstraint(['user_id'], ['users.id'], ondelete='CASCADE'),
        sa.PrimaryKeyConstraint('id'),
    )
    with op.batch_alter_table('auth_sessions', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_auth_sessions_user_id'), ['user_id'], unique=False)
        batch_op.create_index(batch_op.f('ix_auth_sessions_expires_at'), ['expires_at'], unique=False)


def downgrade() -> None:
    with op.batch_alter_table('auth_sessions', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_auth_sessions_expires_at'))
        batch_op.drop_index(batch_op.f('ix_auth_sessions_user_id'))
    op.drop_table('auth_sessions')
    op.drop_table('run_locks')
    with op.batch_alter_table('devices', schema=None) as batch_op:
        batch_op.drop_column('registered')
    with op.batch_alter_table('login_attempts', schema=None) as batch_op:
        batch_op.drop_column('outcome')
