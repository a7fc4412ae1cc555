#!/usr/bin/env python3
"""Write shared/frame_spec/vectors/*.json and index.json from the Python codec.

Run: .venv/bin/python shared/frame_spec/tools/make_vectors.py [--check]
`--check` compares with the committed files instead of writing (the tests run it that way).
Every invalid vector states the error code it is built to provoke; the script refuses to write a
vector whose decoded result differs, so a codec bug cannot slip silently into the vectors.
"""

from __future__ import annotations

import argparse
import json
import random
import struct
import sys
from pathlib import Path

from moladis.frames import (
    Calibration,
    Command,
    FrameError,
    Session,
    SessionHeader,
    Status,
    ThrowSummary,
    Transport,
    canonical_json,
    decode_capture_log,
    decode_command,
    decode_legacy_log,
    decode_status,
    decode_throw_summary,
    encode_capture_log,
    encode_command,
    encode_legacy_log,
    encode_status,
    encode_throw_summary,
)
from moladis.frames.model import RESULTS, STATES
from moladis.frames.stream import (
    T_END,
    T_HEADER,
    T_RAW,
    T_TRAJ,
    chunk_stream,
    encode_stream,
    end_body,
    frame,
    header_body,
    log_from_records,
    raw_body,
    traj_body,
)

sys.path.insert(0, str(Path(__file__).resolve().parent))
import end_anchored_vectors  # noqa: E402
import highg_vectors  # noqa: E402
import signature_vectors  # noqa: E402
import vault_vectors  # noqa: E402

VECTORS_DIR = Path(__file__).resolve().parent.parent / "vectors"
MAX_HEX_CHARS = 100_000

DECODERS = {
    "log": lambda b: decode_capture_log(b).to_canonical(),
    "legacy": lambda b: decode_legacy_log(b).to_canonical(),
    "status": lambda b: decode_status(b).to_canonical(),
    "command": lambda b: decode_command(b).to_canonical(),
    "throw_summary": lambda b: decode_throw_summary(b).to_canonical(),
}
RESULT_KEY = {"log": "session", "legacy": "session", "status": "status", "command": "command",
              "throw_summary": "throw_summary"}
# SPEC 13.5: a `verify:` answer has two keys beside "ok"; the Python testee writes it.
from moladis.frames.testee import answer as _testee_answer  # noqa: E402


# ------------------------------------------------------------------ building blocks


def session(n: int = 4, *, has_mag: bool = False, traj_stride: int = 0, rpf: int = 16, tpf: int = 16,
            chunk: int = 242, seed: int = 1, **header_fields) -> Session:
    """A deterministic session of `n` samples with plausible-looking counts."""
    rng = random.Random(seed)
    width = 9 if has_mag else 6
    raw = [tuple([0 if i == 0 else 2100 + rng.randint(-3, 3)] + [rng.randint(-4000, 4000) for _ in range(width)])
           for i in range(n)]
    h = SessionHeader(
        sensor_model="LSM9DS1", device_id="c0ffee123456", firmware="1.2.3", has_mag=has_mag,
        capture_id=7, sample_count=n, odr_mhz=476000, accel_range_g=16, gyro_range_dps=2000,
        mag_range_uT=400 if has_mag else 0, accel_scale_ng=732000, gyro_scale_udps=70000,
        mag_scale_pT=14000 if has_mag else 0, start_unix_ms=1765584000000, start_uptime_ms=123456,
        raw_per_frame=rpf, traj_per_frame=tpf, traj_stride=traj_stride,
    )
    for key, value in header_fields.items():
        setattr(h, key, value)
    traj = []
    for i in range(h.traj_count):
        t = i * traj_stride
        traj.append((t * 3, -t * 2, t, 100 + t, -50 - t, 7 * t, 200 + 5 * t))
    return Session(header=h, raw=raw, trajectory=traj, transport=Transport(chunk, 0))


def log_of(s: Session, chunk: int | None = None) -> bytes:
    return encode_capture_log(s, chunk)


def records_of(log: bytes) -> list[bytes]:
    """Split a capture log into its notification values."""
    out, o = [], 0
    while o < len(log):
        n = struct.unpack_from("<H", log, o)[0]
        out.append(log[o + 2:o + 2 + n])
        o += 2 + n
    return out


def stream_log(stream: bytes, chunk: int = 242) -> bytes:
    return log_from_records(chunk_stream(stream, chunk))


def log_offset(p: int, chunk: int) -> int:
    """Log offset of stream position `p` in an in-order log of `chunk`-byte notifications."""
    return (p // chunk) * (chunk + 4) + 4 + p % chunk


def with_end(stream: bytes, raw_count: int, traj_count: int) -> bytes:
    """Append a SessionEnd with the given counts and a correct CRC."""
    return stream + frame(T_END, end_body(raw_count, traj_count, stream))


def frames_of(s: Session) -> list[bytes]:
    """The frames of a canonical stream, without the SessionEnd."""
    stream = encode_stream(s)
    out, p = [], 0
    while p < len(stream):
        n = struct.unpack_from("<H", stream, p + 1)[0]
        out.append(stream[p:p + 3 + n])
        p += 3 + n
    assert out[-1][0] == T_END
    return out[:-1]


# ------------------------------------------------------------------ vector table

VECTORS: list[dict] = []


def add(name: str, kind: str, data: bytes, description: str, *, error: str | None = None,
        offset: int | None = None, roundtrip: bool | None = None) -> None:
    try:
        if kind == "verify":
            result = json.loads(_testee_answer(f"verify:{data.hex()}"))
        else:
            result = {"ok": True, RESULT_KEY[kind]: DECODERS[kind](data)}
    except FrameError as exc:
        result = exc.to_canonical()
    if error is None:
        if not result["ok"]:
            raise SystemExit(f"{name}: built as valid but decodes to {result}")
    else:
        if result.get("error") != error or (offset is not None and result["offset"] != offset):
            raise SystemExit(f"{name}: built to fail with {error} at {offset}, decodes to {result}")
    if roundtrip is None:
        roundtrip = error is None
    if roundtrip:
        again = reencode(kind, result[RESULT_KEY[kind]])
        if again != data:
            raise SystemExit(f"{name}: marked round-trip but re-encodes differently")
    if len(data) * 2 > MAX_HEX_CHARS:
        raise SystemExit(f"{name}: {len(data) * 2} hex characters, the limit is {MAX_HEX_CHARS}")
    VECTORS.append({"name": name, "description": description, "kind": kind, "hex": data.hex(),
                    "roundtrip": roundtrip, "expect": result})


def reencode(kind: str, canonical: dict) -> bytes:
    if kind == "log":
        return encode_capture_log(Session.from_canonical(canonical))
    if kind == "legacy":
        return encode_legacy_log(canonical["legacy"])
    if kind == "status":
        return encode_status(Status.from_canonical(canonical))
    if kind == "throw_summary":
        return encode_throw_summary(ThrowSummary.from_canonical(canonical))
    return encode_command(Command.from_canonical(canonical))


def prefix_split(log: bytes, chunk: int) -> bool:
    """Whether some frame's 3-byte type+len prefix straddles two notifications."""
    stream = b"".join(r[2:] for r in records_of(log))
    p = 0
    while p < len(stream):
        if p // chunk != (p + 2) // chunk:
            return True
        p += 3 + struct.unpack_from("<H", stream, p + 1)[0]
    return False


def valid_logs() -> None:
    add("log_one_sample_mtu247", "log", log_of(session(1)),
        "Smallest session: one raw sample, no magnetometer, no trajectory, one notification.")
    add("log_one_sample_mtu23", "log", log_of(session(1), 18),
        "One raw sample at the minimum MTU: 18-byte chunks, the header spans eight notifications.")
    add("log_raw_nomag_mtu23", "log", log_of(session(9, rpf=4), 18),
        "Nine raw samples without magnetometer, 4 per frame (last frame holds 1), MTU 23.")
    add("log_raw_mag_mtu23", "log", log_of(session(7, has_mag=True, rpf=3), 18),
        "Seven raw samples with magnetometer (20-byte samples), 3 per frame, MTU 23.")
    add("log_raw_mag_mtu247", "log", log_of(session(24, has_mag=True, rpf=11)),
        "24 raw samples with magnetometer, 11 per frame, MTU 247 (242-byte chunks).")
    add("log_traj_stride1_mtu247", "log", log_of(session(20, traj_stride=1, tpf=16)),
        "Trajectory for every raw sample (traj_stride 1): 20 raw and 20 trajectory samples.")
    add("log_traj_stride4_mtu23", "log", log_of(session(10, traj_stride=4, tpf=2, rpf=5), 18),
        "traj_stride 4 over 10 raw samples gives ceil(10/4) = 3 trajectory samples, MTU 23.")
    add("log_traj_stride255", "log", log_of(session(3, traj_stride=255)),
        "traj_stride 255 with 3 raw samples: exactly one trajectory sample.")
    s = session(4, has_mag=True, traj_stride=2)
    s.raw = [(0, 32767, -32768, 32767, -32768, 32767, -32768, 32767, -32768, 32767),
             (65535, -32768, 32767, -32768, 32767, -32768, 32767, -32768, 32767, -32768),
             (1, -1, 0, 1, -1, 0, 1, -1, 0, 1), (0, 0, 0, 0, 0, 0, 0, 0, 0, 0)]
    s.trajectory = [(32767, -32768, 32767, -32768, 32767, -32768, 65535), (-32768, 32767, 0, -1, 1, 0, 0)]
    add("log_i16_extremes", "log", log_of(s),
        "int16 minimum and maximum in every raw and trajectory field, dt_us 65535 and 0, speed 65535.")
    s = session(3)
    s.raw = [(0, 1, 2, 3, 4, 5, 6), (65535, 1, 2, 3, 4, 5, 6), (65535, 1, 2, 3, 4, 5, 6)]
    add("log_dt_65535", "log", log_of(s), "Two steps of the largest dt_us, 65535 microseconds.")
    s = session(2, capture_id=0xFFFF, start_unix_ms=2**64 - 1, start_uptime_ms=2**32 - 1,
                odr_mhz=2**32 - 1, accel_scale_ng=2**32 - 1, gyro_scale_udps=2**32 - 1, mag_scale_pT=2**32 - 1,
                accel_range_g=0xFFFF, gyro_range_dps=0xFFFF, mag_range_uT=0xFFFF, rpf=255, tpf=255,
                device_id="ffffffffffff", firmware="255.255.255")
    s.header.calibration = Calibration(id=2**32 - 1, accel_bias=(-32768, 32767, 0),
                                       accel_gain_ppm=(-(2**31), 2**31 - 1, 0), gyro_bias=(32767, -32768, 1),
                                       gyro_gain_ppm=(2**31 - 1, -(2**31), -1), mag_hard_iron=(-1, 32767, -32768),
                                       mag_soft_iron_ppm=(2**31 - 1, -(2**31), 0, 1, -1, 999999, -999999, 0, 1000000))
    add("log_header_maxima", "log", log_of(s),
        "Every header field at its maximum: start_unix_ms 2^64-1 (u64; TS needs BigInt), u32 scales, "
        "capture_id 0xFFFF, i16/i32 calibration extremes.")
    add("log_simulated_device", "log", log_of(session(4, traj_stride=1, device_id="ffffffffffff")),
        "The web app's simulated device: device_id ffffffffffff, reserved for it (SPEC 4.1). It decodes "
        "like any capture; the server stores its throw as simulated.")
    s = session(3, start_unix_ms=0, start_uptime_ms=0, capture_id=0, device_id="000000000000",
                firmware="0.0.0", rpf=1, tpf=1)
    add("log_header_zeros", "log", log_of(s), "Header fields at zero where allowed; one sample per frame.")
    s = session(6, has_mag=True, seed=5)
    s.header.calibration = Calibration(id=42, accel_bias=(12, -7, 30), accel_gain_ppm=(-1500, 800, 0),
                                       gyro_bias=(-3, 4, -5), gyro_gain_ppm=(250, -250, 100),
                                       mag_hard_iron=(-120, 340, -56),
                                       mag_soft_iron_ppm=(1010000, -2000, 1500, -2000, 990000, 300, 1500, 300, 1005000))
    add("log_calibration", "log", log_of(s), "A non-identity calibration with negative biases and gains.")
    add("log_bmi270_bmm150", "log", log_of(session(5, has_mag=True, sensor_model="BMI270_BMM150", accel_scale_ng=488281,
                                                  gyro_scale_udps=60976, mag_scale_pT=312500, mag_range_uT=1300)),
        "Rev2 board: BMI270 with BMM150 magnetometer and its scale factors.")
    add("log_lsm6dso32", "log", log_of(session(5, sensor_model="LSM6DSO32", accel_range_g=32,
                                              accel_scale_ng=976000)), "LSM6DSO32 at +-32 g, no magnetometer.")
    add("log_high_g", "log", log_of(session(5, sensor_model="HIGH_G", accel_range_g=200,
                                           accel_scale_ng=49000000)), "HIGH_G model: a +-200 g accelerometer.")
    # Find a framing at MTU 23 in which a frame's type/len prefix is cut by a notification boundary.
    for rpf in range(1, 16):
        candidate = log_of(session(12, rpf=rpf, traj_stride=3, tpf=2), 18)
        if prefix_split(candidate, 18):
            break
    else:
        raise SystemExit("no MTU-23 framing splits a frame prefix")
    add("log_prefix_split_mtu23", "log", candidate,
        f"MTU 23, raw_per_frame {rpf}: a frame's type/len prefix spans two notifications.")
    s = session(40, traj_stride=2, rpf=16, tpf=8)
    add("log_mtu100", "log", log_of(s, 95), "An intermediate MTU of 100: 95-byte chunks.")
    for n in range(1, 40):
        candidate = log_of(session(n), 18)
        if len(records_of(candidate)[-1]) == 3:
            break
    add("log_last_chunk_one_byte", "log", candidate,
        f"{n} samples at MTU 23: the stream length leaves exactly 1 byte for the last notification.")
    add("log_uneven_dt", "log", _uneven(), "Uneven sample steps: 0, 1, 2100, 4200, 17.")
    add("log_raw_per_frame_255", "log", log_of(session(300, rpf=255, seed=9)),
        "300 samples with raw_per_frame 255: one full frame of 255 samples spanning notifications, then 45.")
    base = log_of(session(10, traj_stride=2, rpf=3, tpf=2), 18)
    recs = records_of(base)
    order = list(range(len(recs)))
    random.Random(3).shuffle(order)
    add("log_reordered_complete", "log", log_from_records(recs[k] for k in order),
        "A complete MTU-23 log whose notifications arrived shuffled; decodes like the sorted one.",
        roundtrip=False)
    late = recs[:2] + recs[3:] + [recs[2]]
    add("log_resend_arrived_last", "log", log_from_records(late),
        "Notification 2 was lost and resent after the last one (a resend arrives late).", roundtrip=False)
    add("log_complete_capture", "log", _complete_capture(247),
        "A complete small capture: 100 samples of a simulated arm swing, magnetometer, trajectory every "
        "2nd sample, MTU 247, as capture_log_from_imu writes it.")
    add("log_complete_capture_mtu23", "log", _complete_capture(23),
        "The same capture at MTU 23 (18-byte chunks).")
    highg_vectors.valid(add, session, log_of)
    signature_vectors.valid(add, session, log_of)
    end_anchored_vectors.valid(add, session, log_of, signature_vectors.TEST_SECRET)


def _uneven() -> bytes:
    s = session(5, rpf=2)
    s.raw = [(dt,) + r[1:] for dt, r in zip((0, 1, 2100, 4200, 17), s.raw)]
    return log_of(s)


def _complete_capture(mtu: int) -> bytes:
    import numpy as np

    from moladis.frames import capture_log_from_imu

    n = 100
    time_s = np.arange(n) / 476.0
    phase = 2 * np.pi * 1.5 * time_s
    accel_g = np.stack([np.sin(phase) * 3.0, np.cos(phase) * 2.0, 1.0 + 0.5 * np.sin(2 * phase)], axis=1)
    gyro_dps = np.stack([np.cos(phase) * 300.0, np.sin(phase) * -150.0, 900.0 * np.sin(phase / 2)], axis=1)
    mag_uT = np.stack([20.0 + 5 * np.cos(phase), -5.0 + 5 * np.sin(phase), np.full(n, -40.0)], axis=1)

    class Samples:  # duck-typed ImuSamples, so the vectors do not depend on moladis.kinematics
        pass

    samples = Samples()
    samples.time_s, samples.accel_g, samples.gyro_dps, samples.mag_uT = time_s, accel_g, gyro_dps, mag_uT
    t = time_s[::2]
    traj = np.stack([0.8 * np.sin(2 * t), 0.8 * (1 - np.cos(2 * t)), 0.1 * t, 1.6 * np.cos(2 * t),
                     1.6 * np.sin(2 * t), np.full(len(t), 0.1), np.full(len(t), 1.6)], axis=1)
    return capture_log_from_imu(samples, sensor_model="LSM9DS1", mtu=mtu, capture_id=3,
                                device_id=bytes.fromhex("a1b2c3d4e5f6"), trajectory=traj, traj_stride=2,
                                start_unix_ms=1765584000123, start_uptime_ms=98765)


def valid_others() -> None:
    add("legacy_simple", "legacy", encode_legacy_log([(0, 0, 0, 0), (12, 34, 56, 78), (123, 456, 789, 1011)]),
        "Three thesis frames as dtostrf(v, 5, 2) writes them, space padded.")
    add("legacy_negative_padded", "legacy",
        encode_legacy_log([(-123, -5, 999, 9999), (-999, -100, -1, 0), (9999, 1, -50, 305)]),
        "Negative values that fit in 5 characters (-9.99, -0.05), and 99.99.")
    minus_zero = struct.pack("<H", 20) + b"-0.00 0.00-0.01 0.01"
    add("legacy_minus_zero", "legacy", minus_zero + encode_legacy_log([(1, 2, 3, 4)]),
        "'-0.00' decodes to 0, so the log does not round-trip; '-0.01' and ' 0.01' are hundredths.", roundtrip=False)
    add("legacy_leading_zeros", "legacy", struct.pack("<H", 20) + b"01.23-1.00 0.0500.50",
        "Fields with leading zeros ('01.23', '00.50') are well formed; re-encoding drops them.", roundtrip=False)
    results = list(RESULTS)
    for k, state in enumerate(STATES):
        st = Status(state=state, battery_pct=(k * 37) % 101 if k != 7 else 255, firmware=f"1.{k}.{2 * k}",
                    mtu=(23, 247, 185, 23, 247, 100, 247, 23)[k], captures_held=k % 3,
                    oldest_capture_id=0xFFFF if k % 3 == 0 else 100 + k, last_result=results[k],
                    last_peak_speed_cmps=0xFFFF if k < 4 else 2345 + k, status_version=1)
        add(f"status_{state}", "status", encode_status(st),
            f"Status version 1 (14 bytes) in state {state} (last_result {results[k]}).")
    # Version 2 (18 bytes): which IMU and high-g add-on were found at boot, and the free heap.
    for name, imu, highg, heap, what in (
        ("status_v2_lsm9ds1", "LSM9DS1", "none", 31744, "an LSM9DS1 board, no add-on, 31744 B free"),
        ("status_v2_bmi270_adxl375", "BMI270_BMM150", "ADXL375", 27136, "a Rev2 board with an ADXL375 add-on"),
        ("status_v2_h3lis331dl_heap_saturated", "LSM9DS1", "H3LIS331DL", 0xFFFF,
         "an H3LIS331DL add-on; free heap 65535 = 65535 B or more (saturated)"),
        ("status_v2_unknown", "unknown", "none", 0, "IMU not identified, heap not measured (0)"),
    ):
        st = Status(state="ready", battery_pct=64, firmware="2.1.0", mtu=247, captures_held=1,
                    oldest_capture_id=12, last_result="ok", last_peak_speed_cmps=2412, imu=imu, highg=highg,
                    free_heap_bytes=heap)
        add(name, "status", encode_status(st), f"Status version 2: {what}.")
    commands = [
        Command("start_capture"), Command("start_transfer", capture_id=0xFFFF),
        Command("resend", capture_id=7, from_seq=12, to_seq=0xFFFF),
        Command("ack", capture_id=0, crc32=0xFFFFFFFF), Command("set_time", unix_ms=2**64 - 1),
        Command("abort"),
    ]
    for c in commands:
        add(f"command_{c.op}", "command", encode_command(c), f"The {c.op} command.")
    add("command_set_time_realistic", "command", encode_command(Command("set_time", unix_ms=1765584000000)),
        "set_time with a 2025 wall clock.")
    vault_vectors.valid(add)


def invalid_logs() -> None:
    s = session(6, traj_stride=2, rpf=4, tpf=2)
    good = log_of(s, 18)
    recs = records_of(good)
    add("log_empty", "log", b"", "No bytes at all.", error="empty_log", offset=0)
    add("log_truncated_length_prefix", "log", good + b"\x14", "A lone byte after the last record.",
        error="truncated", offset=len(good))
    add("log_truncated_record", "log", good[:-5], "The last record is cut 5 bytes short.",
        error="truncated", offset=len(good) - 2 - len(recs[-1]))
    add("log_record_length_too_small", "log", struct.pack("<HH", 2, 0),
        "A record of length 2 (seq and no chunk).", error="bad_length", offset=0)
    add("log_record_length_overflow", "log", struct.pack("<H", 245) + bytes(245),
        "A record of length 245, above the 244 maximum.", error="bad_length", offset=0)
    dup_at = sum(2 + len(r) for r in recs[:4])
    add("log_duplicate_sequence", "log", log_from_records(recs[:4] + [recs[3]] + recs[4:]),
        "Notification 3 appears twice.", error="duplicate_sequence", offset=dup_at)
    gap = recs[:5] + recs[8:]
    add("log_sequence_gap", "log", log_from_records(gap), "Notifications 5-7 are missing.",
        error="sequence_gap", offset=sum(2 + len(r) for r in recs[:5]))
    add("log_missing_seq0", "log", log_from_records(recs[1:]), "Notification 0 is missing.",
        error="sequence_gap", offset=0)
    short = recs[:3] + [recs[3][:-1]] + recs[4:]
    add("log_chunk_length_mismatch", "log", log_from_records(short),
        "Notification 3 carries 17 chunk bytes instead of 18.", error="bad_length",
        offset=sum(2 + len(r) for r in recs[:3]))
    longer = recs[:-1] + [recs[-1] + bytes(18)]
    add("log_last_chunk_longer", "log", log_from_records(longer),
        "The last notification carries more than chunk_bytes.", error="bad_length",
        offset=sum(2 + len(r) for r in recs[:-1]))
    frames = frames_of(s)
    stream = b"".join(frames)
    cut = stream_log(b"".join(frames[:2]) + frames[2][:10], 18)
    add("log_truncated_frame", "log", cut, "The stream ends 10 bytes into the second RawSamples frame.",
        error="truncated")
    add("log_truncated_frame_prefix", "log", stream_log(frames[0] + b"\x02\x13", 18),
        "The stream ends after 2 bytes of a frame prefix.", error="truncated")
    add("log_frame_length_overflow", "log", stream_log(frames[0] + frame(T_RAW, frames[1][3:])[:1] + b"\xff\xff"
                                                     + frames[1][3:], 18),
        "A RawSamples frame whose len (65535) runs past the end of the stream.", error="truncated")
    add("log_incomplete", "log", stream_log(stream, 18), "Every frame but the SessionEnd.", error="incomplete",
        offset=len(stream_log(stream, 18)))
    add("log_incomplete_header_only", "log", stream_log(frames[0], 242), "Only a SessionHeader arrived.",
        error="incomplete")
    add("log_missing_header", "log", stream_log(b"".join(frames[1:]), 18),
        "The stream starts with a RawSamples frame.", error="missing_header", offset=4)
    add("log_missing_header_unknown_type", "log", stream_log(frame(9, bytes(4)) + stream, 242),
        "The first frame has type 9: missing_header is checked before unknown_frame_type.",
        error="missing_header", offset=4)
    add("log_unknown_frame_type", "log", stream_log(frames[0] + frame(5, bytes(3)) + b"".join(frames[1:]), 18),
        "A frame of type 5 after the header.", error="unknown_frame_type")
    add("log_unknown_frame_type_zero", "log", stream_log(frames[0] + frame(0, b""), 242),
        "A frame of type 0 after the header.", error="unknown_frame_type", offset=4 + len(frames[0]))
    v3 = bytearray(frames[0]); v3[3] = 3
    add("log_unknown_version", "log", stream_log(bytes(v3) + b"".join(frames[1:]), 18),
        "spec_version 3 in the header.", error="unknown_version", offset=4)
    add("log_unknown_version_short_header", "log", stream_log(frame(T_HEADER, b"\x03\x01"), 242),
        "A 2-byte header body of version 3: the version is judged before the length.",
        error="unknown_version", offset=4)
    add("log_header_empty_body", "log", stream_log(frame(T_HEADER, b"") + stream[len(frames[0]):], 18),
        "A SessionHeader with len 0.", error="bad_length", offset=4)
    body = header_body(s.header)
    add("log_header_bad_length", "log", stream_log(frame(T_HEADER, body[:137]) + stream[len(frames[0]):], 18),
        "A version-1 SessionHeader of 137 bytes.", error="bad_length", offset=4)
    for name, off, value, what in (
        ("sensor_model", 1, 0, "sensor_model 0"), ("sensor_model_5", 1, 5, "sensor_model 5"),
        ("flags", 11, 0x08, "flags bit 3 set"), ("sample_count", 14, 0, "sample_count 0"),
        ("odr", 18, 0, "odr_mhz 0"), ("raw_per_frame", 52, 0, "raw_per_frame 0"),
        ("traj_per_frame", 53, 0, "traj_per_frame 0"), ("reserved", 55, 1, "reserved byte 1"),
    ):
        b = bytearray(body)
        if name in ("sample_count", "odr"):
            b[off:off + 4] = bytes(4)
        else:
            b[off] = value
        add(f"log_bad_field_{name}", "log", stream_log(frame(T_HEADER, bytes(b)) + stream[len(frames[0]):], 18),
            f"A header with {what}.", error="bad_field", offset=4)
    raw_frames = [f for f in frames if f[0] == T_RAW]
    traj_frames = [f for f in frames if f[0] == T_TRAJ]
    add("log_second_header", "log", stream_log(frames[0] + frames[0] + stream[len(frames[0]):], 242),
        "Two SessionHeaders.", error="unexpected_frame", offset=4 + len(frames[0]))
    add("log_raw_after_trajectory", "log",
        stream_log(frames[0] + raw_frames[0] + traj_frames[0] + raw_frames[1], 242),
        "A RawSamples frame after a Trajectory frame.", error="unexpected_frame",
        offset=4 + len(frames[0]) + len(raw_frames[0]) + len(traj_frames[0]))
    s0 = session(3, traj_stride=0)
    f0 = frames_of(s0)
    add("log_trajectory_without_stride", "log",
        stream_log(b"".join(f0) + frame(T_TRAJ, traj_body(0, [(1, 2, 3, 4, 5, 6, 7)])), 242),
        "A Trajectory frame while traj_stride is 0.", error="unexpected_frame",
        offset=4 + len(b"".join(f0)))
    hdr = frames[0]
    add("log_raw_count_zero", "log", stream_log(hdr + frame(T_RAW, struct.pack("<IB", 0, 0)), 242),
        "A RawSamples frame with count 0.", error="bad_field", offset=4 + len(hdr))
    add("log_raw_count_above_per_frame", "log", stream_log(hdr + frame(T_RAW, raw_body(0, s.raw[:5], False)), 242),
        "A RawSamples frame of 5 samples while raw_per_frame is 4.", error="bad_field", offset=4 + len(hdr))
    add("log_raw_short_body", "log", stream_log(hdr + frame(T_RAW, b"\x00\x00\x00"), 242),
        "A RawSamples body of 3 bytes, shorter than its 5-byte prefix.", error="bad_length", offset=4 + len(hdr))
    add("log_raw_length_mismatch", "log", stream_log(hdr + frame(T_RAW, raw_body(0, s.raw[:2], False) + b"\x00"), 242),
        "A RawSamples frame of count 2 with one byte too many.", error="bad_length", offset=4 + len(hdr))
    add("log_raw_mag_size_without_flag", "log",
        stream_log(hdr + frame(T_RAW, struct.pack("<IB", 0, 1) + bytes(20)), 242),
        "A 20-byte (magnetometer) sample while the header says no magnetometer.", error="bad_length",
        offset=4 + len(hdr))
    add("log_sample_index_mismatch", "log",
        stream_log(hdr + frame(T_RAW, raw_body(0, s.raw[:4], False)) + frame(T_RAW, raw_body(5, s.raw[4:], False)), 242),
        "The second RawSamples frame says first_index 5 after 4 samples.", error="sample_index_mismatch",
        offset=4 + len(hdr) + 3 + 5 + 4 * 14)
    s2 = session(6, rpf=4)
    h2 = frames_of(s2)[0]
    add("log_too_many_raw", "log",
        stream_log(h2 + frame(T_RAW, raw_body(0, s.raw[:4], False)) + frame(T_RAW, raw_body(4, s.raw[:4], False)), 242),
        "Eight raw samples arrive for a sample_count of 6.", error="count_mismatch", offset=4 + len(h2) + 3 + 5 + 56)
    add("log_too_many_trajectory", "log",
        stream_log(hdr + b"".join(raw_frames) + traj_frames[0] + traj_frames[1]
                   + frame(T_TRAJ, traj_body(3, [(0,) * 7])), 242),
        "Four trajectory samples for ceil(6/2) = 3 promised.", error="count_mismatch")
    add("log_bad_crc", "log", _flip_crc(good, s), "The SessionEnd CRC-32 is off by one.", error="crc_mismatch")
    flipped = bytearray(stream_log(with_end(stream, 6, 3), 18))
    flipped[log_offset(160, 18)] ^= 0x01  # a stream byte inside the first raw sample's counts
    add("log_bit_flip_in_sample", "log", bytes(flipped), "One bit of a raw sample flipped in transit.",
        error="crc_mismatch")
    add("log_end_bad_length", "log", stream_log(stream + frame(T_END, bytes(8)), 18),
        "A SessionEnd body of 8 bytes.", error="bad_length")
    add("log_end_count_mismatch", "log", stream_log(with_end(stream, 5, 3), 18),
        "SessionEnd says 5 raw samples (CRC correct) where 6 arrived.", error="count_mismatch")
    add("log_end_traj_count_mismatch", "log", stream_log(with_end(stream, 6, 2), 18),
        "SessionEnd says 2 trajectory samples where 3 arrived.", error="count_mismatch")
    add("log_end_before_all_samples", "log", stream_log(with_end(hdr + raw_frames[0], 6, 3), 18),
        "A SessionEnd after 4 of 6 raw samples and no trajectory.", error="count_mismatch")
    add("log_trailing_data", "log", stream_log(with_end(stream, 6, 3) + b"\x00\x01", 18),
        "Two stream bytes after the SessionEnd.", error="trailing_data")
    trailing_frame = with_end(stream, 6, 3) + frame(T_END, bytes(12))
    add("log_trailing_frame", "log", stream_log(trailing_frame, 242),
        "A second SessionEnd after the first.", error="trailing_data",
        offset=log_offset(len(with_end(stream, 6, 3)), 242))
    # Offsets map back into the log even when notifications arrived out of order.
    bad = bytearray(with_end(stream, 6, 3)); bad[-1] ^= 0xFF
    recs_bad = records_of(stream_log(bytes(bad), 18))
    shuffled = [recs_bad[-1]] + recs_bad[:-1]
    end_at = len(bad) - 15
    k = end_at // 18
    at = shuffled.index(recs_bad[k])
    expected_at = sum(2 + len(r) for r in shuffled[:at]) + 4 + end_at - k * 18
    add("log_reordered_bad_crc", "log", log_from_records(shuffled),
        "The last notification arrived first and the CRC is wrong: the error offset is where the "
        "SessionEnd's type byte sits in the reordered log.", error="crc_mismatch",
        offset=expected_at)
    highg_vectors.invalid(add, session, stream_log, with_end)
    signature_vectors.invalid(add, session, stream_log, with_end, highg_vectors.dual)
    end_anchored_vectors.invalid(add, session, stream_log, with_end, signature_vectors.TEST_SECRET)


def _flip_crc(log: bytes, s: Session) -> bytes:
    stream = encode_stream(s)
    stream = stream[:-4] + struct.pack("<I", (struct.unpack("<I", stream[-4:])[0] + 1) & 0xFFFFFFFF)
    return stream_log(stream, 18)


def invalid_others() -> None:
    good = encode_legacy_log([(1, 2, 3, 4), (5, 6, 7, 8)])
    add("legacy_empty", "legacy", b"", "No bytes at all.", error="empty_log", offset=0)
    add("legacy_six_char_negative", "legacy",
        good + struct.pack("<H", 20) + b"-12.34 1.00 2.00 3.0",
        "dtostrf(-12.34, 5, 2) writes 6 characters and shifts every field after it.",
        error="legacy_malformed", offset=len(good) + 2)
    add("legacy_shift_in_later_field", "legacy", struct.pack("<H", 20) + b" 1.00-10.50 2.00 3.0",
        "A 6-character y shifts z and speed: the y field is the first malformed one.",
        error="legacy_malformed", offset=2 + 5)
    add("legacy_non_numeric", "legacy", struct.pack("<H", 20) + b" 1.00 2.00 3.00 x.yz",
        "A non-numeric speed field.", error="legacy_malformed", offset=2 + 15)
    add("legacy_nul_bytes", "legacy", struct.pack("<H", 20) + b" 1.00 2.00\x00\x00\x00\x00\x00 3.00",
        "NUL bytes in place of a field.", error="legacy_malformed", offset=2 + 10)
    add("legacy_newline_field", "legacy", struct.pack("<H", 20) + b"1.23\n 2.00 3.00 4.00",
        "'1.23\\n': a newline is not the end of the field (a regex $ would accept it).",
        error="legacy_malformed", offset=2)
    add("legacy_one_decimal", "legacy", struct.pack("<H", 20) + b"  1.2 2.00 3.00 4.00",
        "A field with one decimal.", error="legacy_malformed", offset=2)
    add("legacy_wrong_length", "legacy", good + struct.pack("<H", 19) + b" 1.00 2.00 3.00 4.0",
        "A 19-byte legacy record.", error="legacy_bad_length", offset=len(good))
    add("legacy_framing_before_fields", "legacy",
        struct.pack("<H", 20) + b"-12.34 1.00 2.00 3.0" + struct.pack("<H", 21) + b" 1.00 2.00 3.00 4.00 ",
        "A malformed first record and a 21-byte second one: framing is checked first.",
        error="legacy_bad_length", offset=22)
    add("legacy_truncated", "legacy", good[:-3], "The last legacy record is cut short.", error="truncated",
        offset=22)
    base = encode_status(Status(state="ready", battery_pct=80, mtu=247, captures_held=1, oldest_capture_id=3,
                                status_version=1))
    add("status_bad_length", "status", base[:13], "A 13-byte status.", error="bad_length", offset=0)
    add("status_too_long", "status", base + b"\x00", "A 15-byte status.", error="bad_length", offset=0)
    add("status_unknown_version", "status", b"\x04" + base[1:], "status_version 4 at 14 bytes.",
        error="unknown_version", offset=0)
    v2 = encode_status(Status(state="ready", battery_pct=80, mtu=247, captures_held=1, oldest_capture_id=3,
                              imu="LSM9DS1", highg="ADXL375", free_heap_bytes=30000))
    add("status_empty", "status", b"", "An empty status value.", error="bad_length", offset=0)
    add("status_v2_19_bytes", "status", v2 + b"\x00", "A 19-byte status (neither 14 nor 18).",
        error="bad_length", offset=0)
    add("status_unknown_version_18", "status", b"\x00" + v2[1:], "status_version 0 at 18 bytes: the version "
        "is checked before the length of that version.", error="unknown_version", offset=0)
    add("status_v2_at_14_bytes", "status", b"\x02" + base[1:], "status_version 2 in 14 bytes (a version-1 "
        "length).", error="bad_length", offset=0)
    add("status_v1_at_18_bytes", "status", b"\x01" + v2[1:], "status_version 1 in 18 bytes.",
        error="bad_length", offset=0)
    add("status_v2_bad_imu", "status", v2[:14] + b"\x03" + v2[15:], "Version 2 with imu 3.", error="bad_field",
        offset=14)
    add("status_v2_bad_highg", "status", v2[:15] + b"\x03" + v2[16:], "Version 2 with highg 3.",
        error="bad_field", offset=15)
    add("status_v2_bad_state_and_imu", "status", v2[:1] + b"\x08" + v2[2:14] + b"\x09" + v2[15:],
        "Version 2 with state 8 and imu 9: state is checked first.", error="bad_field", offset=1)
    add("status_v2_bad_imu_and_highg", "status", v2[:14] + b"\x05\x05" + v2[16:],
        "Version 2 with imu 5 and highg 5: imu is checked first.", error="bad_field", offset=14)
    add("status_bad_state", "status", base[:1] + b"\x08" + base[2:], "state 8.", error="bad_field", offset=1)
    add("status_bad_result", "status", base[:11] + b"\x08" + base[12:], "last_result 8.", error="bad_field",
        offset=11)
    add("command_empty", "command", b"", "An empty write.", error="bad_length", offset=0)
    add("command_unknown_op", "command", b"\x07", "Op 0x07.", error="unknown_command", offset=0)
    add("command_unknown_op_zero", "command", b"\x00\x01\x02", "Op 0x00 with a body.", error="unknown_command",
        offset=0)
    add("command_unknown_op_long", "command", b"\xff" + bytes(8), "Op 0xFF: unknown whatever its length.",
        error="unknown_command", offset=0)
    add("command_resend_short", "command", encode_command(Command("resend", capture_id=1, from_seq=2, to_seq=3))[:5],
        "A resend of 5 bytes instead of 7.", error="bad_length", offset=0)
    add("command_abort_with_body", "command", b"\x06\x00", "abort followed by a byte.", error="bad_length",
        offset=0)
    vault_vectors.invalid(add)


def build() -> dict[str, str]:
    VECTORS.clear()
    valid_logs()
    valid_others()
    invalid_logs()
    invalid_others()
    names = [v["name"] for v in VECTORS]
    if len(set(names)) != len(names):
        raise SystemExit("duplicate vector names")
    files = {f"{v['name']}.json": render(v) for v in VECTORS}
    valid = sum(1 for v in VECTORS if v["expect"]["ok"])
    index = {"spec_version": 1, "valid": valid, "invalid": len(VECTORS) - valid, "vectors": names}
    files["index.json"] = json.dumps(index, indent=1) + "\n"
    return files


def render(v: dict) -> str:
    """One key per line; `expect` as canonical JSON; `expect_line` is the exact testee answer."""
    line = canonical_json(v["expect"])
    out = {"name": v["name"], "description": v["description"], "kind": v["kind"], "roundtrip": v["roundtrip"],
           "hex": v["hex"], "expect_line": line}
    body = ",\n".join(f" {json.dumps(k)}: {json.dumps(val)}" for k, val in out.items())
    return "{\n" + body + f',\n "expect": {line}\n}}\n'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the committed files, write nothing")
    args = parser.parse_args()
    files = build()
    if args.check:
        stale = [name for name, text in files.items()
                 if not (VECTORS_DIR / name).exists() or (VECTORS_DIR / name).read_text() != text]
        extra = sorted(p.name for p in VECTORS_DIR.glob("*.json") if p.name not in files)
        for name in stale:
            print(f"differs or missing: {name}")
        for name in extra:
            print(f"not generated: {name}")
        return 1 if stale or extra else 0
    VECTORS_DIR.mkdir(parents=True, exist_ok=True)
    for old in VECTORS_DIR.glob("*.json"):
        if old.name not in files:
            old.unlink()
    for name, text in files.items():
        (VECTORS_DIR / name).write_text(text)
    index = json.loads(files["index.json"])
    print(f"wrote {len(index['vectors'])} vectors ({index['valid']} valid, {index['invalid']} invalid) to {VECTORS_DIR}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
