"""The `status` characteristic (SPEC 7) and `control` commands (SPEC 6)."""

from __future__ import annotations

import struct

from .errors import FrameError
from .model import COMMANDS, RESULTS, STATES, Command, Status

STATUS_BYTES = 14
_STATUS_FMT = struct.Struct("<BBB3BHBHBH")
assert _STATUS_FMT.size == STATUS_BYTES
_OPS = {op: (name, fields) for name, (op, fields) in COMMANDS.items()}


def decode_status(b: bytes) -> Status:
    b = bytes(b)
    if len(b) != STATUS_BYTES:
        raise FrameError("bad_length", 0, f"status: need {STATUS_BYTES} bytes, got {len(b)}")
    (version, state, battery, major, minor, patch, mtu, held, oldest, result, peak) = _STATUS_FMT.unpack(b)
    if version != 1:
        raise FrameError("unknown_version", 0, f"status version: need 1, got {version}")
    if state >= len(STATES):
        raise FrameError("bad_field", 1, f"status state: need 0..{len(STATES) - 1}, got {state}")
    if result >= len(RESULTS):
        raise FrameError("bad_field", 11, f"status last_result: need 0..{len(RESULTS) - 1}, got {result}")
    return Status(
        state=STATES[state], battery_pct=battery, firmware=f"{major}.{minor}.{patch}", mtu=mtu,
        captures_held=held, oldest_capture_id=oldest, last_result=RESULTS[result],
        last_peak_speed_cmps=peak, status_version=version,
    )


def encode_status(s: Status) -> bytes:
    def bad(what: str) -> FrameError:
        return FrameError("value_out_of_range", 0, f"status {what}")

    if s.state not in STATES:
        raise bad(f"state: need one of {', '.join(STATES)}, got {s.state!r}")
    if s.last_result not in RESULTS:
        raise bad(f"last_result: need one of {', '.join(RESULTS)}, got {s.last_result!r}")
    parts = s.firmware.split(".")
    if len(parts) != 3 or not all(p.isdigit() and int(p) <= 255 for p in parts):
        raise bad(f"firmware: need 'major.minor.patch' of 0..255, got {s.firmware!r}")
    try:
        return _STATUS_FMT.pack(
            s.status_version, STATES.index(s.state), s.battery_pct, *map(int, parts), s.mtu, s.captures_held,
            s.oldest_capture_id, RESULTS.index(s.last_result), s.last_peak_speed_cmps,
        )
    except struct.error as exc:
        raise bad(f"field out of range: {exc}") from None


def decode_command(b: bytes) -> Command:
    b = bytes(b)
    if not b:
        raise FrameError("bad_length", 0, "command: need at least the op byte, got 0 bytes")
    if b[0] not in _OPS:
        raise FrameError("unknown_command", 0, f"command op: need 0x01..0x06, got 0x{b[0]:02x}")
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
    try:
        return fmt.pack(op, *(getattr(c, f) for f, _ in fields))
    except struct.error as exc:
        raise FrameError("value_out_of_range", 0, f"{c.op} command cannot be encoded: {exc}") from None
