"""Capture and trajectory CSV files.

Capture header: time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps[,mx_uT,my_uT,mz_uT][,hx_g,hy_g,hz_g]
(the last three: the high-g add-on, issue 14, in the IMU's frame at the same instants)
Trajectory header: time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,speed_mps
Capture values are written in Python's shortest round-trip form (repr), so a value that was
count * LSB in the simulator reads back as the same float and `round(value / LSB)` is the count.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .types import ImuSamples, KinematicsResult, Truth

CAPTURE_COLUMNS = ("time_s", "ax_g", "ay_g", "az_g", "gx_dps", "gy_dps", "gz_dps")
MAG_COLUMNS = ("mx_uT", "my_uT", "mz_uT")
HIGHG_COLUMNS = ("hx_g", "hy_g", "hz_g")
TRAJECTORY_COLUMNS = ("time_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "speed_mps")


class CaptureCsvError(ValueError):
    """A malformed capture file; the message names the line and column."""


def read_capture_csv(path: str | Path, *, min_samples: int = 2) -> ImuSamples:
    """Every error names the line and column (1-based) where the file stops making sense.

    A row identical to the one before it (same time, same values) is dropped and counted in
    `duplicates_dropped` (the pipeline flags `duplicate_samples`); the same time with different
    values is an error."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise CaptureCsvError(
            f"{path}: line 1, column 1: not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from exc
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise CaptureCsvError(
            f"{path}: line 1, column 1: empty file, expected header {','.join(CAPTURE_COLUMNS)}"
        )
    header = [h.strip() for h in lines[0].lstrip("\ufeff").split(",")]
    expected = list(CAPTURE_COLUMNS)
    allowed = [expected, expected + list(MAG_COLUMNS), expected + list(HIGHG_COLUMNS),
               expected + list(MAG_COLUMNS) + list(HIGHG_COLUMNS)]
    counts = "7, 10 or 13"
    if header not in allowed:
        # Compare with the layout the file seems to mean: high-g right after the IMU, or the full one.
        full = allowed[2] if len(header) > 7 and header[7] == HIGHG_COLUMNS[0] else allowed[3]
        for col, (got, want) in enumerate(zip(header, full), start=1):
            if got != want:
                raise CaptureCsvError(
                    f"{path}: line 1, column {col}: expected header {want!r}, got {got!r}"
                )
        if len(header) < len(full):  # a correct prefix that stops early
            col = len(header) + 1
            raise CaptureCsvError(
                f"{path}: line 1, column {col}: expected header {full[col - 1]!r}, "
                f"the header ends after {len(header)} columns (expected {counts})"
            )
        raise CaptureCsvError(
            f"{path}: line 1, column {len(full) + 1}: expected {counts} columns, got {len(header)}"
        )
    ncol = len(header)
    rows: list[list[float]] = []
    duplicates = 0
    last_line = 1
    for lineno, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue  # a trailing blank line is harmless
        last_line = lineno
        fields = line.split(",")
        if len(fields) < ncol:
            col = len(fields) + 1
            raise CaptureCsvError(
                f"{path}: line {lineno}, column {col} ({header[col - 1]}): expected {ncol} columns, "
                f"got {len(fields)}"
            )
        if len(fields) > ncol:
            raise CaptureCsvError(
                f"{path}: line {lineno}, column {ncol + 1}: expected {ncol} columns, got {len(fields)}"
            )
        row = []
        for col, field in enumerate(fields, start=1):
            try:
                value = float(field)
            except ValueError:
                raise CaptureCsvError(
                    f"{path}: line {lineno}, column {col} ({header[col - 1]}): "
                    f"expected a number, got {field.strip()!r}"
                ) from None
            if not math.isfinite(value):
                raise CaptureCsvError(
                    f"{path}: line {lineno}, column {col} ({header[col - 1]}): "
                    f"expected a finite number, got {field.strip()!r}"
                )
            row.append(value)
        if rows and row == rows[-1]:
            duplicates += 1  # recorders repeat a row exactly (x-io's short walk: 205 times)
            continue
        if rows and row[0] <= rows[-1][0]:
            raise CaptureCsvError(
                f"{path}: line {lineno}, column 1 (time_s): time must increase, "
                f"got {row[0]!r} after {rows[-1][0]!r}"
            )
        rows.append(row)
    if len(rows) < max(2, min_samples):
        raise CaptureCsvError(
            f"{path}: line {last_line + 1}, column 1 (time_s): need at least "
            f"{max(2, min_samples)} samples, got {len(rows)}"
        )
    data = np.array(rows)
    mag = data[:, 7:10] if "mx_uT" in header else None
    highg = data[:, ncol - 3:] if "hx_g" in header else None
    samples = ImuSamples(data[:, 0], data[:, 1:4], data[:, 4:7], mag, highg_g=highg)
    samples.duplicates_dropped = duplicates
    return samples


def _write(path: str | Path, columns: tuple[str, ...], data: np.ndarray, exact: bool = False) -> None:
    fmt = repr if exact else "{:.10g}".format
    body = "\n".join(",".join(fmt(v) for v in row) for row in data.tolist())
    Path(path).write_text(",".join(columns) + "\n" + body + "\n", encoding="utf-8")


def write_capture_csv(path: str | Path, samples: ImuSamples) -> None:
    columns = CAPTURE_COLUMNS
    parts = [samples.time_s[:, None], samples.accel_g, samples.gyro_dps]
    if samples.mag_uT is not None:
        columns = columns + MAG_COLUMNS
        parts.append(samples.mag_uT)
    if samples.highg_g is not None:
        columns = columns + HIGHG_COLUMNS
        parts.append(samples.highg_g)
    _write(path, columns, np.hstack(parts), exact=True)


def write_trajectory_csv(path: str | Path, result: KinematicsResult | Truth) -> None:
    data = np.hstack(
        (result.time_s[:, None], result.position_m, result.velocity_mps, result.speed_mps[:, None])
    )
    _write(path, TRAJECTORY_COLUMNS, data)
