"""Hypothesis: arbitrary or mutated input gives FrameError only; random sessions round-trip."""

from __future__ import annotations

import struct

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from moladis.frames import (
    ERROR_CODES,
    Calibration,
    FrameError,
    Session,
    SessionHeader,
    Transport,
    decode_capture_log,
    decode_command,
    decode_legacy_log,
    decode_status,
    encode_capture_log,
)
from moladis.frames.testee import answer

from ._vectors import load_vector, vector_names

DECODERS = (decode_capture_log, decode_legacy_log, decode_status, decode_command)
# deadline generous enough for a shared 2-core machine; it is there to catch a hang, not to time.
SETTINGS = settings(max_examples=300, deadline=5000, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
VALID_LOGS = [bytes.fromhex(v["hex"]) for v in map(load_vector, vector_names())
              if v["kind"] == "log" and v["expect"]["ok"] and len(v["hex"]) < 20000]


def _only_frame_errors(decoder, data: bytes) -> None:
    try:
        decoder(data)
    except FrameError as exc:
        assert exc.code in ERROR_CODES
        assert 0 <= exc.offset <= len(data)


@SETTINGS
@given(st.binary(max_size=600))
def test_random_bytes_give_frame_errors_only(data: bytes) -> None:
    for decoder in DECODERS:
        _only_frame_errors(decoder, data)


def _records(data: bytes) -> list[bytes]:
    out, o = [], 0
    while o < len(data):
        n = struct.unpack_from("<H", data, o)[0]
        out.append(data[o + 2:o + 2 + n])
        o += 2 + n
    return out


@SETTINGS
@given(st.sampled_from(VALID_LOGS), st.data())
def test_mutated_logs_give_frame_errors_only(log: bytes, data: st.DataObject) -> None:
    b = bytearray(log)
    for _ in range(data.draw(st.integers(1, 6))):
        action = data.draw(st.sampled_from(("set", "cut", "insert", "delete")))
        i = data.draw(st.integers(0, max(0, len(b) - 1)))
        if action == "set" and b:
            b[i] = data.draw(st.integers(0, 255))
        elif action == "cut":
            del b[i:]
        elif action == "insert":
            b[i:i] = data.draw(st.binary(min_size=1, max_size=8))
        elif b:
            del b[i:i + data.draw(st.integers(1, 30))]
    _only_frame_errors(decode_capture_log, bytes(b))
    _only_frame_errors(decode_legacy_log, bytes(b))


@SETTINGS
@given(st.sampled_from(VALID_LOGS), st.randoms(use_true_random=False))
def test_any_record_order_decodes_the_same(log: bytes, rng) -> None:
    records = _records(log)
    rng.shuffle(records)
    shuffled = b"".join(struct.pack("<H", len(r)) + r for r in records)
    assert decode_capture_log(shuffled).to_canonical() == decode_capture_log(log).to_canonical()


@SETTINGS
@given(st.text(max_size=80))
def test_testee_answers_any_line(line: str) -> None:
    assert answer(line).startswith("{")


i16 = st.integers(-(2**15), 2**15 - 1)


@st.composite
def sessions(draw) -> Session:
    has_mag = draw(st.booleans())
    n = draw(st.integers(1, 40))
    stride = draw(st.sampled_from((0, 1, 2, 3, 7, 255)))
    width = 9 if has_mag else 6
    raw = [tuple([draw(st.integers(0, 65535))] + draw(st.lists(i16, min_size=width, max_size=width)))
           for _ in range(n)]
    header = SessionHeader(
        sensor_model=draw(st.sampled_from(("LSM9DS1", "BMI270_BMM150", "LSM6DSO32", "HIGH_G"))),
        device_id=draw(st.binary(min_size=6, max_size=6)).hex(), has_mag=has_mag,
        capture_id=draw(st.integers(0, 0xFFFF)), sample_count=n, odr_mhz=draw(st.integers(1, 2**32 - 1)),
        start_unix_ms=draw(st.integers(0, 2**64 - 1)), raw_per_frame=draw(st.integers(1, 255)),
        traj_per_frame=draw(st.integers(1, 255)), traj_stride=stride,
        calibration=Calibration(id=draw(st.integers(0, 2**32 - 1)), accel_bias=tuple(draw(st.lists(i16, min_size=3, max_size=3)))),
    )
    traj = [tuple(draw(st.lists(i16, min_size=6, max_size=6)) + [draw(st.integers(0, 65535))])
            for _ in range(header.traj_count)]
    return Session(header=header, raw=raw, trajectory=traj, transport=Transport(draw(st.integers(1, 242)), 0))


@SETTINGS
@given(sessions())
def test_random_sessions_round_trip(session: Session) -> None:
    log = encode_capture_log(session)
    decoded = decode_capture_log(log)
    assert decoded.header == session.header
    assert decoded.raw == session.raw and decoded.trajectory == session.trajectory
    assert encode_capture_log(Session.from_canonical(decoded.to_canonical())) == log
