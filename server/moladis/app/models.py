"""ORM models (SQLAlchemy 2 typed). Heavy blobs of a throw live in `throw_data`, apart from
the metrics row, so trend and squad queries scan narrow rows."""

from __future__ import annotations

import datetime as dt
import enum
import uuid

from sqlalchemy import (
    JSON,
    BigInteger,
    Boolean,
    Date,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    String,
    Text,
    TypeDecorator,
    UniqueConstraint,
    Uuid,
)
from sqlalchemy import event
from sqlalchemy import true as sa_true
from sqlalchemy import false as sa_false
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship


def utcnow() -> dt.datetime:
    return dt.datetime.now(dt.UTC)


def new_token_key() -> str:
    return str(uuid.uuid4())


class UTCDateTime(TypeDecorator[dt.datetime]):
    """Stored as naive UTC (SQLite keeps no zone); always returned timezone-aware."""

    impl = DateTime
    cache_ok = True

    def process_bind_param(self, value: dt.datetime | None, dialect) -> dt.datetime | None:  # noqa: ANN001
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError("naive datetime given; MOLADIS stores UTC-aware datetimes only")
        return value.astimezone(dt.UTC).replace(tzinfo=None)

    def process_result_value(self, value: dt.datetime | None, dialect) -> dt.datetime | None:  # noqa: ANN001
        return None if value is None else value.replace(tzinfo=dt.UTC)


class Role(enum.StrEnum):
    coach = "coach"
    athlete = "athlete"
    admin = "admin"


class Base(DeclarativeBase):
    pass


class User(Base):
    __tablename__ = "users"

    id: Mapped[int] = mapped_column(primary_key=True)
    email: Mapped[str] = mapped_column(String(320), unique=True)
    hashed_password: Mapped[str] = mapped_column(String(255))
    role: Mapped[str] = mapped_column(String(16))
    full_name: Mapped[str] = mapped_column(String(200), default="")
    is_active: Mapped[bool] = mapped_column(Boolean, default=True)
    is_demo: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    # What a token names (`sub`): random, never reused (row ids are, on SQLite), and replaced
    # when the user is deactivated, which ends every token issued before.
    token_key: Mapped[str] = mapped_column(String(36), unique=True, default=new_token_key)
    # Who made this login (a coach may link only the athlete logins they made).
    created_by_id: Mapped[int | None] = mapped_column(
        ForeignKey("users.id", ondelete="SET NULL"), nullable=True
    )


class LoginAttempt(Base):
    """Login attempts in the window, in the database so every worker sees the same count. An
    attempt is written before its password is checked (crud/users.py), so parallel guesses
    count each other."""

    __tablename__ = "login_attempts"
    __table_args__ = (
        Index("ix_login_attempts_email_time", "email", "attempted_at"),
        Index("ix_login_attempts_address_time", "address", "attempted_at"),
    )

    id: Mapped[int] = mapped_column(primary_key=True)
    email: Mapped[str] = mapped_column(String(320))  # normalized
    # The client address (a trusted proxy's X-Forwarded-For); an IPv6 address's /64.
    address: Mapped[str] = mapped_column(String(64))
    attempted_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    # "pending" while its password is checked, then "failed" or "ok" (crud/login_throttle.py):
    # failures count towards the limits; the one "ok" row of a pair marks a known address.
    outcome: Mapped[str] = mapped_column(String(8), default="failed", server_default="failed")


class RunLock(Base):
    """A job that must not run twice at once, across every worker: its row exists while it
    runs (crud/run_lock.py)."""

    __tablename__ = "run_locks"

    name: Mapped[str] = mapped_column(String(40), primary_key=True)
    started_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class AuthSession(Base):
    """One login: its token names it (`sid`), so logging out ends that token on the server and
    not only the cookie (issue 24, row 13). Deactivating the user ends them all (token_key)."""

    __tablename__ = "auth_sessions"

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_token_key)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    expires_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, index=True)
    revoked_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime, nullable=True)


class Squad(Base):
    __tablename__ = "squads"

    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    coach_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="RESTRICT"), index=True)
    # The coach's choice: may the squad's athletes read the squad comparison (names, statistics)?
    athletes_see_leaderboard: Mapped[bool] = mapped_column(Boolean, default=False)
    is_demo: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class Athlete(Base):
    __tablename__ = "athletes"

    id: Mapped[int] = mapped_column(primary_key=True)
    squad_id: Mapped[int] = mapped_column(ForeignKey("squads.id", ondelete="CASCADE"), index=True)
    user_id: Mapped[int | None] = mapped_column(
        ForeignKey("users.id", ondelete="SET NULL"), unique=True, nullable=True
    )
    name: Mapped[str] = mapped_column(String(200))
    birth_year: Mapped[int | None] = mapped_column(Integer, nullable=True)
    # Wrist height standing upright, arm hanging (optional): the release height is measured from
    # the start position, and this turns it into height above the ground.
    standing_wrist_height_m: Mapped[float | None] = mapped_column(Float, nullable=True)
    is_demo: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class Device(Base):
    __tablename__ = "devices"

    id: Mapped[int] = mapped_column(primary_key=True)
    ble_id: Mapped[str] = mapped_column(String(12), unique=True)  # 12 lowercase hex digits
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="RESTRICT"), index=True)
    name: Mapped[str] = mapped_column(String(200), default="")
    firmware: Mapped[str] = mapped_column(String(20), default="")
    sensor_model: Mapped[str] = mapped_column(String(20), default="")
    is_demo: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    # False for a device first seen in an athlete's upload (owned provisionally by the athlete's
    # coach): the first coach to register its id takes it (issue 24, row 10). A coach's own
    # upload registers it. Rows from before revision 0006 count as registered.
    registered: Mapped[bool] = mapped_column(Boolean, default=True, server_default=sa_true())


class DeviceKey(Base):
    """A device's signing secret (SPEC 13), one row per key the coach's page gave it. The secret
    is stored encrypted (crud/device_keys.py): the server must read it back to check an HMAC,
    so it cannot be hashed like a password."""

    __tablename__ = "device_keys"
    __table_args__ = (UniqueConstraint("device_id", "key_id", name="uq_device_keys_device_key"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    device_id: Mapped[int] = mapped_column(ForeignKey("devices.id", ondelete="CASCADE"))
    key_id: Mapped[int] = mapped_column(BigInteger)  # u32, 1.. per device
    secret_sealed: Mapped[bytes] = mapped_column(LargeBinary)  # AES-GCM nonce + ciphertext + tag
    created_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"), nullable=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class DeviceCalibration(Base):
    """One calibration the device reported (SPEC §4.1) or a coach entered; the history of a
    device is its rows by `recorded_at`."""

    __tablename__ = "device_calibrations"
    __table_args__ = (Index("ix_device_calibrations_device", "device_id", "calibration_id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    device_id: Mapped[int] = mapped_column(ForeignKey("devices.id", ondelete="CASCADE"))
    calibration_id: Mapped[int] = mapped_column(BigInteger)  # u32 (SPEC §4.1)
    values: Mapped[dict] = mapped_column(JSON)  # the spec's calibration block, integer counts
    source: Mapped[str] = mapped_column(String(20), default="capture")  # capture | manual
    notes: Mapped[str] = mapped_column(Text, default="")
    recorded_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class TrainingSession(Base):
    __tablename__ = "training_sessions"

    id: Mapped[int] = mapped_column(primary_key=True)
    squad_id: Mapped[int] = mapped_column(ForeignKey("squads.id", ondelete="CASCADE"), index=True)
    date: Mapped[dt.date] = mapped_column(Date)
    place: Mapped[str] = mapped_column(String(200), default="")
    notes: Mapped[str] = mapped_column(Text, default="")
    is_demo: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class Throw(Base):
    __tablename__ = "throws"
    __table_args__ = (
        # Covers the trend and squad queries: they never touch the table rows.
        Index("ix_throws_athlete_time", "athlete_id", "captured_unix_ms", "peak_speed_mps", "implement_kg", "id"),
        Index("ix_throws_session", "session_id"),
    )

    id: Mapped[uuid.UUID] = mapped_column(Uuid, primary_key=True)  # client-generated
    athlete_id: Mapped[int] = mapped_column(ForeignKey("athletes.id", ondelete="CASCADE"))
    device_id: Mapped[int | None] = mapped_column(
        ForeignKey("devices.id", ondelete="SET NULL"), nullable=True, index=True
    )
    session_id: Mapped[int | None] = mapped_column(
        ForeignKey("training_sessions.id", ondelete="SET NULL"), nullable=True
    )
    uploaded_by: Mapped[int | None] = mapped_column(
        ForeignKey("users.id", ondelete="SET NULL"), nullable=True
    )
    captured_at: Mapped[dt.datetime] = mapped_column(UTCDateTime)
    # The same instant as an integer (kept in step by `_sync_unix_ms`): trend and squad queries
    # filter, sort and fit on it without parsing a datetime per row.
    captured_unix_ms: Mapped[int] = mapped_column(BigInteger)
    uploaded_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    implement_kg: Mapped[float] = mapped_column(Float)
    measured_distance_m: Mapped[float | None] = mapped_column(Float, nullable=True)
    notes: Mapped[str] = mapped_column(Text, default="")
    # The coach's labels ("wind", "new technique"): a short list, filtered in the browser.
    tags: Mapped[list] = mapped_column(JSON, default=list, server_default="[]")
    is_demo: Mapped[bool] = mapped_column(Boolean, default=False)
    # From the web app's simulated device (its capture header carries SPEC 4.1's reserved
    # device_id): shown with a badge and never in bests, trends or the leaderboard.
    simulated: Mapped[bool] = mapped_column(Boolean, default=False, server_default=sa_false())
    # --- signed captures (issue 24 row 11, SPEC 13) ---
    # verified: its device signed it with the key the server holds; unsigned: no signature (the
    # thesis device, files, older firmware); simulated; unknown_key: a signature the server has
    # no key for; before_signing: stored before revision 0010. Only "verified" counts, unless
    # include_unverified (crud/summaries.COUNTED). That is true unless the writer says otherwise:
    # the upload path sets it false for an athlete's upload, true for a coach's (who can change it).
    verification: Mapped[str] = mapped_column(String(16), default="unsigned", server_default="unsigned")
    signature_key_id: Mapped[int | None] = mapped_column(BigInteger, nullable=True)  # u32
    include_unverified: Mapped[bool] = mapped_column(Boolean, default=True, server_default=sa_true())
    # --- end signed captures ---
    # What the capture was
    capture_id: Mapped[int] = mapped_column(Integer, default=0)
    sensor_model: Mapped[str] = mapped_column(String(20), default="")
    firmware: Mapped[str] = mapped_column(String(20), default="")
    sample_count: Mapped[int] = mapped_column(Integer, default=0)
    sample_rate_hz: Mapped[float] = mapped_column(Float, default=0.0)
    crc32: Mapped[int] = mapped_column(BigInteger, default=0)  # u32 does not fit PG INTEGER
    # The server's result
    pipeline_version: Mapped[str] = mapped_column(String(40), default="")
    processed_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime, nullable=True)
    peak_speed_mps: Mapped[float] = mapped_column(Float)
    peak_time_s: Mapped[float] = mapped_column(Float, default=0.0)
    release_height_m: Mapped[float | None] = mapped_column(Float, nullable=True)
    release_angle_deg: Mapped[float | None] = mapped_column(Float, nullable=True)
    clipped_ms: Mapped[float] = mapped_column(Float, default=0.0)
    flags: Mapped[list] = mapped_column(JSON, default=list)
    device_peak_speed_mps: Mapped[float | None] = mapped_column(Float, nullable=True)
    # Where the true peak may lie, and whether clipped samples were reconstructed (moladis-1.5);
    # NULL on rows a pipeline before 1.5 computed, until they are reprocessed.
    peak_speed_low_mps: Mapped[float | None] = mapped_column(Float, nullable=True)
    peak_speed_high_mps: Mapped[float | None] = mapped_column(Float, nullable=True)
    peak_speed_reconstructed: Mapped[bool | None] = mapped_column(Boolean, nullable=True)
    # "highg" when the high-g add-on measured where the IMU clipped, else "imu" (issue 14);
    # NULL until reprocessed.
    accel_source: Mapped[str | None] = mapped_column(String(8), nullable=True)

    # The database cascades the delete to throw_data; the ORM never loads the blobs to do it.
    data: Mapped[ThrowData] = relationship(lazy="raise", cascade="all, delete-orphan", uselist=False,
                                           passive_deletes=True)


def unix_ms(when: dt.datetime) -> int:
    return round(when.timestamp() * 1000)


@event.listens_for(Throw.captured_at, "set", retval=False)
def _sync_unix_ms(target: Throw, value: dt.datetime, _old, _initiator) -> None:  # noqa: ANN001
    target.captured_unix_ms = unix_ms(value)


class ThrowData(Base):
    """Everything needed to recompute a throw, and the arrays its detail view shows.

    Array blobs are little-endian numpy buffers (shapes in the column comments; the integer ones
    are the spec's 2-byte fields, see crud/throws.py) so a 6 s capture stays ~200 kB instead of
    megabytes of JSON.
    """

    __tablename__ = "throw_data"

    throw_id: Mapped[uuid.UUID] = mapped_column(
        ForeignKey("throws.id", ondelete="CASCADE"), primary_key=True
    )
    capture_log: Mapped[bytes] = mapped_column(LargeBinary)  # exactly as uploaded
    header: Mapped[dict] = mapped_column(JSON)  # canonical header (SPEC §9)
    raw_columns: Mapped[int] = mapped_column(Integer)  # 7 or 10 (with magnetometer)
    raw_samples: Mapped[bytes] = mapped_column(LargeBinary)  # 2-byte words (n, raw_columns), SPEC §9 "raw"
    device_trajectory: Mapped[bytes] = mapped_column(LargeBinary)  # 2-byte words (m, 7), SPEC §9 "trajectory"
    server_trajectory: Mapped[bytes] = mapped_column(LargeBinary)  # float32 (n, 8): t, xyz, vxyz, speed
    pipeline_version: Mapped[str] = mapped_column(String(40))


class _SummaryColumns:
    """What a summary cell holds about the counted throws it covers (crud/summaries.py keeps
    it, in the transaction of every write of a throw). Everything a trend, a best or the squad
    board shows is combined from these: counts and sums add, bests and minima compare, and the
    speed histogram (uint32 counts of HIST_BIN_MPS-wide bins from `hist_first_bin`) gives the
    quartiles. Times are days since SUMMARY_EPOCH_MS, so the slope sums keep their precision."""

    throw_count: Mapped[int] = mapped_column(Integer)
    speed_sum_mps: Mapped[float] = mapped_column(Float)
    speed_min_mps: Mapped[float] = mapped_column(Float)
    # The best throw of the cell (the earliest on a tie) and what its row says about it.
    best_mps: Mapped[float] = mapped_column(Float)
    best_throw_id: Mapped[uuid.UUID] = mapped_column(Uuid)
    best_unix_ms: Mapped[int] = mapped_column(BigInteger)
    best_low_mps: Mapped[float | None] = mapped_column(Float, nullable=True)
    best_high_mps: Mapped[float | None] = mapped_column(Float, nullable=True)
    best_accel_source: Mapped[str | None] = mapped_column(String(8), nullable=True)
    # Least-squares sums of speed over time (t in days since SUMMARY_EPOCH_MS).
    t_sum_d: Mapped[float] = mapped_column(Float)
    t2_sum_d2: Mapped[float] = mapped_column(Float)
    tv_sum_d_mps: Mapped[float] = mapped_column(Float)
    first_unix_ms: Mapped[int] = mapped_column(BigInteger)
    last_unix_ms: Mapped[int] = mapped_column(BigInteger)
    hist_first_bin: Mapped[int] = mapped_column(Integer)
    hist_counts: Mapped[bytes] = mapped_column(LargeBinary)


class AthleteDaySummary(_SummaryColumns, Base):
    """One athlete's counted throws of one UTC day with one implement and one peak source
    ("imu", "highg", "reconstructed", "unknown": see crud/summaries.peak_source). Trends and
    date-filtered views read these: their number grows with training days, not with throws."""

    __tablename__ = "athlete_day_summaries"
    # A trend's per-day list reads these columns alone: an index-only scan, not the cells with
    # their histograms (6.4 -> 2.7 ms at 10,000 throws per athlete on SQLite).
    __table_args__ = (Index("ix_day_summaries_totals", "athlete_id", "day", "implement_g", "source", "throw_count",
                            "speed_sum_mps", "best_mps"),)

    athlete_id: Mapped[int] = mapped_column(ForeignKey("athletes.id", ondelete="CASCADE"), primary_key=True)
    day: Mapped[int] = mapped_column(Integer, primary_key=True)  # days since 1970-01-01 (UTC)
    implement_g: Mapped[int] = mapped_column(Integer, primary_key=True)
    source: Mapped[str] = mapped_column(String(16), primary_key=True)


class AthleteMonthSummary(_SummaryColumns, Base):
    """The day cells of one calendar month (UTC) combined (issue 25): a date-ranged board or
    trend reads whole months here and only the days of a partial month at either end from
    the day cells, so it reads ~12 cells a year per (implement, source) and not one a day; the
    all-time cells are combined from these too."""

    __tablename__ = "athlete_month_summaries"

    athlete_id: Mapped[int] = mapped_column(ForeignKey("athletes.id", ondelete="CASCADE"), primary_key=True)
    month: Mapped[int] = mapped_column(Integer, primary_key=True)  # months since 1970-01 (UTC)
    implement_g: Mapped[int] = mapped_column(Integer, primary_key=True)
    source: Mapped[str] = mapped_column(String(16), primary_key=True)


class AthleteDayTotal(Base):
    """A trend's per-day line, ready to read (issue 25 round 3): one athlete's counted throws of
    one UTC day, with one implement or all (`implement_g` 0), of every peak source or of the
    measured ones only. Kept from the day cells with them (crud/summaries.py). A trend read its
    per-day list by adding up the day cells of each day (up to 12 a day: implement x source),
    which grew with the throws per day; this reads one row a day, whatever the filter."""

    __tablename__ = "athlete_day_totals"

    athlete_id: Mapped[int] = mapped_column(ForeignKey("athletes.id", ondelete="CASCADE"), primary_key=True)
    implement_g: Mapped[int] = mapped_column(Integer, primary_key=True)  # 0: every implement
    measured_only: Mapped[bool] = mapped_column(Boolean, primary_key=True)
    day: Mapped[int] = mapped_column(Integer, primary_key=True)  # days since 1970-01-01 (UTC)
    throw_count: Mapped[int] = mapped_column(Integer)
    speed_sum_mps: Mapped[float] = mapped_column(Float)
    best_mps: Mapped[float] = mapped_column(Float)


class AthleteSummary(_SummaryColumns, Base):
    """One athlete's counted throws of all time with one implement and one peak source: the
    squad board, per-implement bests and the measured/reconstructed split read a few of these."""

    __tablename__ = "athlete_summaries"

    athlete_id: Mapped[int] = mapped_column(ForeignKey("athletes.id", ondelete="CASCADE"), primary_key=True)
    implement_g: Mapped[int] = mapped_column(Integer, primary_key=True)
    source: Mapped[str] = mapped_column(String(16), primary_key=True)


class ThrowMedia(Base):
    """The video clip of a throw (issue 21). The bytes live in the media store under
    `storage_key`; this row says where, what they are and how the clip sits on the capture's
    time axis: capture time (s from the first sample) = clip time + `offset_s`."""

    __tablename__ = "throw_media"

    throw_id: Mapped[uuid.UUID] = mapped_column(
        ForeignKey("throws.id", ondelete="CASCADE"), primary_key=True
    )
    storage_key: Mapped[str] = mapped_column(String(200))
    content_type: Mapped[str] = mapped_column(String(40))
    size_bytes: Mapped[int] = mapped_column(BigInteger)
    sha256: Mapped[str] = mapped_column(String(64))
    offset_s: Mapped[float] = mapped_column(Float)
    duration_s: Mapped[float] = mapped_column(Float)
    width: Mapped[int] = mapped_column(Integer, default=0)
    height: Mapped[int] = mapped_column(Integer, default=0)
    frame_rate_hz: Mapped[float] = mapped_column(Float, default=0.0)
    # How the two clocks were tied: "set_time" (the device's start_unix_ms against the camera's
    # frame clock) or "status_arrival" (the capturing notification's arrival, when the device
    # clock was never set).
    sync_method: Mapped[str] = mapped_column(String(20), default="set_time")
    uploaded_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"), nullable=True)
    uploaded_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)




# Registers the summaries' after_flush hook wherever the models are used (import last: it reads
# the classes above).
from moladis.app.crud import summaries as _summaries  # noqa: E402, F401
