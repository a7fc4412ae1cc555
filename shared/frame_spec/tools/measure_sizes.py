#!/usr/bin/env python3
"""Measure the bytes and notifications of a 6 s, 476 Hz capture and rewrite SPEC.md section 12.

Run: .venv/bin/python shared/frame_spec/tools/measure_sizes.py [--no-write]
The capture is moladis.kinematics.simulate_throw (LSM9DS1 +-16 g), with its true trajectory as
the device's; the v2 rows add a high-g stream over the same 6 s. Each configuration is encoded by the Python codec and, through `--encode` of
tests/conformance/testee-{ts,cpp} where they exist, by the other two codecs; the script fails if
any codec writes different bytes or any testee decodes them differently.
"""

from __future__ import annotations

import argparse
import math
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from moladis.frames import Session, canonical_json, capture_log_from_imu, decode_capture_log
from moladis.frames.highg import HIGHG_PER_FRAME
from moladis.frames.testee import answer
from moladis.kinematics import ImuSamples, simulate_throw

REPO = Path(__file__).resolve().parents[3]
SPEC = REPO / "shared" / "frame_spec" / "SPEC.md"
CONFORMANCE = REPO / "tests" / "conformance"
SEED = 4
RAW_PER_FRAME = 238  # the firmware's framing (firmware/lib/core: kRawPerFrame, kTrajPerFrame)
THESIS_NOTIFICATIONS, THESIS_BYTES = 3000, 20


@dataclass
class Row:
    label: str
    mtu: int
    traj_stride: int
    has_mag: bool
    air_bytes: int  # sum of notification values
    notifications: int
    log_bytes: int
    raw_samples: int


def capture() -> tuple[ImuSamples, np.ndarray]:
    samples, truth = simulate_throw(SEED, sensor="lsm9ds1_16g")
    traj = np.column_stack([truth.position_m, truth.velocity_mps, truth.speed_mps])
    return samples, traj


def highg_of(samples: ImuSamples, rate_hz: int) -> dict:
    """A high-g add-on stream over the same 6 s: the IMU's accelerometer interpolated to `rate_hz`
    (the sizes do not depend on the values: every field has a fixed width)."""
    t = np.arange(samples.time_s[0], samples.time_s[-1], 1.0 / rate_hz)
    g = np.column_stack([np.interp(t, samples.time_s, samples.accel_g[:, k]) for k in range(3)])
    return {"highg_g": g, "time_s": t, "odr_mhz": rate_hz * 1000}


def encode(samples: ImuSamples, traj: np.ndarray, *, mtu: int, stride: int, has_mag: bool,
           highg_hz: int = 0) -> bytes:
    highg = highg_of(samples, highg_hz) if highg_hz else None
    if not has_mag:
        samples = ImuSamples(time_s=samples.time_s, accel_g=samples.accel_g, gyro_dps=samples.gyro_dps)
    return capture_log_from_imu(samples, mtu=mtu, trajectory=traj[::stride] if stride else None,
                                traj_stride=stride, raw_per_frame=RAW_PER_FRAME, traj_per_frame=RAW_PER_FRAME,
                                device_id=bytes.fromhex("c0ffee000001"), start_unix_ms=1765584000000, highg=highg)


def records(log: bytes) -> list[bytes]:
    out, o = [], 0
    while o < len(log):
        n = log[o] | log[o + 1] << 8
        out.append(log[o + 2:o + 2 + n])
        o += 2 + n
    return out


def zigzag_varint_bytes(values: np.ndarray) -> int:
    """Bytes of the zig-zag LEB128 varints of `values` (int64)."""
    z = np.where(values >= 0, values * 2, -values * 2 - 1).astype(np.uint64)
    size = np.ones(z.shape, dtype=np.int64)
    for k in range(1, 10):  # one more byte for every 7 bits above the first 7
        size += z >= np.uint64(1 << (7 * k))
    return int(size.sum())


def delta_row(session: Session, row: Row) -> Row:
    """The same capture if raw samples were zig-zag varints of per-field deltas (informational)."""
    raw = np.asarray(session.raw, dtype=np.int64)
    deltas = np.diff(raw, axis=0, prepend=np.zeros((1, raw.shape[1]), dtype=np.int64))
    fixed = raw.size * 2
    stream = row.air_bytes - 2 * row.notifications - fixed + zigzag_varint_bytes(deltas)
    chunk = session.transport.chunk_bytes
    n = math.ceil(stream / chunk)
    return Row("delta (zig-zag varint), informational", row.mtu, row.traj_stride, row.has_mag,
               stream + 2 * n, n, stream + 4 * n, row.raw_samples)


def other_codecs(logs: list[bytes]) -> list[str]:
    """Names of the codecs that wrote and decoded every log exactly as Python did."""
    agreeing = ["py"]
    for name in ("ts", "cpp"):
        testee = CONFORMANCE / f"testee-{name}"
        if not testee.exists():
            print(f"testee-{name} not found: measured with Python only", file=sys.stderr)
            continue
        requests = [canonical_json({"chunk_bytes": decode_capture_log(log).transport.chunk_bytes,
                                    "session": decode_capture_log(log).to_canonical()}) for log in logs]
        run = subprocess.run([str(testee), "--encode"], input="\n".join(requests) + "\n", capture_output=True,
                             text=True, timeout=600)
        written = run.stdout.split()
        if run.returncode != 0 or written != [log.hex() for log in logs]:
            raise SystemExit(f"testee-{name} --encode disagrees with Python (exit {run.returncode}): "
                             f"{run.stderr.strip()[-300:]}")
        lines = [f"log:{log.hex()}" for log in logs]
        run = subprocess.run([str(testee)], input="\n".join(lines) + "\n", capture_output=True, text=True, timeout=600)
        if run.stdout.split("\n")[:len(logs)] != [answer(line) for line in lines]:
            raise SystemExit(f"testee-{name} decodes the measured logs differently from Python")
        agreeing.append(name)
    return agreeing


def table(rows: list[Row], agreeing: list[str], n: int) -> str:
    head = ("| format | MTU | traj_stride | magnetometer | notifications | bytes on air | capture-log bytes "
            "| bytes per raw sample |\n|---|---|---|---|---|---|---|---|")
    lines = [head, f"| thesis ASCII (trajectory only, no raw data) | 23 | — | — | {THESIS_NOTIFICATIONS} "
                   f"| {THESIS_NOTIFICATIONS * THESIS_BYTES} | — | — |"]
    for r in rows:
        lines.append(f"| {r.label} | {r.mtu} | {r.traj_stride} | {'yes' if r.has_mag else 'no'} | {r.notifications} "
                     f"| {r.air_bytes} | {r.log_bytes} | {r.air_bytes / r.raw_samples:.2f} |")
    codecs = {"py": "Python", "ts": "TypeScript", "cpp": "C++"}
    return (f"Capture: `simulate_throw({SEED})`, LSM9DS1 ±16 g, {n} samples over 6 s; raw_per_frame and "
            f"traj_per_frame {RAW_PER_FRAME} (the firmware's). \"Bytes on air\" is the sum of notification values "
            f"(seq + chunk); a capture log adds 2 bytes per notification. \"Bytes per raw sample\" is bytes on air "
            f"divided by the raw (IMU) sample count, so it includes the trajectory, the high-g samples and all "
            f"overhead. v2 rows: high-g frames of {HIGHG_PER_FRAME} samples, 6 bytes each. v1 and v2 rows: encoded "
            f"byte-identically by {', '.join(codecs[c] for c in agreeing)}.\n\n" + "\n".join(lines))


def measure() -> tuple[list[Row], list[bytes], int]:
    """The table rows and the v1 logs they were measured from."""
    samples, traj = capture()
    n = len(samples.time_s)
    configs = [(mtu, stride, has_mag, "v1") for has_mag in (False, True) for mtu in (23, 247) for stride in (1, 4)]
    configs = [c + (0,) for c in configs]
    configs += [(mtu, 6, True, "v1 (firmware default)", 0) for mtu in (23, 247)]
    # The high-g add-on (spec_version 2, SPEC 4.5): the firmware's ADXL375 rate, and twice it.
    configs += [(mtu, 6, True, "v2 + ADXL375 at 800 Hz (firmware default with the add-on)", 800) for mtu in (23, 247)]
    configs += [(247, 6, True, "v2 + ADXL375 at 1600 Hz", 1600)]
    rows, logs = [], []
    for mtu, stride, has_mag, label, highg_hz in configs:
        log = encode(samples, traj, mtu=mtu, stride=stride, has_mag=has_mag, highg_hz=highg_hz)
        recs = records(log)
        rows.append(Row(label, mtu, stride, has_mag, sum(map(len, recs)), len(recs), len(log), n))
        logs.append(log)
    for k in (5, 7):  # magnetometer, traj_stride 4, MTU 23 and 247
        rows.append(delta_row(decode_capture_log(logs[k]), rows[k]))
    return rows, logs, n


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-write", action="store_true", help="print the table, leave SPEC.md alone")
    args = parser.parse_args()
    rows, logs, n = measure()
    text = table(rows, other_codecs(logs), n)
    print(text)
    if not args.no_write:
        spec = SPEC.read_text()
        new = re.sub(r"(<!-- sizes:begin -->\n).*?(\n<!-- sizes:end -->)", lambda m: m.group(1) + text + m.group(2),
                     spec, count=1, flags=re.S)
        if new == spec and text not in spec:
            raise SystemExit("SPEC.md has no sizes:begin/sizes:end markers")
        SPEC.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
