"""Frames of the session stream (SPEC 4) and the capture log around them (SPEC 3, 5).

Encoding is split into small pieces (`header_body`, `frame`, `chunk_stream`, `log_from_records`)
so the vector generator can build deliberately broken logs from the same parts.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Iterable, Sequence

from . import signature as sig
from . import spec_constants as spec
from .errors import FrameError
from .model import (
    HIGHG_PART_NAMES,
    HIGHG_PARTS,
    SENSOR_MODEL_NAMES,
    SENSOR_MODELS,
    Calibration,
    DecodedRaw,
    HighGHeader,
    RawRows,
    Session,
    SessionEnd,
    SessionHeader,
    Transport,
)

_T = spec.FRAME_TYPES
T_HEADER, T_RAW, T_TRAJ, T_END, T_HIGHG = (
    _T["session_header"], _T["raw_samples"], _T["trajectory"], _T["session_end"], _T["highg_samples"])
HEADER_BODY_BYTES = spec.HEADER_BODY_BYTES
HEADER_V2_BODY_BYTES = spec.HEADER_V2_BODY_BYTES  # v1 body + the high-g block (SPEC 4.5)
HIGHG_PREFIX_BYTES, HIGHG_SAMPLE_BYTES = spec.HIGHG_PREFIX_BYTES, spec.HIGHG_SAMPLE_BYTES
END_BODY_BYTES = spec.END_BODY_BYTES
FLAG_END_ANCHORED = spec.FLAG_END_ANCHORED  # SessionHeader flags bit 2 (SPEC 4.1)
FRAME_PREFIX_BYTES = spec.FRAME_HEADER_BYTES
SAMPLE_PREFIX_BYTES = spec.RAW_PREFIX_BYTES
RAW_SAMPLE_BYTES, RAW_SAMPLE_BYTES_MAG = spec.RAW_SAMPLE_BYTES, spec.RAW_SAMPLE_BYTES_WITH_MAG
TRAJ_SAMPLE_BYTES = spec.TRAJECTORY_SAMPLE_BYTES
RECORD_LEN_MIN, RECORD_LEN_MAX = spec.TRANSPORT["record_length_min"], spec.TRANSPORT["record_length_max"]
CHUNK_BYTES_MAX = RECORD_LEN_MAX - 2

# SessionHeader body up to the calibration block, then the calibration block (SPEC 4.1).
_HEADER_FMT = struct.Struct("<BB6s3BBHIIHHHIIIQIBBBB")
_CAL_FMT = struct.Struct("<I3h3i3h3i3h9i")
assert _HEADER_FMT.size + _CAL_FMT.size == HEADER_BODY_BYTES
_PREFIX_FMT = struct.Struct("<BH")
_SAMPLES_FMT = struct.Struct("<IB")
_END_FMT = struct.Struct("<III")
_RAW_FMT = struct.Struct("<H6h")
_RAW_MAG_FMT = struct.Struct("<H9h")
_TRAJ_FMT = struct.Struct("<6hH")
_HIGHG_HEADER_FMT = struct.Struct("<BBHIII9i")
assert HEADER_BODY_BYTES + _HIGHG_HEADER_FMT.size == HEADER_V2_BODY_BYTES
_HIGHG_PREFIX_FMT = struct.Struct("<IBi")
_HIGHG_FMT = struct.Struct("<3h")


def crc32(data: bytes) -> int:
    """CRC-32 of SPEC 4.4 (IEEE 802.3, the same as zlib's)."""
    return zlib.crc32(data) & 0xFFFFFFFF


def chunk_bytes_for_mtu(mtu: int) -> int:
    """Stream bytes per notification for a negotiated ATT MTU (SPEC 3)."""
    if mtu < 23:
        raise FrameError("value_out_of_range", 0, f"ATT MTU must be at least 23, got {mtu}")
    return min(mtu, 247) - 3 - 2


# ---------------------------------------------------------------- encoding


def _range(value: int, lo: int, hi: int, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise FrameError("value_out_of_range", 0, f"{what}: need an integer in {lo}..{hi}, got {value!r}")
    return value


def header_body(h: SessionHeader, signed: bool = False) -> bytes:
    """The SessionHeader body: 138 bytes, or 190 with the high-g block (spec_version 2).
    `signed`: flags bit 1, a Signature frame follows (SPEC 13)."""
    if h.sensor_model not in SENSOR_MODELS:
        raise FrameError("value_out_of_range", 0, f"sensor_model: need one of {sorted(SENSOR_MODELS)}, got {h.sensor_model!r}")
    try:
        device_id = bytes.fromhex(h.device_id)
    except ValueError:
        device_id = b""
    if len(device_id) != 6 or h.device_id != h.device_id.lower():
        raise FrameError("value_out_of_range", 0, f"device_id: need 12 lowercase hex digits, got {h.device_id!r}")
    parts = h.firmware.split(".")
    if len(parts) != 3 or not all(p.isdigit() and str(int(p)) == p for p in parts):
        raise FrameError("value_out_of_range", 0, f"firmware: need 'major.minor.patch', got {h.firmware!r}")
    fw = [_range(int(p), 0, 255, "firmware part") for p in parts]
    c = h.calibration
    u8, u16, u32 = 0xFF, 0xFFFF, 0xFFFFFFFF
    head = _HEADER_FMT.pack(
        _range(h.spec_version, 1, 2, "spec_version"), SENSOR_MODELS[h.sensor_model], device_id, *fw,
        (1 if h.has_mag else 0) | (sig.FLAG_SIGNED if signed else 0) | (FLAG_END_ANCHORED if h.end_anchored else 0),
        _range(h.capture_id, 0, u16, "capture_id"),
        _range(h.sample_count, 1, u32, "sample_count"), _range(h.odr_mhz, 1, u32, "odr_mhz"),
        _range(h.accel_range_g, 0, u16, "accel_range_g"), _range(h.gyro_range_dps, 0, u16, "gyro_range_dps"),
        _range(h.mag_range_uT, 0, u16, "mag_range_uT"), _range(h.accel_scale_ng, 0, u32, "accel_scale_ng"),
        _range(h.gyro_scale_udps, 0, u32, "gyro_scale_udps"), _range(h.mag_scale_pT, 0, u32, "mag_scale_pT"),
        _range(h.start_unix_ms, 0, 2**64 - 1, "start_unix_ms"), _range(h.start_uptime_ms, 0, u32, "start_uptime_ms"),
        _range(h.raw_per_frame, 0, u8, "raw_per_frame"), _range(h.traj_per_frame, 0, u8, "traj_per_frame"),
        _range(h.traj_stride, 0, u8, "traj_stride"), 0,
    )
    i16 = (-(2**15), 2**15 - 1)
    i32 = (-(2**31), 2**31 - 1)
    for name, values, (lo, hi) in (
        ("accel_bias", c.accel_bias, i16), ("accel_gain_ppm", c.accel_gain_ppm, i32),
        ("gyro_bias", c.gyro_bias, i16), ("gyro_gain_ppm", c.gyro_gain_ppm, i32),
        ("mag_hard_iron", c.mag_hard_iron, i16), ("mag_soft_iron_ppm", c.mag_soft_iron_ppm, i32),
    ):
        for v in values:
            _range(v, lo, hi, f"calibration.{name}")
    cal = _CAL_FMT.pack(
        _range(c.id, 0, u32, "calibration.id"), *c.accel_bias, *c.accel_gain_ppm, *c.gyro_bias,
        *c.gyro_gain_ppm, *c.mag_hard_iron, *c.mag_soft_iron_ppm,
    )
    if (h.spec_version == 2) != (h.highg is not None):
        raise FrameError("value_out_of_range", 0,
                         f"spec_version {h.spec_version} with{'' if h.highg else 'out'} a high-g block: "
                         "need spec_version 2 exactly when the header names a high-g accelerometer")
    return head + cal + (highg_header_block(h.highg) if h.highg is not None else b"")


def highg_header_block(g: HighGHeader) -> bytes:
    """The 52 bytes a spec_version 2 header adds after the calibration block (SPEC 4.5)."""
    if g.part not in HIGHG_PARTS:
        raise FrameError("value_out_of_range", 0, f"highg.part: need one of {sorted(HIGHG_PARTS)}, got {g.part!r}")
    if len(g.rotation_ppm) != 9:
        raise FrameError("value_out_of_range", 0, f"highg.rotation_ppm: need 9 values, got {len(g.rotation_ppm)}")
    for v in g.rotation_ppm:
        _range(v, -(2**31), 2**31 - 1, "highg.rotation_ppm")
    return _HIGHG_HEADER_FMT.pack(
        HIGHG_PARTS[g.part], _range(g.per_frame, 1, 0xFF, "highg.per_frame"),
        _range(g.range_g, 0, 0xFFFF, "highg.range_g"), _range(g.scale_ng, 0, 0xFFFFFFFF, "highg.scale_ng"),
        _range(g.odr_mhz, 1, 0xFFFFFFFF, "highg.odr_mhz"),
        _range(g.sample_count, 1, 0xFFFFFFFF, "highg.sample_count"), *g.rotation_ppm,
    )


def highg_body(first_index: int, t_first_us: int, samples: Sequence[Sequence[int]]) -> bytes:
    """HighGSamples body: u32 first_index, u8 count, i32 t_first_us, count x (i16 hx, hy, hz)."""
    out = [_HIGHG_PREFIX_FMT.pack(first_index, len(samples),
                                  _range(t_first_us, -(2**31), 2**31 - 1, "highg frame t_first_us"))]
    for k, s in enumerate(samples):
        if len(s) != 3:
            raise FrameError("value_out_of_range", 0, f"highg sample {first_index + k}: need 3 values, got {len(s)}")
        for v in s:
            _range(v, -(2**15), 2**15 - 1, f"highg sample {first_index + k} count")
        out.append(_HIGHG_FMT.pack(*s))
    return b"".join(out)


def frame(frame_type: int, body: bytes) -> bytes:
    return _PREFIX_FMT.pack(frame_type, len(body)) + body


def raw_body(first_index: int, samples: Sequence[Sequence[int]], has_mag: bool) -> bytes:
    fmt = _RAW_MAG_FMT if has_mag else _RAW_FMT
    width = 10 if has_mag else 7
    out = [_SAMPLES_FMT.pack(first_index, len(samples))]
    for k, s in enumerate(samples):
        if len(s) != width:
            raise FrameError("value_out_of_range", 0, f"raw sample {first_index + k}: need {width} values, got {len(s)}")
        _range(s[0], 0, 0xFFFF, f"raw sample {first_index + k} dt_us")
        for v in s[1:]:
            _range(v, -(2**15), 2**15 - 1, f"raw sample {first_index + k} count")
        out.append(fmt.pack(*s))
    return b"".join(out)


def traj_body(first_index: int, samples: Sequence[Sequence[int]]) -> bytes:
    out = [_SAMPLES_FMT.pack(first_index, len(samples))]
    for k, s in enumerate(samples):
        if len(s) != 7:
            raise FrameError("value_out_of_range", 0, f"trajectory sample {first_index + k}: need 7 values, got {len(s)}")
        for v in s[:6]:
            _range(v, -(2**15), 2**15 - 1, f"trajectory sample {first_index + k}")
        _range(s[6], 0, 0xFFFF, f"trajectory sample {first_index + k} speed_mmps")
        out.append(_TRAJ_FMT.pack(*s))
    return b"".join(out)


def end_body(raw_count: int, traj_count: int, stream_before: bytes) -> bytes:
    """SessionEnd body; the CRC covers the stream so far plus the two counts."""
    counts = struct.pack("<II", raw_count, traj_count)
    prefix = _PREFIX_FMT.pack(T_END, END_BODY_BYTES)
    return counts + struct.pack("<I", crc32(stream_before + prefix + counts))


def encode_stream(session: Session) -> bytes:
    """The canonical session stream: header, full RawSamples frames, Trajectory frames, end."""
    h = session.header
    if h.sample_count != len(session.raw):
        raise FrameError("value_out_of_range", 0,
                         f"header.sample_count is {h.sample_count} but raw holds {len(session.raw)} samples")
    if h.sample_count < 1:
        raise FrameError("value_out_of_range", 0, "a session needs at least 1 raw sample, got 0")
    if h.traj_count != len(session.trajectory):
        raise FrameError("value_out_of_range", 0,
                         f"traj_stride {h.traj_stride} needs {h.traj_count} trajectory samples, got {len(session.trajectory)}")
    if h.raw_per_frame < 1 or h.traj_per_frame < 1:
        raise FrameError("value_out_of_range", 0, "raw_per_frame and traj_per_frame: need at least 1, got 0")
    parts = [frame(T_HEADER, header_body(h, signed=session.signature is not None))]
    n = h.raw_per_frame
    for i in range(0, len(session.raw), n):
        parts.append(frame(T_RAW, raw_body(i, session.raw[i:i + n], h.has_mag)))
    if h.highg is not None:
        n = h.highg.per_frame
        frames = -(-len(session.highg) // n)
        if h.highg.sample_count != len(session.highg):
            raise FrameError("value_out_of_range", 0, f"header.highg.sample_count is {h.highg.sample_count} "
                                                      f"but highg holds {len(session.highg)} samples")
        if len(session.highg_frame_t_us) != frames:
            raise FrameError("value_out_of_range", 0, f"{len(session.highg)} high-g samples in frames of {n} need "
                                                      f"{frames} frame times, got {len(session.highg_frame_t_us)}")
        for k, i in enumerate(range(0, len(session.highg), n)):
            parts.append(frame(T_HIGHG, highg_body(i, session.highg_frame_t_us[k], session.highg[i:i + n])))
    n = h.traj_per_frame
    for i in range(0, len(session.trajectory), n):
        parts.append(frame(T_TRAJ, traj_body(i, session.trajectory[i:i + n])))
    if session.signature is not None:  # SPEC 13: last before the SessionEnd, inside its CRC
        parts.append(frame(sig.T_SIGNATURE, sig.signature_body(session.signature)))
    stream = b"".join(parts)
    return stream + frame(T_END, end_body(len(session.raw), len(session.trajectory), stream))


def signed_part(session: Session) -> bytes:
    """The stream bytes a Signature's HMAC covers (SPEC 13): everything before the Signature frame."""
    stream = encode_stream(session)
    return stream[:len(stream) - FRAME_PREFIX_BYTES - END_BODY_BYTES
                  - (FRAME_PREFIX_BYTES + sig.SIGNATURE_BODY_BYTES if session.signature is not None else 0)]


def chunk_stream(stream: bytes, chunk_bytes: int) -> list[bytes]:
    """Notification values (u16 seq + chunk) for a stream, seq 0, 1, 2, ..."""
    _range(chunk_bytes, 1, CHUNK_BYTES_MAX, "chunk_bytes")
    return [struct.pack("<H", k) + stream[i:i + chunk_bytes]
            for k, i in enumerate(range(0, len(stream), chunk_bytes))]


def log_from_records(records: Iterable[bytes]) -> bytes:
    """A capture log: each notification value prefixed by its u16 little-endian length."""
    return b"".join(struct.pack("<H", len(r)) + r for r in records)


def encode_capture_log(session: Session, chunk_bytes: int | None = None) -> bytes:
    """The canonical capture log of a session (SPEC 9, last paragraph)."""
    stream = encode_stream(session)
    cb = session.transport.chunk_bytes if chunk_bytes is None else chunk_bytes
    return log_from_records(chunk_stream(stream, cb))


# ---------------------------------------------------------------- decoding


class _Records:
    """Capture-log records sorted by seq, with stream position -> log offset mapping."""

    def __init__(self, data: bytes) -> None:
        n = len(data)
        if n == 0:
            raise FrameError("empty_log", 0, "capture log is empty: need at least one record")
        if self._in_order(data):
            return
        records: list[tuple[int, int, int]] = []  # (seq, record offset, chunk length)
        seen: set[int] = set()
        o = 0
        while o < n:
            if n - o < 2:
                raise FrameError("truncated", o, f"record length cut short: need 2 bytes, got {n - o}")
            length = data[o] | data[o + 1] << 8
            if not RECORD_LEN_MIN <= length <= RECORD_LEN_MAX:
                raise FrameError("bad_length", o,
                                 f"record length: need {RECORD_LEN_MIN}..{RECORD_LEN_MAX}, got {length}")
            if o + 2 + length > n:
                raise FrameError("truncated", o, f"record cut short: need {length} bytes, got {n - o - 2}")
            seq = data[o + 2] | data[o + 3] << 8
            if seq in seen:
                raise FrameError("duplicate_sequence", o, f"notification {seq} appears twice")
            seen.add(seq)
            records.append((seq, o, length - 2))
            o += 2 + length
        records.sort()
        for expected, (seq, offset, _) in enumerate(records):
            if seq != expected:
                missing = f"{expected}" if seq == expected + 1 else f"{expected}-{seq - 1}"
                raise FrameError("sequence_gap", offset, f"capture log has a gap: notifications {missing} missing")
        chunk_bytes = records[0][2]
        for k, (seq, offset, length) in enumerate(records):
            last = k == len(records) - 1
            if (length != chunk_bytes and not last) or length > chunk_bytes:
                raise FrameError("bad_length", offset,
                                 f"notification {seq}: need a {chunk_bytes}-byte chunk"
                                 f"{' or shorter' if last else ''}, got {length}")
        self.offsets = [offset for _, offset, _ in records]
        self.chunk_bytes = chunk_bytes
        self.log_length = n
        self.stream = b"".join(data[offset + 4:offset + 4 + length] for _, offset, length in records)

    def _in_order(self, data: bytes) -> bool:
        """The usual log, read at once: records 0, 1, 2 ... in order, all of the first one's
        length but the last (which may be shorter). False for anything else, which the loop in
        __init__ then reads and names (the same offsets, chunk size and stream either way)."""
        import numpy as np

        n = len(data)
        if n < 4:
            return False
        length = data[0] | data[1] << 8
        stride = length + 2
        if not RECORD_LEN_MIN <= length <= RECORD_LEN_MAX:
            return False
        full, rest = divmod(n, stride)
        if rest:  # a shorter last record must fill the log exactly
            if rest < 4 or (data[n - rest] | data[n - rest + 1] << 8) != rest - 2 or rest - 2 < RECORD_LEN_MIN:
                return False
        records = np.frombuffer(data, dtype=np.uint8, count=full * stride).reshape(full, stride)
        heads = records[:, :4].copy().view("<u2")  # (full, 2): length, seq
        if not (np.all(heads[:, 0] == length) and np.array_equal(heads[:, 1], np.arange(full))):
            return False
        if rest and (data[n - rest + 2] | data[n - rest + 3] << 8) != full:
            return False
        self.offsets = list(range(0, full * stride, stride)) + ([full * stride] if rest else [])
        self.chunk_bytes = length - 2
        self.log_length = n
        self.stream = records[:, 4:].tobytes() + (data[n - rest + 4:] if rest else b"")
        return True

    def log_offset(self, p: int) -> int:
        k = p // self.chunk_bytes
        return self.offsets[k] + 4 + (p - k * self.chunk_bytes)


def _parse_header(body: bytes, fail) -> SessionHeader:
    if len(body) < 1:
        fail("bad_length", f"SessionHeader body: need {HEADER_BODY_BYTES} bytes, got 0")
    if body[0] not in (1, 2):
        fail("unknown_version", f"spec version: need 1 or 2, got {body[0]}")
    need = HEADER_BODY_BYTES if body[0] == 1 else HEADER_V2_BODY_BYTES
    if len(body) != need:
        fail("bad_length", f"SessionHeader body (version {body[0]}): need {need} bytes, got {len(body)}")
    (version, model, device_id, fw_major, fw_minor, fw_patch, flags, capture_id, sample_count, odr_mhz,
     accel_range_g, gyro_range_dps, mag_range_ut, accel_scale_ng, gyro_scale_udps, mag_scale_pt,
     start_unix_ms, start_uptime_ms, raw_per_frame, traj_per_frame, traj_stride, reserved,
     ) = _HEADER_FMT.unpack_from(body, 0)
    cal = _CAL_FMT.unpack_from(body, _HEADER_FMT.size)
    for bad, what in (
        (model not in SENSOR_MODEL_NAMES, f"sensor_model: need 1..4, got {model}"),
        (flags & ~(1 | sig.FLAG_SIGNED | FLAG_END_ANCHORED), f"flags: need only bits 0, 1 and 2, got 0x{flags:02x}"),
        (sample_count == 0, "sample_count: need at least 1, got 0"),
        (odr_mhz == 0, "odr_mhz: need above 0, got 0"),
        (raw_per_frame == 0, "raw_per_frame: need at least 1, got 0"),
        (traj_per_frame == 0, "traj_per_frame: need at least 1, got 0"),
        (reserved != 0, f"reserved header byte: need 0, got {reserved}"),
    ):
        if bad:
            fail("bad_field", what)
    highg = None
    if version == 2:
        part, per_frame, range_g, scale_ng, g_odr, g_count, *rotation = _HIGHG_HEADER_FMT.unpack_from(
            body, HEADER_BODY_BYTES)
        for bad, what in (
            (part not in HIGHG_PART_NAMES, f"highg.part: need 1..2, got {part}"),
            (per_frame == 0, "highg.per_frame: need at least 1, got 0"),
            (g_odr == 0, "highg.odr_mhz: need above 0, got 0"),
            (g_count == 0, "highg.sample_count: need at least 1, got 0"),
        ):
            if bad:
                fail("bad_field", what)
        highg = HighGHeader(part=HIGHG_PART_NAMES[part], per_frame=per_frame, range_g=range_g,
                            scale_ng=scale_ng, odr_mhz=g_odr, sample_count=g_count,
                            rotation_ppm=tuple(rotation))
    return SessionHeader(
        sensor_model=SENSOR_MODEL_NAMES[model], device_id=device_id.hex(),
        firmware=f"{fw_major}.{fw_minor}.{fw_patch}", has_mag=bool(flags & 1), capture_id=capture_id,
        signed=bool(flags & sig.FLAG_SIGNED), end_anchored=bool(flags & FLAG_END_ANCHORED),
        sample_count=sample_count, odr_mhz=odr_mhz, accel_range_g=accel_range_g,
        gyro_range_dps=gyro_range_dps, mag_range_uT=mag_range_ut, accel_scale_ng=accel_scale_ng,
        gyro_scale_udps=gyro_scale_udps, mag_scale_pT=mag_scale_pt, start_unix_ms=start_unix_ms,
        start_uptime_ms=start_uptime_ms, raw_per_frame=raw_per_frame, traj_per_frame=traj_per_frame,
        traj_stride=traj_stride, spec_version=version, highg=highg,
        calibration=Calibration(
            id=cal[0], accel_bias=cal[1:4], accel_gain_ppm=cal[4:7], gyro_bias=cal[7:10],
            gyro_gain_ppm=cal[10:13], mag_hard_iron=cal[13:16], mag_soft_iron_ppm=cal[16:25],
        ),
    )


def decode_capture_log(data: bytes) -> Session:
    """Reassemble and decode a capture log, checking in the order of SPEC 5.1."""
    rec = _Records(bytes(data))
    stream = rec.stream
    size = len(stream)
    header: SessionHeader | None = None
    raw_chunks: list[bytes] = []  # RawSamples frames' sample bytes, unpacked once at the end
    raw_received = 0
    traj: list[tuple[int, ...]] = []
    highg: list[tuple[int, ...]] = []
    highg_t_us: list[int] = []
    seen_traj = seen_highg = False
    signature = None
    signed_end = 0
    p = 0
    # The common frame, checked in a few lines (set once the header is read): a RawSamples frame
    # in its place whose every field is right. Anything else, or any field wrong, goes through
    # the full checks below, which name the error in SPEC 5.1's order.
    raw_fast = None  # (per_frame, sample bytes, sample_count)

    def fail(code: str, message: str) -> None:
        raise FrameError(code, rec.log_offset(p), message)  # the offset of the frame being read

    while p < size:
        if size - p < FRAME_PREFIX_BYTES:
            fail("truncated", f"frame header cut short: need 3 bytes, got {size - p}")
        frame_type = stream[p]
        length = stream[p + 1] | stream[p + 2] << 8
        if frame_type == T_RAW and raw_fast is not None and SAMPLE_PREFIX_BYTES <= length <= size - p - FRAME_PREFIX_BYTES:
            first_index, count = _SAMPLES_FMT.unpack_from(stream, p + FRAME_PREFIX_BYTES)
            per_frame, sample_size, total = raw_fast
            if (first_index == raw_received and 0 < count <= per_frame and raw_received + count <= total
                    and length == SAMPLE_PREFIX_BYTES + count * sample_size):
                raw_chunks.append(stream[p + FRAME_PREFIX_BYTES + SAMPLE_PREFIX_BYTES:p + FRAME_PREFIX_BYTES + length])
                raw_received += count
                p += FRAME_PREFIX_BYTES + length
                continue
        if p + FRAME_PREFIX_BYTES + length > size:
            fail("truncated", f"frame too short: need {FRAME_PREFIX_BYTES + length} bytes, got {size - p}")
        if header is None and frame_type != T_HEADER:
            fail("missing_header", f"first frame: need a SessionHeader (type 1), got type {frame_type}")
        last_type = T_HIGHG if header is not None and header.highg is not None else T_END
        if not T_HEADER <= frame_type <= last_type and frame_type != sig.T_SIGNATURE:
            fail("unknown_frame_type", f"frame type (spec version {header.spec_version if header else 1}): "
                                       f"need 1..{last_type}, got {frame_type}")
        if header is not None and frame_type == T_HEADER:
            fail("unexpected_frame", "a second SessionHeader")
        if signature is not None and frame_type != T_END:
            fail("unexpected_frame", f"a frame of type {frame_type} after the Signature: need the SessionEnd")
        if frame_type == T_RAW and (seen_traj or seen_highg):
            fail("unexpected_frame", "a RawSamples frame after a HighGSamples or Trajectory frame")
        if frame_type == T_HIGHG and seen_traj:
            fail("unexpected_frame", "a HighGSamples frame after a Trajectory frame")
        if frame_type == T_TRAJ and header is not None and header.traj_stride == 0:
            fail("unexpected_frame", "a Trajectory frame while traj_stride is 0")
        if frame_type == sig.T_SIGNATURE and header is not None and not header.signed:
            fail("unexpected_frame", "a Signature frame but the header's flags bit 1 (signed) is clear")
        if frame_type == T_END and header is not None and header.signed and signature is None:
            fail("unexpected_frame", "a SessionEnd before the Signature the header's flags bit 1 promises")
        body = stream[p + FRAME_PREFIX_BYTES:p + FRAME_PREFIX_BYTES + length]

        if frame_type == T_HEADER:
            header = _parse_header(body, fail)
            raw_fast = (header.raw_per_frame, (_RAW_MAG_FMT if header.has_mag else _RAW_FMT).size, header.sample_count)
        elif frame_type == sig.T_SIGNATURE:
            signature = sig.parse_signature(body, fail)
            signed_end = p
            raw_fast = None  # only the SessionEnd may follow
        elif frame_type == T_HIGHG:
            assert header is not None and header.highg is not None
            raw_fast = None  # no RawSamples frame may follow
            g = header.highg
            if length < HIGHG_PREFIX_BYTES:
                fail("bad_length", f"HighGSamples body: need at least {HIGHG_PREFIX_BYTES} bytes, got {length}")
            first_index, count, t_first_us = _HIGHG_PREFIX_FMT.unpack_from(body, 0)
            if count == 0 or count > g.per_frame:
                fail("bad_field", f"HighGSamples count: need 1..{g.per_frame}, got {count}")
            need = HIGHG_PREFIX_BYTES + count * HIGHG_SAMPLE_BYTES
            if length != need:
                fail("bad_length", f"HighGSamples body for {count} samples: need {need} bytes, got {length}")
            if first_index != len(highg):
                fail("sample_index_mismatch", f"HighGSamples first_index: need {len(highg)}, got {first_index}")
            if len(highg) + count > g.sample_count:
                fail("count_mismatch", f"HighGSamples: header allows {g.sample_count} samples, "
                                       f"this frame brings {len(highg) + count}")
            highg.extend(_HIGHG_FMT.iter_unpack(body[HIGHG_PREFIX_BYTES:]))
            highg_t_us.append(t_first_us)
            seen_highg = True
        elif frame_type in (T_RAW, T_TRAJ):
            assert header is not None
            is_raw = frame_type == T_RAW
            name = "RawSamples" if is_raw else "Trajectory"
            if length < SAMPLE_PREFIX_BYTES:
                fail("bad_length", f"{name} body: need at least 5 bytes, got {length}")
            first_index, count = _SAMPLES_FMT.unpack_from(body, 0)
            per_frame = header.raw_per_frame if is_raw else header.traj_per_frame
            if count == 0 or count > per_frame:
                fail("bad_field", f"{name} count: need 1..{per_frame}, got {count}")
            if is_raw:
                fmt = _RAW_MAG_FMT if header.has_mag else _RAW_FMT
            else:
                fmt = _TRAJ_FMT
            need = SAMPLE_PREFIX_BYTES + count * fmt.size
            if length != need:
                fail("bad_length", f"{name} body for {count} samples: need {need} bytes, got {length}")
            so_far = raw_received if is_raw else len(traj)
            if first_index != so_far:
                fail("sample_index_mismatch", f"{name} first_index: need {so_far}, got {first_index}")
            total = header.sample_count if is_raw else header.traj_count
            if so_far + count > total:
                fail("count_mismatch", f"{name}: header allows {total} samples, this frame brings {so_far + count}")
            if is_raw:
                raw_chunks.append(body[SAMPLE_PREFIX_BYTES:])
                raw_received += count
            else:
                traj.extend(fmt.iter_unpack(body[SAMPLE_PREFIX_BYTES:]))
            seen_traj = seen_traj or not is_raw
            if seen_traj:
                raw_fast = None  # no RawSamples frame may follow
        else:
            assert header is not None
            if length != END_BODY_BYTES:
                fail("bad_length", f"SessionEnd body: need {END_BODY_BYTES} bytes, got {length}")
            raw_count, traj_count, crc = _END_FMT.unpack(body)
            actual = crc32(stream[:p + FRAME_PREFIX_BYTES + 8])
            if crc != actual:
                fail("crc_mismatch", f"session CRC-32: computed 0x{actual:08x}, frame says 0x{crc:08x}")
            if raw_count != header.sample_count or raw_count != raw_received:
                fail("count_mismatch", f"raw samples: header {header.sample_count}, received {raw_received}, "
                                       f"SessionEnd {raw_count}")
            if traj_count != header.traj_count or traj_count != len(traj):
                fail("count_mismatch", f"trajectory samples: expected {header.traj_count}, received {len(traj)}, "
                                       f"SessionEnd {traj_count}")
            if header.highg is not None and len(highg) != header.highg.sample_count:
                fail("count_mismatch", f"high-g samples: header {header.highg.sample_count}, received {len(highg)}")
            after = p + FRAME_PREFIX_BYTES + END_BODY_BYTES
            if after < size:
                raise FrameError("trailing_data", rec.log_offset(after),
                                 f"stream ends at the SessionEnd: need 0 more bytes, got {size - after}")
            sample_bytes = b"".join(raw_chunks)
            raw = RawRows(sample_bytes, _RAW_MAG_FMT if header.has_mag else _RAW_FMT)
            session = Session(
                header=header, raw=raw, trajectory=traj, end=SessionEnd(raw_count, traj_count, crc),
                transport=Transport(rec.chunk_bytes, len(rec.offsets)),
                highg=highg, highg_frame_t_us=highg_t_us, signature=signature,
                signed_message=stream[:signed_end] if signature is not None else None,
            )
            session.decoded_raw = DecodedRaw(raw, sample_bytes, header.has_mag)
            return session
        p += FRAME_PREFIX_BYTES + length
    raise FrameError("incomplete", rec.log_length, "capture log ends before the SessionEnd frame")
