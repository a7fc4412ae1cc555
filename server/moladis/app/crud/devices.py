"""Devices and their calibration history."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app import schemas
from moladis.app.crud import access
from moladis.app.crud.errors import ConflictError
from moladis.app.models import Device, DeviceCalibration, User
from moladis.frames import SessionHeader


def list_devices(db: Session, *, user: User) -> list[Device]:
    return list(db.scalars(select(Device).where(access.device_filter(user)).order_by(Device.id)))


def create_device(db: Session, *, user: User, data: schemas.DeviceCreate) -> Device:
    device = Device(owner_id=user.id, **data.model_dump())
    db.add(device)
    try:
        db.commit()
    except IntegrityError:
        db.rollback()
        raise ConflictError(f"A device with BLE id {data.ble_id} is already registered") from None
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


def upsert_capture_device(db: Session, *, user: User, header: SessionHeader) -> Device:
    """The device a capture came from, registered on first sight (owner: the uploader), its
    firmware and sensor kept current, and a calibration it reports added to its history.
    Runs inside the caller's transaction (the throw insert)."""
    device = db.scalars(select(Device).where(Device.ble_id == header.device_id)).first()
    if device is None:
        device = Device(
            ble_id=header.device_id,
            owner_id=user.id,
            name=f"MOLADIS-{header.device_id[-4:]}",
            firmware=header.firmware,
            sensor_model=header.sensor_model,
        )
        db.add(device)
        db.flush()
    else:
        device.firmware = header.firmware
        device.sensor_model = header.sensor_model
    cal = header.calibration
    if cal.id != 0:
        known = db.scalar(
            select(DeviceCalibration.id).where(
                DeviceCalibration.device_id == device.id,
                DeviceCalibration.calibration_id == cal.id,
                DeviceCalibration.source == "capture",
            )
        )
        if known is None:
            values = cal.to_canonical()
            values.pop("id")
            db.add(DeviceCalibration(device_id=device.id, calibration_id=cal.id, values=values, source="capture"))
    return device
