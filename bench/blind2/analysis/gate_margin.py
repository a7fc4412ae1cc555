"""The speed gate's margin on every generator (round 8, r8-gate): what each window reads, and
how far the slow throws and the non-throw windows sit from a candidate gate.

    PYTHONPATH=bench .venv/bin/python bench/blind2/analysis/gate_margin.py \
        [--own 0,1,2] [--blind 0,1,2] [--minutes 20] [--blind2 DIR ...]

Every window the detector cuts (`detect_throws(keep_rejected=True)`, speed gate not applied) is
matched to the generator's truth: own / blind as bench_detection matches (the window holds the
true release), blind2 as score.py does (release within 0.5 s). A matched window is a throw; the
rest are non-throw windows (swings and the like) with their blind2 truth segment. Printed:
every throw of 12-14 m/s (the ones a gate could lose) and every non-throw window with its point
peak and calibrated interval [low, high]; then, for the two rules the issue leaves open (a point
gate on peak_speed_mps; a floor on the interval's upper bound peak_speed_high_mps, with the 9 m/s
point gate kept), the lowest throw >= 12 m/s, the highest non-throw window and the gap between.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from moladis.detect import detect_throws
from moladis.kinematics import read_capture_csv

MATCH_S = 0.5
LOW_BAND_MPS = (12.0, 14.0)
MIN_THROW_MPS = 12.0


def _row(gen: str, seed: str, d, truth_peak: float | None, motion: str) -> dict:
    r = d.result
    return {"gen": gen, "seed": seed, "release_s": round(d.release_s, 3), "truth_mps": truth_peak,
            "peak_mps": r.peak_speed_mps, "low_mps": r.peak_speed_low_mps, "high_mps": r.peak_speed_high_mps,
            "ends": r.interval_ends, "axes": r.clipped_axes, "reversed": d.window.reversed, "motion": motion}


def generator_rows(gen: str, seed: int, minutes: float) -> list[dict]:
    from moladis_bench.bench_detection import _blind, _own

    samples, truths, _ = (_own if gen == "own" else _blind)(seed, minutes, "right")
    rows = []
    taken: set[int] = set()
    for d in detect_throws(samples, keep_rejected=True):
        inside = [i for i, t in enumerate(truths) if d.start_s <= t["release_s"] <= d.end_s and i not in taken]
        if inside:
            taken.add(inside[0])
            rows.append(_row(gen, str(seed), d, truths[inside[0]]["peak"], "throw"))
        else:
            rows.append(_row(gen, str(seed), d, None, "?"))
    return rows


def blind2_rows(csv: Path) -> list[dict]:
    truth = json.loads(csv.with_name(csv.name.replace(".csv", ".truth.json")).read_text())
    dets = detect_throws(read_capture_csv(str(csv)), keep_rejected=True)
    pairs = sorted((abs(d.release_s - t["release_s"]), i, j) for i, t in enumerate(truth["throws"])
                   for j, d in enumerate(dets) if abs(d.release_s - t["release_s"]) <= MATCH_S)
    got: dict[int, int] = {}
    for _, i, j in pairs:
        if j not in got and i not in got.values():
            got[j] = i
    rows = []
    for j, d in enumerate(dets):
        if j in got:
            rows.append(_row("blind2", csv.stem, d, truth["throws"][got[j]]["peak_speed_mps"], "throw"))
        else:
            seg = next((s for s in truth["segments"] if s["start_s"] <= d.release_s < s["end_s"]), None)
            rows.append(_row("blind2", csv.stem, d, None, seg["kind"] if seg else "?"))
    return rows


def _line(r: dict) -> str:
    truth = f"{r['truth_mps']:.2f}" if r["truth_mps"] is not None else "-"
    return (f"| {r['gen']} | {r['seed']} | {r['release_s']:.3f} | {r['motion']} | {truth} | {r['peak_mps']:.2f} "
            f"| {r['low_mps']:.2f} | {r['high_mps']:.2f} | {r['ends']}, {r['axes']} axes"
            f"{', reversed' if r['reversed'] else ''} |")


def report(rows: list[dict], point_gate_mps: float) -> str:
    head = ["| generator | seed | release s | motion | truth m/s | peak m/s | low | high | class |",
            "|---|---|---|---|---|---|---|---|---|"]
    band = [r for r in rows if r["truth_mps"] is not None and LOW_BAND_MPS[0] <= r["truth_mps"] < LOW_BAND_MPS[1]]
    other = [r for r in rows if r["truth_mps"] is None]
    out = [f"Throws of {LOW_BAND_MPS[0]:g}-{LOW_BAND_MPS[1]:g} m/s (every generator):", "", *head,
           *map(_line, sorted(band, key=lambda r: r["peak_mps"])), "",
           f"Non-throw windows with peak >= {point_gate_mps:g} m/s (what today's gate lets through; motion throw: a real throw's mistimed window):", "", *head,
           *map(_line, sorted((r for r in other if r["peak_mps"] >= point_gate_mps), key=lambda r: -r["high_mps"])),
           ""]
    throws = [r for r in rows if r["truth_mps"] is not None and r["truth_mps"] >= MIN_THROW_MPS]
    # A window inside a truth throw segment that missed its release by > 0.5 s (a mistimed throw,
    # blind2 6205 308.9 s) is a real throw read wrong: no speed gate should drop it, so it is not
    # what the gate is measured against.
    kept_today = [r for r in other if r["peak_mps"] >= point_gate_mps and r["motion"] != "throw"]
    lo_point = min(throws, key=lambda r: r["peak_mps"])
    hi_point = max(kept_today, key=lambda r: r["peak_mps"]) if kept_today else None
    lo_high = min((r for r in throws if r["peak_mps"] >= point_gate_mps), key=lambda r: r["high_mps"])
    hi_high = max(kept_today, key=lambda r: r["high_mps"]) if kept_today else None
    out.append("| rule | lowest throw >= 12 m/s | highest non-throw window (not a mistimed throw) | margin m/s |")
    out.append("|---|---|---|---|")
    for name, lo, hi, key in (("point gate on peak_speed_mps", lo_point, hi_point, "peak_mps"),
                              (f"floor on peak_speed_high_mps (peak >= {point_gate_mps:g} kept)", lo_high, hi_high,
                               "high_mps")):
        hi_v = hi[key] if hi else float("nan")
        out.append(f"| {name} | {lo[key]:.2f} ({lo['gen']} {lo['seed']} {lo['release_s']:.1f} s, truth "
                   f"{lo['truth_mps']:.2f}) | {hi_v:.2f}" + (f" ({hi['gen']} {hi['seed']} {hi['release_s']:.1f} s, "
                                                             f"{hi['motion']})" if hi else "")
                   + f" | {lo[key] - hi_v:.2f} |")
    n_throws = {g: sum(1 for r in throws if r["gen"] == g) for g in sorted({r["gen"] for r in throws})}
    out.append("")
    out.append("Throws >= 12 m/s found per generator (any speed read): " +
               ", ".join(f"{g} {n}" for g, n in n_throws.items()))
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--own", default="0,1,2")
    ap.add_argument("--blind", default="0,1,2")
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--blind2", type=Path, nargs="*", default=[], help="blind2 session directories")
    ap.add_argument("--point-gate", type=float, default=9.0, help="today's point gate (m/s)")
    ap.add_argument("--json", type=Path, help="also write every window's row here")
    args = ap.parse_args(argv)
    rows: list[dict] = []
    for gen, seeds in (("own", args.own), ("blind", args.blind)):
        for seed in filter(None, seeds.split(",")):
            rows += generator_rows(gen, int(seed), args.minutes)
    for d in args.blind2:
        for csv in sorted(d.glob("*.csv")):
            rows += blind2_rows(csv)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    print(report(rows, args.point_gate))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
