"""Devices and their calibration history."""

from __future__ import annotations

from sqlalchemy import bindparam, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app import schemas
from moladis.app.crud import access
from moladis.app.crud.errors import ConflictError
from moladis.app.crud.fastsql import Prebuilt, attach, table_columns
from moladis.app.models import Athlete, Device, DeviceCalibration, Role, Squad, User
from moladis.frames import SessionHeader


def list_devices(db: Session, *, user: User) -> list[Device]:
    return list(db.scalars(select(Device).where(access.device_filter(user)).order_by(Device.id)))


BLE_ID_TAKEN = "This BLE id is already registered"  # the same words for one's own and another's


def create_device(db: Session, *, user: User, data: schemas.DeviceCreate) -> Device:
    """Coaches and admins register devices; athletes throw with their coach's. An id only seen
    in uploads so far (anyone's athlete can name any id in a capture) goes to the coach who
    registers it; a registered one stays its owner's (409)."""
    access.require_role(user, Role.coach, Role.admin)
    seen = db.scalars(select(Device).where(Device.ble_id == data.ble_id, Device.registered.is_(False))).first()
    if seen is not None:
        seen.owner_id, seen.registered = user.id, True
        for name, value in data.model_dump().items():
            if value or name == "ble_id":
                setattr(seen, name, value)
        db.commit()
        return seen
    device = Device(owner_id=user.id, registered=True, **data.model_dump())
    db.add(device)
    try:
        db.commit()
    except IntegrityError:
        db.rollback()
        raise ConflictError(BLE_ID_TAKEN) from None
    return device


def update_device(db: Session, *, user: User, device: Device, data: schemas.DeviceUpdate) -> Device:
    access.require_device_owner(user, device)
    for name, value in data.model_dump(exclude_unset=True).items():
        if value is not None:
            setattr(device, name, value)
    db.commit()
    return device


def delete_device(db: Session, *, user: User, device: Device) -> None:
    access.require_device_owner(user, device)
    db.delete(device)
    db.commit()


def list_calibrations(db: Session, *, device: Device) -> list[DeviceCalibration]:
    stmt = (
        select(DeviceCalibration)
        .where(DeviceCalibration.device_id == device.id)
        .order_by(DeviceCalibration.recorded_at, DeviceCalibration.id)
    )
    return list(db.scalars(stmt))


def add_calibration(
    db: Session, *, user: User, device: Device, data: schemas.CalibrationCreate
) -> DeviceCalibration:
    access.require_device_owner(user, device)
    row = DeviceCalibration(
        device_id=device.id,
        calibration_id=data.calibration_id,
        values=data.values.model_dump(),
        source="manual",
        notes=data.notes,
    )
    db.add(row)
    db.commit()
    return row


def _device_owner_for(db: Session, user: User, athlete_id: int) -> int:
    """Who a device first seen in this upload belongs to: the uploader if a coach or admin, else
    (an athlete's own upload) the coach of the athlete's squad. Devices belong to coaches."""
    if user.role != Role.athlete:
        return user.id
    return db.scalar(select(Squad.coach_id).join(Athlete, Athlete.squad_id == Squad.id).where(Athlete.id == athlete_id))


def may_report_on(db: Session, *, user: User, device: Device, athlete_id: int) -> bool:
    """A capture may update a device (firmware, sensor, calibration history) when it comes from
    the device's owner, an admin, or the owner's own athletes; anyone else's capture is stored
    with its throw and changes nothing of the device (issue 12, row 4)."""
    if user.role == Role.admin or device.owner_id == user.id:
        return True
    return _device_owner_for(db, user, athlete_id) == device.owner_id


# Every upload looks its device up: a statement built once, the row attached as the ORM would
# load it (crud/fastsql.py; the ORM query cost ~1 ms of each upload, issue 25 round 4).
_BY_BLE_ID = Prebuilt(select(*table_columns(Device)).where(Device.ble_id == bindparam("ble_id")).limit(1))


# Whether a capture's calibration is in its device's history (built once, as _BY_BLE_ID).
_CALIBRATION_KNOWN = Prebuilt(select(DeviceCalibration.id).where(
    DeviceCalibration.device_id == bindparam("device_id"), DeviceCalibration.calibration_id == bindparam("calibration_id"),
    DeviceCalibration.source == "capture").limit(1))


def upsert_capture_device(db: Session, *, user: User, header: SessionHeader, athlete_id: int) -> Device | None:
    """The device a capture came from, registered on first sight (owner: see _device_owner_for),
    its firmware and sensor kept current, and a calibration it reports added to its history;
    None for a device registered to someone else (the throw keeps the capture's own header).
    Runs inside the caller's transaction (the throw insert)."""
    found = _BY_BLE_ID.rows(db.connection(), ble_id=header.device_id)
    device = attach(db, Device, _BY_BLE_ID.columns, found[0]) if found else None
    if device is None:
        device = Device(
            ble_id=header.device_id,
            owner_id=_device_owner_for(db, user, athlete_id),
            name=f"MOLADIS-{header.device_id[-4:]}",
            firmware=header.firmware,
            sensor_model=header.sensor_model,
            # An athlete's upload names any id it likes: provisional until a coach registers
            # the id (issue 24, row 10). A coach's own upload counts as registering it.
            registered=user.role != Role.athlete,
        )
        db.add(device)
        db.flush()
    elif not may_report_on(db, user=user, device=device, athlete_id=athlete_id):
        return None
    else:
        # Only a change: an unchanged device (every upload but the first after a firmware
        # update) stays clean, so the commit's flush has nothing of it to compare.
        if device.firmware != header.firmware:
            device.firmware = header.firmware
        if device.sensor_model != header.sensor_model:
            device.sensor_model = header.sensor_model
    cal = header.calibration
    if cal.id != 0:
        known = _CALIBRATION_KNOWN.raw(db.connection(), device_id=device.id, calibration_id=cal.id)
        if not known:
            values = cal.to_canonical()
            values.pop("id")
            db.add(DeviceCalibration(device_id=device.id, calibration_id=cal.id, values=values, source="capture"))
    return device
