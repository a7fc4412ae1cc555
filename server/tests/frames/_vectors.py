"""Loads the shared vectors; a name in index.json without its file is a test failure."""

from __future__ import annotations

import json
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
VECTORS_DIR = REPO / "shared" / "frame_spec" / "vectors"
SPEC_JSON = REPO / "shared" / "frame_spec" / "spec.json"


def vector_names() -> list[str]:
    return json.loads((VECTORS_DIR / "index.json").read_text())["vectors"]


def load_vector(name: str) -> dict:
    path = VECTORS_DIR / f"{name}.json"
    assert path.exists(), f"vector file missing: {path}"
    return json.loads(path.read_text())
