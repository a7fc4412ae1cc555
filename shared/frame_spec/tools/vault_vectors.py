"""Vectors of continuous mode and the session vault: status version 3, the throw summary, the three
vault commands (spec.json section "vault"). Imported by make_vectors.py, which owns `add`.
"""

from __future__ import annotations

from collections.abc import Callable

from moladis.frames import Command, Status, ThrowSummary, encode_command, encode_status, encode_throw_summary

NONE = 0xFFFF


def _v3(**kw: object) -> Status:
    base = dict(state="idle", battery_pct=71, firmware="2.2.0", mtu=247, captures_held=3, oldest_capture_id=40,
                last_result="ok", last_peak_speed_cmps=2210, imu="LSM9DS1", highg="none", free_heap_bytes=24576,
                status_version=3, mode="continuous", vault_capacity=24)
    base.update(kw)
    return Status(**base)  # type: ignore[arg-type]


def valid(add: Callable[..., None]) -> None:
    add("status_v3_continuous", "status", encode_status(_v3()),
        "Status version 3 (20 bytes): continuous mode, 3 of 24 vault places held.")
    add("status_v3_button_empty", "status",
        encode_status(_v3(mode="button", captures_held=0, oldest_capture_id=NONE)),
        "Status version 3 in button mode with an empty vault.")
    add("status_v3_vault_full", "status",
        encode_status(_v3(captures_held=24, vault_full=True)),
        "Status version 3: the vault is full (24 of 24, flag full): detection stops keeping throws.")
    add("status_v3_storage_error", "status",
        encode_status(_v3(captures_held=0, oldest_capture_id=NONE, vault_capacity=0, vault_storage_error=True)),
        "Status version 3: the flash could not be used (capacity 0, flag storage_error).")
    for s, what in (
        (ThrowSummary(throw_id=41, release_unix_ms=1766534400123, peak_speed_cmps=2287, peak_speed_low_cmps=2250,
                      peak_speed_high_cmps=2331, sample_count=2142), "a detected throw with its interval"),
        (ThrowSummary(throw_id=0, detected=False, release_unix_ms=0, peak_speed_cmps=1204, sample_count=2856),
         "a button capture, clock never set (0), no interval"),
        (ThrowSummary(throw_id=0xFFFE, release_unix_ms=2**64 - 1, peak_speed_cmps=NONE, sample_count=0xFFFF),
         "extremes: id 65534, u64 time, no speed"),
    ):
        add(f"throw_summary_{'detected' if s.detected and s.throw_id == 41 else 'button' if not s.detected else 'extremes'}",
            "throw_summary", encode_throw_summary(s), f"Throw summary: {what}.")
    for c, what in ((Command("set_mode", mode=1), "set_mode continuous"), (Command("set_mode", mode=0), None),
                    (Command("delete_throw", throw_id=41), "delete_throw 41"), (Command("list_held"), "list_held")):
        name = f"command_{c.op}" + ("_button" if c.op == "set_mode" and c.mode == 0 else "")
        add(name, "command", encode_command(c), f"The {what or 'set_mode button'} command.")


def invalid(add: Callable[..., None]) -> None:
    v3 = encode_status(_v3())
    add("status_v3_at_18_bytes", "status", v3[:18], "status_version 3 in 18 bytes (a version-2 length).",
        error="bad_length", offset=0)
    add("status_v3_21_bytes", "status", v3 + b"\x00", "A 21-byte status.", error="bad_length", offset=0)
    add("status_v2_at_20_bytes", "status", b"\x02" + v3[1:], "status_version 2 in 20 bytes.",
        error="bad_length", offset=0)
    add("status_v3_bad_vault_flags", "status", v3[:18] + b"\x09" + v3[19:], "Version 3 with vault_flags bit 3 set.",
        error="bad_field", offset=18)
    add("status_v3_bad_highg_and_flags", "status", v3[:15] + b"\x07" + v3[16:18] + b"\xf0" + v3[19:],
        "Version 3 with highg 7 and vault_flags 0xf0: the version-2 fields are checked first.", error="bad_field",
        offset=15)
    good = encode_throw_summary(ThrowSummary(throw_id=5, peak_speed_cmps=1900, peak_speed_low_cmps=1850,
                                             peak_speed_high_cmps=1960, sample_count=2000))
    add("throw_summary_short", "throw_summary", good[:19], "A 19-byte throw summary.", error="bad_length", offset=0)
    add("throw_summary_empty", "throw_summary", b"", "An empty throw summary.", error="bad_length", offset=0)
    add("throw_summary_unknown_version", "throw_summary", b"\x02" + good[1:], "summary_version 2.",
        error="unknown_version", offset=0)
    add("throw_summary_bad_flags", "throw_summary", good[:1] + b"\x07" + good[2:], "Flags with bit 2 set.",
        error="bad_field", offset=1)
    add("throw_summary_interval_without_flag", "throw_summary", good[:1] + b"\x01" + good[2:],
        "Bounds present but has_interval clear.", error="bad_field", offset=1)
    add("command_set_mode_short", "command", encode_command(Command("set_mode", mode=1))[:1],
        "set_mode (0x11) without its mode byte.", error="bad_length", offset=0)
    add("command_delete_throw_long", "command", encode_command(Command("delete_throw", throw_id=1)) + b"\x00",
        "delete_throw with a byte too many.", error="bad_length", offset=0)
    add("command_list_held_with_body", "command", encode_command(Command("list_held")) + b"\x00",
        "list_held (0x13) followed by a byte.",
        error="bad_length", offset=0)
