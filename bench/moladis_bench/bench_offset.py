"""The accelerometer's zero-g offset in the field and the unclipped interval (issue 20, round 16).

Why: on blind2 (an independent generator whose IMU carries a zero-g offset of up to +-30 mg per
axis) the unclipped throws' calibrated intervals held the truth on 21 of 28 (0.75, claim 0.90).
Removing the generator's own offset from those sessions moves the readings onto the truth
(round 16 in bench/detection.md): the miss is the offset, not the reconstruction. The interval
calibration (bench_interval.py) saw only the six-position calibration's residual (sensors.py,
6 mg one sigma), but a wristband in the field also carries the offset's temperature drift (the
LSM9DS1's datasheet: +-0.5 mg/degC; a bench calibration at 20 degC and a field at 0-40 degC is
+-10 mg) and an ageing calibration, or none.

What this bench does: every throw of bench_interval's calibration set (its generators, seeds and
two +-16 g IMUs) gets a field offset on top of the sensor's own, uniform +-FIELD_OFFSET_G per axis
(drawn per throw and sensor), and each window bench_interval cuts is processed. Per ends class,
on the windows with no clipped axis (the IMUs alone) and, in step 4, on the windows the add-on
measured through (the same IMUs with it), the floors are fitted as bench_interval fits them (each
generator and window and the pool, SIDE_MISS per side, FLOOR_MARGIN) from the round-15 row up
(BEFORE). Then the coverage of the held-out set (torque_chain, and every generator on
HELD_OUT_SEEDS, with offsets) under the round-15 rows and the fitted ones. The rules and
FIELD_OFFSET_G were fixed before this bench first ran (bench/offset.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import bench_interval
from .bench_interval import (CALIBRATION_GENERATORS, CALIBRATION_SEEDS, FIT_MIN_GROUP, FLOOR_MARGIN,
                             HELD_OUT_GENERATORS, HELD_OUT_SEEDS, IntervalRecord, _fit_side)
from .bench_interval_windows import WINDOWS
from .generator_bench import SEED_BASE
from moladis.kinematics.interval_calibration import CALIBRATION, ClassCalibration, calibrated_interval
from moladis.kinematics.sensors import SENSOR_PAIRS, split_sensor

FIELD_OFFSET_G = 0.030  # per axis, uniform: calibration residual + temperature drift (see above)
IMUS = ("lsm9ds1_16g", "bmi270")  # the +-16 g IMUs alone: the 0-axes rows are fitted on them
ADDON = SENSOR_PAIRS  # the same IMUs with the add-on (step 4): the add-on rows


def offset_of(gen: str, seed: int, sensor: str) -> np.ndarray:
    rng = np.random.default_rng([SEED_BASE + seed, sum(map(ord, gen)), sum(map(ord, sensor)), 16])
    return rng.uniform(-FIELD_OFFSET_G, FIELD_OFFSET_G, 3)


def with_offset(samples, offset_g: np.ndarray, range_g: float):
    """The samples as the IMU would read them with `offset_g` more zero-g offset (at the rail it stays)."""
    a = samples.accel_g
    railed = np.abs(a) >= range_g * (1.0 - 1e-6)
    moved = np.clip(a + offset_g, -range_g, range_g)
    return dataclasses.replace(samples, accel_g=np.where(railed, a, moved))


def _field(samples, gen: str, seed: int, sensor: str):
    return with_offset(samples, offset_of(gen, seed, sensor), split_sensor(sensor)[0].accel_range_g)


def _kept(sensor: str, r) -> bool:
    """Windows with no clipped axis (the IMUs alone) or with the add-on fused (the pairs)."""
    if sensor in IMUS:
        return r.clipped_axes == 0
    return r.highg_fused and r.clipped_axes > 0


def collect(generators, seeds) -> list[IntervalRecord]:
    return bench_interval.collect(generators, seeds, IMUS + ADDON, perturb=_field, keep=_kept)


# The rows this bench fits, as they were before it (round 15): the baseline each fit starts from and
# the "before" columns, so a re-run reproduces the choice whatever the table holds now.
BEFORE = {("closed", "0 axes"): ClassCalibration(1.0, 1.0, 0.0119, 0.0131),
          ("short_open", "0 axes"): ClassCalibration(1.0, 1.0, 0.0119, 0.0131),
          ("long_open", "0 axes"): ClassCalibration(1.0, 1.0, 0.0305, 0.0289),
          ("closed", "add-on"): ClassCalibration(1.0, 1.0, 0.0069, 0.0125),
          ("short_open", "add-on"): ClassCalibration(1.0, 1.0, 0.0105, 0.0181),
          ("long_open", "add-on"): ClassCalibration(1.0, 1.0, 0.028, 0.0288)}


def pool_of(r: IntervalRecord) -> str:
    """0 axes: the IMUs alone (step 1); add-on: a pair's fused windows, 1-3 axes (step 4)."""
    if r.clipped_axes == 0 and r.sensor in IMUS:
        return "0 axes"
    return "add-on" if r.fused and r.clipped_axes else "-"


def table_keys(ends: str, pool: str) -> list[tuple[str, int, bool]]:
    return [(ends, 0, False), (ends, 0, True)] if pool == "0 axes" else [(ends, a, True) for a in (1, 2, 3)]


def fit_offset_floors(records) -> dict[tuple[str, str], ClassCalibration]:
    """Per (ends, pool): the row with its floors raised to what the offset records need."""
    rows = {}
    for (ends, pool), row in BEFORE.items():
        pooled = [r for r in records if r.ends == ends and pool_of(r) == pool]
        groups = [[r for r in pooled if (r.generator, r.window) == (g, w)] for g in CALIBRATION_GENERATORS
                  for w in WINDOWS]
        groups = [g for g in groups if len(g) >= FIT_MIN_GROUP] + ([pooled] if len(pooled) >= FIT_MIN_GROUP else [])
        if not groups:
            rows[(ends, pool)] = row
            continue
        floors = []
        for side, have, scale in (("down", row.floor_down, row.scale_down), ("up", row.floor_up, row.scale_up)):
            _, f = _fit_side(groups, side, 0.0, scales=(scale,))  # the row's scale kept: only the floor moves
            floors.append(max(have, round(FLOOR_MARGIN * f, 4)) if f > have else have)
        rows[(ends, pool)] = ClassCalibration(row.scale_down, row.scale_up, floors[0], floors[1])
    return rows


def coverage(records, rows: dict[tuple[str, str], ClassCalibration]):
    """{(ends, pool, window): (throws, cover, median width %)} under the table with `rows` in it."""
    table = dict(CALIBRATION)
    for (ends, pool), c in rows.items():
        for key in table_keys(ends, pool):
            table[key] = c
    out = {}
    for r in records:
        if pool_of(r) == "-":
            continue
        lo, hi = calibrated_interval(r.peak_mps, r.own_low_mps, r.own_high_mps, r.clipped_axes, r.fused, table,
                                     ends=r.ends)
        for key in ((r.ends, pool_of(r), r.window), (r.ends, pool_of(r), "(all)")):
            out.setdefault(key, []).append((lo <= r.true_peak_mps <= hi, 100.0 * (hi - lo) / r.peak_mps))
    return {k: (len(v), float(np.mean([c for c, _ in v])), float(np.median([w for _, w in v]))) for k, v in out.items()}


def _cached(path: Path | None, generators, seeds):
    if path is not None and path.exists():
        return [IntervalRecord(**d) for d in json.loads(path.read_text())]
    recs = collect(generators, seeds)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps([asdict(r) for r in recs]))
    return recs


def render(cal, held, rows, seconds) -> list[str]:
    lines = [f"Field offset: uniform +-{FIELD_OFFSET_G * 1e3:.0f} mg per axis on the IMU, on top of the sensor "
             f"model's own. 0 axes: {', '.join(IMUS)}, windows with no clipped axis; add-on: {', '.join(ADDON)}, "
             "windows the add-on measured through (1-3 axes, one row).", "",
             "| ends | pool | floors before down / up % | floors fitted down / up % |", "|---|---|---|---|"]
    for key, o in BEFORE.items():
        n = rows[key]
        lines.append(f"| {key[0]} | {key[1]} | {100 * o.floor_down:.2f} / {100 * o.floor_up:.2f} | "
                     f"{100 * n.floor_down:.2f} / {100 * n.floor_up:.2f} |")
    for name, recs in (("Calibration set (the floors were fitted here)", cal),
                       ("Held out (torque_chain; every generator on the fresh seeds)", held)):
        old, new = coverage(recs, BEFORE), coverage(recs, rows)
        lines += ["", f"### {name}", "", "| ends | pool | window | throws | cover before | width med % before "
                  "| cover fitted | width med % fitted |", "|---|---|---|---|---|---|---|---|"]
        for key in sorted(old):
            n, c0, w0 = old[key]
            _, c1, w1 = new[key]
            lines.append(f"| {key[0]} | {key[1]} | {key[2]} | {n} | {c0:.0%} | {w0:.2f} | {c1:.0%} | {w1:.2f} |")
    lines += ["", f"Run time {seconds:.0f} s on {platform.machine()}, Python {platform.python_version()}."]
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cache-dir", type=Path, default=None, help="keep/reuse the records here")
    p.add_argument("--quick", action="store_true", help="two seeds per set (a smoke test)")
    a = p.parse_args(argv)
    start = time.perf_counter()
    cal_seeds, fresh = (CALIBRATION_SEEDS[:2], HELD_OUT_SEEDS[:1]) if a.quick else (CALIBRATION_SEEDS, HELD_OUT_SEEDS)
    cal = _cached(a.cache_dir and a.cache_dir / "offset-calibration.json", CALIBRATION_GENERATORS, cal_seeds)
    held = _cached(a.cache_dir and a.cache_dir / "offset-held-out.json", HELD_OUT_GENERATORS, cal_seeds)
    held += _cached(a.cache_dir and a.cache_dir / "offset-fresh.json", CALIBRATION_GENERATORS + HELD_OUT_GENERATORS,
                    fresh)
    rows = fit_offset_floors(cal)
    print("\n".join(render(cal, held, rows, time.perf_counter() - start)))
    for (ends, pool), c in rows.items():
        for key in table_keys(ends, pool):
            print(f"    {key}: ClassCalibration({c.scale_down:g}, {c.scale_up:g}, {c.floor_down:.4f}, {c.floor_up:.4f}),")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
