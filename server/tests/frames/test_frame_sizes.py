"""SPEC.md section 12 must carry the table measure_sizes.py produces today (Python rows)."""

from __future__ import annotations

import importlib.util
import sys

from ._vectors import REPO


def test_spec_size_table_is_current() -> None:
    path = REPO / "shared" / "frame_spec" / "tools" / "measure_sizes.py"
    spec = importlib.util.spec_from_file_location("measure_sizes", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["measure_sizes"] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    rows, logs, n = module.measure()
    assert n == 2856 and len(logs) == 10
    text = module.table(rows, ["py"], n)
    section = (REPO / "shared" / "frame_spec" / "SPEC.md").read_text().split("<!-- sizes:begin -->")[1]
    for line in text.splitlines()[2:]:
        assert line in section, f"SPEC.md section 12 is stale (re-run measure_sizes.py): {line}"
