"""`moladis bench accuracy`: seeded throws x sensor models x methods, plus the x-io walks.

Every sensor model sees the same throws (the motion depends on the seed only); release speeds
are spread evenly over 12-26 m/s. Writes a markdown table to bench/accuracy.md.
"""

from __future__ import annotations

import platform
import sys
import time
from pathlib import Path

import numpy as np

from . import PIPELINE_VERSION, SENSOR_MODELS, process_imu, simulate_throw
from .metrics import throw_errors
from .pipeline import process_moladis
from .walks import WALK_CONFIGS, default_walk_dir, run_walk

THROWS = 24
QUICK_THROWS = 5
SPEED_RANGE_MPS = (12.0, 26.0)
METHODS = ("moladis", "thesis")
SIXTEEN_G = ("lsm9ds1_16g", "bmi270")
UNCLIPPED = ("highg",)


def default_bench_dir() -> Path:
    return Path(__file__).resolve().parents[3] / "bench"


def release_speeds(count: int) -> list[float]:
    lo, hi = SPEED_RANGE_MPS
    return [lo + (hi - lo) * (i + 0.5) / count for i in range(count)]


def _stats(errors: list) -> dict:
    speed = np.abs([e.peak_speed_pct for e in errors])
    return {
        "n": len(errors),
        "speed_med": float(np.median(speed)),
        "speed_p90": float(np.percentile(speed, 90)),
        "bias": float(np.median([e.peak_speed_pct for e in errors])),
        "rmse_med": float(np.median([e.rmse_m for e in errors])),
        "release_med": float(np.median([e.release_point_m for e in errors])),
        "height_med": float(np.median(np.abs([e.release_height_m for e in errors]))),
        "angle_med": float(np.median(np.abs([e.release_angle_deg for e in errors]))),
    }


# What each part is worth: the moladis pipeline with one part swapped out.
ABLATIONS = {
    "moladis without clip reconstruction": dict(reconstruct=False),
    "moladis with Fusion AHRS orientation": dict(orientation="fusion"),
}


HELD_OUT_SEED = 100  # the clip-fit constants were chosen on seeds 0-23; 100+ were never looked at


def run_held_out(count: int) -> tuple[list, list]:
    """moladis on +-16 g throws from seeds the constants were not tuned on."""
    errors, clipped = [], []
    for i, speed in enumerate(release_speeds(count)):
        for sensor in SIXTEEN_G:
            samples, truth = simulate_throw(HELD_OUT_SEED + i, sensor, speed)
            result = process_imu(samples, accel_range_g=SENSOR_MODELS[sensor].accel_range_g)
            errors.append(throw_errors(result, truth))
            clipped.append(truth.clipped_ms)
    return errors, clipped


def run_throws(count: int) -> tuple[dict, dict]:
    """{(sensor, method): [ThrowErrors]}, {sensor: [clipped_ms]}."""
    errors: dict[tuple[str, str], list] = {}
    clipped: dict[str, list[float]] = {}
    for sensor, model in SENSOR_MODELS.items():
        for seed, speed in enumerate(release_speeds(count)):
            samples, truth = simulate_throw(seed, sensor, speed)
            clipped.setdefault(sensor, []).append(truth.clipped_ms)
            for method in METHODS:
                result = process_imu(samples, accel_range_g=model.accel_range_g,
                                     gyro_range_dps=model.gyro_range_dps, method=method)
                errors.setdefault((sensor, method), []).append(throw_errors(result, truth))
            if sensor in SIXTEEN_G + UNCLIPPED:
                for name, options in ABLATIONS.items():
                    result = process_moladis(samples, accel_range_g=model.accel_range_g,
                                             gyro_range_dps=model.gyro_range_dps, **options)
                    errors.setdefault((sensor, name), []).append(throw_errors(result, truth))
    return errors, clipped


def _row(label: str, method: str, s: dict, clipped_note: str) -> str:
    return (f"| {label} | {method} | {s['n']} | {clipped_note} | {s['speed_med']:.2f} | "
            f"{s['speed_p90']:.2f} | {s['bias']:+.2f} | {s['rmse_med']:.3f} | {s['release_med']:.3f} | "
            f"{s['height_med']:.3f} | {s['angle_med']:.2f} |")


# What we know about the walk error (measured on these two files; static text, the rows above are
# recomputed on every run). Kept here so the numbers and their caveats travel with the table.
WALK_NOTES = [
    "Neither configuration meets both targets, and the gap is not significant in either "
    "direction: on these two recordings the final error swings by 0.1-2 m when a handful of "
    "samples change sides in the still mask. Measured (short / long, m):",
    "",
    "- foot thresholds + smoother (first rows): 0.203 / 0.618, mostly vertical (+0.12 / +0.60: "
    "a steady ~1.6 cm climb per stride). Shorter or longer stances, or levelling each stance "
    "from its first vs last half, move the long-walk climb between +0.23 and +0.96 m: the "
    "sensor on top of a rolling foot is not at rest during a detected stance (it turns at 20-40 "
    "dps there), so both the zero-velocity update and the accelerometer levelling see motion.",
    "- x-io's still rule + Fusion (second rows): 0.251 / 0.435; vertical drops (-0.04 / +0.41).",
    "- the same, but with the still mask taken from x-io's own AHRS run (Fusion started from "
    "identity with imufusion's gyro-bias tracker, as their script does): 0.068 / 0.344, both "
    "under target. Not adopted: x-io's AHRS is still converging for the first 0.16 s, so "
    "that mask's opening still is 18-19 samples long, shorter than the 0.3 s we need, and our "
    "gyro-bias removal and initial tilt are skipped; with the mask from our own Fusion run and "
    "x-io's margin code (one sample different from ours) the long walk becomes 2.39 m. A "
    "result that fragile is luck, not method.",
    "- thresholds that also catch the two stances missed during turns (0.10 g, or 60 dps, or "
    "50 ms smoothing): 0.29-0.38 / 0.65-0.70, i.e. worse.",
    "- gyroscope advanced against the accelerometer by 2.5 samples (6 ms): 0.103 / 0.420, "
    "but the vertical zero-velocity residual (velocity left at each stance) triples on the "
    "short walk and doubles on the long one (0.04 -> 0.12, 0.09 -> 0.19 m/s rms), "
    "so the data do not support a timing offset; not adopted. Uniform or de-jittered "
    "timestamps: 0.30-0.33 / 0.75-0.93 (worse; the file's timestamps carry dropped samples).",
    "- tilt per swing re-estimated from its velocity residual: 0.236 / 0.544.",
    "",
    "The throw pipeline is not changed by any of this (walk-only settings, `walks.py`).",
]


def render(errors: dict, clipped: dict, walks: list, elapsed_s: float, count: int,
           held_out: tuple[list, list] | None = None) -> str:
    lines = [
        "# Kinematics accuracy benchmark",
        "",
        f"Written by `moladis bench accuracy` ({PIPELINE_VERSION}); {count} seeded throws per sensor "
        f"model, release speeds evenly spread over {SPEED_RANGE_MPS[0]:.0f}-{SPEED_RANGE_MPS[1]:.0f} m/s, "
        "the same throws for every model. Errors are against the simulator's ground truth: "
        "|peak speed error| in % (median, 90th percentile, and the signed median as bias), "
        "trajectory RMSE over the whole capture after aligning heading (both start at the origin), "
        "release-point error, |release height error|, |release angle error|.",
        "",
        "| sensor | method | throws | clipped (median ms) | speed med % | speed p90 % | bias % | "
        "RMSE med m | release pt med m | height med m | angle med deg |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    groups = [(name, (name,)) for name in SENSOR_MODELS]
    groups += [("all +-16 g (lsm9ds1_16g, bmi270)", SIXTEEN_G), ("unclipped (highg)", UNCLIPPED)]
    for label, sensors in groups:
        ms = np.concatenate([clipped[s] for s in sensors])
        share = np.mean(ms > 0)
        note = f"{np.median(ms):.0f} ({share:.0%} clip)"
        for method in METHODS:
            errs = [e for s in sensors for e in errors[(s, method)]]
            lines.append(_row(f"**{label}**" if len(sensors) > 1 or label.startswith("unclipped") else label,
                              method, _stats(errs), note))
    sixteen = _stats([e for s in SIXTEEN_G for e in errors[(s, "moladis")]])
    clean = _stats([e for s in UNCLIPPED for e in errors[(s, "moladis")]])
    checks = [
        ("+-16 g median |peak speed error| <= 2 %", sixteen["speed_med"], 2.0, "%"),
        ("+-16 g p90 |peak speed error| <= 5 %", sixteen["speed_p90"], 5.0, "%"),
        ("+-16 g median trajectory RMSE <= 0.25 m", sixteen["rmse_med"], 0.25, "m"),
        ("unclipped median |peak speed error| <= 1 %", clean["speed_med"], 1.0, "%"),
        ("unclipped median trajectory RMSE <= 0.15 m", clean["rmse_med"], 0.15, "m"),
    ]
    lines += ["", "Targets (issue 3):", ""]
    for text, value, limit, unit in checks:
        verdict = "met" if value <= limit else f"MISSED by {value - limit:.3g} {unit}"
        lines.append(f"- {text}: {value:.3g} {unit}, {verdict}")
    lines += [
        "",
        "Ablations (same throws): the moladis pipeline with one part swapped out, beside the thesis.",
        "",
        "| sensors | variant | throws | clipped (median ms) | speed med % | speed p90 % | bias % | "
        "RMSE med m | release pt med m | height med m | angle med deg |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, sensors, only_clipped in (("+-16 g", SIXTEEN_G, False),
                                         ("+-16 g, clipped throws only", SIXTEEN_G, True),
                                         ("highg", UNCLIPPED, False)):
        keep = {s: [ms > 0 or not only_clipped for ms in clipped[s]] for s in sensors}
        ms = np.array([m for s in sensors for m, k in zip(clipped[s], keep[s]) if k])
        note = f"{np.median(ms):.0f} ({np.mean(ms > 0):.0%} clip)"
        for name in ("moladis", "thesis", *ABLATIONS):
            errs = [e for s in sensors for e, k in zip(errors[(s, name)], keep[s]) if k]
            lines.append(_row(label, name, _stats(errs), note))
    if held_out is not None:
        errs, ms = held_out
        ms = np.array(ms)
        note = f"{np.median(ms):.0f} ({np.mean(ms > 0):.0%} clip)"
        lines.append(_row(f"+-16 g, held-out seeds {HELD_OUT_SEED}+", "moladis", _stats(errs), note))
    lines += ["", "Gain over the thesis chain (ratio of median |peak speed error|, thesis / moladis):", ""]
    for sensor in SENSOR_MODELS:
        ours = _stats(errors[(sensor, "moladis")])["speed_med"]
        theirs = _stats(errors[(sensor, "thesis")])["speed_med"]
        lines.append(f"- {sensor}: {theirs / max(ours, 1e-9):.1f}x")
    lines += [
        "",
        "## Real data: x-io foot-mounted walks (loops that end where they started)",
        "",
        "| walk | configuration | samples | duration s | path m | final error m | of which horizontal m | "
        "vertical m | x-io published m | x-io script re-run here m |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    if walks:
        for w in walks:
            lines.append(f"| {w.name} | {w.config} | {w.samples} | {w.duration_s:.1f} | {w.path_length_m:.1f} | "
                         f"{w.final_error_m:.3f} | {w.final_horizontal_m:.3f} | {w.final_vertical_m:+.3f} | "
                         f"{w.published_m:.3f} | {w.xio_rerun_m:.3f} |")
        lines += ["", "Target: no worse than x-io's published figures: " + "; ".join(
            f"{w.name} with {w.config}: {'met' if w.final_error_m <= w.published_m else 'MISSED'} "
            f"({w.final_error_m / w.published_m:.2f}x)" for w in walks) + "."]
        lines += ["", *WALK_NOTES]
    else:
        lines.append("| (walk files not found) | | | | | | | | | |")
    lines += ["", f"Run time {elapsed_s:.0f} s on {platform.machine()}, Python {sys.version.split()[0]}.", ""]
    return "\n".join(lines)


def main(out: str | None = None, quick: bool = False) -> int:
    start = time.perf_counter()
    count = QUICK_THROWS if quick else THROWS
    errors, clipped = run_throws(count)
    held_out = run_held_out(count)
    walks = []
    walk_dir = default_walk_dir()
    for name in ("short_walk", "long_walk"):
        path = walk_dir / f"{name}.csv"
        if path.exists():
            first = run_walk(path, WALK_CONFIGS[0])
            walks.append(first)
            walks += [run_walk(path, c, first.xio_rerun_m) for c in WALK_CONFIGS[1:]]
    text = render(errors, clipped, walks, time.perf_counter() - start, count, held_out)
    print(text)
    target = Path(out) if out else default_bench_dir() / "accuracy.md"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text, encoding="utf-8")
    return 0
