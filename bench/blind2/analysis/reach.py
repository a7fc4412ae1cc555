"""The reach cut (round 9, r9-reach): every window it changes, old rule beside new.

    PYTHONPATH=bench .venv/bin/python bench/blind2/analysis/reach.py \
        [--own 0,1,2] [--blind 0,1,2] [--minutes 20] [--blind2 DIR ...] [--keep 190]

The old rule is the same detector with reach_keep_n = 0 (the cut can never fire: a window that
holds at most 0 and at least open_min_n samples of the still does not exist). Each window of
either rule is keyed by its core (core_start: the cut moves the end, never the core); a core
whose window differs is printed with both windows' kind (fwd / rev, closed by a still / timed
out / reach), the truth it matches (release within 0.5 s, as score.py) and both readings. Then
per class of change (what the old window was), the count and the median and worst |peak error|
and |release error| of each rule. `--keep N`: the new rule with reach_keep_n = N (143, open_min_n,
is the first version tried: its windows hold 0.298 s of still and the pipeline flags them
no_still_start). The risk the issue names is the class "rev closed": a
reversed window closed by a still that came after the reach, now forward without one.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
from pathlib import Path

from moladis.detect import DEFAULT_SETTINGS, detect_throws
from moladis.kinematics import read_capture_csv

MATCH_S = 0.5
OLD = dataclasses.replace(DEFAULT_SETTINGS, reach_keep_n=0)


def _kind(d, settings) -> str:
    w = d.window
    if w.closed_by_still:
        end = "closed"
    elif w.end == w.core_end + settings.after_n:
        end = "timeout"
    else:
        end = "reach" if settings.reach_keep_n else "end"
    return ("rev " if w.reversed else "fwd ") + end


def _sessions(args):
    from moladis_bench.bench_detection import _blind, _own

    for gen, seeds in (("own", args.own), ("blind", args.blind)):
        for seed in [int(s) for s in seeds.split(",") if s]:
            samples, truths, _ = (_own if gen == "own" else _blind)(seed, args.minutes, "right")
            yield f"{gen} {seed}", samples, [(t["release_s"], t["peak"]) for t in truths]
    for d in args.blind2:
        for csv in sorted(Path(d).glob("*.csv")):
            truth = json.loads(csv.with_name(csv.name.replace(".csv", ".truth.json")).read_text())
            yield csv.stem, read_capture_csv(str(csv)), [
                (t["release_s"], t["peak_speed_mps"]) for t in truth["throws"]]


def _truth(d, truths):
    near = [t for t in truths if abs(t[0] - d.release_s) <= MATCH_S]
    return min(near, key=lambda t: abs(t[0] - d.release_s)) if near else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--own", default="")
    ap.add_argument("--blind", default="")
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--blind2", nargs="*", default=[])
    ap.add_argument("--keep", type=int, default=DEFAULT_SETTINGS.reach_keep_n, help="reach_keep_n, samples")
    args = ap.parse_args()
    # Round 9's reach cut as it was (not deferred: defer.py compares the deferred choice).
    new_settings = dataclasses.replace(DEFAULT_SETTINGS, reach_keep_n=args.keep, reach_defer=False)
    print("| session | core s | truth m/s | old window | old release err ms | old m/s | new window "
          "| new release err ms | new m/s | new accepted |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    classes: dict[str, list[tuple]] = {}
    windows = 0
    for name, samples, truths in _sessions(args):
        old = {d.window.core_start: d for d in detect_throws(samples, OLD, keep_rejected=True)}
        new = {d.window.core_start: d for d in detect_throws(samples, new_settings, keep_rejected=True)}
        windows += len(new)
        for core in sorted(set(old) | set(new)):
            o, n = old.get(core), new.get(core)
            if o and n and (o.window.start, o.window.end) == (n.window.start, n.window.end):
                continue
            t = _truth(n or o, truths)
            cells = []
            errs = []
            for d, s in ((o, OLD), (n, new_settings)):
                if d is None:
                    cells += ["-", "-", "-"]
                    errs.append(None)
                    continue
                rel = (d.release_s - t[0]) * 1e3 if t else None
                pk = (d.result.peak_speed_mps / t[1] - 1) * 100 if t else None
                cells += [_kind(d, s), f"{rel:+.0f}" if rel is not None else "-",
                          f"{d.result.peak_speed_mps:.2f}" + (f" ({pk:+.1f} %)" if pk is not None else "")]
                errs.append((rel, pk))
            core_s = float(samples.time_s[core])
            print(f"| {name} | {core_s:.1f} | {t[1]:.2f} |" if t else f"| {name} | {core_s:.1f} | - |",
                  " | ".join(cells), f"| {n.accepted if n else '-'} |")
            if t and o and n:
                classes.setdefault(_kind(o, OLD), []).append((errs[0], errs[1]))
    print(f"\n{windows} windows (new rule); changed throw windows by the old window's class:")
    print("| old window | throws | old peak err median / max % | new | old release err median / max ms | new |")
    print("|---|---|---|---|---|---|")
    for k, rows in sorted(classes.items()):
        def med_max(i, j):
            v = [abs(r[i][j]) for r in rows]
            return f"{statistics.median(v):.1f} / {max(v):.1f}"
        print(f"| {k} | {len(rows)} | {med_max(0, 1)} | {med_max(1, 1)} | {med_max(0, 0)} | {med_max(1, 0)} |")


if __name__ == "__main__":
    main()
