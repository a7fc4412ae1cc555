"""Vectors of end-anchored captures (SPEC 4.7, header flags bit 2): samples in forward time, the
reconstruction anchored at the closing still. Imported by make_vectors.py, which owns the vector
table (`add`) and the building blocks.
"""

from __future__ import annotations

from collections.abc import Callable

from moladis.frames import Session, sign
from moladis.frames.stream import encode_stream

FLAGS_AT = 3 + 11  # the header's flags byte in the stream: frame prefix, then body offset 11


def valid(add: Callable, session: Callable[..., Session], log_of: Callable, secret: bytes) -> None:
    add("log_end_anchored_traj_mtu23", "log",
        log_of(session(6, traj_stride=2, rpf=3, tpf=2, chunk=18, end_anchored=True)),
        "An end-anchored capture (flags 0x04) with trajectory frames at MTU 23: header.end_anchored true.")
    add("log_end_anchored_mag", "log", log_of(session(3, has_mag=True, end_anchored=True)),
        "End-anchored with the magnetometer: flags 0x05.")
    signed = log_of(sign(session(4, traj_stride=2, end_anchored=True), secret, 5))
    add("verify_end_anchored_signed_valid", "verify", secret + signed,
        "A signed end-anchored capture (flags 0x06): the flag is inside the signed header, verdict valid.",
        roundtrip=False)


def invalid(add: Callable, session: Callable[..., Session], stream_log: Callable, with_end: Callable,
            secret: bytes) -> None:
    stream = bytearray(encode_stream(session(4, end_anchored=True)))
    stream[FLAGS_AT] |= 0x08
    add("log_bad_field_flags_end_anchored_bit3", "log", stream_log(bytes(stream), 18),
        "An end-anchored header with flags bit 3 set too (0x0c).", error="bad_field", offset=4)
    # Someone clears the flag of a signed end-anchored capture and fixes the CRC: the codec decodes
    # a forward capture, the HMAC (which covers the header) says invalid.
    signed = bytearray(encode_stream(sign(session(4, traj_stride=2, end_anchored=True), secret, 5)))
    assert signed[FLAGS_AT] == 0x06
    signed[FLAGS_AT] = 0x02
    add("verify_end_anchored_flag_cleared", "verify", secret + stream_log(with_end(bytes(signed[:-15]), 4, 2)),
        "A signed end-anchored capture with its flags bit 2 cleared and the CRC recomputed: verdict invalid.",
        roundtrip=False)
