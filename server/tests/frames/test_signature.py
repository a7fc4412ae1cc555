"""Signed captures (SPEC 13) in the Python codec: constants, signing, what the HMAC covers."""

from __future__ import annotations

import json

import pytest

from moladis.frames import (
    Command,
    FrameError,
    Session,
    SessionHeader,
    Verdict,
    decode_capture_log,
    decode_command,
    encode_capture_log,
    encode_command,
    sign,
    verify,
)
from moladis.frames import signature as sig
from moladis.frames.stream import encode_stream

from ._vectors import SPEC_JSON

SECRET = bytes(range(32))


def _session(n: int = 6) -> Session:
    h = SessionHeader(sample_count=n, raw_per_frame=4, traj_stride=2, traj_per_frame=2, device_id="c0ffee000001")
    raw = [(0 if i == 0 else 2100, i, -i, 3 * i, 5, 6, 7) for i in range(n)]
    traj = [(i, i, i, 1, 2, 3, 100 + i) for i in range(h.traj_count)]
    return Session(header=h, raw=raw, trajectory=traj)


def test_constants_match_spec_json() -> None:
    spec = json.loads(SPEC_JSON.read_text())
    sc = spec["signed_captures"]
    assert sig.T_SIGNATURE == sc["frame_type"]
    assert sig.SIGNATURE_BODY_BYTES == sc["signature"]["body_bytes"]
    assert sig.SECRET_BYTES == sc["secret_bytes"] and sig.HMAC_BYTES == sc["hmac_bytes"]
    assert sig.OP_SET_SECRET == sc["commands"]["set_secret"]["op"]
    assert sig.FLAG_SIGNED == spec["session_header"]["flags"]["signed"]
    assert bytes.fromhex(sc["test_secret_hex"]) == SECRET


def test_the_hmac_covers_the_stream_before_the_signature_frame() -> None:
    s = sign(_session(), SECRET, 5)
    stream = encode_stream(s)
    signed = stream[:len(stream) - 15 - 39]
    assert stream[len(signed)] == sig.T_SIGNATURE
    assert signed[11 + 3] & sig.FLAG_SIGNED, "the header inside the signed bytes says signed"
    import hashlib
    import hmac

    assert s.signature.hmac == hmac.new(SECRET, signed, hashlib.sha256).digest()


@pytest.mark.parametrize("chunk", [18, 100, 242])
def test_a_signed_capture_verifies_at_any_mtu_and_only_with_its_secret(chunk: int) -> None:
    log = encode_capture_log(sign(_session(40), SECRET, 5), chunk)
    d = decode_capture_log(log)
    assert d.header.signed and d.signature.key_id == 5
    assert verify(d, SECRET) is Verdict.VALID
    assert verify(d, bytes(32)) is Verdict.INVALID
    assert encode_capture_log(d, chunk) == log


def test_a_changed_sample_with_a_fixed_crc_decodes_but_does_not_verify() -> None:
    s = sign(_session(), SECRET, 5)
    s.raw[2] = (2100, 999, -2, 6, 5, 6, 7)  # edited after signing; the encoder writes a good CRC
    d = decode_capture_log(encode_capture_log(s))
    assert verify(d, SECRET) is Verdict.INVALID


def test_an_unsigned_capture_is_absent_and_unflagged() -> None:
    d = decode_capture_log(encode_capture_log(_session()))
    assert d.signature is None and not d.header.signed
    assert verify(d, SECRET) is Verdict.ABSENT


def test_set_secret_refuses_a_secret_of_the_wrong_length() -> None:
    good = Command("set_secret", key_id=3, secret=SECRET)
    assert decode_command(encode_command(good)) == good
    with pytest.raises(FrameError) as exc:
        encode_command(Command("set_secret", key_id=3, secret=SECRET[:31]))
    assert exc.value.code == "value_out_of_range" and "need 32 bytes" in exc.value.detail
