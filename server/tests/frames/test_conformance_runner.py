"""The conformance runner itself: it passes agreeing testees and catches a disagreeing one."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from ._vectors import REPO

RUN = REPO / "tests" / "conformance" / "run"
TESTEE_PY = REPO / "tests" / "conformance" / "testee-py"


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(RUN), *args], capture_output=True, text=True, timeout=600)


def _fake(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "fake-testee"
    path.write_text(f"#!/usr/bin/env bash\n{body}\n")
    os.chmod(path, 0o755)
    return path


def test_agreeing_testees_pass(tmp_path: Path) -> None:
    run = _run("--only", "py,ts", "--testee", f"ts={TESTEE_PY}", "--mutations", "300")
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.strip().splitlines()[-1].endswith("passed, 0 failed")
    passed = int(run.stdout.strip().splitlines()[-1].split()[0])
    assert passed >= 300 + 37


def test_one_wrong_answer_is_reported(tmp_path: Path) -> None:
    # Same answers as testee-py except the 120th line, which is replaced.
    fake = _fake(tmp_path, f'"{TESTEE_PY}" "$@" | awk \'NR==120{{print "{{\\"ok\\":false}}"; next}} {{print}}\'')
    run = _run("--only", "py,ts", "--testee", f"ts={fake}", "--mutations", "300", "--no-encode")
    assert run.returncode == 1
    lines = run.stdout.strip().splitlines()
    assert lines[-1].endswith(" passed, 1 failed")
    assert any(line.startswith("--- #119 ") for line in lines)
    assert any('ts: {"ok":false}' in line for line in lines)


def test_one_wrong_encoding_is_reported(tmp_path: Path) -> None:
    # Decodes like testee-py; in --encode mode the first answer loses its last hex digit pair.
    fake = _fake(tmp_path, f'if [ "${{1:-}}" = --encode ]; then "{TESTEE_PY}" "$@" | sed "1s/..$//"; '
                           f'else exec "{TESTEE_PY}"; fi')
    run = _run("--only", "py,ts", "--testee", f"ts={fake}", "--mutations", "100")
    assert run.returncode == 1
    lines = run.stdout.strip().splitlines()
    assert lines[-1].endswith(" passed, 1 failed")
    assert any(line.startswith("--- #0 encode(") for line in lines)


def test_missing_testee_fails(tmp_path: Path) -> None:
    run = _run("--only", "py,ts", "--testee", f"ts={tmp_path / 'absent'}", "--mutations", "10")
    assert run.returncode == 1
    assert "missing testee" in run.stdout and run.stdout.strip().endswith("0 passed, 1 failed")


def test_short_output_fails(tmp_path: Path) -> None:
    fake = _fake(tmp_path, f'"{TESTEE_PY}" | head -n 50')
    run = _run("--only", "py,ts", "--testee", f"ts={fake}", "--mutations", "100")
    assert run.returncode == 1
    assert "50 output lines for" in run.stdout
