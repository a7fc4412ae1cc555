from __future__ import annotations

from fastapi import APIRouter, Response

from moladis.app import schemas
from moladis.app.api.deps import CurrentUser, SessionDep, SettingsDep, VisibleDevice
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud import device_keys
from moladis.app.crud import devices as crud

router = APIRouter(route_class=ReleasingRoute, prefix="/devices", tags=["devices"])


@router.get("")
def list_devices(user: CurrentUser, db: SessionDep) -> list[schemas.DevicePublic]:
    return crud.list_devices(db, user=user)


@router.post("", status_code=201)
def create_device(data: schemas.DeviceCreate, user: CurrentUser, db: SessionDep) -> schemas.DevicePublic:
    return crud.create_device(db, user=user, data=data)


@router.get("/{device_id}")
def read_device(device: VisibleDevice) -> schemas.DevicePublic:
    return device


@router.patch("/{device_id}")
def update_device(
    device: VisibleDevice, data: schemas.DeviceUpdate, user: CurrentUser, db: SessionDep
) -> schemas.DevicePublic:
    return crud.update_device(db, user=user, device=device, data=data)


@router.delete("/{device_id}", status_code=204)
def delete_device(device: VisibleDevice, user: CurrentUser, db: SessionDep) -> Response:
    crud.delete_device(db, user=user, device=device)
    return Response(status_code=204)


@router.get("/{device_id}/calibrations")
def list_calibrations(device: VisibleDevice, db: SessionDep) -> list[schemas.CalibrationPublic]:
    """Calibration history, oldest first: reported by captures, or entered by hand."""
    return crud.list_calibrations(db, device=device)


@router.post("/{device_id}/calibrations", status_code=201)
def add_calibration(
    device: VisibleDevice, data: schemas.CalibrationCreate, user: CurrentUser, db: SessionDep
) -> schemas.CalibrationPublic:
    return crud.add_calibration(db, user=user, device=device, data=data)


@router.post("/{device_id}/keys", status_code=201)
def add_device_key(
    device: VisibleDevice, data: schemas.DeviceKeyCreate, user: CurrentUser, db: SessionDep, settings: SettingsDep
) -> schemas.DeviceKeyPublic:
    """Store a signing secret the coach's page generated for this device (SPEC 13.1) and answer
    its key_id; the page then writes set_secret(key_id, secret) to the device. The device's
    owner (or an admin) only. The secret is stored sealed and never returned."""
    return device_keys.add_key(db, user=user, device=device, secret_hex=data.secret_hex,
                               secret_key=settings.secret_key)


@router.get("/{device_id}/keys")
def list_device_keys(device: VisibleDevice, user: CurrentUser, db: SessionDep) -> list[schemas.DeviceKeyPublic]:
    """The key numbers this device was given, oldest first (no secrets)."""
    return device_keys.list_keys(db, device=device)
