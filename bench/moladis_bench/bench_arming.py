"""Round 13: the arming threshold. How fast must a throw's turn be for the detector to arm, and
what does a lower threshold cost?

    PYTHONPATH=bench .venv/bin/python -m moladis_bench.bench_arming --cache DIR \\
        --set own:15-24:20 --set blind:15-19:10 --set blind2:DIR_OF_SESSIONS [--thresholds 500,450,...]

A turn run arms the machine when its 0.2 s vector-averaged gyro rate peaks at
`DetectSettings.core_peak_dps` (500 dps before this round; detect.cpp the same). Round 12 found
a fresh own throw of 12.11 m/s whose averaged rate peaked at 487 dps: never armed, so missed.

Two tables, both from the Python reference (the device computes the same features in counts):
  - the turn rate of every true throw: the highest averaged rate from 2 s before its release to
    0.2 s after it, over its true peak speed (dps per m/s). A throw's rate scales with its speed
    over its radius, so every throw, not only the few near 12 m/s, says how slow a 12 m/s turn can
    be: 12 m/s times the lowest ratio is the slowest 12 m/s turn each generator makes.
  - the sweep: the detector at each threshold (every other setting the default): throws >= 12 m/s
    found, false detections (accepted windows holding no throw) per 30 min of non-throw motion,
    windows the pipeline runs on (each costs the device 0.1-1.4 s of CPU, bench/device-latency.md,
    and a Busy while it waits), release and peak error, the paired detected - button peak error
    (bench_reach's bootstrap), and the throws whose window differs from the 500 dps one.
Matching as bench_close: own and blind, a detection holding a true release (a second accepted
detection holding an already found release is counted as a duplicate: the device would store the
throw twice); blind2, the release within 0.5 s, one detection per throw, the rest false. Per-session results are cached in --cache (JSON, keyed by session and thresholds)."""

from __future__ import annotations

import dataclasses
import statistics
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from moladis.detect import DEFAULT_SENSOR, DEFAULT_SETTINGS, DetectSettings, detect_windows, process_window
from moladis.detect.features import compute_features
from moladis.kinematics import ImuSamples

from .bench_close import _ci, _med, scored_sets, set_parser
from .bench_detection import MIN_SPEED_MPS

THRESHOLDS_DPS = (500.0, 450.0, 400.0, 350.0, 300.0)
RATE_BEFORE_S = 2.0  # a throw's turn ends at its release; its whip peaks in the last 0.5 s of it
RATE_AFTER_S = 0.2  # the 0.2 s box average trails the rate by up to 0.2 s


def arming_settings(threshold_dps: float, base: DetectSettings = DEFAULT_SETTINGS) -> DetectSettings:
    return dataclasses.replace(base, core_peak_dps=threshold_dps)


def throw_turn_rates(turn_dps: np.ndarray, time_s: np.ndarray, releases_s: Sequence[float]) -> list[float]:
    """The highest averaged turn rate (dps) from RATE_BEFORE_S before each release to RATE_AFTER_S
    after it (clipped to the stream; nan when the span holds no sample)."""
    out = []
    for r in releases_s:
        a, b = np.searchsorted(time_s, [r - RATE_BEFORE_S, r + RATE_AFTER_S])
        out.append(float(turn_dps[a:b].max()) if b > a else float("nan"))
    return out


def score_session(samples: ImuSamples, truths: list[dict], quiet_min: float, match: Callable,
                  thresholds_dps: Sequence[float]) -> dict:
    """`truths`: release_s, peak (m/s), button (m/s). Each window is run through the pipeline once,
    whichever thresholds cut it."""
    f = compute_features(samples.accel_g, samples.gyro_dps, DEFAULT_SETTINGS, DEFAULT_SENSOR)
    rates = throw_turn_rates(f.turn_dps, samples.time_s, [t["release_s"] for t in truths])
    big = [i for i, t in enumerate(truths) if t["peak"] >= MIN_SPEED_MPS]
    processed: dict = {}
    out: dict = dict(quiet_min=quiet_min, big=len(big), duration_min=float(samples.time_s[-1] - samples.time_s[0]) / 60,
                     throws=[dict(peak=t["peak"], rate_dps=r) for t, r in zip(truths, rates)], sweep={})
    base_windows: dict[int, tuple] = {}
    for th in thresholds_dps:
        s = arming_settings(th)
        windows = detect_windows(samples, s)
        dets = []
        for w in windows:
            key = (w.start, w.end, w.reversed)
            if key not in processed:
                processed[key] = process_window(samples, w, s)
            dets.append(processed[key])
        accepted = [d for d in dets if d.accepted]
        got, false = match(truths, accepted)
        rows = []
        for i, j in sorted(got.items()):
            d, t = accepted[j], truths[i]
            key = (d.window.start, d.window.end, d.window.reversed)
            if th == thresholds_dps[0]:
                base_windows[i] = key
            rows.append(dict(truth=i, det=abs(d.result.peak_speed_mps / t["peak"] - 1) * 100,
                             btn=abs(t["button"] / t["peak"] - 1) * 100,
                             rel_ms=abs(d.release_s - t["release_s"]) * 1e3,
                             same=base_windows.get(i) == key))
        out["sweep"][f"{th:g}"] = dict(
            windows=len(windows), rejected=len(dets) - len(accepted), false=false,
            duplicates=len(accepted) - len(got) - false,
            found_big=sum(i in got for i in big),
            missed=[round(truths[i]["peak"], 2) for i in big if i not in got], rows=rows)
    return out


def run_set(spec: str, cache: Path, thresholds_dps: Sequence[float]) -> tuple[str, list[dict]]:
    """bench_close.scored_sets with score_session at each threshold."""
    ths = "_".join(f"{t:g}" for t in thresholds_dps)
    return scored_sets(spec, cache, f"arming_t{ths}",
                       lambda session, match: score_session(*session, match, thresholds_dps))


def rate_row(name: str, results: list[dict]) -> str:
    throws = [t for r in results for t in r["throws"] if np.isfinite(t["rate_dps"])]
    ratio = sorted(t["rate_dps"] / t["peak"] for t in throws)
    big = sorted((t["rate_dps"], t["peak"]) for t in throws if t["peak"] >= MIN_SPEED_MPS)
    slowest = ", ".join(f"{r:.0f} dps at {v:.2f} m/s" for r, v in big[:3])
    p5 = ratio[max(0, int(round(0.05 * (len(ratio) - 1))))]
    return (f"| {name} | {len(throws)} | {ratio[0]:.1f} | {p5:.1f} | {statistics.median(ratio):.1f} "
            f"| {MIN_SPEED_MPS * ratio[0]:.0f} | {slowest} |")


def sweep_row(name: str, th: float, results: list[dict]) -> str:
    cs = [r["sweep"][f"{th:g}"] for r in results]
    rows = [x for c in cs for x in c["rows"]]
    quiet = sum(r["quiet_min"] for r in results)
    hours = sum(r["duration_min"] for r in results) / 60
    false = sum(c["false"] for c in cs)
    windows = sum(c["windows"] for c in cs)
    missed = [v for c in cs for v in c["missed"]]
    differs = [x["det"] - x["btn"] for x in rows if not x["same"]]
    return (f"| {name} | {th:g} | {sum(c['found_big'] for c in cs)}/{sum(r['big'] for r in results)} "
            f"| {', '.join(f'{v:g}' for v in missed) or '-'} | {false} ({false / max(quiet, 1e-9) * 30:.2f}) "
            f"| {sum(c['duplicates'] for c in cs)} "
            f"| {windows} ({windows / max(hours, 1e-9):.0f}/h) | {sum(c['rejected'] for c in cs)} "
            f"| {_med([x['rel_ms'] for x in rows])} | {_med([x['det'] for x in rows])} "
            f"| {_ci([x['det'] - x['btn'] for x in rows])} | {len(differs)}: {_ci(differs)} |")


RATE_HEADER = (
    "| sessions | throws | dps per m/s: lowest | 5th percentile | median | 12 m/s x the lowest, dps "
    "| the slowest turns of throws >= 12 m/s |\n|---|---|---|---|---|---|---|")
SWEEP_HEADER = (
    "| sessions | core_peak_dps | found >= 12 m/s | missed m/s | false (per 30 min) "
    "| duplicates (a second accepted window holding a found throw's release; blind2's matching counts them as false) "
    "| windows the pipeline ran (per hour) | of them rejected by the speed gate "
    "| release err median ms | peak err median % | paired detected - button, median pp [95 % CI] "
    "| window not the 500 dps one: n, paired |\n|---|---|---|---|---|---|---|---|---|---|---|---|")


def main(argv: list[str] | None = None) -> int:
    p = set_parser("bench_arming", __doc__.splitlines()[0])
    p.add_argument("--thresholds", default=",".join(f"{t:g}" for t in THRESHOLDS_DPS),
                   help="core_peak_dps values, dps; the first is the reference for 'window not the same'")
    args = p.parse_args(argv)
    ths = [float(t) for t in args.thresholds.split(",")]
    args.cache.mkdir(parents=True, exist_ok=True)
    sets = [run_set(s, args.cache, ths) for s in args.sets]
    print("Turn rate of the true throws (0.2 s vector-averaged, the highest from 2 s before the release "
          "to 0.2 s after)\n\n" + RATE_HEADER)
    print("\n".join(rate_row(name, res) for name, res in sets))
    print(f"\nThe detector at each arming threshold (the first, {ths[0]:g} dps, is the reference)\n\n" + SWEEP_HEADER)
    print("\n".join(sweep_row(name, th, res) for name, res in sets for th in ths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
