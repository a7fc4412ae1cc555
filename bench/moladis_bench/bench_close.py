"""Round 12: how long a closing still? Detected throws' peak error against their button captures
when the window ends 0, 0.25, 0.5 or 1.0 s further into the still after the throw.

    PYTHONPATH=bench .venv/bin/python -m moladis_bench.bench_close --cache DIR \\
        --set own:5-14:20 --set blind:5-14:10 --set blind2:DIR_OF_SESSIONS [--extras 0,0.25,0.5,1]

The Python reference only; no default changes (device and Python keep agreeing). Two ways to
end a window later, both measured on the same throws:
  - re-run: the default detector's window, ending extra_n samples later (clipped to the stream),
    through the pipeline again; bench_reach's "+1 s of closing still", for every extra. The
    detector's still flag (features.py, the pipeline's rule) over the added samples says whether
    the extra still is there or the athlete moved within it.
  - close_n: the detector itself run with DetectSettings.close_n (how far into the closing still
    it cuts, 0.4 s by default) raised by the extra: what a changed default would do. Where the
    extra still is there and the window stays within max_window_n (6 s) it cuts the re-run's
    window; elsewhere it waits for a later still of close_n, or the time-out (after_n) cuts it,
    or the 6 s buffer moves its start; a window the time-out cut today (no still of close_n within
    after_n, 3 s after the turn) ends where it did, and a still that begins late may now reach
    the time-out before it lasts close_n. The table counts where the two differ.

Per set and extra: the paired difference (detected |error| minus its button capture's |error|,
percentage points) with a percentile-bootstrap 95 % interval of its median, the detected
median, the change from today per throw, and the windows whose extra still is not there. Button
captures and matching as bench_reach (own and blind: a detection holding a true release; blind2:
release within 0.5 s). Each session's figures are cached in --cache (JSON per session, keyed by
generator, seed or file, minutes and extras), so a set is computed once and one command prints
every set's rows; delete the cache to recompute."""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from moladis.detect import (DEFAULT_SENSOR, DEFAULT_SETTINGS, DetectSettings, Window, detect_throws,
                            window_samples)
from moladis.detect.features import compute_features
from moladis.detect.settings import ODR_HZ, samples as samples_of
from moladis.kinematics import ImuSamples, process_imu

from .bench_detection import MIN_SPEED_MPS, generate
from .bench_reach import BOOTSTRAP_SEED, _match, blind2_session, median_ci

EXTRAS_S = (0.0, 0.25, 0.5, 1.0)

# bench/device-latency.md (rounds 8-10, QEMU icount, CI 15 ms), the worst throw: own seed 1
# window 4, forward clipped, 2313 samples. (a0) still -> number = the detector's wait (close_n +
# the still flag's 0.1 s look-ahead) + cut -> number CPU + one connection interval; (a) -> the
# summary on `throws` adds the vault put and its flash time. Printed here as ARITHMETIC on those
# counted figures, not counted again.
LAT_WAIT_S = 0.5
LAT_CI_S = 0.015
LAT_WORST_N = 2313
LAT_A0_S = {1.0: 1.61, 1.3: 1.93}  # CPI -> (a0) worst
LAT_A_S = {1.0: 1.83, 1.3: 2.19}  # CPI -> (a) worst
LAT_WORST_CPU_S = {1.0: 1.09, 1.3: 1.42}  # cut -> number, the worst window
LAT_PLAIN_CPU_S = {1.0: 0.11, 1.3: 0.15}  # cut -> number, forward not clipped, 2430 samples
LAT_PLAIN_N = 2430
LAT_TARGET_S = 3.0


# --- the helpers the test holds (bench/tests/test_bench_close.py) --------------------------------

def extended(w: Window, extra_n: int, n_samples: int) -> Window:
    """The window ending extra_n samples later, clipped to the stream's last sample."""
    return dataclasses.replace(w, end=min(n_samples - 1, w.end + extra_n))


def extra_still_holds(still: np.ndarray, end: int, extra_n: int) -> bool:
    """Every sample of (end, end + extra_n] is still by the detector's flag; False when the
    stream ends before them (the extra still is not there to be had)."""
    if extra_n <= 0:
        return True
    if end + extra_n >= len(still):
        return False
    return bool(still[end + 1:end + extra_n + 1].all())


def close_settings(extra_s: float, base: DetectSettings = DEFAULT_SETTINGS) -> DetectSettings:
    return dataclasses.replace(base, close_n=base.close_n + samples_of(extra_s))


def match_inside(truths: Sequence[dict], dets: Sequence) -> tuple[dict[int, int], int]:
    """bench_detection's rule: a detection holding a true release is that throw's (the first
    such detection for each throw); one holding none is false. -> truth index: detection index,
    false count."""
    got: dict[int, int] = {}
    false = 0
    for j, d in enumerate(dets):
        inside = [i for i, t in enumerate(truths) if d.start_s <= t["release_s"] <= d.end_s]
        if inside:
            got.setdefault(inside[0], j)
        else:
            false += 1
    return got, false


def match_release(truths: Sequence[dict], dets: Sequence) -> tuple[dict[int, int], int]:
    """score.py's rule (blind2): nearest release within 0.5 s, one detection per throw
    (bench_reach's matcher)."""
    got = _match(truths, dets)
    return got, len(dets) - len(got)


def kind(w: Window) -> str:
    return "reversed" if w.reversed else "both stills" if w.closed_by_still else "opening only"


# --- one session ---------------------------------------------------------------------------------

def _err_pct(v: float, truth: float) -> float:
    return abs(v / truth - 1.0) * 100.0


def score_session(samples: ImuSamples, truths: list[dict], quiet_min: float,
                  match: Callable, extras_s: Sequence[float]) -> dict:
    """Both ways of ending later, every extra. `truths`: release_s, peak (m/s), button (m/s)."""
    n = len(samples)
    still = compute_features(samples.accel_g, samples.gyro_dps, DEFAULT_SETTINGS, DEFAULT_SENSOR).still
    base = detect_throws(samples, DEFAULT_SETTINGS)
    got, _ = match(truths, base)
    big = [i for i, t in enumerate(truths) if t["peak"] >= MIN_SPEED_MPS]
    out: dict = dict(quiet_min=quiet_min, big=len(big), rerun={}, close={})
    base_windows = {i: base[j].window for i, j in got.items()}
    for x in extras_s:
        xn = samples_of(x)
        rows = []
        for i, j in sorted(got.items()):
            d, t = base[j], truths[i]
            w2 = extended(d.window, xn, n)
            peak = d.result.peak_speed_mps if xn == 0 else process_imu(
                window_samples(samples, w2, reverse=d.window.reversed)).peak_speed_mps
            rows.append(dict(truth=i, det=_err_pct(peak, t["peak"]), btn=_err_pct(t["button"], t["peak"]),
                             kind=kind(d.window), window_n=w2.end - w2.start + 1,
                             closed=d.window.closed_by_still, holds=extra_still_holds(still, d.window.end, xn)))
        out["rerun"][str(x)] = rows
        dets = base if xn == 0 else detect_throws(samples, close_settings(x))
        cgot, false = match(truths, dets)
        rows = []
        for i, j in sorted(cgot.items()):
            d, t = dets[j], truths[i]
            same = i in base_windows and extended(base_windows[i], xn, n) == d.window
            rows.append(dict(truth=i, det=_err_pct(d.result.peak_speed_mps, t["peak"]),
                             btn=_err_pct(t["button"], t["peak"]), kind=kind(d.window),
                             window_n=d.window.end - d.window.start + 1, closed=d.window.closed_by_still,
                             same=same, rel_ms=abs(d.release_s - t["release_s"]) * 1e3))
        out["close"][str(x)] = dict(false=false, found_big=sum(i in cgot for i in big), rows=rows)
    return out


def _own_blind(gen: str, seed: int, minutes: float) -> tuple[ImuSamples, list[dict], float]:
    samples, truths, quiet_s = generate(gen, seed, minutes, "right")
    return samples, [dict(release_s=t["release_s"], peak=t["peak"], button=t["button"]) for t in truths], quiet_s / 60


def _blind2(csv: Path) -> tuple[ImuSamples, list[dict], float]:
    s, truth, buttons = blind2_session(csv)
    return s, [dict(release_s=t["release_s"], peak=t["peak_speed_mps"], button=b)
               for t, b in zip(truth["throws"], buttons)], truth["non_throw_minutes"]


# --- sets, cache, table --------------------------------------------------------------------------

def parse_seeds(text: str) -> list[int]:
    """"5-14" or "0,1,2" or "3-4,9"."""
    out: list[int] = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b) + 1)) if b else [int(a)]
    return out


def _cached(cache: Path, key: str, compute: Callable[[], dict]) -> dict:
    f = cache / f"{key}.json"
    if f.exists():
        return json.loads(f.read_text())
    r = compute()
    f.write_text(json.dumps(r))
    return r


def set_parser(prog: str, description: str) -> argparse.ArgumentParser:
    """The options every set bench takes: --set (repeat; args.sets) and --cache."""
    p = argparse.ArgumentParser(prog=prog, description=description)
    p.add_argument("--set", action="append", required=True, dest="sets",
                   help="own:SEEDS:MINUTES, blind:SEEDS:MINUTES or blind2:DIR (repeat)")
    p.add_argument("--cache", type=Path, required=True, help="per-session results (JSON) kept here")
    return p


def scored_sets(spec: str, cache: Path, tag: str,
                score: Callable[[tuple[ImuSamples, list[dict], float], Callable], dict]) -> tuple[str, list[dict]]:
    """`spec`: own:SEEDS:MINUTES, blind:SEEDS:MINUTES or blind2:DIR. Each session's
    score(session, match) (session: samples, truths, non-throw minutes; match: match_inside for
    own and blind, match_release for blind2), cached in `cache` under the session and `tag`.
    -> name, per-session results."""
    gen, _, rest = spec.partition(":")
    results = []
    if gen == "blind2":
        csvs = sorted(Path(rest).glob("*.csv"))
        if not csvs:
            raise SystemExit(f"expected blind2 sessions (*.csv + *.truth.json) in {rest}, found none")
        for csv in csvs:
            results.append(_cached(cache, f"{csv.stem}_{tag}", lambda c=csv: score(_blind2(c), match_release)))
            print(f"# {csv.stem} done", file=sys.stderr, flush=True)
        name = f"blind2 {csvs[0].stem.split('-')[-1]}-{csvs[-1].stem.split('-')[-1]}"
        return name, results
    if gen not in ("own", "blind"):
        raise SystemExit(f"--set: expected own:SEEDS:MINUTES, blind:SEEDS:MINUTES or blind2:DIR, got {spec!r}")
    seeds_text, _, minutes_text = rest.partition(":")
    minutes = float(minutes_text or 20)
    for seed in parse_seeds(seeds_text):
        results.append(_cached(cache, f"{gen}-{seed}-{minutes:g}min_{tag}", lambda s=seed: score(
            _own_blind(gen, s, minutes), match_inside)))
        print(f"# {gen} seed {seed} done", file=sys.stderr, flush=True)
    return f"{gen} {seeds_text} ({minutes:g} min)", results


def run_set(spec: str, cache: Path, extras_s: Sequence[float]) -> tuple[str, list[dict]]:
    """scored_sets with score_session at each extra closing still."""
    xs = "_".join(f"{x:g}" for x in extras_s)
    return scored_sets(spec, cache, f"x{xs}", lambda session, match: score_session(*session, match, extras_s))


def _ci(x: list[float]) -> str:
    if not x:
        return "-"
    m, lo, hi = median_ci(x, np.random.default_rng(BOOTSTRAP_SEED))
    return f"{m:+.2f} [{lo:+.2f}, {hi:+.2f}]"


def _med(x: list[float]) -> str:
    return f"{statistics.median(x):.2f}" if x else "nan"


def rerun_row(name: str, x: float, results: list[dict]) -> str:
    rows = [dict(r, s=k) for k, res in enumerate(results) for r in res["rerun"][str(x)]]
    today = {(k, r["truth"]): r for k, res in enumerate(results) for r in res["rerun"]["0.0"]}
    paired = [r["det"] - r["btn"] for r in rows]
    change = [r["det"] - today[(r["s"], r["truth"])]["det"] for r in rows]
    gone = [r for r in rows if not r["holds"]]
    gone_timeout = sum(not r["closed"] for r in gone)
    gone_today = [today[(r["s"], r["truth"])]["det"] - r["btn"] for r in gone]
    gone_now = [r["det"] - r["btn"] for r in gone]
    held = [r["det"] - r["btn"] for r in rows if r["holds"]]
    over = sum(r["window_n"] > DEFAULT_SETTINGS.max_window_n for r in rows)
    return (f"| {name} | {x:g} | {len(rows)} | {_med([r['det'] for r in rows])} | {_med([r['btn'] for r in rows])} "
            f"| {_ci(paired)} | {_ci(change)} | {len(gone)} ({gone_timeout}) "
            f"| {_ci(gone_today) if gone else '-'} -> {_ci(gone_now) if gone else '-'} "
            f"| {len(held)}: {_ci(held)} | {over} |")


def close_row(name: str, x: float, results: list[dict]) -> str:
    cs = [res["close"][str(x)] for res in results]
    rows = [r for c in cs for r in c["rows"]]
    quiet = sum(res["quiet_min"] for res in results)
    false = sum(c["false"] for c in cs)
    paired = [r["det"] - r["btn"] for r in rows]
    differs = [r["det"] - r["btn"] for r in rows if not r["same"]]
    kinds = {k: sum(r["kind"] == k for r in rows) for k in ("reversed", "both stills", "opening only")}
    return (f"| {name} | {(DEFAULT_SETTINGS.close_n + samples_of(x)) / ODR_HZ:.2f} (+{x:g}) "
            f"| {sum(c['found_big'] for c in cs)}/{sum(res['big'] for res in results)} "
            f"| {false} ({false / max(quiet, 1e-9) * 30:.2f}) | {_med([r['rel_ms'] for r in rows])} "
            f"| {_med([r['det'] for r in rows])} | {_med([r['btn'] for r in rows])} | {_ci(paired)} "
            f"| {len(rows) - len(differs)}/{len(rows)} | {len(differs)}: {_ci(differs) if differs else '-'} "
            f"| {kinds['reversed']} / {kinds['both stills']} / {kinds['opening only']} "
            f"| {sum(not r['closed'] for r in rows)} |")


def latency_rows(extras_s: Sequence[float]) -> list[str]:
    """Worst (a0) and (a) with extra_s more closing still: the wait grows by extra_s; the pipeline's
    CPU grows by the added samples at a still sample's cost (low: the unclipped forward window's
    mean a sample) or at the worst window's mean a sample (high: its cost is the clipped stretch's,
    which still samples do not add)."""
    out = []
    for x in extras_s:
        n = samples_of(x)
        cells = []
        for cpi in (1.0, 1.3):
            low = x + n * LAT_PLAIN_CPU_S[cpi] / LAT_PLAIN_N
            high = x + n * LAT_WORST_CPU_S[cpi] / LAT_WORST_N
            cells.append(f"{LAT_A0_S[cpi] + low:.2f} - {LAT_A0_S[cpi] + high:.2f}")
            cells.append(f"{LAT_A_S[cpi] + low:.2f} - {LAT_A_S[cpi] + high:.2f}")
        worst = LAT_A0_S[1.3] + x + n * LAT_WORST_CPU_S[1.3] / LAT_WORST_N
        out.append(f"| +{x:g} | {(DEFAULT_SETTINGS.close_n + n) / ODR_HZ:.2f} | {n} | " + " | ".join(cells)
                   + f" | {'yes' if worst <= LAT_TARGET_S else 'no' if LAT_A0_S[1.3] + x > LAT_TARGET_S else 'low end only'} |")
    return out


LATENCY_HEADER = (
    "| extra still s | close_n s | added samples | (a0) still -> number s, CPI 1.0 | (a) -> summary, CPI 1.0 "
    "| (a0) CPI 1.3 | (a) CPI 1.3 | (a0) at CPI 1.3 within 3 s at both ends |\n|---|---|---|---|---|---|---|---|")


RERUN_HEADER = (
    "| sessions | extra still s | throws | peak err median % detected | button "
    "| paired detected - button, median pp [95 % CI] | change from today (extra - 0), median pp [95 % CI] "
    "| extra still not there: n (of them time-out cut) | those: paired today -> at this extra "
    "| extra still there: n, paired | windows over 6 s |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|")
CLOSE_HEADER = (
    "| sessions | close_n s (extra) | found >= 12 m/s | false (per 30 min) | release err median ms "
    "| peak err median % detected | button | paired detected - button, median pp [95 % CI] "
    "| window = the re-run's | differs: n, paired | windows: reversed / both stills / opening only "
    "| cut by the time-out (after_n), not a still |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|")


def main(argv: list[str] | None = None) -> int:
    p = set_parser("bench_close", __doc__.splitlines()[0])
    p.add_argument("--extras", default=",".join(f"{x:g}" for x in EXTRAS_S), help="seconds of extra closing still")
    args = p.parse_args(argv)
    extras = [float(x) for x in args.extras.split(",")]
    if extras[0] != 0.0:
        print(f"--extras: expected the list to start with 0 (today), got {args.extras}", file=sys.stderr)
        return 2
    args.cache.mkdir(parents=True, exist_ok=True)
    sets = [run_set(s, args.cache, extras) for s in args.sets]
    print("Re-run: the default window ending later\n\n" + RERUN_HEADER)
    print("\n".join(rerun_row(name, x, res) for name, res in sets for x in extras))
    print("\nclose_n: the detector cutting later\n\n" + CLOSE_HEADER)
    print("\n".join(close_row(name, x, res) for name, res in sets for x in extras))
    print("\nLatency, worst throw (ARITHMETIC on bench/device-latency.md's counted figures; "
          "low - high: an added still sample at the unclipped or the worst window's cost)\n\n" + LATENCY_HEADER)
    print("\n".join(latency_rows(extras)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
