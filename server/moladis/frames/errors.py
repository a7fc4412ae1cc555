"""The one error type of the frame codecs, with the shared list of codes (SPEC section 11)."""

from __future__ import annotations

from .spec_constants import ERROR_CODES  # generated from spec.json

__all__ = ["ERROR_CODES", "FrameError"]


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
