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
    assert n == 2856 and len(logs) == 13
    text = module.table(rows, ["py"], n)
    section = (REPO / "shared" / "frame_spec" / "SPEC.md").read_text().split("<!-- sizes:begin -->")[1]
    for line in text.splitlines()[2:]:
        assert line in section, f"SPEC.md section 12 is stale (re-run measure_sizes.py): {line}"


def test_spec_size_table_is_written_byte_identically_by_all_three_codecs() -> None:
    # SPEC 12 claims the TypeScript and C++ encoders write the measured logs byte for byte;
    # hold it to that (needs the testees: `make setup-test`; a missing one fails, never skips).
    path = REPO / "shared" / "frame_spec" / "tools" / "measure_sizes.py"
    spec = importlib.util.spec_from_file_location("measure_sizes", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["measure_sizes"] = module
    spec.loader.exec_module(module)
    rows, logs, n = module.measure()
    agreeing = module.other_codecs(logs)
    assert agreeing == ["py", "ts", "cpp"], f"expected all three codecs to agree, got {agreeing}"
    section = (REPO / "shared" / "frame_spec" / "SPEC.md").read_text()
    assert module.table(rows, agreeing, n) in section, "SPEC.md section 12 is stale (re-run measure_sizes.py)"
