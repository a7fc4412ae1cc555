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
THESIS_QUIET_MS = 30.71  # the thesis chain's median at load 0.4 (moladis-1.6's run); thesis.py unchanged since


def _time_ms(samples, method: str, repeats: int) -> tuple[list[float], list[float]]:
    """(wall ms, CPU ms) per run. The CPU time is this process's own: on a loaded machine it
    leaves out the time spent waiting for a core (not the slowdown of shared caches)."""
    process_imu(samples, method=method)  # warm caches and lazy imports
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        process_imu(samples, method=method)
        wall.append((time.perf_counter() - start) * 1e3)
        cpu.append((time.process_time() - start_cpu) * 1e3)
    return wall, cpu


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
        "| method | median ms | min ms | max ms | median CPU ms | CPU ratio to thesis | target ms |",
        "|---|---|---|---|---|---|---|",
    ]
    medians, cpu_medians, rows = {}, {}, {}
    # Interleaved, so a change of load during the run hits both methods alike.
    for method in ("moladis", "thesis"):
        rows[method] = ([], [])
    for _ in range(repeats):
        for method in ("moladis", "thesis"):
            wall, cpu = _time_ms(samples, method, 1)
            rows[method][0].extend(wall)
            rows[method][1].extend(cpu)
    for method in ("moladis", "thesis"):
        medians[method] = statistics.median(rows[method][0])
        cpu_medians[method] = statistics.median(rows[method][1])
    for method in ("moladis", "thesis"):
        t, c = rows[method]
        target = f"{TARGET_MS:.0f}" if method == "moladis" else "-"
        lines.append(f"| {method} | {medians[method]:.2f} | {min(t):.2f} | {max(t):.2f} | {cpu_medians[method]:.2f} | "
                     f"{cpu_medians[method] / cpu_medians['thesis']:.3f} | {target} |")
    t = _time_cli_ms(samples, CLI_REPEATS if not quick else 2)
    lines.append(f"| `moladis process` command (start-up, CSV in and out) | {statistics.median(t):.0f} | "
                 f"{min(t):.0f} | {max(t):.0f} | - | - | - |")
    verdict = "met" if medians["moladis"] <= TARGET_MS else f"MISSED by {medians['moladis'] - TARGET_MS:.1f} ms"
    estimate = cpu_medians["moladis"] / cpu_medians["thesis"] * THESIS_QUIET_MS
    estimate_verdict = "met" if estimate <= TARGET_MS else f"MISSED by {estimate - TARGET_MS:.1f} ms"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines += [
        "",
        f"Target (issue 3): median <= {TARGET_MS:.0f} ms for moladis: {verdict} (wall clock, this run).",
        f"Estimated quiet median from the CPU ratio: {cpu_medians['moladis'] / cpu_medians['thesis']:.3f} x "
        f"{THESIS_QUIET_MS:.2f} ms = {estimate:.1f} ms: {estimate_verdict}.",
        "",
        "On a loaded machine read the ratio, not the milliseconds: the two methods run interleaved "
        "in one process, so the load slows both alike; the thesis chain has not changed since "
        "moladis-1.6, so the ratio times the thesis chain's quiet median (THESIS_QUIET_MS, from the "
        "last run at load 0.4) estimates moladis's quiet median.",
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
