"""The codecs' constants are generated from spec.json: the committed files are what the generator writes."""

from __future__ import annotations

import json
import subprocess
import sys

from moladis.frames import spec_constants

from ._vectors import REPO

GENERATOR = REPO / "shared" / "frame_spec" / "tools" / "gen_constants.py"


def test_generated_files_match_spec_json() -> None:
    done = subprocess.run([sys.executable, str(GENERATOR), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, f"expected the generated constants to match spec.json, got:\n{done.stderr}"


def test_check_fails_when_a_generated_file_drifts(tmp_path) -> None:
    """The drift check can fail: a hand edit of a generated file is named."""
    target = REPO / "server" / "moladis" / "frames" / "spec_constants.py"
    original = target.read_text()
    try:
        target.write_text(original.replace("SUMMARY_BYTES = 20", "SUMMARY_BYTES = 21"))
        done = subprocess.run([sys.executable, str(GENERATOR), "--check"], capture_output=True, text=True)
        assert done.returncode == 1
        assert "server/moladis/frames/spec_constants.py differs" in done.stderr
    finally:
        target.write_text(original)


def test_generated_values_are_spec_json_values() -> None:
    spec = json.loads((REPO / "shared" / "frame_spec" / "spec.json").read_text())
    assert list(spec_constants.ERROR_CODES) == spec["error_codes"]
    assert spec_constants.GATT_UUIDS["throws"] == spec["vault"]["gatt"]["throws"]
    assert spec_constants.STATUS_BYTES_BY_VERSION[3] == spec["vault"]["status_v3"]["bytes"] == 20
    ops = {name: op for name, (op, _) in spec_constants.COMMANDS.items()}
    # set_secret (signed captures) was released at 0x10 first; the vault's ops follow it.
    assert ops["set_secret"] == 0x10 and ops["start_capture"] == 1
    assert (ops["set_mode"], ops["delete_throw"], ops["list_held"]) == (0x11, 0x12, 0x13)
    assert len(set(ops.values())) == len(ops)
    signed = spec["signed_captures"]
    assert spec_constants.COMMANDS["set_secret"][1] == (("key_id", "I"), ("secret", "32s"))
    assert spec_constants.SIGNATURE_FRAME_TYPE == signed["frame_type"] == 0x10
    assert spec_constants.SIGNATURE_FRAME_TYPE not in spec_constants.FRAME_TYPES.values()
    assert spec_constants.SIGNATURE_BODY_BYTES == signed["signature"]["body_bytes"]
    assert (spec_constants.HMAC_BYTES, spec_constants.SECRET_BYTES) == (signed["hmac_bytes"], signed["secret_bytes"])
    assert spec_constants.FLAG_SIGNED == spec["session_header"]["flags"]["signed"]
