"""The throw summary (the `throws` characteristic, SPEC 7.1): what a device says about one held throw.

20 bytes, so one fits a notification at the minimum MTU; the layout is generated from spec.json.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from .errors import FrameError
from .spec_constants import SUMMARY_BYTES, SUMMARY_FLAGS, SUMMARY_NO_SPEED, SUMMARY_OFFSETS, SUMMARY_VERSION

_FMT = struct.Struct("<BBHQHHHH")
assert _FMT.size == SUMMARY_BYTES and SUMMARY_OFFSETS["sample_count"] == SUMMARY_BYTES - 2
_KNOWN_FLAGS = sum(SUMMARY_FLAGS.values())


@dataclass
class ThrowSummary:
    """One held throw: `throw_id` is the capture_id of start_transfer/ack/delete_throw."""

    throw_id: int
    detected: bool = True            # False: taken with the button or start_capture
    release_unix_ms: int = 0         # 0 = the device's clock was never set
    peak_speed_cmps: int = SUMMARY_NO_SPEED
    peak_speed_low_cmps: int = SUMMARY_NO_SPEED   # SUMMARY_NO_SPEED for both when has_interval is false
    peak_speed_high_cmps: int = SUMMARY_NO_SPEED
    sample_count: int = 0            # raw samples of the window (what a transfer will carry)
    summary_version: int = SUMMARY_VERSION

    @property
    def has_interval(self) -> bool:
        return self.peak_speed_low_cmps != SUMMARY_NO_SPEED or self.peak_speed_high_cmps != SUMMARY_NO_SPEED

    def to_canonical(self) -> dict:
        return dict(sorted({
            "detected": self.detected, "has_interval": self.has_interval, "peak_speed_cmps": self.peak_speed_cmps,
            "peak_speed_high_cmps": self.peak_speed_high_cmps, "peak_speed_low_cmps": self.peak_speed_low_cmps,
            "release_unix_ms": self.release_unix_ms, "sample_count": self.sample_count,
            "summary_version": self.summary_version, "throw_id": self.throw_id,
        }.items()))

    @classmethod
    def from_canonical(cls, d: dict) -> ThrowSummary:
        keys = ("throw_id", "detected", "release_unix_ms", "peak_speed_cmps", "peak_speed_low_cmps",
                "peak_speed_high_cmps", "sample_count", "summary_version")
        return cls(**{k: d[k] for k in keys})


def decode_throw_summary(b: bytes) -> ThrowSummary:
    """Checks in order: length, version, flags (unknown bits, has_interval against the bounds)."""
    b = bytes(b)
    if len(b) != SUMMARY_BYTES:
        raise FrameError("bad_length", 0, f"throw summary: need {SUMMARY_BYTES} bytes, got {len(b)}")
    version, flags, throw_id, unix_ms, peak, low, high, samples = _FMT.unpack(b)
    if version != SUMMARY_VERSION:
        raise FrameError("unknown_version", 0, f"throw summary version: need {SUMMARY_VERSION}, got {version}")
    at = SUMMARY_OFFSETS["flags"]
    if flags & ~_KNOWN_FLAGS:
        raise FrameError("bad_field", at, f"throw summary flags: need bits of 0x{_KNOWN_FLAGS:02x}, got 0x{flags:02x}")
    has_interval = bool(flags & SUMMARY_FLAGS["has_interval"])
    if has_interval != (low != SUMMARY_NO_SPEED or high != SUMMARY_NO_SPEED):
        raise FrameError("bad_field", at, f"throw summary has_interval is {has_interval} but the bounds are "
                                          f"{low}..{high} (65535 = none)")
    return ThrowSummary(throw_id=throw_id, detected=bool(flags & SUMMARY_FLAGS["detected"]),
                        release_unix_ms=unix_ms, peak_speed_cmps=peak, peak_speed_low_cmps=low,
                        peak_speed_high_cmps=high, sample_count=samples, summary_version=version)


def encode_throw_summary(s: ThrowSummary) -> bytes:
    if s.summary_version != SUMMARY_VERSION:
        raise FrameError("value_out_of_range", 0,
                         f"throw summary summary_version: need {SUMMARY_VERSION}, got {s.summary_version!r}")
    flags = (SUMMARY_FLAGS["detected"] if s.detected else 0) | (SUMMARY_FLAGS["has_interval"] if s.has_interval else 0)
    try:
        return _FMT.pack(s.summary_version, flags, s.throw_id, s.release_unix_ms, s.peak_speed_cmps,
                         s.peak_speed_low_cmps, s.peak_speed_high_cmps, s.sample_count)
    except struct.error as exc:
        raise FrameError("value_out_of_range", 0, f"throw summary field out of range: {exc}") from None
