"""The detector's defaults are written twice, here (settings.py) and in the device's
kDefaultDetectSettings (firmware/lib/core/src/detect.cpp): a setting changed on one side only
would move windows on the device that the Python reference does not move. The cross-check
(detect_crosscheck_test.cpp) sees that only where a session has a throw near the threshold;
this reads the C++ initializer and compares every field."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from moladis.detect import DEFAULT_SETTINGS

CORE = Path(__file__).resolve().parents[3] / "firmware" / "lib" / "core" / "src"
FIELD = re.compile(r"/\*(\w+)=\*/\s*([^,}]+?)\s*[,}]")
CONSTANT = re.compile(r"constexpr\s+uint32_t\s+(k\w+)\s*=\s*(\d+)\s*;")
PRODUCT = re.compile(r"constexpr\s+uint32_t\s+(k\w+)\s*=\s*(k\w+)\s*\*\s*(k\w+)\s*;")


def _constants() -> dict[str, int]:
    """The uint32 constants the initializer names (detect.h, capture_store.h), with
    kCaptureSamples = kOdrHz * kCaptureSeconds evaluated as written there."""
    out: dict[str, int] = {}
    for header in ("detect.h", "capture_store.h"):
        text = (CORE / "moladis" / "core" / header).read_text()
        out.update({k: int(v) for k, v in CONSTANT.findall(text)})
        for name, a, b in PRODUCT.findall(text):
            out[name] = out[a] * out[b]
    return out


def device_defaults() -> dict[str, float | int | bool]:
    text = (CORE / "detect.cpp").read_text()
    body = text[text.index("kDefaultDetectSettings = {"):]
    body = body[:body.index("};") + 2]
    consts = _constants()
    out: dict[str, float | int | bool] = {}
    for name, raw in FIELD.findall(body):
        raw = raw.rstrip("f")
        if raw in ("true", "false"):
            out[name] = raw == "true"
        elif raw in consts:
            out[name] = consts[raw]
        else:
            out[name] = float(raw) if "." in raw else int(raw)
    return out


def test_every_python_setting_is_in_the_device_initializer_with_the_same_value():
    device = device_defaults()
    python = dataclasses.asdict(DEFAULT_SETTINGS)
    assert sorted(device) == sorted(python), "fields differ between detect.cpp and settings.py"
    for name, value in python.items():
        assert device[name] == pytest.approx(value, rel=0, abs=1e-6), (
            f"{name}: settings.py {value!r}, detect.cpp {device[name]!r}")
