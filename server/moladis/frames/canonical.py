"""Canonical JSON (SPEC section 9): sorted keys, no whitespace, integers only."""

from __future__ import annotations

import json
from typing import Any


def _check(obj: Any, path: str) -> None:
    # Floats print differently in each language, so the spec forbids them outright.
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return
    if isinstance(obj, float):
        raise TypeError(f"canonical JSON holds integers only, got float {obj!r} at {path}")
    if isinstance(obj, dict):
        for key, value in obj.items():
            if not isinstance(key, str):
                raise TypeError(f"canonical JSON keys are strings, got {key!r} at {path}")
            _check(value, f"{path}.{key}")
        return
    if isinstance(obj, (list, tuple)):
        for i, value in enumerate(obj):
            _check(value, f"{path}[{i}]")
        return
    # numpy integers and the like: refuse rather than guess how they print.
    raise TypeError(f"canonical JSON cannot hold {type(obj).__name__} at {path}")


def canonical_json(obj: Any) -> str:
    """The one string form of `obj` that all three codecs produce."""
    _check(obj, "$")
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
