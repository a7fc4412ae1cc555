"""Throws: upload (decode, check, process, store in one transaction), listing, reprocessing.

Routes never parse bytes: the codec (moladis.frames) decodes, the pipeline
(moladis.kinematics) computes, and this module stores. Processing runs before the write
transaction opens, so a slow pipeline never holds database locks.
"""

from __future__ import annotations

import base64
import binascii
import datetime as dt
import math
import uuid
from dataclasses import dataclass

import numpy as np
from sqlalchemy import Select, bindparam, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app import schemas
from moladis.app.crud import access, device_keys, run_lock, summaries
from moladis.app.crud.bounds import check_capture, check_log_size, check_result
from moladis.app.crud.devices import upsert_capture_device
from moladis.app.crud.end_anchored import process_end_anchored
from moladis.app.crud.errors import CaptureLogError, ConflictError, InvalidError, NotFoundError
from moladis.app.crud.fastsql import Prebuilt, attach, read_only, rows_together, run_together
from moladis.app.models import Athlete, Role, Throw, ThrowData, TrainingSession, User, unix_ms, utcnow
from moladis.frames import FrameError, decode_capture_log, session_to_imu
from moladis.frames.imu import raw_counts
from moladis.frames import Session as CaptureSession
from moladis.kinematics import PIPELINE_VERSION, KinematicsResult, process_imu

ID_TAKEN = "Throw id is already used by a different capture"
# SPEC 4.1: the device_id the web app's simulated device writes. All ones is no BLE address a
# real device can have (the Core spec forbids it for a random static address; no OUI is all ones).
SIMULATED_DEVICE_ID = "ffffffffffff"
TRAJ_COLUMNS = ("time_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "speed_mps")


@dataclass
class Processed:
    """A decoded and processed capture, ready to store."""

    session: CaptureSession
    result: KinematicsResult
    pipeline_version: str


def _finite(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(float(value)) else float(value)


def decode_b64(text: str) -> bytes:
    try:
        return base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError):
        raise CaptureLogError("capture_log_b64 is not valid base64", code="bad_base64", offset=0) from None


def decode_and_process(log: bytes) -> Processed:
    check_log_size(log)  # before decoding: its cost grows with the log
    try:
        session = decode_capture_log(log)
    except FrameError as exc:
        raise CaptureLogError(f"Capture log rejected: {exc.detail}", code=exc.code, offset=exc.offset) from None
    if session.header.end_anchored:  # SPEC 4.7: run from the closing still, stored forward
        return process_end_anchored(session, process_session)
    return process_session(session)


def process_session(session: CaptureSession) -> Processed:
    """Checked before and after the pipeline (crud/bounds.py): what cannot be a real throw is a
    CaptureLogError (422 with a code), never a stored row and never a 500."""
    header = session.header
    check_capture(session)
    try:
        with np.errstate(all="ignore"):  # a blow-up shows as a non-finite result, checked below
            result = process_imu(
                session_to_imu(session),
                accel_range_g=float(header.accel_range_g),
                gyro_range_dps=float(header.gyro_range_dps),
                # The add-on's own full scale (SPEC 4.5): an H3LIS331DL at +-100 g saturates there.
                **({} if header.highg is None else {"highg_range_g": float(header.highg.range_g)}),
            )
    except (ValueError, ArithmeticError, IndexError, np.linalg.LinAlgError) as exc:
        raise CaptureLogError(f"Capture rejected: the pipeline could not process it: {exc}",
                              code="unprocessable", offset=0) from None
    check_result(result)
    return Processed(session=session, result=result, pipeline_version=PIPELINE_VERSION)


# --- array blobs -----------------------------------------------------------------------------
def pack_raw(session: CaptureSession) -> tuple[int, bytes]:
    """Raw samples as little-endian 2-byte words (n, 7 or 10): dt_us as u16, counts as i16."""
    cols = 10 if session.header.has_mag else 7
    # From the decoder's wire bytes when it kept them (frames.imu.raw_counts): the same numbers
    # as np.asarray(session.raw), without 2,856 tuples of Python ints (~2.5 ms of an upload).
    arr = raw_counts(session) if session.decoded_raw is not None else np.asarray(
        session.raw, dtype=np.int64).reshape(-1, cols)
    return cols, arr.astype(np.uint16).astype("<u2").tobytes()  # two's complement keeps i16 exact


def _unpack_words(blob: bytes, cols: int, unsigned_col: int) -> np.ndarray:
    words = np.frombuffer(blob, dtype="<u2").reshape(-1, cols)
    out = words.view("<i2").astype(np.int64)
    out[:, unsigned_col] = words[:, unsigned_col]
    return out


def raw_array(data: ThrowData) -> np.ndarray:
    return _unpack_words(data.raw_samples, data.raw_columns, 0)


def unpack_raw(data: ThrowData) -> list[tuple[int, ...]]:
    return [tuple(row) for row in raw_array(data).tolist()]


def pack_device_trajectory(session: CaptureSession) -> bytes:
    """Device trajectory as 2-byte words (m, 7): mm and mm/s as i16, speed_mmps as u16."""
    return np.asarray(session.trajectory, dtype=np.int64).reshape(-1, 7).astype(np.uint16).astype("<u2").tobytes()


def pack_server_trajectory(result: KinematicsResult) -> bytes:
    arr = np.column_stack(
        [result.time_s, result.position_m, result.velocity_mps, result.speed_mps]
    ).astype("<f4")
    return arr.tobytes()


def server_arrays(data: ThrowData) -> np.ndarray:
    return np.frombuffer(data.server_trajectory, dtype="<f4").reshape(-1, len(TRAJ_COLUMNS))


def device_arrays(data: ThrowData) -> np.ndarray | None:
    """The device trajectory in SI units, timed by its raw samples (SPEC §4.3: sample i*stride)."""
    traj = _unpack_words(data.device_trajectory, 7, 6)
    stride = int(data.header.get("traj_stride", 0))
    if len(traj) == 0 or stride == 0:
        return None
    raw = raw_array(data)
    raw_time_s = np.cumsum(raw[:, 0].astype(np.float64)) * 1e-6
    index = np.minimum(np.arange(len(traj)) * stride, len(raw_time_s) - 1)
    out = np.empty((len(traj), 8), dtype=np.float64)
    out[:, 0] = raw_time_s[index]
    out[:, 1:] = traj.astype(np.float64) * 1e-3
    return out


# --- upload ----------------------------------------------------------------------------------
def _apply_result(throw: Throw, data: ThrowData, processed: Processed) -> None:
    r = processed.result
    throw.pipeline_version = processed.pipeline_version
    throw.processed_at = utcnow()
    throw.peak_speed_mps = float(r.peak_speed_mps)
    throw.peak_time_s = float(r.peak_time_s)
    throw.release_height_m = _finite(r.release_height_m)
    throw.release_angle_deg = _finite(r.release_angle_deg)
    throw.clipped_ms = float(r.clipped_ms)
    throw.peak_speed_low_mps = _finite(r.peak_speed_low_mps)
    throw.peak_speed_high_mps = _finite(r.peak_speed_high_mps)
    throw.peak_speed_reconstructed = bool(r.peak_speed_reconstructed)
    throw.accel_source = r.accel_source
    throw.flags = list(r.flags)
    data.server_trajectory = pack_server_trajectory(r)
    data.pipeline_version = processed.pipeline_version


def _same_upload(existing: Throw, db: Session, payload: schemas.ThrowCreate, log: bytes) -> bool:
    stored = db.scalar(select(ThrowData.capture_log).where(ThrowData.throw_id == existing.id))
    return existing.athlete_id == payload.athlete_id and stored == log


# Whether a throw id is stored, built once (crud/fastsql.py): an ORM get of a missing row cost
# ~1 ms of every upload's CPU (issue 25 round 4).
_ID_TAKEN = Prebuilt(select(Throw.id).where(Throw.id == bindparam("throw_id")))


def _existing(db: Session, *, user: User, payload: schemas.ThrowCreate, log: bytes) -> Throw | None:
    """The stored throw for a repeated UUID; a UUID taken by a different capture is a conflict,
    in the same words whether or not that capture is the caller's (no probing of ids)."""
    if not _ID_TAKEN.raw(db.connection(), throw_id=payload.id):  # a new id: the usual case, one cheap read
        return None
    try:
        visible = access.get_throw(db, user=user, throw_id=payload.id)
    except NotFoundError:
        raise ConflictError(ID_TAKEN) from None
    if not _same_upload(visible, db, payload, log):
        raise ConflictError(ID_TAKEN)
    return visible


def create_throw(db: Session, *, user: User, payload: schemas.ThrowCreate,
                 secret_key: str | None = None) -> tuple[Throw, bool]:
    """Store an upload; returns (throw, created). Idempotent on `payload.id`, also when two
    uploads of the same UUID race: the primary key decides, the loser returns the winner's row.
    `secret_key` (the install's) opens the device keys that check signed captures (SPEC 13);
    without it a signed capture is stored as unknown_key."""
    log = decode_b64(payload.capture_log_b64)
    # Only reads (fastsql.read_only: on PostgreSQL no BEGIN/COMMIT round trips), and the read
    # transaction ended before the pipeline: it is tens of ms of CPU (seconds with many uploads
    # in flight), and a pooled connection held through it is one the other requests wait for
    # until the pool timeout (503). A concurrent upload of the same id is caught at insert.
    with read_only(db) as conn:
        # Whether the id is taken and the athlete, in one round trip on PostgreSQL (issue 25
        # round 11); a taken id is still answered first (409 or the stored throw, never a 404).
        athlete_read = access.visible_read(Athlete, user=user, row_id=payload.athlete_id)
        taken, athlete_rows = rows_together(conn, (_ID_TAKEN, {"throw_id": payload.id}), athlete_read)
        if taken:
            found = _existing(db, user=user, payload=payload, log=log)
            if found is not None:
                return found, False
        athlete = access.visible_from(db, Athlete, athlete_read[0], athlete_rows, "Athlete not found")
        if payload.session_id is not None:
            _check_session(db, user=user, athlete=athlete, session_id=payload.session_id)
    # commit, not rollback: nothing was written, and the loaded rows stay loaded (no expiry).
    db.commit()
    processed = decode_and_process(log)  # outside any write: nothing is stored if it fails
    # A signature that does not match is refused here, before the write (SPEC 13.4).
    verification = device_keys.verdict(db, capture=processed.session, secret_key=secret_key)
    for attempt in range(3):
        try:
            throw = _insert(db, user=user, payload=payload, log=log, processed=processed,
                            verification=verification)
            return throw, True
        except IntegrityError:
            db.rollback()
            found = _existing(db, user=user, payload=payload, log=log)
            if found is not None:
                return found, False
            if attempt == 2:
                raise
            # otherwise a concurrent first upload from the same device registered it: retry
    raise AssertionError("unreachable")


def _check_session(db: Session, *, user: User, athlete: Athlete, session_id: int) -> None:
    try:
        session = access.get_session(db, user=user, session_id=session_id)
    except NotFoundError:
        raise InvalidError(f"session_id {session_id} is not a session you can see") from None
    if session.squad_id != athlete.squad_id:
        raise InvalidError("The session belongs to another squad than the athlete")


def _insert(db: Session, *, user: User, payload: schemas.ThrowCreate, log: bytes, processed: Processed,
            verification: tuple[str, int | None]) -> Throw:
    return store_throw(
        db, user=user, throw_id=payload.id, athlete_id=payload.athlete_id, session_id=payload.session_id,
        implement_kg=payload.implement_kg, measured_distance_m=payload.measured_distance_m, notes=payload.notes,
        log=log, processed=processed, verification=verification,
    )


def store_throw(
    db: Session,
    *,
    user: User,
    throw_id: uuid.UUID,
    athlete_id: int,
    session_id: int | None,
    implement_kg: float,
    measured_distance_m: float | None,
    notes: str,
    log: bytes,
    processed: Processed,
    is_demo: bool = False,
    commit: bool = True,
    verification: tuple[str, int | None] = (device_keys.UNSIGNED, None),
) -> Throw:
    """Insert a throw and its data (and register its device) in the caller's transaction.
    `verification`: device_keys.verdict's answer. An unverified capture counts only when the
    uploader is a coach or admin (uploading it is the coach including it; PATCH can undo that),
    never when an athlete sends it (issue 24 row 11: athletes could top the board with a file)."""
    header = processed.session.header
    # The simulated device is in every browser, nobody's to register: its throws name no device.
    simulated = header.device_id == SIMULATED_DEVICE_ID
    device = None if simulated else upsert_capture_device(db, user=user, header=header, athlete_id=athlete_id)
    throw, data = build_throw_rows(
        uploader_id=user.id, device_id=device.id if device is not None else None, throw_id=throw_id, athlete_id=athlete_id,
        session_id=session_id, implement_kg=implement_kg, measured_distance_m=measured_distance_m,
        notes=notes, log=log, processed=processed, is_demo=is_demo,
        verification=verification, include_unverified=user.role != Role.athlete,
    )
    throw = _insert_rows(db, throw, data)
    if commit:
        db.commit()
    return throw


def _insert_statement(table) -> Prebuilt:  # noqa: ANN001
    return Prebuilt(table.insert().values({c: bindparam("v_" + c.key, type_=c.type) for c in table.columns}))


# The two INSERTs of an upload, built once (crud/fastsql.py): the ORM's unit of work (dependency
# sort, per-attribute history, the flush events) cost more CPU than sending the rows (issue 25
# round 8, bench_split.py).
_INSERT_THROW, _INSERT_DATA = _insert_statement(Throw.__table__), _insert_statement(ThrowData.__table__)


def _row_values(obj: object, table) -> dict:  # noqa: ANN001
    """Every column of `obj`'s row, its Python-side default where the object holds none (what the
    ORM's INSERT would have sent)."""
    values = {}
    for column in table.columns:
        value = obj.__dict__.get(column.key)
        if value is None and column.default is not None:
            value = column.default.arg(None) if column.default.is_callable else column.default.arg
        values[column.key] = value
    return values


def _insert_rows(db: Session, throw: Throw, data: ThrowData) -> Throw:
    """The throw, then its data (a duplicate UUID fails on the first; the second is not run),
    as Core INSERTs in the session's transaction; the summaries are told as the ORM's flush
    would have (summaries.note_inserted). Returns the throw as a persistent instance of `db`
    holding the stored values, as after a flush: a later change of it flushes as an UPDATE."""
    conn = db.connection()
    values = _row_values(throw, Throw.__table__)
    # On PostgreSQL both in one pipeline, one round trip, not two (issue 25 round 11: the wait
    # on the server was the largest part of the INSERTs' wall). The statements still run in
    # this order, and a failure of either stops the rest and arrives as SQLAlchemy's error.
    run_together(conn, [
        _INSERT_THROW.bound(conn, {"v_" + k: v for k, v in values.items()}),
        _INSERT_DATA.bound(conn, {"v_" + k: v for k, v in _row_values(data, ThrowData.__table__).items()}),
    ])
    stored = attach(db, Throw, tuple(values), tuple(values.values()))
    summaries.note_inserted(db, stored)
    return stored


def build_throw_rows(
    *,
    uploader_id: int,
    device_id: int | None,
    throw_id: uuid.UUID,
    athlete_id: int,
    session_id: int | None,
    implement_kg: float,
    measured_distance_m: float | None,
    notes: str,
    log: bytes,
    processed: Processed,
    is_demo: bool = False,
    packed: PackedSamples | None = None,
    verification: tuple[str, int | None] = (device_keys.UNSIGNED, None),
    include_unverified: bool = True,
) -> tuple[Throw, ThrowData]:
    """The two rows of one throw, not yet added to a session (the demo seed adds many at once,
    and passes `packed` for throws that share one capture's samples)."""
    session = processed.session
    header = session.header
    captured_at = (
        dt.datetime.fromtimestamp(header.start_unix_ms / 1000.0, tz=dt.UTC) if header.start_unix_ms else utcnow()
    )
    device_speeds = [s[6] for s in session.trajectory]
    packed = packed or pack_samples(session)
    throw = Throw(
        id=throw_id,
        athlete_id=athlete_id,
        device_id=device_id,
        session_id=session_id,
        uploaded_by=uploader_id,
        captured_at=captured_at,
        implement_kg=implement_kg,
        measured_distance_m=measured_distance_m,
        notes=notes,
        is_demo=is_demo,
        simulated=header.device_id == SIMULATED_DEVICE_ID,
        verification=verification[0],
        signature_key_id=verification[1],
        include_unverified=include_unverified,
        capture_id=header.capture_id,
        sensor_model=header.sensor_model,
        firmware=header.firmware,
        sample_count=header.sample_count,
        sample_rate_hz=header.odr_mhz / 1000.0,
        crc32=session.end.crc32 if session.end else 0,
        device_peak_speed_mps=max(device_speeds) / 1000.0 if device_speeds else None,
    )
    data = ThrowData(
        throw_id=throw_id,
        capture_log=log,
        header=header.to_canonical(),
        raw_columns=packed.raw_columns,
        raw_samples=packed.raw_samples,
        device_trajectory=packed.device_trajectory,
    )
    _apply_result(throw, data, processed)
    return throw, data


@dataclass(frozen=True)
class PackedSamples:
    """A capture's samples as the blobs ThrowData stores."""

    raw_columns: int
    raw_samples: bytes
    device_trajectory: bytes


def pack_samples(session: CaptureSession) -> PackedSamples:
    raw_columns, raw_blob = pack_raw(session)
    return PackedSamples(raw_columns, raw_blob, pack_device_trajectory(session))


# --- reading and changing --------------------------------------------------------------------
def throws_query(
    *,
    user: User,
    athlete_id: int | None = None,
    session_id: int | None = None,
    squad_id: int | None = None,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    simulated: bool | None = None,
) -> Select:
    """`simulated`: None every throw, True only the simulated device's, False only real ones."""
    stmt = select(Throw).where(access.throw_filter(user))
    if simulated is not None:
        stmt = stmt.where(Throw.simulated.is_(simulated))
    if athlete_id is not None:
        stmt = stmt.where(Throw.athlete_id == athlete_id)
    if session_id is not None:
        stmt = stmt.where(Throw.session_id == session_id)
    if squad_id is not None:
        stmt = stmt.where(Throw.athlete_id.in_(select(Athlete.id).where(Athlete.squad_id == squad_id)))
    return apply_filters(stmt, date_from=date_from, date_to=date_to, implement_kg=implement_kg)


def apply_filters(
    stmt: Select, *, date_from: dt.date | None, date_to: dt.date | None, implement_kg: float | None,
    measured_only: bool = False,
) -> Select:
    """Date range (inclusive, UTC days), implement mass (to the gram), and `measured_only`: only
    throws whose peak was measured, not reconstructed from a clipped accelerometer (nothing
    clipped, or the high-g add-on measured through it; rows not yet reprocessed are left out)."""
    if measured_only:
        stmt = stmt.where(Throw.peak_speed_reconstructed.is_(False))
    if date_from is not None:
        stmt = stmt.where(Throw.captured_unix_ms >= unix_ms(dt.datetime.combine(date_from, dt.time(), dt.UTC)))
    if date_to is not None and date_to < dt.date.max:  # up to the last day there is: no bound
        end = dt.datetime.combine(date_to + dt.timedelta(days=1), dt.time(), dt.UTC)
        stmt = stmt.where(Throw.captured_unix_ms < unix_ms(end))
    if implement_kg is not None:
        stmt = stmt.where(Throw.implement_kg.between(implement_kg - 0.0005, implement_kg + 0.0005))
    return stmt


def get_data(db: Session, *, throw: Throw) -> ThrowData:
    return db.get(ThrowData, throw.id)


def update_throw(db: Session, *, user: User, throw: Throw, data: schemas.ThrowUpdate) -> Throw:
    athlete = db.get(Athlete, throw.athlete_id)
    access.require_athlete_manager(db, user, athlete)
    fields = data.model_dump(exclude_unset=True)
    if fields.get("athlete_id") is not None and fields["athlete_id"] != throw.athlete_id:
        athlete = _moved_to(db, user=user, throw=throw, athlete_id=fields["athlete_id"], fields=fields)
    if fields.get("session_id") is not None:
        _check_session(db, user=user, athlete=athlete, session_id=fields["session_id"])
    if fields.get("tags") is not None:
        fields["tags"] = list(dict.fromkeys(fields["tags"]))  # same tag twice is one tag; order kept
    for name, value in fields.items():
        if value is None and name in ("implement_kg", "notes", "athlete_id", "tags", "include_unverified"):
            continue  # not nullable: null means "leave as is"
        setattr(throw, name, value)
    db.commit()
    return throw


def _moved_to(db: Session, *, user: User, throw: Throw, athlete_id: int, fields: dict) -> Athlete:
    """The athlete a throw saved to the wrong one moves to: one the user manages too. Its session
    goes with it only if it belongs to the new athlete's squad (a session is a squad's)."""
    try:
        target = access.get_athlete(db, user=user, athlete_id=athlete_id)
    except NotFoundError:
        raise InvalidError(f"athlete_id {athlete_id} is not an athlete you can see") from None
    access.require_athlete_manager(db, user, target)
    if "session_id" not in fields and throw.session_id is not None:
        session = db.get(TrainingSession, throw.session_id)
        if session is not None and session.squad_id != target.squad_id:
            raise InvalidError(
                f"the throw's session {throw.session_id} belongs to another squad than {target.name}'s: "
                "send session_id (one of that squad's sessions, or null) with the move"
            )
    return target


def delete_throw(db: Session, *, user: User, throw: Throw) -> None:
    access.require_athlete_manager(db, user, db.get(Athlete, throw.athlete_id))
    db.delete(throw)
    db.commit()


def delete_throws(db: Session, *, user: User, throw_ids: list[uuid.UUID]) -> int:
    """Delete several throws in one transaction: all of them, or none when one is not visible
    to the user or not theirs to manage (its id named in the error)."""
    wanted = list(dict.fromkeys(throw_ids))
    throws = []
    for throw_id in wanted:
        try:
            throw = access.get_throw(db, user=user, throw_id=throw_id)
        except NotFoundError:
            raise NotFoundError(f"Throw not found: {throw_id} (nothing was deleted)") from None
        access.require_athlete_manager(db, user, db.get(Athlete, throw.athlete_id))
        throws.append(throw)
    for throw in throws:
        db.delete(throw)
    db.commit()
    return len(throws)


def reprocess_throw(db: Session, *, throw: Throw, commit: bool = True) -> Throw:
    """Recompute from the stored capture log, decoded again: every part of the capture (the
    high-g add-on's samples too; issue 24 row 5, rebuilding from the raw IMU samples alone
    lost them), never the device's own result."""
    data = get_data(db, throw=throw)
    _apply_result(throw, data, decode_and_process(data.capture_log))
    if commit:
        db.commit()
    return throw


@dataclass(frozen=True)
class NotReprocessed:
    throw_id: uuid.UUID
    code: str
    detail: str


def reprocess_all(db: Session, *, user: User, only_outdated: bool) -> tuple[int, list[NotReprocessed]]:
    """(how many were recomputed, each one that could not be, with why). One run at a time
    across every worker; a throw that fails keeps the result it had."""
    with run_lock.held(db, name="reprocess_all", what="reprocess"):
        stmt = select(Throw).where(access.throw_filter(user))
        if only_outdated:
            stmt = stmt.where(Throw.pipeline_version != PIPELINE_VERSION)
        count, failed = 0, []
        for throw in db.scalars(stmt.order_by(Throw.captured_at)).all():
            try:
                reprocess_throw(db, throw=throw, commit=False)
            except CaptureLogError as exc:
                failed.append(NotReprocessed(throw.id, exc.code, exc.detail))
                continue
            count += 1
            if count % 50 == 0:
                db.commit()
        db.commit()
    return count, failed
