"""The one error type of the frame codecs, with the shared list of codes (SPEC section 11)."""

from __future__ import annotations

ERROR_CODES: tuple[str, ...] = (
    "empty_log",
    "truncated",
    "bad_length",
    "duplicate_sequence",
    "sequence_gap",
    "missing_header",
    "unknown_version",
    "unknown_frame_type",
    "unexpected_frame",
    "bad_field",
    "sample_index_mismatch",
    "count_mismatch",
    "crc_mismatch",
    "incomplete",
    "trailing_data",
    "legacy_bad_length",
    "legacy_malformed",
    "unknown_command",
    "value_out_of_range",
    "bad_hex",
)


class FrameError(Exception):
    """A decode or encode failure: `code` from ERROR_CODES, `offset` a byte offset in the input."""

    def __init__(self, code: str, offset: int, message: str) -> None:
        if code not in ERROR_CODES:
            raise ValueError(f"unknown frame error code {code!r}")
        super().__init__(f"{message} (code {code}, offset {offset})")
        self.code = code
        self.offset = offset
        self.detail = message

    def to_canonical(self) -> dict:
        return {"error": self.code, "offset": self.offset, "ok": False}
