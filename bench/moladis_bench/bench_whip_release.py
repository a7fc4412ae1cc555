"""Does the turn's whip check on the release help in every window, not only unanchored ones?
Issue 20 round 15.

    PYTHONPATH=bench .venv/bin/python -m moladis_bench.bench_whip_release --cache DIR \\
        --set own:15-24:20 --set blind:0-4:10 --set blind2:DIR_OF_SESSIONS

Round 14 kept a window's speed peak as its release only near the core's whip (0.35 s before to
0.05 s after the highest 0.2 s averaged turn rate) in windows with no still at either end, and
took the whip's release (whip + whip_release_n) otherwise. A fresh blind2 session (6246)
then gave a clipped 19.0 m/s turn whose end-anchored window (a still at one end) read its speed
peak 0.506 s before the release: outside score.py's +-0.5 s, a miss and a false detection. This
runs the detector once per session and scores, for every accepted window, the release three
ways: the speed peak always ("none"), the whip check only with no still at either end
("unanchored", round 14), with a still missing at either end ("open end"), and in every window
("every"). Per set: windows where each rule moves the release, release errors against the
nearest true release (within 1 s of the whip), and how many exceed 0.1 s and 0.5 s.
"""

from __future__ import annotations

import sys

import numpy as np

from moladis.detect import DEFAULT_SETTINGS, detect_throws
from moladis.detect.features import whip_peak

from .bench_close import scored_sets, set_parser

RULES = ("none", "unanchored", "open end", "every")
NEAR_S = 1.0


def fires(rule: str, flags: list[str]) -> bool:
    start, end = "no_still_start" in flags, "no_still_end" in flags
    return {"none": False, "unanchored": start and end, "open end": start or end, "every": True}[rule]


def score(session, _match) -> dict:  # noqa: ANN001
    samples, truths, _minutes = session
    s = DEFAULT_SETTINGS
    t = samples.time_s
    rows = []
    for d in detect_throws(samples, s):
        w, flags = d.window, list(d.result.flags)
        k_peak = w.start + (w.end - w.start - d.result.peak_index if w.reversed else d.result.peak_index)
        whip = whip_peak(samples.gyro_dps, w.core_start, w.core_end, s)
        near = whip - s.whip_peak_before_n <= k_peak <= whip + s.whip_peak_after_n
        fallback = min(max(whip + s.whip_release_n, w.start), w.end)
        true = [tr["release_s"] for tr in truths if abs(tr["release_s"] - t[whip]) <= NEAR_S]
        if not true:
            continue  # a false detection: no release to be near
        truth = min(true, key=lambda r: abs(r - t[whip]))
        errs = {}
        for rule in RULES:
            k = fallback if fires(rule, flags) and not near else k_peak
            errs[rule] = float(t[k] - truth)
        rows.append(dict(flags=flags, near=near, errs=errs))
    return dict(windows=rows)


def _line(name: str, rows: list[dict]) -> str:
    cells = [name, str(len(rows))]
    for rule in RULES:
        e = np.abs([r["errs"][rule] for r in rows]) * 1000
        moved = sum(r["errs"][rule] != r["errs"]["none"] for r in rows)
        cells.append(f"{moved} | {np.median(e):.1f} / {np.percentile(e, 90):.1f} / {e.max():.1f} | "
                     f"{int((e > 100).sum())} / {int((e > 500).sum())}" if len(e) else "- | - | -")
    return "| " + " | ".join(cells) + " |"


def main(argv: list[str] | None = None) -> int:
    p = set_parser("bench_whip_release", __doc__.splitlines()[0])
    args = p.parse_args(argv)
    args.cache.mkdir(parents=True, exist_ok=True)
    head = ["set", "windows matched"]
    for rule in RULES:
        head += [f"{rule}: moved", f"{rule}: abs err ms median / p90 / max", f"{rule}: > 0.1 s / > 0.5 s"]
    print("| " + " | ".join(head) + " |")
    print("|---|---:|" + "---:|---|---|" * len(RULES))
    for spec in args.sets:
        name, results = scored_sets(spec, args.cache, "whip", score)
        print(_line(name, [r for res in results for r in res["windows"]]), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
