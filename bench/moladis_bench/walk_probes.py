"""Walk probes for the benchmark: how fragile the x-io walk result is, and why.

Three measurements on the reported walk configuration, none of them a setting the pipeline uses:
the stance detector's thresholds varied one at a time, each stance's zero-velocity update left
out in turn, and the opening still cut short.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.stationary import StationarySettings, detect_stationary, runs
from moladis.kinematics.types import ImuSamples
from .walks import WALK_SETTINGS, WALK_STATIONARY, WalkSettings, read_xio_csv

# How the reported configuration's final error moves when one stance-detector setting changes
# (the others stay at WALK_STATIONARY): the benchmark's sensitivity table. A result that only
# holds at one value of one setting is a knife edge, not a fix.
SENSITIVITY_GRID: dict[str, tuple[float, ...]] = {
    "gyro_threshold_dps": (30.0, 40.0, 45.0, 50.0, 60.0),
    "accel_threshold_g": (0.03, 0.04, 0.05, 0.06, 0.08),
    "smooth_s": (0.01, 0.02, 0.05),
    "margin_s": (0.05, 0.08, 0.10, 0.12, 0.15),  # before and after together (x-io uses one value)
    "min_still_s": (0.03, 0.05, 0.08, 0.10, 0.12),
}


def _varied(name: str, value: float) -> StationarySettings:
    if name == "margin_s":
        return replace(WALK_STATIONARY, margin_before_s=value, margin_after_s=value)
    return replace(WALK_STATIONARY, **{name: value})


def stance_count(samples: ImuSamples, settings: StationarySettings) -> int:
    """Still runs between the opening and the closing still (one per stride when none is missed)."""
    period_s = float(np.median(np.diff(samples.time_s)))
    still_runs = runs(detect_stationary(samples.accel_g, samples.gyro_dps, period_s, settings))
    return max(0, len(still_runs) - 2)


@dataclass
class SensitivityRow:
    setting: str
    value: float
    is_default: bool
    final_error_m: dict[str, float]  # walk name -> final error
    stances: dict[str, int]


def walk_sensitivity(paths: list[Path], base: WalkSettings = WALK_SETTINGS) -> list[SensitivityRow]:
    samples = {p.stem: read_xio_csv(p) for p in paths}
    rows = []
    for setting, values in SENSITIVITY_GRID.items():
        for value in values:
            stationary = _varied(setting, value)
            errors, stances = {}, {}
            for name, walk in samples.items():
                result = process_moladis(
                    walk, accel_range_g=16.0, gyro_range_dps=2000.0, stationary=stationary,
                    orientation=base.orientation, zupt_still=base.zupt_still,
                    level_min_still_s=base.level_min_still_s,
                )
                errors[name] = float(np.linalg.norm(result.position_m[-1]))
                stances[name] = stance_count(walk, stationary)
            rows.append(SensitivityRow(setting, value, stationary == base.stationary, errors, stances))
    return rows


@dataclass
class StanceDrop:
    time_s: float  # start of the stance's still run
    duration_s: float
    final_error_m: float  # with this one stance's zero-velocity update left out


def stance_leave_one_out(path: Path, base: WalkSettings = WALK_SETTINGS) -> list[StanceDrop]:
    """Final error with each stance's ZUPT removed in turn: is one stance the cause, or do
    many contribute a few cm each? (Opening and closing stills stay.)"""
    walk = read_xio_csv(path)
    t = walk.time_s
    period_s = float(np.median(np.diff(t)))
    base_still = detect_stationary(walk.accel_g, walk.gyro_dps, period_s, base.stationary)
    stances = runs(base_still)[1:-1]
    out = []
    for start, end in stances:
        still = base_still.copy()
        still[start : end + 1] = False
        result = process_moladis(
            walk, accel_range_g=16.0, gyro_range_dps=2000.0, stationary=base.stationary,
            orientation=base.orientation, zupt_still=base.zupt_still,
            level_min_still_s=base.level_min_still_s, still_mask=still,
        )
        out.append(StanceDrop(float(t[start]), float(t[end] - t[start]), float(np.linalg.norm(result.position_m[-1]))))
    return out


@dataclass
class OpeningTrim:
    trim_s: float  # cut from the end of the opening still (those samples count as motion)
    gyro_bias_dps: tuple[float, float, float]  # mean gyro over what is left: the bias the pipeline uses
    final_error_m: float
    final_vertical_m: float


def opening_trim_probe(path: Path, trims_s=(0.0, 0.5, 1.0, 2.0, 4.0),
                       base: WalkSettings = WALK_SETTINGS) -> list[OpeningTrim]:
    """The opening still's last second is the walker getting ready (gyro spread ~5 dps against
    ~0.1 dps while standing): how much do bias, tilt, and the walk's result depend on it?"""
    walk = read_xio_csv(path)
    t = walk.time_s
    period_s = float(np.median(np.diff(t)))
    base_still = detect_stationary(walk.accel_g, walk.gyro_dps, period_s, base.stationary)
    _, opening_end = runs(base_still)[0]
    out = []
    for trim_s in trims_s:
        still = base_still.copy()
        cut = int(np.searchsorted(t, t[opening_end] - trim_s))
        still[cut : opening_end + 1] = trim_s <= 0
        result = process_moladis(
            walk, accel_range_g=16.0, gyro_range_dps=2000.0, stationary=base.stationary,
            orientation=base.orientation, zupt_still=base.zupt_still,
            level_min_still_s=base.level_min_still_s, still_mask=still,
        )
        end = opening_end + 1 if trim_s <= 0 else cut
        bias = walk.gyro_dps[:end].mean(axis=0)
        out.append(OpeningTrim(float(trim_s), tuple(float(b) for b in bias),
                               float(np.linalg.norm(result.position_m[-1])), float(result.position_m[-1, 2])))
    return out


@dataclass
class CalibrationProbe:
    change: str
    final_error_m: dict[str, float]


def calibration_probe(paths: list[Path], base: WalkSettings = WALK_SETTINGS,
                      accel_bias_g: float = 0.005, gyro_lead_ms: float = 2.0) -> list[CalibrationProbe]:
    """How far errors at the level of a calibrated MEMS sensor move the result: a constant
    accelerometer offset on one axis (+-`accel_bias_g`), and the gyroscope read `gyro_lead_ms`
    earlier or later than the accelerometer (linear interpolation). Same still mask throughout."""
    walks = {p.stem: read_xio_csv(p) for p in paths}
    changes: list[tuple[str, object]] = [("none", None)]
    for axis, label in enumerate("xyz"):
        for sign in (-1.0, 1.0):
            changes.append((f"accel {label} {sign * accel_bias_g:+.3f} g", (axis, sign * accel_bias_g)))
    for sign in (-1.0, 1.0):
        changes.append((f"gyro sample from t {sign * gyro_lead_ms:+g} ms", sign * gyro_lead_ms * 1e-3))
    out = []
    for label, change in changes:
        errors = {}
        for name, walk in walks.items():
            period_s = float(np.median(np.diff(walk.time_s)))
            still = detect_stationary(walk.accel_g, walk.gyro_dps, period_s, base.stationary)
            accel, gyro = walk.accel_g, walk.gyro_dps
            if isinstance(change, tuple):
                accel = accel.copy()
                accel[:, change[0]] += change[1]
            elif change is not None:
                t = walk.time_s
                gyro = np.column_stack([np.interp(t + change, t, gyro[:, j]) for j in range(3)])
            moved = ImuSamples(walk.time_s, accel, gyro, None, walk.duplicates_dropped)
            result = process_moladis(
                moved, accel_range_g=16.0, gyro_range_dps=2000.0, stationary=base.stationary,
                orientation=base.orientation, zupt_still=base.zupt_still,
                level_min_still_s=base.level_min_still_s, still_mask=still,
            )
            errors[name] = float(np.linalg.norm(result.position_m[-1]))
        out.append(CalibrationProbe(label, errors))
    return out


def render_walk_probes(walk_dir: Path, target_m: dict[str, float]) -> list[str]:
    """Markdown lines for bench/accuracy.md (empty if the walk files are missing)."""
    paths = [walk_dir / f"{name}.csv" for name in target_m]
    if not all(p.exists() for p in paths):
        return []
    names = [p.stem for p in paths]
    rows = walk_sensitivity(paths)
    lines = [
        "### How fragile: the stance detector's settings, one at a time",
        "",
        "The reported configuration with one `StationarySettings` value changed (margin = before and "
        "after together); **bold** = the value used. Stances = still runs between the opening and the "
        "closing still. From the ~1.05 s stride period there is one stance per stride, 15 in the short walk "
        "and 36 in the long one; the used settings miss one in each (a 2.2 s gap).",
        "",
        "| setting | value | " + " | ".join(f"{n} final error m | {n} stances" for n in names) + " |",
        "|---|---|" + "---|---|" * len(names),
    ]
    for r in rows:
        value = f"**{r.value:g}**" if r.is_default else f"{r.value:g}"
        cells = " | ".join(f"{r.final_error_m[n]:.3f} | {r.stances[n]}" for n in names)
        lines.append(f"| {r.setting} | {value} | {cells} |")
    lines.append("")
    for n in names:
        errors = np.array([r.final_error_m[n] for r in rows])
        met = int(np.sum(errors <= target_m[n]))
        lines.append(f"- {n}: {met} of {len(rows)} settings meet <= {target_m[n]:.3f} m; over the grid "
                     f"median {np.median(errors):.3f} m, range {errors.min():.3f}-{errors.max():.3f} m.")
    lines += ["", "### Is one stance the cause? Each stance's zero-velocity update left out in turn", ""]
    for path in paths:
        drops = stance_leave_one_out(path)
        errors = np.array([d.final_error_m for d in drops])
        worst = drops[int(np.argmin(errors))]
        lines.append(f"- {path.stem}: {len(drops)} stances; final error without one of them "
                     f"median {np.median(errors):.3f} m, range {errors.min():.3f}-{errors.max():.3f} m "
                     f"(lowest without the stance at {worst.time_s:.2f} s, {worst.duration_s * 1e3:.0f} ms long).")
    lines += [
        "",
        "### The opening still: its end is the walker getting ready",
        "",
        "Cut from the end of the opening still (those samples then count as motion), which moves the "
        "gyro bias and the initial tilt the pipeline takes from it.",
        "",
        "| walk | cut s | gyro bias x y z dps | final error m | vertical m |",
        "|---|---|---|---|---|",
    ]
    for path in paths:
        for o in opening_trim_probe(path):
            bias = " ".join(f"{b:+.3f}" for b in o.gyro_bias_dps)
            lines.append(f"| {path.stem} | {o.trim_s:g} | {bias} | {o.final_error_m:.3f} | {o.final_vertical_m:+.3f} |")
    lines += [
        "",
        "### Calibration-level errors: how far they move the result",
        "",
        "Same still mask; one small sensor error added: 5 mg (0.5 % of gravity) on one accelerometer "
        "axis, or the gyroscope read 2 ms (under one 2.5 ms sample) earlier or later than the "
        "accelerometer.",
        "",
        "| change | " + " | ".join(f"{n} final error m" for n in names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for c in calibration_probe(paths):
        lines.append(f"| {c.change} | " + " | ".join(f"{c.final_error_m[n]:.3f}" for n in names) + " |")
    return lines
