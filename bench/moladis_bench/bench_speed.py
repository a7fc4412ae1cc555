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
# A run judges the target only on a quiet machine: above this 1-minute load average (before or
# after the run) other jobs share the two cores and every row is slower than the code is.
QUIET_LOAD_MAX = 1.0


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


def target_verdict(median_ms: float, load_before: float, load_after: float) -> str:
    """The target line: met or missed by the measured median, or no verdict on a loaded machine."""
    target = f"Target (issue 22): median <= {TARGET_MS:.0f} ms for moladis"
    load = max(load_before, load_after)
    if not load <= QUIET_LOAD_MAX:  # NaN (no load average) is not quiet either
        return (f"{target}: NOT JUDGED: this run is not valid for the target (1-minute load average "
                f"{load_before:.1f} before, {load_after:.1f} after, above {QUIET_LOAD_MAX:.1f}); "
                f"measured median {median_ms:.2f} ms. Re-run on a quiet machine.")
    verdict = "met" if median_ms <= TARGET_MS else f"MISSED by {median_ms - TARGET_MS:.1f} ms"
    return f"{target}: {verdict} (measured median {median_ms:.2f} ms, wall clock, this run)."


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def main(out: str | None = None, quick: bool = False) -> int:
    repeats = QUICK_REPEATS if quick else REPEATS
    load_before = _load()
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
    load_after = _load()
    lines += ["", target_verdict(medians["moladis"], load_before, load_after), "",
              "Every figure is measured in this run; none is estimated from another run. The two methods "
              "run interleaved in one process, so their ratio holds under load; the milliseconds do not.",
              "",
              f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {sys.version.split()[0]}, "
              f"1-minute load average {load_before:.1f} before and {load_after:.1f} after the run.",
              ""]
    text = "\n".join(lines)
    print(text)
    target_path = Path(out) if out else default_bench_dir() / "speed.md"
    target_path.parent.mkdir(parents=True, exist_ok=True)
    target_path.write_text(text, encoding="utf-8")
    return 0


def _package_of(rev: str, into: Path) -> str:
    """The server package of commit `rev`, copied under `into` as a package of its own name
    (`moladis_<rev>`, its absolute imports renamed), so both run in this one process."""
    import io
    import re
    import tarfile

    name = "moladis_" + re.sub(r"\W", "_", rev)
    repo = Path(__file__).resolve().parents[2]
    archive = subprocess.run(["git", "-C", str(repo), "archive", rev, "server/moladis"], check=True,
                             capture_output=True).stdout
    tarfile.open(fileobj=io.BytesIO(archive)).extractall(into / "tmp", filter="data")
    (into / "tmp" / "server" / "moladis").rename(into / name)
    pattern = re.compile(r"\bmoladis(\.(?:kinematics|frames|app|cli|core)\b| import\b)")
    for path in (into / name).rglob("*.py"):
        path.write_text(pattern.sub(lambda m: name + m.group(1), path.read_text(encoding="utf-8")), encoding="utf-8")
    return name


def compare(rev: str, repeats: int = 21) -> str:
    """This tree's pipeline against commit `rev`'s, interleaved in one process (so the load slows
    both alike): CPU medians and their ratio on the bench capture and on the server's upload path
    (decode_and_process of six simulated LSM9DS1 logs, seeds 700-705, as moladis.app.bench)."""
    import importlib

    from moladis.app.crud.throws import decode_and_process
    from moladis.frames import capture_log_from_imu

    with tempfile.TemporaryDirectory() as tmp:
        name = _package_of(rev, Path(tmp))
        sys.path.insert(0, tmp)
        try:
            other = importlib.import_module(f"{name}.kinematics")
            other_upload = importlib.import_module(f"{name}.app.crud.throws").decode_and_process
        finally:
            sys.path.remove(tmp)
        samples, _ = simulate_throw(SEED)
        logs = [capture_log_from_imu(simulate_throw(seed)[0], sensor_model="LSM9DS1", capture_id=seed,
                                     device_id=bytes.fromhex("be0c00000001")) for seed in range(700, 706)]
        cases = {
            f"bench capture (seed {SEED})": (lambda: other.process_imu(samples), lambda: process_imu(samples), 1),
            "decode + pipeline (6 upload logs)": (lambda: [other_upload(log) for log in logs],
                                                  lambda: [decode_and_process(log) for log in logs], len(logs)),
        }
        load_before = _load()
        lines = [f"| case | {rev} CPU ms | this tree CPU ms | ratio |", "|---|---|---|---|"]
        for case, (theirs, ours, per) in cases.items():
            theirs(), ours()
            times = ([], [])
            for _ in range(repeats):
                for run, out in ((theirs, times[0]), (ours, times[1])):
                    start = time.process_time()
                    run()
                    out.append((time.process_time() - start) * 1e3 / per)
            a, b = statistics.median(times[0]), statistics.median(times[1])
            lines.append(f"| {case} | {a:.2f} | {b:.2f} | {b / a:.3f} |")
        lines.append(f"\nCPU medians of {repeats} interleaved runs per capture; 1-minute load average "
                     f"{load_before:.1f} before, {_load():.1f} after. Ratios, not milliseconds, hold under load.")
    return "\n".join(lines)


if __name__ == "__main__":  # python -m moladis_bench.bench_speed --against c4ea4ce
    import argparse

    parser = argparse.ArgumentParser(description=compare.__doc__)
    parser.add_argument("--against", required=True, help="a commit of this repository")
    parser.add_argument("--repeats", type=int, default=21)
    args = parser.parse_args()
    print(compare(args.against, args.repeats))
