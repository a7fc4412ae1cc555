"""One case per shared vector, in both directions where the vector round-trips."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from moladis.frames import (
    Command,
    FrameError,
    LegacySession,
    Session,
    Status,
    ThrowSummary,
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
from moladis.frames.testee import answer

from ._vectors import REPO, VECTORS_DIR, load_vector, vector_names

DECODE = {
    "log": (decode_capture_log, "session"),
    "legacy": (decode_legacy_log, "session"),
    "status": (decode_status, "status"),
    "command": (decode_command, "command"),
    "throw_summary": (decode_throw_summary, "throw_summary"),
}
NAMES = vector_names()


def _decode(kind: str, data: bytes) -> dict:
    if kind == "verify":  # SPEC 13.5: the testee's answer is the one definition of this kind
        return json.loads(answer(f"verify:{data.hex()}"))
    decoder, key = DECODE[kind]
    try:
        return {"ok": True, key: decoder(data).to_canonical()}
    except FrameError as exc:
        return exc.to_canonical()


def _encode(kind: str, value: dict) -> bytes:
    if kind == "log":
        return encode_capture_log(Session.from_canonical(value))
    if kind == "legacy":
        return encode_legacy_log(LegacySession.from_canonical(value).samples)
    if kind == "status":
        return encode_status(Status.from_canonical(value))
    if kind == "throw_summary":
        return encode_throw_summary(ThrowSummary.from_canonical(value))
    return encode_command(Command.from_canonical(value))


def test_index_counts_meet_the_issue() -> None:
    vectors = [load_vector(n) for n in NAMES]
    valid = sum(v["expect"]["ok"] for v in vectors)
    assert valid >= 25 and len(vectors) - valid >= 12
    assert {v["kind"] for v in vectors} == set(DECODE) | {"verify"}
    listed = {f"{n}.json" for n in NAMES} | {"index.json"}
    on_disk = {p.name for p in VECTORS_DIR.glob("*.json")}
    assert on_disk == listed, f"unlisted or missing vector files: {on_disk ^ listed}"


@pytest.mark.parametrize("name", NAMES)
def test_decode_matches_vector(name: str) -> None:
    v = load_vector(name)
    got = _decode(v["kind"], bytes.fromhex(v["hex"]))
    assert canonical_json(got) == v["expect_line"]
    assert json.loads(v["expect_line"]) == v["expect"]


@pytest.mark.parametrize("name", [n for n in NAMES if load_vector(n)["roundtrip"]])
def test_encode_reproduces_vector(name: str) -> None:
    v = load_vector(name)
    key = DECODE[v["kind"]][1]
    assert _encode(v["kind"], v["expect"][key]).hex() == v["hex"]


@pytest.mark.parametrize("name", NAMES)
def test_testee_answer_matches_vector(name: str) -> None:
    v = load_vector(name)
    assert answer(f"{v['kind']}:{v['hex']}") == v["expect_line"]


def test_error_codes_are_the_shared_list() -> None:
    from moladis.frames import ERROR_CODES

    spec = json.loads((REPO / "shared" / "frame_spec" / "spec.json").read_text())
    assert list(ERROR_CODES) == spec["error_codes"]
    used = {load_vector(n)["expect"].get("error") for n in NAMES} - {None}
    assert used <= set(ERROR_CODES)
    # every decoder error the spec defines has at least one vector
    decode_errors = set(ERROR_CODES) - {"value_out_of_range", "bad_hex"}
    assert decode_errors - used == set()


def test_make_vectors_reproduces_committed_files() -> None:
    script = REPO / "shared" / "frame_spec" / "tools" / "make_vectors.py"
    run = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
