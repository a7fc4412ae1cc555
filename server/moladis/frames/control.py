"""The `status` characteristic (SPEC 7) and `control` commands (SPEC 6)."""

from __future__ import annotations

import struct

from .errors import FrameError
from .model import COMMANDS, MODES, RESULTS, STATES, STATUS_HIGHG, STATUS_IMUS, Command, Status
from .spec_constants import STATUS_BYTES_BY_VERSION, STATUS_OFFSETS, STATUS_VERSION, VAULT_FLAGS

# status_version -> value length (SPEC 7, generated); version 2 appends imu, highg, free_heap_bytes,
# version 3 vault_flags (mode, full, storage error) and vault_capacity.
STATUS_BYTES = STATUS_BYTES_BY_VERSION[STATUS_VERSION]
_STATUS_V1_FMT = struct.Struct("<BBB3BHBHBH")
_STATUS_V2_TAIL = struct.Struct("<BBH")
_STATUS_V3_TAIL = struct.Struct("<BB")
assert _STATUS_V1_FMT.size == STATUS_BYTES_BY_VERSION[1] == STATUS_OFFSETS["imu"]
assert _STATUS_V1_FMT.size + _STATUS_V2_TAIL.size == STATUS_BYTES_BY_VERSION[2] == STATUS_OFFSETS["vault_flags"]
assert STATUS_BYTES_BY_VERSION[2] + _STATUS_V3_TAIL.size == STATUS_BYTES_BY_VERSION[3]
_VAULT_FLAGS_KNOWN = sum(VAULT_FLAGS.values())
_VERSIONS = " or ".join(map(str, sorted(STATUS_BYTES_BY_VERSION)))
_OPS = {op: (name, fields) for name, (op, fields) in COMMANDS.items()}


def decode_status(b: bytes) -> Status:
    """Checks in SPEC 7's order: length known, version known, length of that version, fields."""
    b = bytes(b)
    lengths = sorted(set(STATUS_BYTES_BY_VERSION.values()))
    if len(b) not in lengths:
        raise FrameError("bad_length", 0, f"status: need {' or '.join(map(str, lengths))} bytes, got {len(b)}")
    version = b[0]
    if version not in STATUS_BYTES_BY_VERSION:
        raise FrameError("unknown_version", 0, f"status version: need {_VERSIONS}, got {version}")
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
    if version >= 3:
        flags, capacity = _STATUS_V3_TAIL.unpack_from(b, STATUS_OFFSETS["vault_flags"])
        if flags & ~_VAULT_FLAGS_KNOWN:
            raise FrameError("bad_field", STATUS_OFFSETS["vault_flags"],
                             f"status vault_flags: need bits of 0x{_VAULT_FLAGS_KNOWN:02x}, got 0x{flags:02x}")
        extra.update(mode=MODES[flags & VAULT_FLAGS["continuous"]], vault_capacity=capacity,
                     vault_full=bool(flags & VAULT_FLAGS["full"]),
                     vault_storage_error=bool(flags & VAULT_FLAGS["storage_error"]))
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
        raise bad(f"status_version: need {_VERSIONS}, got {s.status_version!r}")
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
    if s.status_version >= 3 and s.mode not in MODES:
        raise bad(f"mode: need one of {', '.join(MODES)}, got {s.mode!r}")
    try:
        out = _STATUS_V1_FMT.pack(
            s.status_version, STATES.index(s.state), s.battery_pct, *map(int, parts), s.mtu, s.captures_held,
            s.oldest_capture_id, RESULTS.index(s.last_result), s.last_peak_speed_cmps,
        )
        if s.status_version >= 2:
            out += _STATUS_V2_TAIL.pack(STATUS_IMUS.index(s.imu), STATUS_HIGHG.index(s.highg), s.free_heap_bytes)
        if s.status_version >= 3:
            flags = (MODES.index(s.mode) * VAULT_FLAGS["continuous"]) | (VAULT_FLAGS["full"] if s.vault_full else 0) | (
                VAULT_FLAGS["storage_error"] if s.vault_storage_error else 0)
            out += _STATUS_V3_TAIL.pack(flags, s.vault_capacity)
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
