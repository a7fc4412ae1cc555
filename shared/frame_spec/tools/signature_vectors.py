"""Vectors of signed captures (SPEC 13): set_secret, the Signature frame, and `verify:` answers.

Imported by make_vectors.py, which owns the vector table (`add`) and the v1 building blocks.
Every signed vector uses the test secret of spec.json (bytes 0..31).
"""

from __future__ import annotations

from collections.abc import Callable

from moladis.frames import Command, Session, encode_command, sign
from moladis.frames.signature import SIGNATURE_BODY_BYTES, T_SIGNATURE
from moladis.frames.stream import T_TRAJ, encode_stream, frame, traj_body

TEST_SECRET = bytes(range(32))


def _at(p: int, chunk: int = 242) -> int:
    """Log offset of stream position `p` in an in-order log of `chunk`-byte notifications."""
    return (p // chunk) * (chunk + 4) + 4 + p % chunk

OTHER_SECRET = bytes(range(32, 64))


def valid(add: Callable, session: Callable[..., Session], log_of: Callable) -> None:
    s = sign(session(5, traj_stride=2, rpf=2, tpf=2, chunk=18), TEST_SECRET, 1)
    add("log_signed_mtu23", "log", log_of(s),
        "A signed capture at MTU 23: the Signature frame (key 1) spans notifications, before the SessionEnd.")
    s = sign(session(3, has_mag=True), TEST_SECRET, 0xFFFFFFFF)
    add("log_signed_key_max", "log", log_of(s), "A signed capture with key_id 4294967295, MTU 247.")
    for name, c, what in (
        ("command_set_secret", Command("set_secret", key_id=1, secret=TEST_SECRET), "set_secret, key 1, the test secret."),
        ("command_set_secret_forget", Command("set_secret", key_id=0, secret=bytes(32)),
         "set_secret with key_id 0: the device forgets its secret."),
    ):
        add(name, "command", encode_command(c), what)
    signed = log_of(sign(session(4, traj_stride=2), TEST_SECRET, 3))
    add("verify_signed_valid", "verify", TEST_SECRET + signed, "The test secret, then a capture it signed.",
        roundtrip=False)
    add("verify_signed_other_secret", "verify", OTHER_SECRET + signed,
        "Another secret (bytes 32..63), then a capture the test secret signed: verdict invalid.", roundtrip=False)
    add("verify_unsigned", "verify", TEST_SECRET + log_of(session(4)), "An unsigned capture: verdict absent.",
        roundtrip=False)


def invalid(add: Callable, session: Callable[..., Session], stream_log: Callable, with_end: Callable,
            highg_dual: Callable) -> None:
    sig_len = 3 + SIGNATURE_BODY_BYTES
    signed = encode_stream(sign(session(4, traj_stride=2), TEST_SECRET, 2))
    head = signed[:-15 - sig_len]  # a flagged header and the samples: what the HMAC covers
    sig_ok = signed[-15 - sig_len:-15]
    add("log_signature_short_body", "log", stream_log(with_end(head + frame(T_SIGNATURE, bytes(35)), 4, 2)),
        "A Signature frame of 35 bytes.", error="bad_length", offset=_at(len(head)))
    add("log_signature_key_id_zero", "log", stream_log(with_end(head + frame(T_SIGNATURE, bytes(36)), 4, 2)),
        "A Signature with key_id 0 (names no key).", error="bad_field", offset=_at(len(head)))
    add("log_two_signatures", "log", stream_log(with_end(head + sig_ok + sig_ok, 4, 2)),
        "Two Signature frames.", error="unexpected_frame", offset=_at(len(head) + sig_len))
    add("log_signed_flag_without_signature", "log", stream_log(with_end(head, 4, 2)),
        "The header's flags bit 1 says signed, but the SessionEnd comes with no Signature.",
        error="unexpected_frame", offset=_at(len(head)))
    plain = encode_stream(session(4, traj_stride=2))[:-15]
    add("log_signature_flag_clear", "log", stream_log(with_end(plain + sig_ok, 4, 2)),
        "A Signature frame in a capture whose header does not say signed.", error="unexpected_frame",
        offset=_at(len(plain)))
    one = encode_stream(sign(session(4, traj_stride=4, tpf=1), TEST_SECRET, 2))
    last_traj = frame(T_TRAJ, traj_body(0, [(0, 0, 0, 100, -50, 0, 200)]))
    before = one[:-15 - sig_len - len(last_traj)]
    assert one[len(before):len(before) + len(last_traj)] == last_traj
    add("log_trajectory_after_signature", "log",
        stream_log(with_end(before + one[-15 - sig_len:-15] + last_traj, 4, 1)),
        "The Trajectory frame after the Signature.", error="unexpected_frame",
        offset=_at(len(before) + sig_len))
    at = len(signed) - 15 - 32  # first HMAC byte
    flipped = signed[:at] + bytes([signed[at] ^ 1]) + signed[at + 1:]
    add("log_signed_hmac_flip_crc_kept", "log", stream_log(flipped),
        "One HMAC bit flipped in transit: the SessionEnd's CRC covers the Signature.", error="crc_mismatch",
        offset=_at(len(signed) - 15))
    # Someone edits a sample and fixes the CRC: the codec decodes it, the HMAC says invalid.
    sample_at = 3 + 138 + 3 + 5 + 2  # header frame, RawSamples prefix, first sample's dt: its ax
    body = bytearray(signed[:-15])
    body[sample_at] ^= 0x40
    add("verify_tampered_crc_fixed", "verify", TEST_SECRET + stream_log(with_end(bytes(body), 4, 2)),
        "A signed capture with one sample changed and its CRC recomputed: verdict invalid.", roundtrip=False)
    dual = sign(highg_dual(session, 4, 10, per_frame=4), TEST_SECRET, 9)
    add("verify_signed_v2_valid", "verify", TEST_SECRET + stream_log(encode_stream(dual)),
        "A signed spec_version 2 capture (high-g frames inside the signed bytes).", roundtrip=False)
    add("verify_short_secret", "verify", TEST_SECRET[:31], "31 bytes: shorter than the secret.",
        error="bad_length", offset=0)
    add("verify_empty_log", "verify", TEST_SECRET, "The secret and no log.", error="empty_log", offset=0)
    good = encode_command(Command("set_secret", key_id=1, secret=TEST_SECRET))
    add("command_set_secret_short", "command", good[:-1], "set_secret of 36 bytes.", error="bad_length", offset=0)
    add("command_set_secret_long", "command", good + b"\x00", "set_secret of 38 bytes.", error="bad_length",
        offset=0)
    add("command_unknown_op_0f", "command", b"\x0f", "Op 0x0F, below set_secret.", error="unknown_command", offset=0)
    add("command_unknown_op_14", "command", b"\x14" + bytes(36),
        "Op 0x14, above set_secret (0x10) and the vault's ops (0x11-0x13), with set_secret's length.",
        error="unknown_command", offset=0)
