"""The detection bench: `PYTHONPATH=bench python -m moladis_bench.bench_detection [--quick]`
prints the table of bench/detection.md for both session generators (ours, tuned on; the blind
one, measured only), several seeds, left and right hand.

Per session: throws of >= 12 m/s missed; false detections (a window holding no true release)
per 30 minutes of non-throw motion; median |release_s - true release| (ms); median |peak - true
peak| of the detected throws against the same throws' button captures (the pipeline on the
generator's true window: ours, the simulated 6 s capture itself; blind, 0.8 s before the
wind-up to 0.5 s after the rest begins); how often the detected throw's calibrated interval
[peak_speed_low_mps, peak_speed_high_mps] holds the true peak, and its median width (% of the
peak), with the interval classes' ends (interval_calibration.interval_ends) the windows fell in."""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

import dataclasses

from moladis.detect import DEFAULT_SETTINGS, DetectSettings, detect_throws, window_samples
from moladis.kinematics import ImuSamples, process_imu

MIN_SPEED_MPS = 12.0
# The cause check of the peak column: a reversed window anchors on its closing still, cut 0.4 s
# into it (0.2-0.4 s of it still to the pipeline), where a button capture has a second or more;
# the same window ending this much later, so its anchoring still is that much longer.
LONGER_STILL_N = 476


def _own(seed: int, minutes: float, hand: str):
    from moladis_bench.sessions.own import generate_session

    s = generate_session(seed, minutes, throws=max(4, int(minutes / 2)), hand=hand)
    truths = []
    for t in s.throws:
        button = process_imu(t["button"])
        truths.append(dict(release_s=t["release_s"], peak=t["peak_speed_mps"], button=button.peak_speed_mps,
                           kind="pre-swings" if t["pre_swings"] else "still"))
    return s.samples, truths, s.non_throw_s


def _blind(seed: int, minutes: float, hand: str):
    from moladis_bench.sessions.blind import generate_session

    s = generate_session(seed=seed, minutes=minutes, hand=hand)
    rec = s.recording
    js = s.truth_json()
    t_s = rec.time_us * 1e-6
    sm = s.sensor
    samples = _blind_samples(s)
    truths = []
    busy = 0.0
    for tr in js["throws"]:
        a = np.searchsorted(t_s, tr["windup_start_s"] - 0.8)
        b = np.searchsorted(t_s, tr["rest_start_s"] + 0.5)
        button = process_imu(ImuSamples(samples.time_s[a:b], samples.accel_g[a:b], samples.gyro_dps[a:b]))
        truths.append(dict(release_s=tr["release_s"], peak=tr["peak_speed_mps"], button=button.peak_speed_mps,
                           kind=tr["kind"]))
        busy += tr["rest_start_s"] - tr["windup_start_s"]
    del sm
    return samples, truths, js["duration_s"] - busy


def _blind_samples(s) -> ImuSamples:
    """The blind session's CSV, read back as `moladis detect` reads it (no file in between)."""
    import tempfile
    from pathlib import Path

    from moladis.kinematics import read_capture_csv

    with tempfile.TemporaryDirectory() as d:
        csv, _ = s.write(d)
        return read_capture_csv(Path(csv))


def generate(gen: str, seed: int, minutes: float, hand: str):
    """The session's samples, its truth throws (with each one's button capture) and its
    non-throw seconds."""
    return (_own if gen == "own" else _blind)(seed, minutes, hand)


def run_one(gen: str, seed: int, minutes: float, hand: str,
            settings: DetectSettings = DEFAULT_SETTINGS, session=None, longer_all: bool = False) -> dict:
    """`session`: generate()'s result, to score one session under several settings.
    `longer_all`: also every detected window (not only the reversed) re-run ending LONGER_STILL_N
    later (`longer_err`, in det_err's order)."""
    t0 = time.process_time()
    samples, truths, quiet_s = session if session is not None else generate(gen, seed, minutes, hand)
    t1 = time.process_time()
    found = detect_throws(samples, settings)
    t2 = time.process_time()
    hits: dict[int, object] = {}
    false = 0
    for d in found:
        inside = [i for i, t in enumerate(truths) if d.start_s <= t["release_s"] <= d.end_s]
        if inside:
            hits.setdefault(inside[0], d)
        else:
            false += 1
    big = [i for i, t in enumerate(truths) if t["peak"] >= MIN_SPEED_MPS]
    missed = [i for i in big if i not in hits]
    rel_ms, det_err, btn_err, rev_err, rev_longer_err, outliers = [], [], [], [], [], []
    window_kind = []  # per detected throw, in det_err's order: reversed, both stills, opening only
    window_n = []  # and its window's length, samples
    hit_truth = []  # and its index in truths
    longer_err = []  # with longer_all: the window ending LONGER_STILL_N later
    covered, width_pct, ends = [], [], []
    for i, d in hits.items():
        t = truths[i]
        rel_ms.append(abs(d.release_s - t["release_s"]) * 1e3)
        det_err.append(abs(d.result.peak_speed_mps - t["peak"]) / t["peak"] * 100)
        btn_err.append(abs(t["button"] - t["peak"]) / t["peak"] * 100)
        window_n.append(d.window.end - d.window.start + 1)
        hit_truth.append(i)
        window_kind.append("reversed" if d.window.reversed else
                           "both stills" if d.window.closed_by_still else "opening only")
        r = d.result
        inside = r.peak_speed_low_mps <= t["peak"] <= r.peak_speed_high_mps
        covered.append(inside)
        width_pct.append(100.0 * (r.peak_speed_high_mps - r.peak_speed_low_mps) / max(r.peak_speed_mps, 1e-9))
        ends.append(f"{r.interval_ends}, {r.clipped_axes} axes" + (" + add-on" if r.highg_fused else ""))
        if longer_all:
            w2 = dataclasses.replace(d.window, end=min(len(samples) - 1, d.window.end + LONGER_STILL_N))
            longer = process_imu(window_samples(samples, w2, reverse=d.window.reversed)).peak_speed_mps
            longer_err.append(abs(longer - t["peak"]) / t["peak"] * 100)
        if d.window.reversed:
            rev_err.append(det_err[-1])
            w2 = dataclasses.replace(d.window, end=min(len(samples) - 1, d.window.end + LONGER_STILL_N))
            longer = process_imu(window_samples(samples, w2, reverse=True)).peak_speed_mps
            rev_longer_err.append(abs(longer - t["peak"]) / t["peak"] * 100)
        if rel_ms[-1] > 30.0:
            outliers.append(f"release {rel_ms[-1]:.0f} ms off: true {t['peak']:.1f} m/s, read "
                            f"{d.result.peak_speed_mps:.1f}, {'reversed' if d.window.reversed else 'forward'} "
                            f"{d.window.end - d.window.start + 1} samples, flags {d.result.flags}; interval "
                            f"{r.peak_speed_low_mps:.1f}-{r.peak_speed_high_mps:.1f} m/s ({r.interval_ends}, "
                            f"{r.clipped_axes} axes): the truth is {'inside' if inside else 'OUTSIDE'}")
    return dict(gen=gen, seed=seed, hand=hand, minutes=minutes, throws=len(truths), big=len(big),
                missed=len(missed), missed_speeds=[round(truths[i]["peak"], 1) for i in missed],
                missed_kinds=[truths[i]["kind"] for i in missed],
                detected=len(hits), false=false, quiet_min=quiet_s / 60,
                rel_ms=rel_ms, det_err=det_err, btn_err=btn_err, window_kind=window_kind, window_n=window_n, hit_truth=hit_truth, longer_err=longer_err, rev_err=rev_err, rev_longer_err=rev_longer_err,
                outliers=outliers,
                covered=covered, width_pct=width_pct, ends=ends,
                gen_s=t1 - t0, detect_s=t2 - t1)


def _med(x):
    return statistics.median(x) if x else float("nan")


def _cover(flags: list[bool]) -> str:
    return f"{sum(flags)}/{len(flags)} ({100.0 * sum(flags) / len(flags):.0f}%)" if flags else "-"


def table(rows: list[dict]) -> str:
    out = ["| generator | seed | hand | min | throws (>=12 m/s) | detected | missed >=12 | false | false/30 min "
           "| release err median ms (max) | peak err median % detected | button | reversed windows: n, peak err median % "
           "| same, +1 s of closing still | interval cover | width med % | detect CPU s |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        fp30 = r["false"] / max(r["quiet_min"], 1e-9) * 30
        miss = f"{r['missed']}" + (f" ({', '.join(map(str, r['missed_speeds']))} m/s)" if r["missed"] else "")
        out.append(f"| {r['gen']} | {r['seed']} | {r['hand']} | {r['minutes']:g} | {r['throws']} ({r['big']}) "
                   f"| {r['detected']} | {miss} | {r['false']} | {fp30:.2f} "
                   f"| {_med(r['rel_ms']):.1f} ({max(r['rel_ms'], default=float('nan')):.1f}) "
                   f"| {_med(r['det_err']):.2f} | {_med(r['btn_err']):.2f} "
                   f"| {len(r['rev_err'])}, {_med(r['rev_err']):.2f} | {_med(r['rev_longer_err']):.2f} "
                   f"| {_cover(r['covered'])} "
                   f"| {_med(r['width_pct']):.1f} | {r['detect_s']:.1f} |")
    for gen in sorted({r["gen"] for r in rows}):
        rs = [r for r in rows if r["gen"] == gen]
        quiet = sum(r["quiet_min"] for r in rs)
        out.append(f"| **{gen} all** | | | {sum(r['minutes'] for r in rs):g} "
                   f"| {sum(r['throws'] for r in rs)} ({sum(r['big'] for r in rs)}) "
                   f"| {sum(r['detected'] for r in rs)} | {sum(r['missed'] for r in rs)} "
                   f"| {sum(r['false'] for r in rs)} | {sum(r['false'] for r in rs) / max(quiet, 1e-9) * 30:.2f} "
                   f"| {_med([x for r in rs for x in r['rel_ms']]):.1f} "
                   f"| {_med([x for r in rs for x in r['det_err']]):.2f} "
                   f"| {_med([x for r in rs for x in r['btn_err']]):.2f} "
                   f"| {sum(len(r['rev_err']) for r in rs)}, {_med([x for r in rs for x in r['rev_err']]):.2f} "
                   f"| {_med([x for r in rs for x in r['rev_longer_err']]):.2f} "
                   f"| {_cover([x for r in rs for x in r['covered']])} "
                   f"| {_med([x for r in rs for x in r['width_pct']]):.1f} | |")
    out += ["", "Interval by class of the detected windows (interval_calibration.interval_ends; axes clipped):", "",
            "| generator | class | throws | interval cover | width med % |", "|---|---|---|---|---|"]
    for gen in sorted({r["gen"] for r in rows}):
        rs = [r for r in rows if r["gen"] == gen]
        per: dict[str, list] = {}
        for r in rs:
            for e, c, w in zip(r["ends"], r["covered"], r["width_pct"]):
                per.setdefault(e, []).append((c, w))
        for e, cw in sorted(per.items()):
            out.append(f"| {gen} | {e} | {len(cw)} | {_cover([c for c, _ in cw])} | {_med([w for _, w in cw]):.1f} |")
    notes = [f"- {r['gen']} seed {r['seed']} {r['hand']}: {o}" for r in rows for o in r["outliers"]]
    if notes:
        out += ["", "Release errors above 30 ms:", *notes]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_detection", description=__doc__)
    p.add_argument("--generators", default="own,blind")
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--minutes", type=float, default=20.0)
    p.add_argument("--hands", default="right,left")
    p.add_argument("--no-reach-defer", action="store_true",
                   help="round 9's reach cut (DetectSettings.reach_defer False) instead of the deferred choice")
    args = p.parse_args(argv)
    settings = dataclasses.replace(DEFAULT_SETTINGS, reach_defer=not args.no_reach_defer)
    rows = []
    for gen in args.generators.split(","):
        for seed in map(int, args.seeds.split(",")):
            for hand in args.hands.split(","):
                r = run_one(gen, seed, args.minutes, hand, settings)
                print(f"# {gen} seed {seed} {hand}: {r['detected']}/{r['throws']} found, {r['missed']} missed "
                      f"{r['missed_speeds']} {r['missed_kinds']}, {r['false']} false", file=sys.stderr, flush=True)
                rows.append(r)
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
