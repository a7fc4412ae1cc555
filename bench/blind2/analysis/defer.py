"""The deferred choice at the reach (round 10, r10-defer): round 8 (no reach cut), round 9 (the
reach cut) and the deferred choice (reach_defer) side by side, on every window where they differ.

    PYTHONPATH=bench .venv/bin/python bench/blind2/analysis/defer.py \
        [--own 0,1,2] [--blind 0,1,2] [--minutes 20] [--blind2 DIR ...]

Windows are keyed by their core (core_start), as reach.py keys them; a throw is matched to the
truth whose release is within 0.5 s of the detection (score.py's rule). The summary groups the
changed throws by generator and by the round-8 window's class (reach.py's: "rev closed" = a
reversed window closed by a still after the reach, the one the reach cut turned forward without
a closing still; "rev timeout" = no still at either end, the one the reach cut was built for)
and says how many deferred windows are exactly the round-8 window and how many the round-9 one.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
from pathlib import Path

from moladis.detect import DEFAULT_SETTINGS, detect_windows, process_window

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reach import _kind, _sessions, _truth  # noqa: E402

_R9 = dataclasses.replace(DEFAULT_SETTINGS, reach_defer=False)
RULES = {"r8": dataclasses.replace(_R9, reach_keep_n=0), "r9": _R9,
         "defer": dataclasses.replace(DEFAULT_SETTINGS, reach_defer=True)}


def _span(d):
    return (d.window.start, d.window.end, d.window.reversed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--own", default="")
    ap.add_argument("--blind", default="")
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--blind2", nargs="*", default=[])
    args = ap.parse_args()
    print("| session | core s | truth m/s | r8 window | r8 err % (ms) | r9 window | r9 err % (ms) "
          "| defer window | defer err % (ms) | defer = |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    groups: dict[tuple[str, str], list[dict]] = {}
    for name, samples, truths in _sessions(args):
        gen = name.split()[0] if " " in name else "blind2"
        wins = {k: {w.core_start: w for w in detect_windows(samples, s)} for k, s in RULES.items()}
        done: dict[tuple, object] = {}  # the pipeline once per distinct window (the gate's
        # settings are the same in all three rules)
        per = {k: {} for k in RULES}
        for core in set().union(*wins.values()):
            ws = {k: wins[k].get(core) for k in RULES}
            if len({(w.start, w.end, w.reversed) if w else None for w in ws.values()}) == 1:
                continue
            for k, w in ws.items():
                if w is not None:
                    key = (w.start, w.end, w.reversed)
                    if key not in done:
                        done[key] = process_window(samples, w)
                    per[k][core] = done[key]
        for core in sorted(set().union(*per.values())):
            ds = {k: per[k].get(core) for k in RULES}
            spans = {k: _span(d) if d else None for k, d in ds.items()}
            if len(set(spans.values())) == 1:
                continue
            # Matched by the rule in force (a round-8 reading can be 1 s off its throw).
            t = _truth(ds["defer"] or next(d for d in ds.values() if d), truths)
            cells, errs = [], {}
            for k, d in ds.items():
                if d is None:
                    cells += ["-", "-"]
                    continue
                pk = (d.result.peak_speed_mps / t[1] - 1) * 100 if t else None
                rel = (d.release_s - t[0]) * 1e3 if t else None
                errs[k] = (pk, rel, d.accepted)
                cells += [_kind(d, RULES[k]) + ("" if d.accepted else " (gated)"),
                          f"{pk:+.1f} ({rel:+.0f})" if t else f"{d.result.peak_speed_mps:.1f} m/s, no truth"]
            same = ("r8" if spans["defer"] == spans["r8"] else "") + \
                   ("r9" if spans["defer"] == spans["r9"] else "")
            print(f"| {name} | {float(samples.time_s[core]):.1f} | {t[1]:.2f} |" if t else
                  f"| {name} | {float(samples.time_s[core]):.1f} | - |", " | ".join(cells), f"| {same or 'neither'} |")
            if t and all(k in errs for k in RULES):
                r8cls = _kind(ds["r8"], RULES["r8"])
                groups.setdefault((gen, r8cls), []).append({"errs": errs, "same": same})
    print("\nChanged throws by generator and round-8 window class (|peak err| median / max %, "
          "|release err| median ms):")
    print("| generator | r8 class | throws | r8 | r9 | defer | defer = r8 window | defer = r9 window |")
    print("|---|---|---|---|---|---|---|---|")
    for (gen, cls), rows in sorted(groups.items()):
        def cell(k):
            p = [abs(r["errs"][k][0]) for r in rows]
            m = [abs(r["errs"][k][1]) for r in rows]
            return f"{statistics.median(p):.1f} / {max(p):.1f} % ({statistics.median(m):.1f} ms)"
        print(f"| {gen} | {cls} | {len(rows)} | {cell('r8')} | {cell('r9')} | {cell('defer')} "
              f"| {sum('r8' in r['same'] for r in rows)} | {sum('r9' in r['same'] for r in rows)} |")


if __name__ == "__main__":
    main()
