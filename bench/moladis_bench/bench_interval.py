"""`moladis bench interval`: calibrate the peak-speed interval by class, and check it on throws
the calibration never saw (issue 22).

Calibration set: our simulator and three blind generators (segment_chain, perturbed_turn,
keyframe_ik) on seeds CALIBRATION_SEEDS. Held out, never looked at while choosing the
constants: the blind generator torque_chain on every seed, and every generator on the fresh seeds
HELD_OUT_SEEDS. Each throw is seen by the two +-16 g IMUs, the same IMUs with the ADXL375 add-on,
and the unclipped high-g IMU. Each capture is processed as three windows (bench_interval_windows.py):
whole, cut in the follow-through (no closing still), and end-anchored (the detector's reversed
window). A throw's class is (ends: interval_calibration.interval_ends, accelerometer axes the IMU
clipped on, add-on fused); `interval_calibration.calibrated_interval` is the one function the
pipeline and the firmware run. Writes bench/interval.md; `--fit` prints the constants table it
would choose.
"""

from __future__ import annotations

import json
import platform
import re
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .bench_interval_windows import CUT_AFTER_RELEASE_S, WINDOWS, windows_of
from .generator_bench import SEED_BASE, available_generators, throw_capture
from moladis.kinematics.interval_calibration import (CALIBRATION, ENDS, SHORT_OPEN_MAX_S, ClassCalibration,
                                                     calibrated_interval, interval_ends)
from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.sensor_stage import fine_grid, simulate_from_motion
from moladis.kinematics.sensors import SENSOR_PAIRS, split_sensor

CALIBRATION_GENERATORS = ("simulator", "segment_chain", "perturbed_turn", "keyframe_ik")
HELD_OUT_GENERATORS = ("torque_chain",)
CALIBRATION_SEEDS = range(300, 328)
HELD_OUT_SEEDS = range(500, 508)
# The targets are at +-16 g and with the add-on (an unclipped +-16 g throw is the 0-axes class).
SENSORS = ("lsm9ds1_16g", "bmi270") + SENSOR_PAIRS
SPEED_RANGE_MPS = (12.0, 26.0)
TARGET_COVERAGE = 0.90  # in every class with at least MIN_CLASS_THROWS throws, on every generator
MIN_CLASS_THROWS = 10
# Each side may miss at most this share of a calibration generator's throws in a class: 2 x 2.5 %
# leaves half the 10 % the target allows for generators the calibration never saw.
SIDE_MISS = 0.025
FIT_MIN_GROUP = 5
# A floor the data chose is raised by a quarter: it is an extreme quantile of 10-60 throws per
# class, and the owner checks on throws we never see (fixed before the held-out sets were run).
FLOOR_MARGIN = 1.25
SCALES = (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0)
FLOOR_STEP = 0.0005  # floors are searched in 0.05 % steps of the peak speed
CLASSES = tuple((ends, axes, fused) for ends in ENDS for fused in (False, True) for axes in range(4))


@dataclass
class IntervalRecord:
    generator: str
    sensor: str
    seed: int
    true_peak_mps: float
    peak_mps: float
    own_low_mps: float  # the pipeline's own interval, before the class calibration
    own_high_mps: float
    low_mps: float  # what the pipeline reports (calibrated)
    high_mps: float
    clipped_axes: int
    fused: bool
    window: str = "whole"  # bench_interval_windows.WINDOWS
    has_closing_still: bool = True
    anchor_to_peak_s: float = float("nan")

    @property
    def ends(self) -> str:
        return interval_ends(self.has_closing_still, self.anchor_to_peak_s)


def speed_of(seed: int) -> float:
    """Release speeds spread over 12-26 m/s by a fixed low-discrepancy sequence of the seed."""
    lo, hi = SPEED_RANGE_MPS
    return lo + (hi - lo) * ((seed * 0.6180339887) % 1.0)


def collect(generators, seeds, sensors=SENSORS, *, perturb=None, keep=None) -> list[IntervalRecord]:
    """`perturb(samples, generator, seed, sensor)`: the samples as some other sensor would read them
    (bench_offset's field offset); `keep(sensor, result)`: which processed windows to record."""
    makers = available_generators()
    out = []
    for gen in generators:
        for seed in seeds:
            make = makers[gen]
            if make is not None:  # one motion per seed, seen by every sensor (as throw_capture makes it)
                motion = make(np.random.default_rng([SEED_BASE + seed, sum(map(ord, gen))]),
                              fine_grid(1.0 / split_sensor(sensors[0])[0].odr_hz)[0], speed_of(seed))
            for sensor in sensors:
                if make is None:
                    samples, truth = throw_capture(gen, None, seed, sensor, speed_of(seed))
                else:
                    samples, truth = simulate_from_motion(motion, sensor, SEED_BASE + seed)
                if perturb is not None:
                    samples = perturb(samples, gen, seed, sensor)
                for window, cut in windows_of(samples, truth.peak_time_s, seed).items():
                    if cut is None:  # the detector cut no window around the release: not a capture
                        continue
                    r = process_moladis(cut, accel_range_g=split_sensor(sensor)[0].accel_range_g)
                    if keep is not None and not keep(sensor, r):
                        continue
                    own_low, own_high = r.own_interval_mps
                    out.append(IntervalRecord(gen, sensor, seed, truth.peak_speed_mps, r.peak_speed_mps, own_low,
                                              own_high, r.peak_speed_low_mps, r.peak_speed_high_mps, r.clipped_axes,
                                              r.highg_fused, window, "no_still_end" not in r.flags,
                                              r.anchor_to_peak_s))
    return out


def class_of(r: IntervalRecord) -> tuple[str, int, bool]:
    return (r.ends, r.clipped_axes, r.fused)


def _side_needs(recs, side: str) -> tuple[np.ndarray, np.ndarray]:
    """(own half-width, needed half-width) per throw, as fractions of the peak, on one side."""
    peak = np.array([r.peak_mps for r in recs])
    truth = np.array([r.true_peak_mps for r in recs])
    if side == "down":
        own = np.array([r.peak_mps - r.own_low_mps for r in recs])
        need = peak - truth
    else:
        own = np.array([r.own_high_mps - r.peak_mps for r in recs])
        need = truth - peak
    return np.maximum(own, 0.0) / peak, need / peak


def _fit_side(groups: list[list[IntervalRecord]], side: str, floor_min: float,
              scales: tuple[float, ...] = SCALES) -> tuple[float, float]:
    """(scale, floor) with the least median half-width over all groups such that in each group at
    most SIDE_MISS of the throws fall outside this side."""
    best = None
    for scale in scales:
        floor = floor_min
        while True:
            ok, widths = True, []
            for recs in groups:
                own, need = _side_needs(recs, side)
                half = np.maximum(scale * own, floor)
                widths.append(half)
                if np.mean(need > half) > SIDE_MISS:
                    ok = False
            if ok:
                break
            floor += FLOOR_STEP
        width = float(np.median(np.concatenate(widths)))
        if best is None or width < best[0] - 1e-12:
            best = (width, scale, floor)
    return best[1], best[2]


def twins_half_range_pct(bench_dir: Path) -> dict[int, float]:
    """{clipped axes: median twins' half-range %} from bench/identifiability.md's class table."""
    path = bench_dir / "identifiability.md"
    found = {}
    if path.exists():
        for m in re.finditer(r"^\| (\d) \| \d+ \| ([\d.]+) / [\d.]+ / [\d.]+ \|", path.read_text(), re.M):
            found[int(m.group(1))] = float(m.group(2))
    return found


def fit_group(key: tuple[str, int, bool]) -> tuple:
    """Classes fitted on one pool, per ends: nothing clipped (add-on or not: the same samples), and
    every clipped class with the add-on fused (it measured through the clip whatever the axes); a
    constant per class still, so the table and the firmware keep one row per class."""
    ends, axes, fused = key
    if axes == 0:
        return (ends, 0)
    return (ends, "add-on") if fused else (ends, axes, False)


def fit(records: list[IntervalRecord], twins_pct: dict[int, float], closed: dict | None = None) -> dict:
    """The constants table from the calibration records; a class with too few throws on every
    generator borrows from the class with one axis fewer (same ends and add-on state). Each
    generator and kind of window in a class must be held on its own (a class's windows differ).
    `closed`: keep these rows of the closed classes as they are (issue 22's, checked on whole
    captures and held out), fit only the classes with no closing still. These records carry no
    field offset, so the rows with no clipped axis and the add-on's come out narrower than the
    table's: bench_offset.py raises those (bench/offset.md)."""
    table: dict = {} if closed is None else {k: c for k, c in closed.items() if k[0] == "closed"}
    for ends, axes, fused in CLASSES:
        if (ends, axes, fused) in table:
            continue
        if ends == "unanchored":  # calibrated on its own windows (bench_unanchored.py), kept as it is
            table[(ends, axes, fused)] = CALIBRATION[(ends, axes, fused)]
            continue
        pooled = [r for r in records if fit_group(class_of(r)) == fit_group((ends, axes, fused))]
        groups = [[r for r in pooled if (r.generator, r.window) == (g, w)]
                  for g in CALIBRATION_GENERATORS for w in WINDOWS]
        # Every generator's share of misses counts where it has a few throws in the class (with
        # fewer than 40, SIDE_MISS allows none), and the pool's.
        groups = [g for g in groups if len(g) >= FIT_MIN_GROUP] + ([pooled] if len(pooled) >= FIT_MIN_GROUP else [])
        # The identifiability floor: never narrower than the class's median twins (IMU alone).
        floor_min = 0.0 if fused else twins_pct.get(axes, 0.0) / 100.0
        # No closing still is never held tighter than a closing still (same axes and add-on).
        shut = table.get(("closed", axes, fused)) if ends != "closed" else None
        min_down = max(floor_min, shut.floor_down) if shut else floor_min
        min_up = max(floor_min, shut.floor_up) if shut else floor_min
        if not groups:
            prev = table.get((ends, axes - 1, fused)) if axes else None
            c = prev or ClassCalibration(1.0, 1.0, 0.0, 0.0)
            table[(ends, axes, fused)] = ClassCalibration(c.scale_down, c.scale_up, max(c.floor_down, min_down),
                                                          max(c.floor_up, min_up))
            continue
        sd, fd = _fit_side(groups, "down", min_down)
        su, fu = _fit_side(groups, "up", min_up)
        fd, fu = (max(m, FLOOR_MARGIN * f) if f > m else f for f, m in ((fd, min_down), (fu, min_up)))
        table[(ends, axes, fused)] = ClassCalibration(sd, su, round(fd, 4), round(fu, 4))
    return table


def evaluate(records, table=None, bare=None) -> dict:
    """{(generator, window, class): (throws, coverage, median width %, own coverage, own width %,
    coverage and median width % under `bare`, the table fitted without the twins' floors)}."""
    out = {}
    for r in records:
        out.setdefault((r.generator, r.window, class_of(r)), []).append(r)
    for r in records:  # every generator of the set together, per class
        out.setdefault(("(all)", r.window, class_of(r)), []).append(r)
    result = {}
    for key, recs in out.items():
        cov, width, own_cov, own_width, bare_cov, bare_width = [], [], [], [], [], []
        for r in recs:
            if bare is not None:
                blo, bhi = calibrated_interval(r.peak_mps, r.own_low_mps, r.own_high_mps, r.clipped_axes, r.fused, bare,
                                               ends=r.ends)
                bare_cov.append(blo <= r.true_peak_mps <= bhi)
                bare_width.append(100.0 * (bhi - blo) / r.peak_mps)
            lo, hi = (r.low_mps, r.high_mps) if table is None else calibrated_interval(
                r.peak_mps, r.own_low_mps, r.own_high_mps, r.clipped_axes, r.fused, table, ends=r.ends)
            cov.append(lo <= r.true_peak_mps <= hi)
            width.append(100.0 * (hi - lo) / r.peak_mps)
            own_cov.append(r.own_low_mps <= r.true_peak_mps <= r.own_high_mps)
            own_width.append(100.0 * (r.own_high_mps - r.own_low_mps) / r.peak_mps)
        result[key] = (len(recs), float(np.mean(cov)), float(np.median(width)), float(np.mean(own_cov)),
                       float(np.median(own_width)), float(np.mean(bare_cov)) if bare_cov else float("nan"),
                       float(np.median(bare_width)) if bare_width else float("nan"))
    return result


ENDS_NAMES = {"closed": "closing still", "short_open": "no closing still, short",
              "long_open": "no closing still, long", "unanchored": "no still at either end"}


def _class_name(key) -> str:
    ends, axes, fused = key
    return f"{ENDS_NAMES[ends]}: {axes} axes" + (" + add-on" if fused else "")


def anchor_table(records) -> list[str]:
    """Where the runtime key puts each kind of window: the anchoring still to the peak, for the
    captures with no closing still (the class boundary SHORT_OPEN_MAX_S lies between the kinds)."""
    lines = ["| window | captures with no closing still | anchoring still to peak s: min / p10 / median / p90 / max "
             f"| short (<= {SHORT_OPEN_MAX_S:g} s) |", "|---|---|---|---|"]
    for w in WINDOWS:
        x = np.array([r.anchor_to_peak_s for r in records if r.window == w and not r.has_closing_still])
        if len(x):
            q = np.percentile(x, [0, 10, 50, 90, 100])
            lines.append(f"| {w} | {len(x)} | {' / '.join(f'{v:.2f}' for v in q)} | {np.mean(x <= SHORT_OPEN_MAX_S):.0%} |")
        else:
            lines.append(f"| {w} | 0 | - | - |")
    return lines


def render(calibration, held_out, twins_pct, seconds, fresh_seeds=(), held_seeds=(0,), anchors=()) -> list[str]:
    lines = [
        "# Peak-speed interval by class of throw (issue 22)",
        "",
        "Written by `moladis bench interval` (bench_interval.py). \"cover\" is the share of throws whose true "
        "peak lies in [peak_speed_low_mps, peak_speed_high_mps]; \"own\" is the pipeline's interval before the "
        "class calibration (interval_calibration.py), the one moladis-1.7 reported. Class = accelerometer axes the "
        "IMU clipped on, whether the high-g add-on was fused, and the capture's ends: a closing still, or none "
        f"with the peak at most {SHORT_OPEN_MAX_S:g} s (\"short\") or more (\"long\") after the anchoring still "
        "(interval_calibration.interval_ends, what the pipeline knows at run time). Every throw is processed as three "
        "windows: whole; a forward cut "
        f"{CUT_AFTER_RELEASE_S[0]:g}-{CUT_AFTER_RELEASE_S[1]:g} s after the release (spread by seed: no closing still); and "
        "end-anchored (the device's detector with no opening still in reach cuts 0.5 s before the turn to 0.4 s into the "
        "closing still and runs it backwards, as server/moladis/detect does). Sensors: "
        f"{', '.join(SENSORS)}. Target: cover >= {TARGET_COVERAGE:.0%} in every class with >= {MIN_CLASS_THROWS} "
        "throws, on every generator. Twins: the median identifiability half-range of the class "
        "(bench/identifiability.md, +-16 g IMU alone), doubled to a width; the calibrated floor is never below it. "
        "\"without the twins' floor\": the same fit with no floor from the twins (what coverage alone asks for; shown, "
        "not used). \"(all)\" pools the set's generators. A verdict is per generator, kind of window and class.",
        "",
    ]
    verdicts = []
    for title, res, note in (
            ("Calibration set", calibration,
             f"{', '.join(CALIBRATION_GENERATORS)}, seeds {CALIBRATION_SEEDS.start}-{CALIBRATION_SEEDS.stop - 1} "
             "(the constants were chosen here)"),
            ("Held out", held_out,
             f"{', '.join(HELD_OUT_GENERATORS)} on seeds {held_seeds[0]}-{held_seeds[-1]}, "
             f"and every generator on the fresh seeds {', '.join(map(str, fresh_seeds))}: never seen by the calibration")):
        lines += [f"## {title}", "", note + ".", "",
                  "| generator | window | class | throws | cover | width med % | twins width med % | own cover | own width med % "
                  "| without the twins' floor: cover / width med % | verdict |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        order = {w: i for i, w in enumerate(WINDOWS)}
        for (gen, window, key), (n, cov, width, own_cov, own_width, bare_cov, bare_width) in sorted(
                res.items(), key=lambda kv: (kv[0][0], order[kv[0][1]], ENDS.index(kv[0][2][0]), kv[0][2][2], kv[0][2][1])):
            twins = twins_pct.get(key[1]) if not key[2] and key[1] else None
            if n >= MIN_CLASS_THROWS:
                ok = cov >= TARGET_COVERAGE
                verdicts.append((title, gen, window, key, ok))
                verdict = "pass" if ok else "FAIL"
            else:
                verdict = f"(< {MIN_CLASS_THROWS} throws)"
            lines.append(f"| {gen} | {window} | {_class_name(key)} | {n} | {cov:.0%} | {width:.2f} | "
                         f"{'-' if twins is None else f'{2 * twins:.2f}'} | {own_cov:.0%} | {own_width:.2f} | "
                         f"{bare_cov:.0%} / {bare_width:.2f} | {verdict} |")
        lines.append("")
    failed = [v for v in verdicts if not v[4]]
    lines += [f"Classes judged: {len(verdicts)}; below the {TARGET_COVERAGE:.0%} target: "
              + (", ".join(f"{t.lower()} {g} {w} {_class_name(k)}" for t, g, w, k, _ in failed) if failed else "none") + ".",
              "", "## Anchoring still to peak (the class boundary)", "",
              "Every window of both sets with no closing still. The boundary was set between the two kinds, "
              "not fitted: a class holds whatever falls into it, and the tables above judge each kind in each class.", "",
              *anchors, "", "## The constants (interval_calibration.CALIBRATION)", "",
              "| class | scale down | scale up | floor down % | floor up % |", "|---|---|---|---|---|"]
    for key in CLASSES:
        c = CALIBRATION[key]
        lines.append(f"| {_class_name(key)} | {c.scale_down:g} | {c.scale_up:g} | {100 * c.floor_down:.2f} | {100 * c.floor_up:.2f} |")
    lines += ["", "No window of this bench has no still at either end (each kind keeps one), so the \"no still at "
              "either end\" rows are not judged here: bench_unanchored.py calibrates and checks them "
              "(bench/detection.md, issue 20 round 14).",
              "", f"Run time {seconds:.0f} s on {platform.machine()}, Python {platform.python_version()}."]
    return lines


def _cached(path: Path | None, generators, seeds) -> list[IntervalRecord]:
    if path is not None and path.exists():
        return [IntervalRecord(**d) for d in json.loads(path.read_text())]
    recs = collect(generators, seeds)
    if path is not None:
        path.write_text(json.dumps([asdict(r) for r in recs]))
    return recs


def main(out: str | None = None, quick: bool = False, *, fit_only: bool = False,
         cache_dir: Path | None = None) -> int:
    """`quick`: two seeds per set (a smoke test, not a calibration)."""
    start = time.perf_counter()
    bench_dir = Path(__file__).resolve().parents[2] / "bench"
    target = Path(out) if out else bench_dir / "interval.md"
    cal_seeds, fresh_seeds = (CALIBRATION_SEEDS[:2], HELD_OUT_SEEDS[:2]) if quick else (CALIBRATION_SEEDS, HELD_OUT_SEEDS)
    twins = twins_half_range_pct(bench_dir)
    cal = _cached(cache_dir and cache_dir / "interval-calibration.json", CALIBRATION_GENERATORS, cal_seeds)
    if fit_only:
        refit = fit(cal, twins)  # the closed rows refitted too: shown, to see they did not need to move
        for key in CLASSES:
            if key[0] == "closed":
                print(f"    refit {key}: {refit[key]} (kept: {CALIBRATION[key]})")
        table = fit(cal, twins, CALIBRATION)
        for key, c in table.items():
            print(f"    {key}: ClassCalibration({c.scale_down:g}, {c.scale_up:g}, {c.floor_down:.4f}, {c.floor_up:.4f}),")
        for (gen, window, key), v in sorted(evaluate(cal, table).items()):
            print(gen, window, _class_name(key), v)
        return 0
    held = _cached(cache_dir and cache_dir / "interval-held-out.json", HELD_OUT_GENERATORS, cal_seeds)
    held += _cached(cache_dir and cache_dir / "interval-fresh.json", CALIBRATION_GENERATORS + HELD_OUT_GENERATORS,
                    fresh_seeds)
    table = CALIBRATION if cache_dir else None  # cached records were run under an older table
    bare = fit(cal, {})  # what coverage alone would ask for: shown beside, never used
    lines = render(evaluate(cal, table, bare), evaluate(held, table, bare), twins, time.perf_counter() - start,
                   sorted({r.seed for r in held if r.seed in HELD_OUT_SEEDS}),
                   sorted({r.seed for r in held if r.generator in HELD_OUT_GENERATORS and r.seed not in HELD_OUT_SEEDS}),
                   anchor_table(cal + held))
    if cache_dir:
        lines.append(f"Throws read from {cache_dir} (records this bench's collect() wrote: the pipeline's own "
                     "interval per throw), the calibrated interval recomputed with interval_calibration.calibrated_interval, "
                     "the function the pipeline runs.")
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description="calibrate and check the peak-speed interval by class")
    parser.add_argument("--fit", action="store_true", help="print the constants the calibration set chooses")
    parser.add_argument("--cache-dir", type=Path, default=None, help="keep/reuse the throws' records here")
    parser.add_argument("--out", default=None)
    a = parser.parse_args()
    sys.exit(main(a.out, fit_only=a.fit, cache_dir=a.cache_dir))
