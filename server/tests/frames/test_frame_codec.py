"""CRC, byte layout against spec.json (an independent reading of the offsets), and error texts."""

from __future__ import annotations

import json
import struct
import zlib

import pytest

from moladis.frames import (
    Command,
    FrameError,
    Session,
    SessionHeader,
    Transport,
    canonical_json,
    chunk_bytes_for_mtu,
    crc32,
    decode_capture_log,
    encode_capture_log,
    encode_command,
    encode_legacy_frame,
)
from moladis.frames.testee import answer

from ._vectors import SPEC_JSON, load_vector

SPEC = json.loads(SPEC_JSON.read_text())


def test_crc32_check_value() -> None:
    # The standard CRC-32 check value (IEEE 802.3 / zlib) for "123456789".
    assert crc32(b"123456789") == 0xCBF43926
    assert crc32(b"") == 0


def _bitwise_crc32(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0xEDB88320 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


@pytest.mark.parametrize("data", [b"\x00", b"\xff" * 7, bytes(range(256)), b"MOLADIS"])
def test_crc32_matches_the_spec_polynomial(data: bytes) -> None:
    assert crc32(data) == _bitwise_crc32(data) == zlib.crc32(data)


def test_chunk_bytes_for_mtu() -> None:
    assert chunk_bytes_for_mtu(23) == 18
    assert chunk_bytes_for_mtu(247) == 242
    assert chunk_bytes_for_mtu(517) == 242
    with pytest.raises(FrameError) as err:
        chunk_bytes_for_mtu(22)
    assert err.value.code == "value_out_of_range"


_FORMATS = {"u8": "B", "u16": "H", "u32": "I", "u64": "Q", "i16x3": "3h", "i32x3": "3i", "i32x9": "9i",
            "u8x3": "3B", "bytes6": "6s"}


def _stream_of(hex_log: str) -> bytes:
    log, out, o = bytes.fromhex(hex_log), [], 0
    while o < len(log):
        n = struct.unpack_from("<H", log, o)[0]
        out.append(log[o + 4:o + 2 + n])
        o += 2 + n
    return b"".join(out)


def test_header_offsets_follow_spec_json() -> None:
    """Read the maxima vector's header with the offsets of spec.json, not with the codec."""
    v = load_vector("log_header_maxima")
    stream = _stream_of(v["hex"])
    assert stream[0] == SPEC["frame_types"]["session_header"]
    body_len = struct.unpack_from("<H", stream, 1)[0]
    assert body_len == SPEC["session_header"]["body_bytes"]
    body = stream[3:3 + body_len]
    header = v["expect"]["session"]["header"]
    for name, offset, kind in SPEC["session_header"]["fields"]:
        value = struct.unpack_from("<" + _FORMATS[kind], body, offset)
        if name == "device_id":
            assert value[0].hex() == header["device_id"]
        elif name == "firmware":
            assert ".".join(map(str, value)) == header["firmware"]
        elif name == "sensor_model":
            assert SPEC["sensor_models"][header["sensor_model"]] == value[0]
        elif name == "flags":
            assert value[0] == int(header["has_mag"])
        elif name == "reserved":
            assert value[0] == 0
        elif name.startswith("calibration."):
            got = header["calibration"][name.split(".")[1]]
            assert list(value) == (got if isinstance(got, list) else [got])
        else:
            assert value[0] == header[name], name


def test_end_crc_covers_stream_before_the_crc_field() -> None:
    v = load_vector("log_complete_capture")
    stream = _stream_of(v["hex"])
    assert stream[-15] == SPEC["frame_types"]["session_end"]
    assert struct.unpack("<I", stream[-4:])[0] == zlib.crc32(stream[:-4]) == v["expect"]["session"]["end"]["crc32"]


def test_error_message_names_expected_and_actual() -> None:
    h = SessionHeader(sample_count=1)
    log = encode_capture_log(Session(h, [(0, 1, 2, 3, 4, 5, 6)], transport=Transport(242, 0)))
    with pytest.raises(FrameError) as err:
        decode_capture_log(log[:-3])
    assert err.value.code == "truncated" and err.value.offset == 0
    assert str(err.value) == f"record cut short: need {len(log) - 2} bytes, got {len(log) - 5} (code truncated, offset 0)"
    bad = bytearray(log)
    bad[4 + 3 + 1] = 9  # sensor_model
    with pytest.raises(FrameError, match=r"sensor_model: need 1..4, got 9") as err:
        decode_capture_log(bytes(bad))
    assert (err.value.code, err.value.offset) == ("bad_field", 4)


def test_encoder_refuses_out_of_range_values() -> None:
    h = SessionHeader(sample_count=2)
    for raw, needle in (([(0, 1, 2, 3, 4, 5, 6), (65536, 1, 2, 3, 4, 5, 6)], "dt_us"),
                        ([(0, 1, 2, 3, 4, 5, 6), (1, 32768, 2, 3, 4, 5, 6)], "count"),
                        ([(0, 1, 2, 3, 4, 5, 6)], "sample_count is 2")):
        with pytest.raises(FrameError, match=needle) as err:
            encode_capture_log(Session(h, raw, transport=Transport(242, 0)))
        assert err.value.code == "value_out_of_range"
    with pytest.raises(FrameError) as err:
        encode_legacy_frame(-1234, 0, 0, 0)
    assert err.value.code == "value_out_of_range" and "'-12.34'" in str(err.value)
    with pytest.raises(FrameError) as err:
        encode_command(Command("set_time", unix_ms=2**64))
    assert err.value.code == "value_out_of_range"


def test_legacy_frame_format_matches_dtostrf() -> None:
    assert encode_legacy_frame(-5, 0, 1234, -999) == b"-0.05 0.0012.34-9.99"


def test_canonical_json_refuses_floats_and_sorts_keys() -> None:
    assert canonical_json({"b": 1, "a": [True, -2, "x"]}) == '{"a":[true,-2,"x"],"b":1}'
    with pytest.raises(TypeError, match="float"):
        canonical_json({"speed": 1.5})


@pytest.mark.parametrize("line, expected", [
    ("", '{"error":"empty_log","offset":0,"ok":false}'),
    ("log:", '{"error":"empty_log","offset":0,"ok":false}'),
    ("status:", '{"error":"bad_length","offset":0,"ok":false}'),
    ("command:01", '{"command":{"op":"start_capture"},"ok":true}'),
    ("COMMAND:01", '{"error":"bad_hex","offset":0,"ok":false}'),
    ("command:0", '{"error":"bad_hex","offset":0,"ok":false}'),
    ("command:01\r", '{"error":"bad_hex","offset":0,"ok":false}'),
    ("command: 01", '{"error":"bad_hex","offset":0,"ok":false}'),
    ("command:0G", '{"error":"bad_hex","offset":0,"ok":false}'),
    ("Command:06", '{"error":"bad_hex","offset":0,"ok":false}'),
    ("command:06", '{"command":{"op":"abort"},"ok":true}'),
    ("command:0500000000000000FF", '{"command":{"op":"set_time","unix_ms":18374686479671623680},"ok":true}'),
])
def test_testee_line_handling(line: str, expected: str) -> None:
    assert answer(line) == expected


def test_scale_table_matches_spec_json() -> None:
    from moladis.frames import SENSOR_SCALES

    for model, scales in SPEC["sensor_scales"].items():
        ours = SENSOR_SCALES[model]
        assert {int(k): v for k, v in scales["accel_scale_ng"].items()} == ours.accel_ng
        assert {int(k): v for k, v in scales["gyro_scale_udps"].items()} == ours.gyro_udps
        assert (scales["mag_range_uT"], scales["mag_scale_pT"]) == (ours.mag or (0, 0))


def test_status_encoder_names_the_bad_field() -> None:
    from moladis.frames import Status, encode_status

    with pytest.raises(FrameError, match=r"status state: need one of idle, .*, got 'sleeping'"):
        encode_status(Status(state="sleeping"))
    with pytest.raises(FrameError, match=r"firmware: need 'major.minor.patch' of 0..255, got '1.2'"):
        encode_status(Status(firmware="1.2"))
    with pytest.raises(FrameError, match="out of range") as err:
        encode_status(Status(mtu=70000))
    assert err.value.code == "value_out_of_range"
    with pytest.raises(FrameError, match=r"status imu: need one of unknown, LSM9DS1, BMI270_BMM150, got 'MPU6050'"):
        encode_status(Status(imu="MPU6050"))
    with pytest.raises(FrameError, match="out of range"):
        encode_status(Status(free_heap_bytes=65536))


def test_status_v2_is_18_bytes_and_v1_stays_14() -> None:
    from moladis.frames import Status, decode_status, encode_status

    v2 = Status(state="ready", imu="BMI270_BMM150", highg="H3LIS331DL", free_heap_bytes=29000)
    b = encode_status(v2)
    assert len(b) == 18 and b[14:] == bytes([2, 2]) + (29000).to_bytes(2, "little")
    assert decode_status(b) == v2
    v1 = decode_status(encode_status(Status(state="idle", status_version=1)))
    assert v1.status_version == 1 and "imu" not in v1.to_canonical()
    with pytest.raises(FrameError, match="status version 2: need 18 bytes, got 14") as err:
        decode_status(b"\x02" + encode_status(Status(status_version=1))[1:])
    assert (err.value.code, err.value.offset) == ("bad_length", 0)
    with pytest.raises(FrameError, match="status highg: need 0..2, got 7") as err:
        decode_status(b[:15] + b"\x07" + b[16:])
    assert err.value.offset == 15
