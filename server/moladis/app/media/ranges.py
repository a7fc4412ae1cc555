"""HTTP Range requests (RFC 9110 §14): one byte range per request, which is what a <video>
element sends when it seeks."""

from __future__ import annotations

import re
from dataclasses import dataclass

_SINGLE = re.compile(r"^\s*bytes\s*=\s*(\d*)\s*-\s*(\d*)\s*$")


@dataclass(frozen=True)
class ByteRange:
    start: int
    end: int  # inclusive

    @property
    def length(self) -> int:
        return self.end - self.start + 1


class Unsatisfiable(ValueError):
    """The range starts past the end: 416 with `Content-Range: bytes */size`."""


def parse_range(header: str | None, size: int) -> ByteRange | None:
    """The one range asked for, clipped to the object; None means send the whole object (no
    header, a malformed one or several ranges: RFC 9110 lets a server ignore those)."""
    if not header:
        return None
    m = _SINGLE.match(header)
    if m is None:
        return None
    first, last = m.group(1), m.group(2)
    if first == "" and last == "":
        return None
    if first == "":  # suffix: the last N bytes
        n = int(last)
        if n == 0:
            raise Unsatisfiable(f"suffix range of 0 bytes on a {size}-byte object")
        return ByteRange(max(0, size - n), size - 1)
    start = int(first)
    end = size - 1 if last == "" else min(int(last), size - 1)
    if last != "" and int(last) < start:
        return None  # invalid: ignored, the whole object is sent
    if start >= size:
        raise Unsatisfiable(f"range starts at byte {start}, the object has {size} bytes")
    return ByteRange(start, end)
