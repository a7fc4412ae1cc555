"""Release and peak errors of the detected throws by the throw's true load (round 7 diagnosis).

    .venv/bin/python bench/blind2/analysis/by_load.py SESSIONS_DIR

Every truth throw matched (release within +-0.5 s) by a `moladis detect` window, grouped by its
unclipped peak axis load from the truth JSON: up to 41 g (the real throws' 27-41 g) and above
(blind2's fast turns, whose v^2/r on a 0.8-1.15 m lever is 55-95 g). Per throw: release error,
peak error, the pipeline's speed at the true release, clipped axes, reversed or not.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from windows import describe  # noqa: E402

REAL_MAX_G = 41.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sessions", type=Path)
    args = ap.parse_args(argv)
    groups: dict[str, list[dict]] = {"<= 41 g": [], "> 41 g": []}
    for csv in sorted(args.sessions.glob("blind2-*.csv")):
        for r in describe(csv, False, None):
            for th in r["truth_throws_within_2s"]:
                if abs(th["release_s"] - r["release_s"]) > 0.5:
                    continue
                row = {"session": csv.stem, "truth": th, "release_err_ms": 1000 * (r["release_s"] - th["release_s"]),
                       "peak_err_pct": 100 * (r["peak_mps"] / th["peak_mps"] - 1),
                       "at_truth_pct": 100 * (r.get("pipeline_speed_at_truth_release_mps", float("nan"))
                                              / th["peak_mps"] - 1),
                       "axes": r["clipped_axes"], "reversed": r["reversed"], "closed": r["closed_by_still"]}
                groups["<= 41 g" if th["peak_accel_g"] <= REAL_MAX_G else "> 41 g"].append(row)
                print(f"{csv.stem} {th['kind']} {th['release_s']:.3f} s {th['peak_mps']:.2f} m/s "
                      f"{th['peak_accel_g']:.0f} g: release {row['release_err_ms']:+.0f} ms, peak "
                      f"{row['peak_err_pct']:+.1f} %, speed at the true release {row['at_truth_pct']:+.1f} %, "
                      f"{row['axes']} axes, {'reversed' if row['reversed'] else 'forward'}, "
                      f"{'still-closed' if row['closed'] else 'timed out'}")
    print("\n| true load | throws | release err median ms | > 30 ms | peak err median % | max |abs| % |")
    print("|---|---|---|---|---|---|")
    for name, rows in groups.items():
        if not rows:
            continue
        rel = [abs(r["release_err_ms"]) for r in rows]
        pk = [abs(r["peak_err_pct"]) for r in rows]
        print(f"| {name} | {len(rows)} | {statistics.median(rel):.1f} | {sum(x > 30 for x in rel)} | "
              f"{statistics.median(pk):.2f} | {max(pk):.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
