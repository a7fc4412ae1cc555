"""Signed captures (SPEC 13): the Signature frame, the bytes its HMAC covers, signing and checking.

The codec itself holds no key: decoding reads the frame and keeps the signed bytes
(`Session.signed_message`); `verify` compares an HMAC computed with a secret the caller holds
(the server's per-device key, server/moladis/app/crud/device_keys.py).
"""

from __future__ import annotations

import hashlib
import hmac as _hmac
import struct
from collections.abc import Callable
from enum import Enum

from . import spec_constants as _spec
from .errors import FrameError
from .model import Session, Signature

# Signed captures' constants come from spec.json "signed_captures" (generated, SPEC 13).
T_SIGNATURE = _spec.SIGNATURE_FRAME_TYPE
SIGNATURE_BODY_BYTES = _spec.SIGNATURE_BODY_BYTES  # u32 key_id + 32-byte HMAC-SHA256
SECRET_BYTES = _spec.SECRET_BYTES
HMAC_BYTES = _spec.HMAC_BYTES
OP_SET_SECRET = _spec.COMMANDS["set_secret"][0]
FLAG_SIGNED = _spec.FLAG_SIGNED  # SessionHeader flags bit 1
_BODY_FMT = struct.Struct("<I32s")
assert _BODY_FMT.size == SIGNATURE_BODY_BYTES


def compute_hmac(secret: bytes, signed_message: bytes) -> bytes:
    """HMAC-SHA256 (RFC 2104 / FIPS 198-1) of the signed stream bytes under a 32-byte secret."""
    if len(secret) != SECRET_BYTES:
        raise FrameError("value_out_of_range", 0, f"device secret: need {SECRET_BYTES} bytes, got {len(secret)}")
    return _hmac.new(secret, signed_message, hashlib.sha256).digest()


def signature_body(sig: Signature) -> bytes:
    if isinstance(sig.key_id, bool) or not isinstance(sig.key_id, int) or not 1 <= sig.key_id <= 0xFFFFFFFF:
        raise FrameError("value_out_of_range", 0, f"signature key_id: need 1..4294967295, got {sig.key_id!r}")
    if len(sig.hmac) != HMAC_BYTES:
        raise FrameError("value_out_of_range", 0, f"signature hmac: need {HMAC_BYTES} bytes, got {len(sig.hmac)}")
    return _BODY_FMT.pack(sig.key_id, bytes(sig.hmac))


def parse_signature(body: bytes, fail: Callable[[str, str], None]) -> Signature:
    """The Signature body's own checks (SPEC 5.1 step 5.9): length, then key_id."""
    if len(body) != SIGNATURE_BODY_BYTES:
        fail("bad_length", f"Signature body: need {SIGNATURE_BODY_BYTES} bytes, got {len(body)}")
    key_id, mac = _BODY_FMT.unpack(body)
    if key_id == 0:
        fail("bad_field", "Signature key_id: need 1..4294967295, got 0 (0 names no key)")
    return Signature(key_id=key_id, hmac=mac)


def sign(session: Session, secret: bytes, key_id: int) -> Session:
    """`session` with a Signature frame computed over its canonical stream (what a device does)."""
    from .stream import signed_part  # the stream module imports this one

    session.signature = Signature(key_id=key_id, hmac=bytes(HMAC_BYTES))
    message = signed_part(session)
    session.signature = Signature(key_id=key_id, hmac=compute_hmac(secret, message))
    session.signed_message = message
    return session


class Verdict(str, Enum):
    VALID = "valid"      # signed, and the HMAC matches the secret
    INVALID = "invalid"  # signed, and it does not
    ABSENT = "absent"    # no Signature frame


def verify(session: Session, secret: bytes) -> Verdict:
    """Whether a decoded session's Signature matches `secret` (constant-time comparison)."""
    if session.signature is None:
        return Verdict.ABSENT
    if session.signed_message is None:
        raise ValueError("verify needs a decoded session (its signed_message), not one built in memory")
    expected = compute_hmac(secret, session.signed_message)
    return Verdict.VALID if _hmac.compare_digest(expected, session.signature.hmac) else Verdict.INVALID
