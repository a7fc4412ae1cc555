"""initial schema

Revision ID: 0001
Revises: 
Create Date: 2026-12-13
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa


revision = '0001'
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table('login_attempts',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('key', sa.String(length=400), nullable=False),
    sa.Column('attempted_at', sa.DateTime(), nullable=False),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('login_attempts', schema=None) as batch_op:
        batch_op.create_index('ix_login_attempts_key_time', ['key', 'attempted_at'], unique=False)

    op.create_table('users',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('email', sa.String(length=320), nullable=False),
    sa.Column('hashed_password', sa.String(length=255), nullable=False),
    sa.Column('role', sa.String(length=16), nullable=False),
    sa.Column('full_name', sa.String(length=200), nullable=False),
    sa.Column('is_active', sa.Boolean(), nullable=False),
    sa.Column('is_demo', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.PrimaryKeyConstraint('id'),
    sa.UniqueConstraint('email')
    )
    op.create_table('devices',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('ble_id', sa.String(length=12), nullable=False),
    sa.Column('owner_id', sa.Integer(), nullable=False),
    sa.Column('name', sa.String(length=200), nullable=False),
    sa.Column('firmware', sa.String(length=20), nullable=False),
    sa.Column('sensor_model', sa.String(length=20), nullable=False),
    sa.Column('is_demo', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.ForeignKeyConstraint(['owner_id'], ['users.id'], ondelete='RESTRICT'),
    sa.PrimaryKeyConstraint('id'),
    sa.UniqueConstraint('ble_id')
    )
    with op.batch_alter_table('devices', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_devices_owner_id'), ['owner_id'], unique=False)

    op.create_table('squads',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('name', sa.String(length=200), nullable=False),
    sa.Column('coach_id', sa.Integer(), nullable=False),
    sa.Column('is_demo', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.ForeignKeyConstraint(['coach_id'], ['users.id'], ondelete='RESTRICT'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('squads', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_squads_coach_id'), ['coach_id'], unique=False)

    op.create_table('athletes',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('squad_id', sa.Integer(), nullable=False),
    sa.Column('user_id', sa.Integer(), nullable=True),
    sa.Column('name', sa.String(length=200), nullable=False),
    sa.Column('birth_year', sa.Integer(), nullable=True),
    sa.Column('is_demo', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.ForeignKeyConstraint(['squad_id'], ['squads.id'], ondelete='CASCADE'),
    sa.ForeignKeyConstraint(['user_id'], ['users.id'], ondelete='SET NULL'),
    sa.PrimaryKeyConstraint('id'),
    sa.UniqueConstraint('user_id')
    )
    with op.batch_alter_table('athletes', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_athletes_squad_id'), ['squad_id'], unique=False)

    op.create_table('device_calibrations',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('device_id', sa.Integer(), nullable=False),
    sa.Column('calibration_id', sa.Integer(), nullable=False),
    sa.Column('values', sa.JSON(), nullable=False),
    sa.Column('source', sa.String(length=20), nullable=False),
    sa.Column('notes', sa.Text(), nullable=False),
    sa.Column('recorded_at', sa.DateTime(), nullable=False),
    sa.ForeignKeyConstraint(['device_id'], ['devices.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('device_calibrations', schema=None) as batch_op:
        batch_op.create_index('ix_device_calibrations_device', ['device_id', 'calibration_id'], unique=False)

    op.create_table('training_sessions',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('squad_id', sa.Integer(), nullable=False),
    sa.Column('date', sa.Date(), nullable=False),
    sa.Column('place', sa.String(length=200), nullable=False),
    sa.Column('notes', sa.Text(), nullable=False),
    sa.Column('is_demo', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.ForeignKeyConstraint(['squad_id'], ['squads.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('training_sessions', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_training_sessions_squad_id'), ['squad_id'], unique=False)

    op.create_table('throws',
    sa.Column('id', sa.Uuid(), nullable=False),
    sa.Column('athlete_id', sa.Integer(), nullable=False),
    sa.Column('device_id', sa.Integer(), nullable=True),
    sa.Column('session_id', sa.Integer(), nullable=True),
    sa.Column('uploaded_by', sa.Integer(), nullable=True),
    sa.Column('captured_at', sa.DateTime(), nullable=False),
    sa.Column('captured_unix_ms', sa.BigInteger(), nullable=False),
    sa.Column('uploaded_at', sa.DateTime(), nullable=False),
    sa.Column('implement_kg', sa.Float(), nullable=False),
    sa.Column('measured_distance_m', sa.Float(), nullable=True),
    sa.Column('notes', sa.Text(), nullable=False),
    sa.Column('is_demo', sa.Boolean(), nullable=False),
    sa.Column('capture_id', sa.Integer(), nullable=False),
    sa.Column('sensor_model', sa.String(length=20), nullable=False),
    sa.Column('firmware', sa.String(length=20), nullable=False),
    sa.Column('sample_count', sa.Integer(), nullable=False),
    sa.Column('sample_rate_hz', sa.Float(), nullable=False),
    sa.Column('crc32', sa.BigInteger(), nullable=False),
    sa.Column('pipeline_version', sa.String(length=40), nullable=False),
    sa.Column('processed_at', sa.DateTime(), nullable=True),
    sa.Column('peak_speed_mps', sa.Float(), nullable=False),
    sa.Column('peak_time_s', sa.Float(), nullable=False),
    sa.Column('release_height_m', sa.Float(), nullable=True),
    sa.Column('release_angle_deg', sa.Float(), nullable=True),
    sa.Column('clipped_ms', sa.Float(), nullable=False),
    sa.Column('flags', sa.JSON(), nullable=False),
    sa.Column('device_peak_speed_mps', sa.Float(), nullable=True),
    sa.ForeignKeyConstraint(['athlete_id'], ['athletes.id'], ondelete='CASCADE'),
    sa.ForeignKeyConstraint(['device_id'], ['devices.id'], ondelete='SET NULL'),
    sa.ForeignKeyConstraint(['session_id'], ['training_sessions.id'], ondelete='SET NULL'),
    sa.ForeignKeyConstraint(['uploaded_by'], ['users.id'], ondelete='SET NULL'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.create_index('ix_throws_athlete_time', ['athlete_id', 'captured_unix_ms', 'peak_speed_mps', 'implement_kg', 'id'], unique=False)
        batch_op.create_index(batch_op.f('ix_throws_device_id'), ['device_id'], unique=False)
        batch_op.create_index('ix_throws_session', ['session_id'], unique=False)

    op.create_table('throw_data',
    sa.Column('throw_id', sa.Uuid(), nullable=False),
    sa.Column('capture_log', sa.LargeBinary(), nullable=False),
    sa.Column('header', sa.JSON(), nullable=False),
    sa.Column('raw_columns', sa.Integer(), nullable=False),
    sa.Column('raw_samples', sa.LargeBinary(), nullable=False),
    sa.Column('device_trajectory', sa.LargeBinary(), nullable=False),
    sa.Column('server_trajectory', sa.LargeBinary(), nullable=False),
    sa.Column('pipeline_version', sa.String(length=40), nullable=False),
    sa.ForeignKeyConstraint(['throw_id'], ['throws.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('throw_id')
    )


def downgrade() -> None:
    op.drop_table('throw_data')
    with op.batch_alter_table('throws', schema=None) as batch_op:
        batch_op.drop_index('ix_throws_session')
        batch_op.drop_index(batch_op.f('ix_throws_device_id'))
        batch_op.drop_index('ix_throws_athlete_time')

    op.drop_table('throws')
    with op.batch_alter_table('training_sessions', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_training_sessions_squad_id'))

    op.drop_table('training_sessions')
    with op.batch_alter_table('device_calibrations', schema=None) as batch_op:
        batch_op.drop_index('ix_device_calibrations_device')

    op.drop_table('device_calibrations')
    with op.batch_alter_table('athletes', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_athletes_squad_id'))

    op.drop_table('athletes')
    with op.batch_alter_table('squads', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_squads_coach_id'))

    op.drop_table('squads')
    with op.batch_alter_table('devices', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_devices_owner_id'))

    op.drop_table('devices')
    op.drop_table('users')
    with op.batch_alter_table('login_attempts', schema=None) as batch_op:
        batch_op.drop_index('ix_login_attempts_key_time')

    op.drop_table('login_attempts')
