"""Request and response bodies, a family per entity (Create / Update / Public)."""

from __future__ import annotations

import datetime as dt
import uuid
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, StringConstraints

RoleName = Literal["coach", "athlete", "admin"]
# A row id in a request body: what fits PostgreSQL's INTEGER (api/deps.py MAX_DB_ID).
DbId = Annotated[int, Field(ge=1, le=2**31 - 1)]


class ORM(BaseModel):
    model_config = ConfigDict(from_attributes=True)


# --- auth and users -------------------------------------------------------------------------
class Token(BaseModel):
    access_token: str
    token_type: Literal["bearer"] = "bearer"
    expires_in_s: int


class UserCreate(BaseModel):
    email: str = Field(min_length=3, max_length=320, pattern=r"^[^@\s]+@[^@\s]+$")
    password: str = Field(min_length=8, max_length=200)
    role: RoleName
    full_name: str = Field(default="", max_length=200)
    athlete_id: int | None = Field(default=None, ge=1, le=2**31 - 1, description=(
        "an athlete of the caller's, not linked to a login yet, to link the new login to (the answer "
        "does not say whether the email had an account, so it names no user id to link later)"))


class UserCreateAccepted(BaseModel):
    detail: str


class UserUpdate(BaseModel):
    is_active: bool | None = None
    full_name: str | None = Field(default=None, max_length=200)


class UserPublic(ORM):
    id: int
    email: str
    role: RoleName
    full_name: str
    is_active: bool
    is_demo: bool
    athlete_id: int | None = None  # the athlete record linked to this login, if any


# --- squads, athletes, sessions ---------------------------------------------------------------
class SquadCreate(BaseModel):
    name: str = Field(min_length=1, max_length=200)
    coach_id: DbId | None = None  # admins only; a coach always owns what they create
    athletes_see_leaderboard: bool = False


class SquadUpdate(BaseModel):
    name: str | None = Field(default=None, min_length=1, max_length=200)
    athletes_see_leaderboard: bool | None = None


class SquadPublic(ORM):
    id: int
    name: str
    coach_id: int
    athletes_see_leaderboard: bool = Field(description="the squad's athletes may read the squad comparison")
    is_demo: bool
    created_at: dt.datetime


class AthleteCreate(BaseModel):
    squad_id: DbId
    name: str = Field(min_length=1, max_length=200)
    birth_year: int | None = Field(default=None, ge=1900, le=2100)
    user_id: DbId | None = None
    standing_wrist_height_m: float | None = Field(default=None, ge=0.3, le=2.5, description="wrist height standing, arm hanging; optional")


class AthleteUpdate(BaseModel):
    squad_id: DbId | None = None
    name: str | None = Field(default=None, min_length=1, max_length=200)
    birth_year: int | None = Field(default=None, ge=1900, le=2100)
    user_id: DbId | None = None
    standing_wrist_height_m: float | None = Field(default=None, ge=0.3, le=2.5, description="wrist height standing, arm hanging; optional")


class AthletePublic(ORM):
    id: int
    squad_id: int
    name: str
    birth_year: int | None
    user_id: int | None
    standing_wrist_height_m: float | None
    is_demo: bool
    created_at: dt.datetime


class SessionCreate(BaseModel):
    squad_id: DbId
    date: dt.date
    place: str = Field(default="", max_length=200)
    notes: str = Field(default="", max_length=5000)


class SessionUpdate(BaseModel):
    date: dt.date | None = None
    place: str | None = Field(default=None, max_length=200)
    notes: str | None = Field(default=None, max_length=5000)


class SessionPublic(ORM):
    id: int
    squad_id: int
    date: dt.date
    place: str
    notes: str
    is_demo: bool
    created_at: dt.datetime


# --- devices ---------------------------------------------------------------------------------
BleId = Field(pattern=r"^[0-9a-f]{12}$", description="BLE address, 12 lowercase hex digits")


class DeviceCreate(BaseModel):
    ble_id: str = BleId
    name: str = Field(default="", max_length=200)
    firmware: str = Field(default="", max_length=20)
    sensor_model: str = Field(default="", max_length=20)


class DeviceUpdate(BaseModel):
    name: str | None = Field(default=None, max_length=200)
    firmware: str | None = Field(default=None, max_length=20)
    sensor_model: str | None = Field(default=None, max_length=20)


class DevicePublic(ORM):
    id: int
    ble_id: str
    owner_id: int
    name: str
    firmware: str
    sensor_model: str
    is_demo: bool
    created_at: dt.datetime
    registered: bool = Field(description="false: first seen in an athlete's upload, not registered by a coach yet "
                                         "(the first coach to register its id takes it)")


class DeviceKeyCreate(BaseModel):
    """A signing secret the coach's page generated for a device (SPEC 13.1); never returned."""

    secret_hex: str = Field(min_length=64, max_length=64, pattern=r"^[0-9a-fA-F]{64}$",
                            description="32 random bytes (crypto.getRandomValues), 64 hex digits")


class DeviceKeyPublic(ORM):
    device_id: int
    key_id: int = Field(description="write it to the device with the secret: set_secret(key_id, secret), SPEC 13.1")
    created_at: dt.datetime


class CalibrationValues(BaseModel):
    """The calibration block of SPEC §4.1, integer counts and ppm."""

    accel_bias: list[int] = Field(min_length=3, max_length=3)
    accel_gain_ppm: list[int] = Field(min_length=3, max_length=3)
    gyro_bias: list[int] = Field(min_length=3, max_length=3)
    gyro_gain_ppm: list[int] = Field(min_length=3, max_length=3)
    mag_hard_iron: list[int] = Field(min_length=3, max_length=3)
    mag_soft_iron_ppm: list[int] = Field(min_length=9, max_length=9)


class CalibrationCreate(BaseModel):
    calibration_id: int = Field(ge=0, le=2**32 - 1, description="u32, as in the capture header (SPEC §4.1)")
    values: CalibrationValues
    notes: str = Field(default="", max_length=2000)


class CalibrationPublic(ORM):
    id: int
    device_id: int
    calibration_id: int
    values: dict
    source: str
    notes: str
    recorded_at: dt.datetime


# --- throws ----------------------------------------------------------------------------------
class ThrowCreate(BaseModel):
    id: uuid.UUID = Field(description="client-generated UUID; sending it again returns the stored throw")
    athlete_id: DbId
    session_id: DbId | None = None
    implement_kg: float = Field(gt=0, le=10)
    measured_distance_m: float | None = Field(default=None, ge=0, le=120)
    notes: str = Field(default="", max_length=5000)
    capture_log_b64: str = Field(min_length=1, description="the capture log (SPEC §5), base64")


Tag = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=40)]


class ThrowUpdate(BaseModel):
    athlete_id: DbId | None = Field(default=None, description="move the throw to another athlete (saved to the wrong one)")
    tags: list[Tag] | None = Field(default=None, max_length=20)
    session_id: DbId | None = None
    implement_kg: float | None = Field(default=None, gt=0, le=10)
    measured_distance_m: float | None = Field(default=None, ge=0, le=120)
    notes: str | None = Field(default=None, max_length=5000)
    include_unverified: bool | None = Field(
        default=None, description="true: a throw its device did not sign counts in bests, trends and the board anyway "
                                  "(the coach vouches for it); false: it does not (issue 24 row 11)")


class ThrowPublic(ORM):
    id: uuid.UUID
    athlete_id: int
    device_id: int | None
    session_id: int | None
    captured_at: dt.datetime
    uploaded_at: dt.datetime
    implement_kg: float
    measured_distance_m: float | None
    notes: str
    tags: list[str]
    is_demo: bool
    simulated: bool = Field(description="from the web app's simulated device (SPEC 4.1's reserved device_id): kept out of bests, trends and the leaderboard")
    verification: Literal["verified", "unsigned", "simulated", "unknown_key", "before_signing"] = Field(
        description="verified: its device signed it with the key the server holds (SPEC 13); the others are unverified")
    include_unverified: bool = Field(
        description="an unverified throw counts in bests, trends and the board only when this is true (a coach's "
                    "own upload, or a coach included it)")
    capture_id: int
    sensor_model: str
    firmware: str
    sample_count: int
    sample_rate_hz: float
    crc32: int
    pipeline_version: str
    peak_speed_mps: float
    peak_time_s: float
    release_height_m: float | None
    release_angle_deg: float | None
    clipped_ms: float
    flags: list[str]
    device_peak_speed_mps: float | None
    peak_speed_low_mps: float | None  # NULL until reprocessed by moladis-1.5
    peak_speed_high_mps: float | None
    peak_speed_reconstructed: bool | None
    accel_source: str | None = Field(default=None, description='"highg": the high-g add-on measured the peak; "imu": the IMU alone')


class FlagPublic(BaseModel):
    code: str
    message: str


class TrajectoryArrays(BaseModel):
    time_s: list[float]
    x_m: list[float]
    y_m: list[float]
    z_m: list[float]
    vx_mps: list[float]
    vy_mps: list[float]
    vz_mps: list[float]
    speed_mps: list[float]


class ThrowDetail(ThrowPublic):
    flag_messages: list[FlagPublic]
    server_trajectory: TrajectoryArrays
    device_trajectory: TrajectoryArrays | None


class ReprocessFailure(BaseModel):
    throw_id: uuid.UUID
    code: str = Field(description="the codec's or the pipeline's error code")
    detail: str
class DemoLogin(BaseModel):
    email: str
    password: str
    role: str


class DemoLogins(BaseModel):
    logins: list[DemoLogin]


class BulkDelete(BaseModel):
    throw_ids: list[uuid.UUID] = Field(min_length=1, max_length=1000)


class BulkDeleteResult(BaseModel):
    deleted: int


class ReprocessResult(BaseModel):
    reprocessed: int
    pipeline_version: str
    failed: list[ReprocessFailure] = Field(
        default_factory=list, description="throws that could not be recomputed: they keep the result they had")


# --- trends and squads -----------------------------------------------------------------------
class ThrowPoint(BaseModel):
    throw_id: uuid.UUID
    captured_at: dt.datetime
    implement_kg: float
    peak_speed_mps: float
    peak_speed_low_mps: float | None  # NULL until reprocessed by moladis-1.5
    peak_speed_high_mps: float | None
    peak_speed_reconstructed: bool | None
    accel_source: str | None = Field(default=None, description='"highg": the high-g add-on measured the peak; "imu": the IMU alone')


class DayPoint(BaseModel):
    date: dt.date
    count: int
    best_peak_speed_mps: float
    mean_peak_speed_mps: float


class ImplementStats(BaseModel):
    implement_kg: float
    count: int
    best_peak_speed_mps: float
    mean_peak_speed_mps: float
    measured_count: int = Field(description="throws whose peak was measured (nothing clipped, or the high-g add-on)")
    reconstructed_count: int = Field(description="throws whose peak was reconstructed from a clipped IMU (a range)")
    best: ThrowPoint = Field(description="the best throw with this implement (its interval says if it is reconstructed)")
    best_measured: ThrowPoint | None = Field(description="the best throw with this implement whose peak was measured")


class AthleteTrends(BaseModel):
    athlete_id: int
    count: int
    rolling_n: int
    personal_best: ThrowPoint | None
    per_throw: list[ThrowPoint] = Field(description="the latest max_throws throws under the filters, oldest first "
                                        "(count is all of them; per_day and by_implement cover all)")
    rolling_best_mps: list[float] = Field(description="best of the last rolling_n throws, aligned with per_throw")
    per_day: list[DayPoint]
    by_implement: list[ImplementStats]


class AthleteDistribution(BaseModel):
    athlete_id: int
    name: str
    count: int
    best_peak_speed_mps: float | None
    mean_peak_speed_mps: float | None
    min_peak_speed_mps: float | None
    p25_peak_speed_mps: float | None
    median_peak_speed_mps: float | None
    p75_peak_speed_mps: float | None
    max_peak_speed_mps: float | None
    trend_slope_mps_per_day: float | None


class LeaderboardEntry(BaseModel):
    rank: int
    athlete_id: int
    name: str
    best_peak_speed_mps: float
    best_throw_id: uuid.UUID
    peak_speed_low_mps: float | None  # NULL until reprocessed by moladis-1.5
    peak_speed_high_mps: float | None
    peak_speed_reconstructed: bool | None
    accel_source: str | None = Field(default=None, description='"highg": the high-g add-on measured the peak; "imu": the IMU alone')


class SquadComparison(BaseModel):
    squad_id: int
    athletes: list[AthleteDistribution]
    leaderboard: list[LeaderboardEntry]


class FieldError(BaseModel):
    loc: list[str | int]
    msg: str
    type: str


class ErrorPublic(BaseModel):
    """Every error body: a short message; a rejected capture log adds the codec's `code` and
    byte `offset`; invalid fields add `errors`."""

    detail: str
    code: str | None = None
    offset: int | None = None
    errors: list[FieldError] | None = None


class Health(BaseModel):
    status: Literal["ok"]
    database: str
    pipeline_version: str
    version: str


class VideoPublic(ORM):
    """A throw's clip: capture time (s from the first sample) = clip time + `offset_s`."""

    throw_id: uuid.UUID
    content_type: str
    size_bytes: int
    sha256: str
    offset_s: float
    duration_s: float
    width: int
    height: int
    frame_rate_hz: float
    sync_method: str
    uploaded_at: dt.datetime
