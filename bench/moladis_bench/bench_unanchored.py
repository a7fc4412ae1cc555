"""Windows with no still at either end ("unanchored"), issue 20 round 14: where is the release,
and how far off is the peak?

    PYTHONPATH=bench .venv/bin/python -m moladis_bench.bench_unanchored --cache DIR \\
        --set own:15-24:20 --set blind:0-4:10 --set blind2:DIR_OF_SESSIONS

A throw whose raise, wind-up swings and turn run longer than the 6 s buffer from the still before
it, followed by no still (the athlete walks off), gives a window the pipeline runs from its end
back with no still at either end (flags no_still_start and no_still_end): the reading rests on an
anchor that is not still. Two such throws in blind2 6228-6239 read 31.4 and 30.7 m/s for 15.50
and 13.45, with the release 1.3 and 1.6 s early (round 13). Such windows are rare in sessions, so
this makes them from every true throw: the window the detector would cut (0.5 s before the turn
run that holds the throw's whip, `reverse_pre_n`) ending AFTER_S after the release in the
follow-through or the walk, kept when the pipeline flags both ends open. Per set it prints:
  - the release: the true release minus the time of the whip's peak (the highest 0.2 s averaged
    turn rate from 2 s before the release to 0.2 s after it): a rule "release = whip peak +
    offset" needs this offset steady across generators;
  - the detector's release error on them (process_window: the speed peak near the whip, else the
    whip's release);
  - the reading: the pipeline's peak over the true peak, and how many calibrated intervals hold
    the truth; and, as an alternative not taken, the speed peak searched only near the whip.
"""

from __future__ import annotations

import sys

import numpy as np

from moladis.detect import DEFAULT_SETTINGS, Window, process_window
from moladis.detect.features import compute_features

from .bench_arming import RATE_AFTER_S, RATE_BEFORE_S
from .bench_close import scored_sets, set_parser

AFTER_S = (1.0, 2.0, 3.0)


def whip_peak(turn_dps: np.ndarray, t: np.ndarray, release_s: float) -> int:
    """The sample of the highest averaged turn rate around a true release (bench_arming's span)."""
    a, b = np.searchsorted(t, [release_s - RATE_BEFORE_S, release_s + RATE_AFTER_S])
    return int(a + np.argmax(turn_dps[a:b]))


def hot_run_end(hot: np.ndarray, k: int) -> int:
    while k + 1 < len(hot) and hot[k + 1]:
        k += 1
    return k


def hot_run_start(hot: np.ndarray, k: int) -> int:
    while k > 0 and hot[k - 1]:
        k -= 1
    return k


def score(session, _match) -> dict:  # noqa: ANN001
    samples, truths, _minutes = session
    s = DEFAULT_SETTINGS
    f = compute_features(samples.accel_g, samples.gyro_dps, s)
    t = samples.time_s
    rows = []
    for tr in truths:
        if tr["peak"] < 9.0:
            continue
        k = whip_peak(f.turn_dps, t, tr["release_s"])
        core_start, core_end = hot_run_start(f.hot, k), hot_run_end(f.hot, k)
        start = max(0, core_start - s.reverse_pre_n)
        row = dict(peak=tr["peak"], offset_s=float(tr["release_s"] - t[k]), windows=[])
        timeout = core_end + s.after_n  # the detector's time-out after the turn
        ends = [int(np.searchsorted(t, tr["release_s"] + a)) for a in AFTER_S] + [timeout]
        for after, end in zip((*AFTER_S, "timeout"), ends, strict=True):
            end = min(end, len(t) - 1, start + s.max_window_n - 1)
            w = Window(start=start, end=end, core_start=core_start, core_end=core_end,
                       opening_still=None, closed_by_still=False)
            d = process_window(samples, w)
            flags = d.result.flags
            if "no_still_start" not in flags or "no_still_end" not in flags:
                continue
            rev_k = (end - start) - (k - start)  # the whip peak on the reversed clock
            # The peak searched only where the detector keeps one (the whip's span; on the reversed
            # clock "after" comes first).
            sp = d.result.speed_mps
            lo = max(0, rev_k - s.whip_peak_after_n)
            hi = min(len(sp), rev_k + s.whip_peak_before_n + 1)
            j = lo + int(np.argmax(sp[lo:hi]))
            near = dict(near=float(sp[j]), near_release_err_s=float(t[end - j] - tr["release_s"]))
            row["windows"].append(dict(after_s=after, read=d.result.peak_speed_mps,
                                       low=d.result.peak_speed_low_mps, high=d.result.peak_speed_high_mps,
                                       release_err_s=float(d.release_s - tr["release_s"]),
                                       clipped_axes=d.result.clipped_axes, anchor_s=d.result.anchor_to_peak_s,
                                       **near))
        rows.append(row)
    return dict(throws=rows)


def _q(x: list[float], qs=(5, 50, 95)) -> str:
    return " / ".join(f"{np.percentile(x, q):+.3f}" for q in qs) if x else "-"


def _print_group(name: str, throws: list[dict], ws: list) -> None:
    offs = [r["offset_s"] for r in throws]
    rel = [w["release_err_s"] for _, w in ws]
    read = [w["read"] / r["peak"] for r, w in ws]
    holds = sum(w["low"] <= r["peak"] <= w["high"] for r, w in ws)
    near = [w["near"] / r["peak"] for r, w in ws]
    near_rel = [w["near_release_err_s"] for _, w in ws]
    print(f"| {name} | {len(throws)} | {_q(offs)} | {len(ws)} | {_q(rel)} | {_q(read)} | "
          f"{holds}/{len(ws)} | {_q(near)} | {_q(near_rel)} |", flush=True)


def main(argv: list[str] | None = None) -> int:
    p = set_parser("bench_unanchored", __doc__.splitlines()[0])
    args = p.parse_args(argv)
    args.cache.mkdir(parents=True, exist_ok=True)
    print("| set, windows | throws >= 9 m/s | release - whip peak, s: 5 / 50 / 95 % | unanchored windows | "
          "pipeline release err s: 5/50/95 | read / true: 5 / 50 / 95 % | "
          "interval holds | near-whip peak / true: 5 / 50 / 95 % | its release err s: 5 / 50 / 95 |")
    print("|---|---:|---|---:|---|---|---:|---|---|")
    for spec in args.sets:
        name, results = scored_sets(spec, args.cache, "unanchored", score)
        throws = [r for res in results for r in res["throws"]]
        every = [(r, w) for r in throws for w in r["windows"]]
        groups = {"all": every,
                  "anchor <= 1.5 s": [(r, w) for r, w in every if w["anchor_s"] <= 1.5],
                  "anchor > 1.5 s": [(r, w) for r, w in every if w["anchor_s"] > 1.5],
                  "at the time-out": [(r, w) for r, w in every if w["after_s"] == "timeout"]}
        for label, ws in groups.items():
            _print_group(f"{name}, {label}", throws, ws)
    return 0


if __name__ == "__main__":
    sys.exit(main())
