"""Device signing keys (issue 24 row 11, SPEC 13) and the verdict on an uploaded capture.

How a key gets here: the coach's page, when it registers or binds a wristband, draws 32 random
bytes, POSTs them to `/api/devices/{id}/keys` (this module stores them and answers the key_id)
and then writes `set_secret(key_id, secret)` to the device over the control characteristic.

How it is stored, and why: the server checks an HMAC, so it needs the secret itself (a hash,
as for passwords, cannot check an HMAC). It is sealed with AES-256-GCM (`cryptography`) under a
key derived (HKDF-SHA256) from the install's `secret_key` file, which lives beside the
database, mode 0600, never inside it: a copy of the database alone (a backup, a dump, a
PostgreSQL replica) does not let anyone sign a throw. The associated data binds each sealed
secret to its device and key number, so a sealed value copied onto another row does not open.
No route ever returns a secret. Changing `secret_key` makes every stored key unreadable: signed
captures are then stored as `unknown_key` until the coach binds the devices again.
"""

from __future__ import annotations

import os

from cryptography.exceptions import InvalidTag
from cryptography.hazmat.primitives import hashes
from cryptography.hazmat.primitives.ciphers.aead import AESGCM
from cryptography.hazmat.primitives.kdf.hkdf import HKDF
from sqlalchemy import func, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app.crud import access
from moladis.app.crud.errors import CaptureLogError, ConflictError, InvalidError
from moladis.app.models import Device, DeviceKey, Role, User
from moladis.frames import Session as CaptureSession
from moladis.frames import Verdict, verify
from moladis.frames.signature import SECRET_BYTES

SIMULATED_DEVICE_ID = "ffffffffffff"  # SPEC 4.1 (crud/throws.py has the same constant)
MAX_KEY_ID = 0xFFFFFFFF
_NONCE_BYTES = 12

# Throw.verification values; only VERIFIED counts without the coach including the throw.
VERIFIED, UNSIGNED, SIMULATED, UNKNOWN_KEY, BEFORE_SIGNING = (
    "verified", "unsigned", "simulated", "unknown_key", "before_signing")
VERIFICATIONS = (VERIFIED, UNSIGNED, SIMULATED, UNKNOWN_KEY, BEFORE_SIGNING)


def _sealing_key(secret_key: str) -> bytes:
    return HKDF(algorithm=hashes.SHA256(), length=32, salt=None,
                info=b"moladis device signing keys v1").derive(secret_key.encode())


def _aad(ble_id: str, key_id: int) -> bytes:
    return f"moladis-device-key:{ble_id}:{key_id}".encode()


def seal(secret_key: str, ble_id: str, key_id: int, secret: bytes) -> bytes:
    nonce = os.urandom(_NONCE_BYTES)
    return nonce + AESGCM(_sealing_key(secret_key)).encrypt(nonce, secret, _aad(ble_id, key_id))


def unseal(secret_key: str, ble_id: str, key_id: int, sealed: bytes) -> bytes | None:
    """The secret, or None when it does not open (another secret_key, or a row edited by hand)."""
    try:
        return AESGCM(_sealing_key(secret_key)).decrypt(sealed[:_NONCE_BYTES], sealed[_NONCE_BYTES:],
                                                        _aad(ble_id, key_id))
    except (InvalidTag, ValueError):
        return None


def parse_secret(secret_hex: str) -> bytes:
    try:
        secret = bytes.fromhex(secret_hex)
    except ValueError:
        raise InvalidError(f"secret_hex: expected {SECRET_BYTES * 2} hex digits, got {secret_hex[:80]!r}") from None
    if len(secret) != SECRET_BYTES or len(secret_hex) != SECRET_BYTES * 2:
        raise InvalidError(f"secret_hex: expected {SECRET_BYTES * 2} hex digits ({SECRET_BYTES} bytes), "
                           f"got {len(secret_hex)} characters")
    if secret == bytes(SECRET_BYTES):
        raise InvalidError("secret_hex: all zeros is no secret; generate 32 random bytes")
    return secret


def add_key(db: Session, *, user: User, device: Device, secret_hex: str, secret_key: str) -> DeviceKey:
    """A new key for a device its owner registered (key_id = the device's largest + 1). Also
    registers a provisional device (one only seen in an athlete's upload) to the coach who binds it."""
    access.require_role(user, Role.coach, Role.admin)
    access.require_device_owner(user, device)
    secret = parse_secret(secret_hex)
    for _ in range(3):
        last = db.scalar(select(func.max(DeviceKey.key_id)).where(DeviceKey.device_id == device.id)) or 0
        if last >= MAX_KEY_ID:
            raise ConflictError(f"device {device.ble_id} has used every key_id up to {MAX_KEY_ID}")
        key_id = last + 1
        row = DeviceKey(device_id=device.id, key_id=key_id, created_by=user.id,
                        secret_sealed=seal(secret_key, device.ble_id, key_id, secret))
        device.registered = True
        db.add(row)
        try:
            db.commit()
            return row
        except IntegrityError:  # another tab bound the same device at the same moment: next number
            db.rollback()
    raise ConflictError(f"device {device.ble_id}: could not allocate a key_id, try again")


def list_keys(db: Session, *, device: Device) -> list[DeviceKey]:
    return list(db.scalars(select(DeviceKey).where(DeviceKey.device_id == device.id).order_by(DeviceKey.key_id)))


def verdict(db: Session, *, capture: CaptureSession, secret_key: str | None) -> tuple[str, int | None]:
    """(Throw.verification, signature key_id) for a decoded capture (SPEC 13.4). A signature with
    a key the server holds for that device and a different HMAC is refused: CaptureLogError 422
    `signature_mismatch`, before anything is stored."""
    header, sig = capture.header, capture.signature
    if header.device_id == SIMULATED_DEVICE_ID:
        return SIMULATED, sig.key_id if sig else None
    if sig is None:
        return UNSIGNED, None
    device = db.scalars(select(Device).where(Device.ble_id == header.device_id)).first()
    row = None
    if device is not None and device.registered:
        row = db.scalars(select(DeviceKey).where(DeviceKey.device_id == device.id,
                                                 DeviceKey.key_id == sig.key_id)).first()
    secret = None if row is None or secret_key is None else unseal(secret_key, header.device_id, sig.key_id,
                                                                    row.secret_sealed)
    if secret is None:
        return UNKNOWN_KEY, sig.key_id
    if verify(capture, secret) is Verdict.VALID:
        return VERIFIED, sig.key_id
    # The expected HMAC is NOT in the message: it would make this route a signing oracle (send a
    # made-up capture, read the right HMAC back, send it again as "verified").
    raise CaptureLogError(
        f"Capture refused: its signature does not match. Expected an HMAC-SHA256 made with device "
        f"{header.device_id}'s key {sig.key_id} over the {len(capture.signed_message or b'')} signed stream bytes "
        f"(SPEC 13.3); the capture carries {sig.hmac.hex()}, which is not it. The capture was changed after "
        "the device signed it, or signed with another secret. Nothing was stored.",
        code="signature_mismatch", offset=0,
    )
