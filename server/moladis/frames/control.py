"""The `status` characteristic (SPEC 7) and `control` commands (SPEC 6)."""

from __future__ import annotations

import struct

from .errors import FrameError
from .model import COMMANDS, RESULTS, STATES, STATUS_HIGHG, STATUS_IMUS, Command, Status

# status_version -> value length (SPEC 7); version 2 appends imu, highg, free_heap_bytes.
STATUS_BYTES_BY_VERSION = {1: 14, 2: 18}
STATUS_VERSION = 2
STATUS_BYTES = STATUS_BYTES_BY_VERSION[STATUS_VERSION]
_STATUS_V1_FMT = struct.Struct("<BBB3BHBHBH")
_STATUS_V2_TAIL = struct.Struct("<BBH")
assert _STATUS_V1_FMT.size == 14 and _STATUS_V1_FMT.size + _STATUS_V2_TAIL.size == STATUS_BYTES
_OPS = {op: (name, fields) for name, (op, fields) in COMMANDS.items()}


def decode_status(b: bytes) -> Status:
    """Checks in SPEC 7's order: length known, version known, length of that version, fields."""
    b = bytes(b)
    lengths = sorted(set(STATUS_BYTES_BY_VERSION.values()))
    if len(b) not in lengths:
        raise FrameError("bad_length", 0, f"status: need {' or '.join(map(str, lengths))} bytes, got {len(b)}")
    version = b[0]
    if version not in STATUS_BYTES_BY_VERSION:
        raise FrameError("unknown_version", 0, f"status version: need 1 or 2, got {version}")
    if len(b) != STATUS_BYTES_BY_VERSION[version]:
        raise FrameError("bad_length", 0,
                         f"status version {version}: need {STATUS_BYTES_BY_VERSION[version]} bytes, got {len(b)}")
    (_, state, battery, major, minor, patch, mtu, held, oldest, result, peak) = _STATUS_V1_FMT.unpack_from(b)
    if state >= len(STATES):
        raise FrameError("bad_field", 1, f"status state: need 0..{len(STATES) - 1}, got {state}")
    if result >= len(RESULTS):
        raise FrameError("bad_field", 11, f"status last_result: need 0..{len(RESULTS) - 1}, got {result}")
    extra: dict = {}
    if version >= 2:
        imu, highg, heap = _STATUS_V2_TAIL.unpack_from(b, _STATUS_V1_FMT.size)
        if imu >= len(STATUS_IMUS):
            raise FrameError("bad_field", 14, f"status imu: need 0..{len(STATUS_IMUS) - 1}, got {imu}")
        if highg >= len(STATUS_HIGHG):
            raise FrameError("bad_field", 15, f"status highg: need 0..{len(STATUS_HIGHG) - 1}, got {highg}")
        extra = {"imu": STATUS_IMUS[imu], "highg": STATUS_HIGHG[highg], "free_heap_bytes": heap}
    return Status(
        state=STATES[state], battery_pct=battery, firmware=f"{major}.{minor}.{patch}", mtu=mtu,
        captures_held=held, oldest_capture_id=oldest, last_result=RESULTS[result],
        last_peak_speed_cmps=peak, status_version=version, **extra,
    )


def encode_status(s: Status) -> bytes:
    """Writes the value of `s.status_version` (2 by default; 1 only to re-encode an old device's)."""
    def bad(what: str) -> FrameError:
        return FrameError("value_out_of_range", 0, f"status {what}")

    if s.status_version not in STATUS_BYTES_BY_VERSION:
        raise bad(f"status_version: need 1 or 2, got {s.status_version!r}")
    if s.state not in STATES:
        raise bad(f"state: need one of {', '.join(STATES)}, got {s.state!r}")
    if s.last_result not in RESULTS:
        raise bad(f"last_result: need one of {', '.join(RESULTS)}, got {s.last_result!r}")
    parts = s.firmware.split(".")
    if len(parts) != 3 or not all(p.isdigit() and int(p) <= 255 for p in parts):
        raise bad(f"firmware: need 'major.minor.patch' of 0..255, got {s.firmware!r}")
    if s.status_version >= 2:
        if s.imu not in STATUS_IMUS:
            raise bad(f"imu: need one of {', '.join(STATUS_IMUS)}, got {s.imu!r}")
        if s.highg not in STATUS_HIGHG:
            raise bad(f"highg: need one of {', '.join(STATUS_HIGHG)}, got {s.highg!r}")
    try:
        out = _STATUS_V1_FMT.pack(
            s.status_version, STATES.index(s.state), s.battery_pct, *map(int, parts), s.mtu, s.captures_held,
            s.oldest_capture_id, RESULTS.index(s.last_result), s.last_peak_speed_cmps,
        )
        if s.status_version >= 2:
            out += _STATUS_V2_TAIL.pack(STATUS_IMUS.index(s.imu), STATUS_HIGHG.index(s.highg), s.free_heap_bytes)
        return out
    except struct.error as exc:
        raise bad(f"field out of range: {exc}") from None


def decode_command(b: bytes) -> Command:
    b = bytes(b)
    if not b:
        raise FrameError("bad_length", 0, "command: need at least the op byte, got 0 bytes")
    if b[0] not in _OPS:
        known = ", ".join(f"0x{op:02x}" for op in sorted(_OPS))
        raise FrameError("unknown_command", 0, f"command op: need one of {known}, got 0x{b[0]:02x}")
    name, fields = _OPS[b[0]]
    fmt = struct.Struct("<B" + "".join(f for _, f in fields))
    if len(b) != fmt.size:
        raise FrameError("bad_length", 0, f"{name} command: need {fmt.size} bytes, got {len(b)}")
    values = fmt.unpack(b)[1:]
    return Command(op=name, **{field: v for (field, _), v in zip(fields, values)})


def encode_command(c: Command) -> bytes:
    if c.op not in COMMANDS:
        raise FrameError("unknown_command", 0, f"command op: need one of {sorted(COMMANDS)}, got {c.op!r}")
    op, fields = COMMANDS[c.op]
    fmt = struct.Struct("<B" + "".join(f for _, f in fields))
    for name, f in fields:  # struct pads a short bytes value with zeros: refuse it instead
        value = getattr(c, name)
        if f.endswith("s") and (not isinstance(value, bytes | bytearray) or len(value) != int(f[:-1])):
            raise FrameError("value_out_of_range", 0, f"{c.op} command {name}: need {f[:-1]} bytes, got {value!r}")
    try:
        return fmt.pack(op, *(getattr(c, f) for f, _ in fields))
    except struct.error as exc:
        raise FrameError("value_out_of_range", 0, f"{c.op} command cannot be encoded: {exc}") from None
