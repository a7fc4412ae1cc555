"""Conformance testee (SPEC 10): one hex input per stdin line, one canonical JSON line out.

With `--encode`, each line is `{"chunk_bytes":N,"session":S}` (chunk_bytes optional) and the answer
is the hex capture log, or an error line.
"""

from __future__ import annotations

import json
import re
import sys

from .canonical import canonical_json
from .control import decode_command, decode_status
from .errors import FrameError
from .legacy import decode_legacy_log
from .model import Session
from .signature import SECRET_BYTES, verify
from .stream import decode_capture_log, encode_capture_log
from .throw_summary import decode_throw_summary

_HEX = re.compile(r"[0-9a-fA-F]*\Z")
_KINDS = ("log", "legacy", "status", "command", "verify", "throw_summary")


def answer(line: str) -> str:
    """The canonical answer to one input line (without its trailing newline)."""
    kind, sep, text = line.partition(":")
    if not sep:
        kind, text = "log", line
    if kind not in _KINDS or not _HEX.match(text) or len(text) % 2:
        return canonical_json({"error": "bad_hex", "offset": 0, "ok": False})
    data = bytes.fromhex(text)
    try:
        if kind == "log":
            out = {"ok": True, "session": decode_capture_log(data).to_canonical()}
        elif kind == "legacy":
            out = {"ok": True, "session": decode_legacy_log(data).to_canonical()}
        elif kind == "verify":  # SPEC 13.5: 32-byte secret, then the capture log
            if len(data) < SECRET_BYTES:
                raise FrameError("bad_length", 0, f"verify: need a {SECRET_BYTES}-byte secret first, got {len(data)} bytes")
            session = decode_capture_log(data[SECRET_BYTES:])
            out = {"ok": True, "session": session.to_canonical(),
                   "verdict": verify(session, data[:SECRET_BYTES]).value}
        elif kind == "status":
            out = {"ok": True, "status": decode_status(data).to_canonical()}
        elif kind == "throw_summary":
            out = {"ok": True, "throw_summary": decode_throw_summary(data).to_canonical()}
        else:
            out = {"ok": True, "command": decode_command(data).to_canonical()}
    except FrameError as exc:
        out = exc.to_canonical()
    return canonical_json(out)


def answer_encode(line: str) -> str:
    try:
        request = json.loads(line)
        return encode_capture_log(Session.from_canonical(request["session"]), request.get("chunk_bytes")).hex()
    except FrameError as exc:
        return canonical_json(exc.to_canonical())
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        print(f"testee-py: cannot encode: {exc!r}", file=sys.stderr)
        return canonical_json({"error": "bad_field", "offset": 0, "ok": False})


def main() -> int:
    stdin = sys.stdin.buffer
    out = sys.stdout
    if "--encode" in sys.argv[1:]:
        for raw in stdin:
            if raw.strip():
                out.write(answer_encode(raw.decode("utf-8")) + "\n")
        out.flush()
        return 0
    for raw in stdin:
        if raw.endswith(b"\n"):
            raw = raw[:-1]
        try:
            line = raw.decode("ascii")
        except UnicodeDecodeError:
            out.write(canonical_json({"error": "bad_hex", "offset": 0, "ok": False}) + "\n")
            continue
        out.write(answer(line) + "\n")
    out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
