"""MOLADIS frame spec codec, v1 and v2 (the high-g add-on) (shared/frame_spec/SPEC.md): encoder, decoder, capture-log reassembler.

Pure Python; numpy only in the unit-conversion helpers of `imu`.
"""

from .canonical import canonical_json
from .control import decode_command, decode_status, encode_command, encode_status
from .errors import ERROR_CODES, FrameError
from .imu import SENSOR_SCALES, capture_log_from_imu, session_to_imu
from .legacy import decode_legacy_frame, decode_legacy_log, encode_legacy_frame, encode_legacy_log
from .model import (
    Calibration,
    Command,
    HighGHeader,
    LegacySession,
    Session,
    SessionEnd,
    SessionHeader,
    Signature,
    Status,
    Transport,
)
from .signature import Verdict, compute_hmac, sign, verify
from .throw_summary import ThrowSummary, decode_throw_summary, encode_throw_summary
from .stream import chunk_bytes_for_mtu, crc32, decode_capture_log, encode_capture_log, encode_stream

__all__ = [
    "ERROR_CODES", "SENSOR_SCALES", "Calibration", "Command", "FrameError", "HighGHeader", "LegacySession", "Session",
    "SessionEnd", "SessionHeader", "Status", "ThrowSummary", "Transport", "decode_throw_summary", "encode_throw_summary", "canonical_json", "capture_log_from_imu",
    "chunk_bytes_for_mtu", "crc32", "decode_capture_log", "decode_command", "decode_legacy_frame",
    "decode_legacy_log", "decode_status", "encode_capture_log", "encode_command", "encode_legacy_frame",
    "encode_legacy_log", "encode_status", "encode_stream", "session_to_imu",
    "Signature", "Verdict", "compute_hmac", "sign", "verify",
]
