"""`moladis bench speed`: time to process one 6 s, 476 Hz capture, ours beside the thesis chain."""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from moladis.kinematics import PIPELINE_VERSION, process_imu, simulate_throw, write_capture_csv
from .bench_accuracy import default_bench_dir

REPEATS = 40
QUICK_REPEATS = 5
CLI_REPEATS = 5
SEED = 3
TARGET_MS = 30.0


def _time_ms(samples, method: str, repeats: int) -> list[float]:
    process_imu(samples, method=method)  # warm caches and lazy imports
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        process_imu(samples, method=method)
        times.append((time.perf_counter() - start) * 1e3)
    return times


def _time_cli_ms(samples, repeats: int) -> list[float]:
    with tempfile.TemporaryDirectory() as tmp:
        capture = Path(tmp) / "capture.csv"
        write_capture_csv(capture, samples)
        command = [sys.executable, "-m", "moladis.cli", "process", str(capture), "--out",
                   str(Path(tmp) / "trajectory.csv")]
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True)
            times.append((time.perf_counter() - start) * 1e3)
    return times


def main(out: str | None = None, quick: bool = False) -> int:
    repeats = QUICK_REPEATS if quick else REPEATS
    samples, truth = simulate_throw(SEED)
    lines = [
        "# Kinematics speed benchmark",
        "",
        f"Written by `moladis bench speed` ({PIPELINE_VERSION}): one simulated capture (seed {SEED}, "
        f"lsm9ds1_16g, {len(samples)} samples, {samples.time_s[-1] - samples.time_s[0]:.2f} s, "
        f"{truth.clipped_ms:.0f} ms clipped), processed {repeats} times per method after one warm-up run; "
        "wall-clock time of `process_imu` (no file I/O); the last row times the whole command "
        f"({CLI_REPEATS} runs), mostly Python and numpy start-up.",
        "",
        "| method | median ms | min ms | max ms | target ms |",
        "|---|---|---|---|---|",
    ]
    medians = {}
    for method in ("moladis", "thesis"):
        t = _time_ms(samples, method, repeats)
        medians[method] = statistics.median(t)
        target = f"{TARGET_MS:.0f}" if method == "moladis" else "-"
        lines.append(f"| {method} | {medians[method]:.2f} | {min(t):.2f} | {max(t):.2f} | {target} |")
    t = _time_cli_ms(samples, CLI_REPEATS if not quick else 2)
    lines.append(f"| `moladis process` command (start-up, CSV in and out) | {statistics.median(t):.0f} | "
                 f"{min(t):.0f} | {max(t):.0f} | - |")
    verdict = "met" if medians["moladis"] <= TARGET_MS else f"MISSED by {medians['moladis'] - TARGET_MS:.1f} ms"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines += [
        "",
        f"Target (issue 3): median <= {TARGET_MS:.0f} ms for moladis: {verdict}.",
        "",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {sys.version.split()[0]}, "
        f"1-minute load average {load:.1f} when run (other jobs slow every row).",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    target_path = Path(out) if out else default_bench_dir() / "speed.md"
    target_path.parent.mkdir(parents=True, exist_ok=True)
    target_path.write_text(text, encoding="utf-8")
    return 0
