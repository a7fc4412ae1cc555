"""Round 11: would a longer ring (reach) give detected throws the button captures' peak accuracy?

    PYTHONPATH=bench .venv/bin/python -m moladis_bench.bench_reach --reaches 6,8,10,12 \\
        --seeds 0,1,2 --minutes 20 [--blind2 DIR]

The Python reference only, with `DetectSettings.max_window_n` (the device's 6 s ring: how far
back an opening still can be and how long a window can be) set to each reach; every other
setting is the default, and the default itself is not changed. Each session is generated once
and detected at every reach.

Per generator and reach: throws >= 12 m/s found, false detections per 30 min of non-throw
motion, release error median, peak error median of the detected throws and of the button
captures of the same throws, the detected throws' windows by kind (reversed: no opening still
in reach; both stills: opened in a still and closed by one, what a button capture has; opening
only: opened in a still, cut by the time-out), and the paired per-throw difference (detected
|error| minus button |error|, percentage points) with a bootstrap 95 % interval of its median.

Button captures: own and blind as bench_detection builds them (own: the simulated 6 s capture;
blind: 0.8 s before the wind-up to 0.5 s after the rest begins). blind2 (bench/blind2, its
truth JSON): the pipeline on 0.8 s before the truth throw segment's start (inside the still
segment before it; the segment itself opens with 0.3-1.0 s of still) to 0.2 s after its end (the
segment ends with 0.3 s of still and the walk after it starts with 0.2 s more), so both stills
are in it as in a button capture. blind2 detections are matched to the truth as score.py does
(release within 0.5 s, nearest first)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
from pathlib import Path

import numpy as np

from moladis.detect import DEFAULT_SETTINGS, DetectSettings, detect_throws, window_samples
from moladis.detect.settings import ODR_HZ, samples as samples_of
from moladis.kinematics import ImuSamples, process_imu, read_capture_csv

from .bench_detection import LONGER_STILL_N, MIN_SPEED_MPS, generate, run_one

BOOTSTRAP_N = 4000
BOOTSTRAP_SEED = 11
BLIND2_MATCH_S = 0.5  # score.py's MATCH_S
BLIND2_BUTTON_BEFORE_S = 0.8
BLIND2_BUTTON_AFTER_S = 0.2


def settings_for(reach_s: float) -> DetectSettings:
    return dataclasses.replace(DEFAULT_SETTINGS, max_window_n=samples_of(reach_s))


def median_ci(x: list[float], rng: np.random.Generator) -> tuple[float, float, float]:
    """The median and a percentile-bootstrap 95 % interval of it."""
    if not x:
        return float("nan"), float("nan"), float("nan")
    a = np.asarray(x)
    meds = np.median(a[rng.integers(0, len(a), size=(BOOTSTRAP_N, len(a)))], axis=1)
    return float(np.median(a)), float(np.percentile(meds, 2.5)), float(np.percentile(meds, 97.5))


def _own_blind_rows(gen: str, seed: int, minutes: float, reach_s: float, session) -> dict:
    r = run_one(gen, seed, minutes, "right", settings_for(reach_s), session=session, longer_all=True)
    return dict(big=r["big"], found_big=r["big"] - r["missed"], false=r["false"],
                quiet_min=r["quiet_min"], rel_ms=r["rel_ms"], det_err=r["det_err"],
                btn_err=r["btn_err"], kinds=r["window_kind"], window_n=r["window_n"],
                keys=[(gen, seed, i) for i in r["hit_truth"]], longer_err=r["longer_err"])


def _match(truth: list[dict], dets: list) -> dict[int, int]:
    pairs = sorted((abs(d.release_s - t["release_s"]), i, j) for i, t in enumerate(truth)
                   for j, d in enumerate(dets) if abs(d.release_s - t["release_s"]) <= BLIND2_MATCH_S)
    got: dict[int, int] = {}
    used: set[int] = set()
    for _, i, j in pairs:
        if i not in got and j not in used:
            got[i] = j
            used.add(j)
    return got


def blind2_session(csv: Path):
    truth = json.loads(csv.with_name(csv.name.replace(".csv", ".truth.json")).read_text())
    s = read_capture_csv(csv)
    buttons = []
    for t in truth["throws"]:
        a = int(np.searchsorted(s.time_s, t["start_s"] - BLIND2_BUTTON_BEFORE_S))
        b = int(np.searchsorted(s.time_s, t["end_s"] + BLIND2_BUTTON_AFTER_S))
        w = ImuSamples(s.time_s[a:b], s.accel_g[a:b], s.gyro_dps[a:b],
                       None if s.mag_uT is None else s.mag_uT[a:b],
                       highg_g=None if s.highg_g is None else s.highg_g[a:b])
        buttons.append(process_imu(w).peak_speed_mps)
    return s, truth, buttons


def _blind2_rows(session, reach_s: float, name: str) -> dict:
    s, truth, buttons = session
    dets = detect_throws(s, settings_for(reach_s))
    got = _match(truth["throws"], dets)
    out = dict(big=0, found_big=0, false=len(dets) - len(got), quiet_min=truth["non_throw_minutes"],
               rel_ms=[], det_err=[], btn_err=[], kinds=[], window_n=[], keys=[], longer_err=[])
    for i, t in enumerate(truth["throws"]):
        big = t["peak_speed_mps"] >= MIN_SPEED_MPS
        out["big"] += big
        if i not in got:
            continue
        d = dets[got[i]]
        out["found_big"] += big
        out["rel_ms"].append(abs(d.release_s - t["release_s"]) * 1e3)
        out["det_err"].append(abs(d.result.peak_speed_mps / t["peak_speed_mps"] - 1) * 100)
        out["btn_err"].append(abs(buttons[i] / t["peak_speed_mps"] - 1) * 100)
        out["window_n"].append(d.window.end - d.window.start + 1)
        out["keys"].append((name, i))
        w2 = dataclasses.replace(d.window, end=min(len(s) - 1, d.window.end + LONGER_STILL_N))
        longer = process_imu(window_samples(s, w2, reverse=d.window.reversed)).peak_speed_mps
        out["longer_err"].append(abs(longer / t["peak_speed_mps"] - 1) * 100)
        out["kinds"].append("reversed" if d.window.reversed else
                            "both stills" if d.window.closed_by_still else "opening only")
    return out


def _merge(rows: list[dict]) -> dict:
    m = {k: sum((r[k] for r in rows), [] if isinstance(rows[0][k], list) else 0) for k in rows[0]}
    return m


def _fmt(name: str, reach_s: float, m: dict, rng: np.random.Generator, base: dict) -> str:
    """`base`: throw key -> its window kind at the first reach (today's 6 s)."""
    diff = [d - b for d, b in zip(m["det_err"], m["btn_err"])]
    was = [d - b for d, b, k in zip(m["det_err"], m["btn_err"], m["keys"]) if base.get(k) == "reversed"]
    wmed, wlo, whi = median_ci(was, rng)
    longer = [d - b for d, b in zip(m["longer_err"], m["btn_err"])] if m.get("longer_err") else []
    lmed, llo, lhi = median_ci(longer, rng)
    med, lo, hi = median_ci(diff, rng)
    rev = [d - b for d, b, k in zip(m["det_err"], m["btn_err"], m["kinds"]) if k == "reversed"]
    rmed, rlo, rhi = median_ci(rev, rng)
    n = {k: m["kinds"].count(k) for k in ("reversed", "both stills", "opening only")}
    fp30 = m["false"] / max(m["quiet_min"], 1e-9) * 30
    md = statistics.median
    return (f"| {name} | {reach_s:g} | {m['found_big']}/{m['big']} | {m['false']} ({fp30:.2f}) "
            f"| {md(m['rel_ms']) if m['rel_ms'] else float('nan'):.1f} "
            f"| {md(m['det_err']) if m['det_err'] else float('nan'):.2f} "
            f"| {md(m['btn_err']) if m['btn_err'] else float('nan'):.2f} "
            f"| {n['reversed']} / {n['both stills']} / {n['opening only']} "
            f"| {med:+.2f} [{lo:+.2f}, {hi:+.2f}] | {len(rev)}: {rmed:+.2f} [{rlo:+.2f}, {rhi:+.2f}] "
            f"| {md(m['window_n']) / ODR_HZ if m['window_n'] else float('nan'):.1f} / "
            f"{max(m['window_n'], default=0) / ODR_HZ:.1f} "
            f"| {len(was)}: {wmed:+.2f} [{wlo:+.2f}, {whi:+.2f}] "
            f"| {lmed:+.2f} [{llo:+.2f}, {lhi:+.2f}] |")


HEADER = ("| sessions | reach s | found >= 12 m/s | false (per 30 min) | release err median ms "
          "| peak err median % detected | button | windows: reversed / both stills / opening only "
          "| paired detected - button, median pp [95 % CI] | reversed only: n, median pp [95 % CI] "
          "| window s median / max | reversed at the first reach: n, median pp [95 % CI] "
          "| every window +1 s of closing still: paired median pp [95 % CI] |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_reach", description=__doc__.splitlines()[0])
    p.add_argument("--reaches", default="6,8,10,12", help="ring lengths to try, seconds")
    p.add_argument("--generators", default="own,blind")
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--minutes", type=float, default=20.0)
    p.add_argument("--blind2", type=Path, help="a directory of blind2 sessions (CSV + truth JSON)")
    args = p.parse_args(argv)
    reaches = [float(x) for x in args.reaches.split(",")]
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    lines = [HEADER]
    groups: list[tuple[str, list]] = []
    for gen in [g for g in args.generators.split(",") if g]:
        per_reach: dict[float, list[dict]] = {r: [] for r in reaches}
        for seed in map(int, args.seeds.split(",")):
            session = generate(gen, seed, args.minutes, "right")
            for reach in reaches:
                per_reach[reach].append(_own_blind_rows(gen, seed, args.minutes, reach, session))
            print(f"# {gen} seed {seed} done", file=sys.stderr, flush=True)
        groups.append((f"{gen} {args.seeds}", per_reach))
    if args.blind2:
        csvs = sorted(args.blind2.glob("*.csv"))
        if not csvs:
            print(f"expected blind2 sessions (*.csv + *.truth.json) in {args.blind2}, found none",
                  file=sys.stderr)
            return 2
        per_reach = {r: [] for r in reaches}
        for csv in csvs:
            session = blind2_session(csv)
            for reach in reaches:
                per_reach[reach].append(_blind2_rows(session, reach, csv.stem))
            print(f"# {csv.stem} done", file=sys.stderr, flush=True)
        groups.append((f"blind2 {csvs[0].stem.split('-')[-1]}-{csvs[-1].stem.split('-')[-1]}", per_reach))
    for name, per_reach in groups:
        first = _merge(per_reach[reaches[0]])
        base = dict(zip(first["keys"], first["kinds"]))
        for reach in reaches:
            lines.append(_fmt(name, reach, _merge(per_reach[reach]), rng, base))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
