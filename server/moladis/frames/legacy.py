"""The thesis device's 20-byte ASCII frames and their capture logs (SPEC 8)."""

from __future__ import annotations

import struct
from collections.abc import Iterable, Sequence

from .errors import FrameError
from .model import LegacySession

LEGACY_FRAME_BYTES = 20
FIELD_CHARS = 5
FIELD_NAMES = ("x", "y", "z", "speed")


def _field(raw: bytes) -> int | None:
    """Hundredths from a 5-byte `dtostrf(v, 5, 2)` field, or None if malformed.

    Parsed by hand rather than with a regex: Python's `$` also matches before a final newline.
    """
    i = 0
    while i < len(raw) and raw[i] == 0x20:
        i += 1
    negative = i < len(raw) and raw[i] == 0x2D
    if negative:
        i += 1
    digits = raw[i:-3]
    if not digits or not all(0x30 <= b <= 0x39 for b in digits):
        return None
    if raw[-3] != 0x2E or not all(0x30 <= b <= 0x39 for b in raw[-2:]):
        return None
    value = int(digits.decode("ascii")) * 100 + int(raw[-2:].decode("ascii"))
    return -value if negative else value


def decode_legacy_frame(frame: bytes, base_offset: int = 0) -> tuple[int, int, int, int]:
    """x_cm, y_cm, z_cm, speed_cmps of one 20-byte notification."""
    if len(frame) != LEGACY_FRAME_BYTES:
        raise FrameError("legacy_bad_length", base_offset,
                         f"legacy frame: need {LEGACY_FRAME_BYTES} bytes, got {len(frame)}")
    values = []
    for k in range(4):
        raw = frame[k * FIELD_CHARS:(k + 1) * FIELD_CHARS]
        value = _field(raw)
        if value is None:
            raise FrameError("legacy_malformed", base_offset + k * FIELD_CHARS,
                             f"legacy field {FIELD_NAMES[k]}: need 5 characters like ' 1.23' or '-9.99', got {raw!r}")
        values.append(value)
    return values[0], values[1], values[2], values[3]


def decode_legacy_log(data: bytes) -> LegacySession:
    """Framing of every record first, then the fields in log order (SPEC 8)."""
    data = bytes(data)
    n = len(data)
    if n == 0:
        raise FrameError("empty_log", 0, "legacy capture log is empty: need at least one record")
    offsets = []
    o = 0
    while o < n:
        if n - o < 2:
            raise FrameError("truncated", o, f"record length cut short: need 2 bytes, got {n - o}")
        length = data[o] | data[o + 1] << 8
        if length != LEGACY_FRAME_BYTES:
            raise FrameError("legacy_bad_length", o, f"legacy record: need {LEGACY_FRAME_BYTES} bytes, got {length}")
        if o + 2 + length > n:
            raise FrameError("truncated", o, f"record cut short: need {length} bytes, got {n - o - 2}")
        offsets.append(o)
        o += 2 + length
    samples = [decode_legacy_frame(data[o + 2:o + 2 + LEGACY_FRAME_BYTES], o + 2) for o in offsets]
    return LegacySession(samples, len(offsets))


def _format(hundredths: int, name: str) -> bytes:
    sign = "-" if hundredths < 0 else ""
    text = f"{sign}{abs(hundredths) // 100}.{abs(hundredths) % 100:02d}".rjust(FIELD_CHARS)
    if len(text) > FIELD_CHARS:
        raise FrameError("value_out_of_range", 0,
                         f"legacy field {name}: need at most {FIELD_CHARS} characters, got {text!r}")
    return text.encode("ascii")


def encode_legacy_frame(x_cm: int, y_cm: int, z_cm: int, speed_cmps: int) -> bytes:
    """The 20 bytes the thesis device would send, refusing values that would overflow a field."""
    return b"".join(_format(v, name) for v, name in zip((x_cm, y_cm, z_cm, speed_cmps), FIELD_NAMES))


def encode_legacy_log(samples: Iterable[Sequence[int]]) -> bytes:
    out = []
    for s in samples:
        out.append(struct.pack("<H", LEGACY_FRAME_BYTES) + encode_legacy_frame(*s))
    return b"".join(out)
