"""scripts/suite-needs.sh and scripts/install-system-packages.sh: a suite that finds a tool or
header missing names the Debian package, and the install script installs every package named."""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import pytest

from .helpers import REPO_ROOT

NEEDS = REPO_ROOT / "scripts" / "suite-needs.sh"
INSTALL = REPO_ROOT / "scripts" / "install-system-packages.sh"


def _needs(suite: str, path: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(NEEDS), suite], capture_output=True, text=True, timeout=60,
                          env={**os.environ, "PATH": path})


def test_every_package_suite_needs_names_is_installed_by_the_install_script():
    named = set(re.findall(r"apt-get install ([a-z0-9.+-]+)", NEEDS.read_text()))
    named |= set(re.findall(r'need_\w+ .*? ([a-z0-9.+-]+)\s*(?:#.*)?$', NEEDS.read_text(), re.M))
    block = INSTALL.read_text().split("needed=(\n", 1)[1].split("\n)\n", 1)[0]
    installed = {word for line in block.splitlines() for word in line.split("#", 1)[0].split()}
    named -= {"nodejs"}  # comes with the machine (Debian 12's is too old for vite), never apt-installed
    assert named, "no package names found in suite-needs.sh"
    assert named <= installed, f"named by suite-needs.sh but not installed: {sorted(named - installed)}"
    assert "libstdc++-arm-none-eabi-newlib" in installed


def test_a_cross_compiler_without_its_cpp_headers_names_the_package(tmp_path):
    real = shutil.which("arm-none-eabi-g++")
    if real is None:
        pytest.fail("arm-none-eabi-g++ is missing: apt-get install gcc-arm-none-eabi")
    # The same compiler with its C++ headers hidden: what a machine without the package sees.
    shim = tmp_path / "arm-none-eabi-g++"
    shim.write_text(f'#!/bin/sh\nexec {real} -nostdinc++ "$@"\n')
    shim.chmod(0o755)
    done = _needs("cpp-cross", f"{tmp_path}:{os.environ['PATH']}")
    assert done.returncode == 1
    assert "<optional> for arm-none-eabi-g++ (apt-get install libstdc++-arm-none-eabi-newlib)" in done.stderr
    assert "stdint.h" not in done.stderr  # the C library is still there
    assert _needs("cpp-cross", os.environ["PATH"]).returncode == 0


def test_a_missing_tool_names_its_package(tmp_path):
    # A PATH with bash and the coreutils the script uses, and none of the suites' tools.
    for tool in ("bash", "printf", "cat"):
        found = shutil.which(tool)
        if found:
            (tmp_path / tool).symlink_to(found)
    done = _needs("browser", str(tmp_path))
    assert done.returncode == 1
    for line in ("chromium (apt-get install chromium)", "caddy (apt-get install caddy)",
                 "certutil (apt-get install libnss3-tools)"):
        assert line in done.stderr, done.stderr
