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

from moladis.kinematics import PIPELINE_VERSION, SENSOR_MODELS, process_imu, simulate_throw
from .generator_bench import available_generators, render_generators, run_generator
from .metrics import throw_errors
from .fusion import fusion_orientation
from moladis.kinematics.pipeline import process_moladis
from .walk_probes import render_walk_probes
from .walks import WALK_CONFIGS, WALK_GUARD_M, XIO_PUBLISHED_M, default_walk_dir, run_walk

THROWS = 24
QUICK_THROWS = 5
SPEED_RANGE_MPS = (12.0, 26.0)
METHODS = ("moladis", "thesis")
SIXTEEN_G = ("lsm9ds1_16g", "bmi270")
UNCLIPPED = ("highg",)


def default_bench_dir() -> Path:
    return Path(__file__).resolve().parents[2] / "bench"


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
    "moladis with Fusion AHRS orientation": dict(orientation=fusion_orientation),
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
    "What made the difference (short / long, m): re-levelling the orientation at every foot "
    "stance, as a throw does at its still periods, gave 0.203 / 0.618, mostly vertical "
    "(+0.12 / +0.60: a steady ~1.6 cm climb per 1.5 m stride, i.e. a ~0.6 degree tilt). The "
    "sensor sits on a foot that rolls at 20-40 dps through a 0.15-0.3 s stance and is still "
    "decelerating or already lifting, so the stance's mean specific force is not vertical: "
    "levelling each stance from its first half instead of its second moved the long-walk climb "
    "from +0.23 to +0.96 m, and with no re-levelling at all (gyro only after the opening "
    "still) the walks gave 0.284 / 0.129. The NGIMU gyroscope reads within 0.21 dps of zero on "
    "every axis at the opening stills, so the "
    "walk configuration re-levels only at still runs as long as the opening still the pipeline "
    "trusts (0.3 s: standing, not a stance; 0.3, 0.5 and 1.0 s give the same result): "
    "0.165 / 0.138. Every stance still gets its zero-velocity update.",
    "",
    "How fragile it is: see the three probe tables below (recomputed on every run).",
    "",
    "Other things tried, none adopted (short / long, m):",
    "",
    "- x-io's script with the imufusion it was published with (1.0.9, built in a scratch "
    "environment) reproduces 0.082 / 0.421 exactly; the same script on the installed 1.3.3 "
    "(last column) gives 0.730 / 0.383, so the published figures depend on that library "
    "version. Its earth acceleration and still mask fed to our integration: 0.080 / 0.419 (our "
    "trapezoid drift removal matches theirs).",
    "- x-io's still rule + Fusion 1.3.3 orientation (third rows): 0.251 / 0.435.",
    "- thresholds that also catch the two stances missed during turns (0.10 g, or 60 dps, or "
    "50 ms smoothing), with re-levelling at every stance: 0.29-0.38 / 0.65-0.70.",
    "- gyroscope advanced against the accelerometer by 2.5 samples (6 ms), re-levelling at "
    "every stance: 0.103 / 0.420, but the vertical zero-velocity residual (velocity left at "
    "each stance) triples on the short walk and doubles on the long one (0.04 -> 0.12, "
    "0.09 -> 0.19 m/s rms), so the data do not support a timing offset. Uniform or "
    "de-jittered timestamps: 0.30-0.33 / 0.75-0.93 (the file's timestamps carry dropped "
    "samples).",
    "- tilt per swing re-estimated from its velocity residual: 0.236 / 0.544.",
    "",
    "The throw pipeline is not changed by any of this (walk-only settings, `walks.py`).",
    "",
    "moladis-1.5 drops exact repeated rows (205 in the short walk, 252 in the long one), as "
    "`moladis process` now does: 0.165 / 0.138 became 0.168 / 0.133 (the figures above predate "
    "it). Issue 9's short-walk target (<= 82 mm) was dropped by issue 22 (guards above); the "
    "minimum still run, the one setting that reaches it (0.10 s: 0.089 / 0.125), gives 0.131 at 0.09 s and 0.47 at "
    "0.12 s, so it was not adopted. x-io's script (last column) reads the file as x-io does, "
    "repeats included; on the de-duplicated file it gives 0.076 / 0.440.",
    "",
    "Issue 9 item 6 (this round): not closed. Tried with exploratory scripts, none adopted "
    "(short / long, m): a still mask with hysteresis (seed under 20 dps and 0.03 g, extend "
    "under 45-60 dps and 0.06-0.10 g, margins 0.03-0.10 s): 0.21-0.49 / 0.27-1.05 (longer "
    "zero-velocity windows are worse); each stance's ZUPT cut to a fixed 0-150 ms window "
    "centred on its quietest sample: 0.11-0.23 / 0.18-0.28; a ZUPT added at the quietest "
    "point of each gap longer than 1.5 strides (the missed stances): 0.18-0.24 / 0.12; gyro "
    "bias from the quietest 0.5-6 s of the opening still: 0.22-0.27 / 0.43-0.64; bias "
    "interpolated between opening and closing still: 0.23 / 0.37; gyro bias fitted to the "
    "velocity left at the stances: 1.7 / 3.0 (it asks for -0.8 to -1.25 dps on z, which the "
    "standing stills rule out); accelerometer offset fitted the same way (linear, converges, "
    "cuts the long walk's stance residual from 0.17 to 0.04 m/s rms): 0.24 / 0.27; "
    "accelerometer magnitude scaled to 1 g at the opening still: 0.16 / 0.14; velocity drift "
    "removed in proportion to |a| or |w| instead of time: 0.22-0.45 / 0.22-0.84; the 67 / 100 "
    "dropped-sample gaps in motion (5-10 ms, often at 300-500 dps) filled by cubic "
    "interpolation: 0.18 / 0.12.",
    "",
    "What the probe tables below show: no single detector setting, stance or calibration "
    "change is the cause. The result is a sum of per-stride errors of a few cm (leaving out "
    "any one stance moves it from 0.168 to 0.069-0.205 m), a 5 mg accelerometer offset or a "
    "2 ms gyroscope timing shift moves it by up to 0.14 m, and it leans on the opening still's "
    "last second, when the walker is already moving (gyro spread ~5 dps against ~0.1 dps "
    "while standing). A bias and tilt from the standing part only make both walks worse, "
    "with a steady climb (+0.18 to +0.45 m after cuts of 1 s or more; ~+1 cm per stride "
    "whichever way the walker faces), while the short walk's horizontal error drops to "
    "~0.01 m. So a vertical error that is the same in the foot's frame every stride (the "
    "climb that re-levelling at every stance also shows) is being cancelled by a "
    "contaminated opening still; finding its source is the open item. x-io's own figure is "
    "as fragile (0.082 with imufusion 1.0.9, 0.730 with 1.3.3).",
]


def render(errors: dict, clipped: dict, walks: list, elapsed_s: float, count: int,
           held_out: tuple[list, list] | None = None, generator_lines: list[str] | None = None) -> str:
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
        ("unclipped median |peak speed error| <= 0.5 %", clean["speed_med"], 0.5, "%"),
        ("unclipped median trajectory RMSE <= 0.15 m", clean["rmse_med"], 0.15, "m"),
    ]
    lines += ["", "Targets (issues 3 and 9, our simulator):", ""]
    for text, value, limit, unit in checks:
        verdict = "met" if value <= limit else f"MISSED by {value - limit:.3g} {unit}"
        lines.append(f"- {text}: {value:.3g} {unit}, {verdict}")
    if generator_lines:
        lines += ["", *generator_lines]
    lines += [
        "",
        "## Our simulator in detail",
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
        reported = [w for w in walks if w.config == WALK_CONFIGS[0].label]
        lines += ["", f"Regression guard (issue 22 dropped x-io's published figures as targets: they do not "
                  f"reproduce with today's imufusion), for the reported configuration ({WALK_CONFIGS[0].label}): " + ", ".join(
            f"{w.name} {w.final_error_m:.3f} m {'holds' if w.final_error_m <= WALK_GUARD_M[w.name] else 'BROKEN'} "
            f"(guard {WALK_GUARD_M[w.name]:.3f} m)" for w in reported) + ". The other rows "
            "are the same machinery with other settings, for comparison. The last column is x-io's "
            "Gait-Tracking script ported to the installed imufusion 1.3.3."]
        lines += ["", *WALK_NOTES]
        probes = render_walk_probes(default_walk_dir(), XIO_PUBLISHED_M)
        lines += ["", *probes] if probes else []
    else:
        lines.append("| (walk files not found) | | | | | | | | | |")
    lines += ["", f"Run time {elapsed_s:.0f} s on {platform.machine()}, Python {sys.version.split()[0]}.", ""]
    return "\n".join(lines)


def main(out: str | None = None, quick: bool = False) -> int:
    start = time.perf_counter()
    count = QUICK_THROWS if quick else THROWS
    errors, clipped = run_throws(count)
    held_out = run_held_out(count)
    speeds = release_speeds(count)
    records = {name: run_generator(name, make, speeds) for name, make in available_generators().items()}
    generator_lines = render_generators(records)
    walks = []
    walk_dir = default_walk_dir()
    for name in ("short_walk", "long_walk"):
        path = walk_dir / f"{name}.csv"
        if path.exists():
            first = run_walk(path, WALK_CONFIGS[0])
            walks.append(first)
            walks += [run_walk(path, c, first.xio_rerun_m) for c in WALK_CONFIGS[1:]]
    text = render(errors, clipped, walks, time.perf_counter() - start, count, held_out, generator_lines)
    print(text)
    target = Path(out) if out else default_bench_dir() / "accuracy.md"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text, encoding="utf-8")
    return 0
