"""`python -m moladis_bench.bench_highg_window`: what the device's add-on window costs the fused number.

The device cannot keep 6 s of an 800 Hz add-on in both capture slots (firmware/arduino/RAM.md), so
it keeps a window (firmware/lib/core/src/moladis/core/highg.h: 960 samples). This bench takes
every generator's throws with the ADXL375 add-on (recorded at every IMU sample by the sensor
stage) and processes them as the server would see each design of that window, against the add-on
recorded throughout: the rows the window does not hold are not recorded (NaN, frames/highg.py).
Writes bench/highg-window.md.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from moladis.kinematics import process_imu
from moladis.kinematics.clipping import detect_clipping
from moladis.kinematics.sensors import SENSOR_PAIRS, split_sensor
from moladis.kinematics.types import ImuSamples

from .bench_accuracy import default_bench_dir, release_speeds
from .generator_bench import available_generators, throw_capture

SEEDS = 4
WINDOW_SAMPLES = 960  # highg.h kHighGWindowSamples: 4 frames of 240 (5,760 B per slot)
# (label, stored rate Hz, tail after the IMU's last clip s): the window holds WINDOW_SAMPLES at
# that rate ending `tail` after the last clipped IMU sample.
DESIGNS = (
    ("800 Hz, 1.2 s ending 0.3 s after the last clip (firmware before round 3)", 800.0, 0.3),
    ("200 Hz (800 Hz averaged 4:1), 4.8 s ending 1.5 s after the last clip (firmware since round 3)", 200.0, 1.5),
    ("100 Hz, 9.6 s (the whole capture)", 100.0, 1.5),
)


NOTES = [
    "How to read it: the sensor stage records the add-on at every IMU sample (476 Hz), so the "
    "\"800 Hz\" row is that series interpolated to 800 Hz (its deviation is the window's, not the "
    "rate's); the slower rows are point samples of it (a real part at 200 Hz averages through "
    "its 100 Hz bandwidth, which can only help).",
    "",
    "Decision (issue 22 step 5): with the server fusing only the rows the add-on recorded "
    "(moladis-1.8 + this round), the 1.2 s window already fused every clipped throw here. A window "
    "covering the whole motion fits the same RAM only by storing fewer samples per second: 800 Hz "
    "over the motion (3.4-4.4 s, i22fw's measurement) needs 16.4-21.1 KB per slot, 33-42 KB for "
    "two, against the 11.5 KB (2 x 5,760 B) reserved and 365 B of headroom (RAM.md); 960 samples "
    "at 200 Hz (the 800 Hz stream averaged 4:1 on the device) cover 4.8 s in the same 5,760 B and "
    "move the fused peak less (row 2). The device builds row 2 since round 3 (r3-highg: "
    "the header's high-g rate in device.cpp, the 5 ms averaging push in highg.cpp).",
]


def windowed(samples: ImuSamples, accel_range_g: float, rate_hz: float, tail_s: float) -> ImuSamples:
    """The add-on as the server receives it from such a window: sampled at `rate_hz` (point
    samples of the sensor stage's add-on, linear in between), NaN outside the window."""
    t = samples.time_s
    clipped = np.flatnonzero(detect_clipping(samples.accel_g, accel_range_g).mask.any(axis=1))
    end_s = (t[clipped[-1]] if len(clipped) else t[-1]) + tail_s
    start_s = end_s - WINDOW_SAMPLES / rate_hz
    grid = np.arange(max(t[0], start_s), min(t[-1], end_s), 1.0 / rate_hz)
    at_rate = np.column_stack([np.interp(grid, t, samples.highg_g[:, k]) for k in range(3)])
    back = np.column_stack([np.interp(t, grid, at_rate[:, k]) for k in range(3)])
    back[(t < grid[0] - 1.0 / rate_hz) | (t > grid[-1] + 1.0 / rate_hz)] = np.nan
    return ImuSamples(t, samples.accel_g, samples.gyro_dps, samples.mag_uT, 0, back)


def run() -> list[dict]:
    rows = []
    makers = available_generators()
    for gen, make in makers.items():
        for seed, speed in enumerate(release_speeds(SEEDS)):
            for sensor in SENSOR_PAIRS:
                samples, truth = throw_capture(gen, make, seed, sensor, speed)
                rng = split_sensor(sensor)[0].accel_range_g
                full = process_imu(samples, accel_range_g=rng)
                if full.accel_source != "highg":
                    continue  # nothing clipped: the add-on has nothing to measure
                row = dict(generator=gen, sensor=sensor, truth=truth.peak_speed_mps, full=full.peak_speed_mps)
                for label, rate, tail in DESIGNS:
                    r = process_imu(windowed(samples, rng, rate, tail), accel_range_g=rng)
                    row[label] = (r.peak_speed_mps, r.accel_source, "highg_misaligned" in r.flags,
                                  r.peak_speed_low_mps <= truth.peak_speed_mps <= r.peak_speed_high_mps)
                rows.append(row)
    return rows


def render(rows: list[dict], elapsed_s: float) -> str:
    lines = ["# The add-on's window on the device (issue 22, step 5)", "",
             "Written by `python -m moladis_bench.bench_highg_window`: every generator (ours and the blind "
             f"ones), seeds 0-{SEEDS - 1}, {', '.join(SENSOR_PAIRS)}, the throws whose IMU clipped "
             f"({len(rows)}). Each window design holds {WINDOW_SAMPLES} add-on samples (today's RAM, 5,760 B "
             "per slot); the server fuses the rows it holds (frames/highg.py leaves the others NaN). "
             "\"vs full\": the fused peak against the same throw with the add-on recorded at every IMU "
             "sample; \"fused\": the add-on measured the clip (else the IMU alone reconstructs it).", "",
             "| window | fused | misaligned | median vs full % | max vs full % | cover (truth in range) |",
             "|---|---|---|---|---|---|"]
    for label, _, _ in DESIGNS:
        got = [r[label] for r in rows]
        fused = [g for g, r in zip(got, rows) if g[1] == "highg"]
        dev = np.abs([100.0 * (g[0] / r["full"] - 1.0) for g, r in zip(got, rows) if g[1] == "highg"])
        lines.append(f"| {label} | {len(fused)} of {len(rows)} | {sum(g[2] for g in got)} | "
                     f"{np.median(dev) if len(dev) else float('nan'):.3f} | {dev.max() if len(dev) else float('nan'):.3f} | "
                     f"{np.mean([g[3] for g in got]):.0%} |")
    lines += ["", *NOTES, "", f"Run time {elapsed_s:.0f} s.", ""]
    return "\n".join(lines)


def main(out: str | None = None) -> int:
    start = time.perf_counter()
    text = render(run(), time.perf_counter() - start)
    print(text)
    target = Path(out) if out else default_bench_dir() / "highg-window.md"
    target.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else None))
