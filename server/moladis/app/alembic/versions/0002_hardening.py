"""hardening (issue 12): token keys, login creators, the squad leaderboard setting, per-email and
per-address login attempts, u32 calibration ids

Revision ID: 0002_hardening
Revises: 0001
Create Date: 2026-12-16
"""
from __future__ import annotations

import uuid

from alembic import op
import sqlalchemy as sa


revision = '0002_hardening'
down_revision = '0001'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('users', schema=None) as batch_op:
        batch_op.add_column(sa.Column('token_key', sa.String(length=36), nullable=True))
        batch_op.add_column(sa.Column('created_by_id', sa.Integer(), nullable=True))
        batch_op.create_foreign_key('fk_users_created_by_id', 'users', ['created_by_id'], ['id'], ondelete='SET NULL')
    # Every existing login gets its own random key (so tokens issued before this revision, which
    # named a row id, stop working: users log in once more).
    users = sa.table('users', sa.column('id', sa.Integer), sa.column('token_key', sa.String))
    conn = op.get_bind()
    for (user_id,) in conn.execute(sa.select(users.c.id)).all():
        conn.execute(users.update().where(users.c.id == user_id).values(token_key=str(uuid.uuid4())))
    with op.batch_alter_table('users', schema=None) as batch_op:
        batch_op.alter_column('token_key', existing_type=sa.String(length=36), nullable=False)
        batch_op.create_unique_constraint('uq_users_token_key', ['token_key'])

    with op.batch_alter_table('squads', schema=None) as batch_op:
        batch_op.add_column(sa.Column('athletes_see_leaderboard', sa.Boolean(), nullable=False,
                                      server_default=sa.false()))

    with op.batch_alter_table('device_calibrations', schema=None) as batch_op:
        batch_op.alter_column('calibration_id', existing_type=sa.Integer(), type_=sa.BigInteger(),
                              existing_nullable=False)

    # Attempts are a short-lived window: the old rows (keyed "<email>|<ip>") are dropped.
    op.drop_table('login_attempts')
    op.create_table('login_attempts',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('email', sa.String(length=320), nullable=False),
    sa.Column('address', sa.String(length=64), nullable=False),
    sa.Column('attempted_at', sa.DateTime(), nullable=False),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('login_attempts', schema=None) as batch_op:
        batch_op.create_index('ix_login_attempts_email_time', ['email', 'attempted_at'], unique=False)
        batch_op.create_index('ix_login_attempts_address_time', ['address', 'attempted_at'], unique=False)


def downgrade() -> None:
    op.drop_table('login_attempts')
    op.create_table('login_attempts',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('key', sa.String(length=400), nullable=False),
    sa.Column('attempted_at', sa.DateTime(), nullable=False),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('login_attempts', schema=None) as batch_op:
        batch_op.create_index('ix_login_attempts_key_time', ['key', 'attempted_at'], unique=False)
    with op.batch_alter_table('device_calibrations', schema=None) as batch_op:
        batch_op.alter_column('calibration_id', existing_type=sa.BigInteger(), type_=sa.Integer(),
                              existing_nullable=False)
    with op.batch_alter_table('squads', schema=None) as batch_op:
        batch_op.drop_column('athletes_see_leaderboard')
    with op.batch_alter_table('users', schema=None) as batch_op:
        batch_op.drop_constraint('uq_users_token_key', type_='unique')
        batch_op.drop_constraint('fk_users_created_by_id', type_='foreignkey')
        batch_op.drop_column('created_by_id')
        batch_op.drop_column('token_key')
