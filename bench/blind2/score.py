"""Score `moladis detect` and `moladis-devsim --continuous` on blind2 sessions against their truth.

    .venv/bin/python bench/blind2/score.py SESSIONS_DIR [--devsim build/firmware/moladis-devsim]

A detection matches a truth throw when its release is within +-0.5 s (nearest first, one each).
Everything else it reports is a false detection, charged to the motion segment that holds its
release. Targets (issue 20): no throw >= 12 m/s missed, <= 1 false detection per 30 min of
non-throw motion, median release error <= 30 ms; device and Python agree (same throws, release
within one sample, peak within 1 %).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
MATCH_S = 0.5
ODR_HZ = 476.0


def run_python(csv: Path, extra: list[str] = ()) -> list[dict]:
    out = subprocess.run([str(ROOT / ".venv/bin/moladis"), "detect", str(csv), *extra], check=True,
                         capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def run_device(devsim: Path, csv: Path, extra: list[str] = ()) -> list[dict]:
    out = subprocess.run([str(devsim), "--continuous", str(csv), "--sensor", "lsm9ds1_16g", *extra],
                         check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip().startswith("{")]


def match(truth: list[dict], dets: list[dict]) -> tuple[dict[int, int], list[int]]:
    """truth index -> detection index, and the detections left over (false)."""
    pairs = sorted((abs(d["release_s"] - t["release_s"]), i, j)
                   for i, t in enumerate(truth) for j, d in enumerate(dets)
                   if abs(d["release_s"] - t["release_s"]) <= MATCH_S)
    got: dict[int, int] = {}
    used: set[int] = set()
    for _, i, j in pairs:
        if i not in got and j not in used:
            got[i] = j
            used.add(j)
    return got, [j for j in range(len(dets)) if j not in used]


def segment_at(segments: list[dict], time_s: float) -> dict:
    for s in segments:
        if s["start_s"] <= time_s < s["end_s"]:
            return s
    return segments[-1]


def pct(x: list[float], q: float) -> float:
    return float(np.percentile(x, q)) if x else float("nan")


def score_sessions(sessions_dir: Path, devsim: Path, detect_args: list[str] = ()) -> dict:
    rows: list[dict] = []      # one per truth throw
    false: list[dict] = []     # one per false detection
    agree = {"sessions": 0, "same_throws": 0, "release_1_sample": 0, "peak_1pct": 0, "pairs": 0,
             "disagreements": []}
    non_throw_min = 0.0
    motions: dict[str, list[dict]] = {}
    for truth_path in sorted(sessions_dir.glob("*.truth.json")):
        truth = json.loads(truth_path.read_text())
        csv = truth_path.with_name(truth_path.name.replace(".truth.json", ".csv"))
        name = csv.stem
        non_throw_min += truth["non_throw_minutes"]
        for seg in truth["segments"]:
            motions.setdefault(seg["kind"], []).append(seg)
        py = run_python(csv, detect_args)
        dev = run_device(devsim, csv, detect_args)
        for label, dets in (("python", py), ("device", dev)):
            got, extra = match(truth["throws"], dets)
            for i, t in enumerate(truth["throws"]):
                if label == "python":
                    rows.append({"session": name, **t})
                row = next(r for r in rows if r["session"] == name and r["release_s"] == t["release_s"])
                if i in got:
                    d = dets[got[i]]
                    row[label] = {"release_err_ms": 1000 * (d["release_s"] - t["release_s"]),
                                  "peak_err_pct": 100 * (d["peak_speed_mps"] / t["peak_speed_mps"] - 1),
                                  "covered": d["peak_speed_low_mps"] <= t["peak_speed_mps"]
                                  <= d["peak_speed_high_mps"], "det": d}
                else:
                    row[label] = None
            for j in extra:
                seg = segment_at(truth["segments"], dets[j]["release_s"])
                false.append({"session": name, "detector": label, "release_s": dets[j]["release_s"],
                              "peak_speed_mps": dets[j]["peak_speed_mps"], "motion": seg["kind"],
                              "motion_peak_wrist_mps": seg["peak_wrist_speed_mps"]})
        # Device vs Python: the same set of throws, release within a sample, peak within 1 %.
        agree["sessions"] += 1
        got, extra = match(py, dev)
        same = len(got) == len(py) == len(dev)
        agree["same_throws"] += int(same)
        for i, j in got.items():
            agree["pairs"] += 1
            dr = abs(py[i]["release_s"] - dev[j]["release_s"])
            dp = abs(dev[j]["peak_speed_mps"] / py[i]["peak_speed_mps"] - 1)
            ok_r, ok_p = dr <= 1.0 / ODR_HZ * 1.02, dp <= 0.01
            agree["release_1_sample"] += int(ok_r)
            agree["peak_1pct"] += int(ok_p)
            if not (ok_r and ok_p):
                agree["disagreements"].append(f"{name} t={py[i]['release_s']:.3f}: release "
                                              f"{1000 * dr:.1f} ms, peak {100 * dp:.2f} %")
        if not same:
            agree["disagreements"].append(f"{name}: python {len(py)} throws, device {len(dev)}, "
                                          f"matched {len(got)}")
        print(f"{name}: {len(truth['throws'])} throws, python {len(py)} detections, "
              f"device {len(dev)}", file=sys.stderr, flush=True)
    return {"rows": rows, "false": false, "agree": agree, "non_throw_min": non_throw_min,
            "motions": motions}


def group_line(name: str, rows: list[dict], label: str) -> str:
    found = [r[label] for r in rows if r[label] is not None]
    rel = [abs(f["release_err_ms"]) for f in found]
    pk = [abs(f["peak_err_pct"]) for f in found]
    cov = sum(f["covered"] for f in found)
    return (f"| {name} | {label} | {len(rows)} | {len(found)} | {len(rows) - len(found)} | "
            f"{pct(rel, 50):.1f} | {pct(rel, 90):.1f} | {max(rel, default=float('nan')):.1f} | "
            f"{pct(pk, 50):.2f} | {pct(pk, 90):.2f} | {max(pk, default=float('nan')):.2f} | "
            f"{cov}/{len(found)} |")


def report(result: dict) -> str:
    rows, false, agree = result["rows"], result["false"], result["agree"]
    groups = [("all", rows),
              ("turn", [r for r in rows if r["kind"] == "turn"]),
              ("standing", [r for r in rows if r["kind"] == "standing"]),
              ("right-handed", [r for r in rows if r["handedness"] == "right"]),
              ("left-handed", [r for r in rows if r["handedness"] == "left"]),
              ("clipped", [r for r in rows if r["clipped"]]),
              ("not clipped", [r for r in rows if not r["clipped"]]),
              ("12-18 m/s", [r for r in rows if r["peak_speed_mps"] < 18]),
              ("18-26 m/s", [r for r in rows if r["peak_speed_mps"] >= 18])]
    out = ["| group | detector | throws | found | missed | release err median ms | p90 | max | "
           "peak err median % | p90 | max | interval covers truth |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, g in groups:
        if not g:
            continue
        for label in ("python", "device"):
            out.append(group_line(name, g, label))
    out.append("")
    out.append("| motion (truth segments) | count | minutes | max wrist speed m/s | max axis accel g "
               "(unclipped) | max axis gyro dps | python false detections |")
    out.append("|---|---|---|---|---|---|---|")
    for kind, segs in sorted(result["motions"].items()):
        n_false = sum(1 for x in false if x["detector"] == "python" and x["motion"] == kind)
        out.append(f"| {kind} | {len(segs)} | {sum(s['end_s'] - s['start_s'] for s in segs) / 60:.1f} | "
                   f"{max(s['peak_wrist_speed_mps'] for s in segs):.1f} | "
                   f"{max(s['peak_accel_g'] for s in segs):.1f} | "
                   f"{max(s['peak_gyro_dps'] for s in segs):.0f} | {n_false} |")
    out.append("")
    minutes = result["non_throw_min"]
    out.append(f"Non-throw motion: {minutes:.1f} min.")
    for label in ("python", "device"):
        f = [x for x in false if x["detector"] == label]
        rate = len(f) / minutes * 30 if minutes else float("nan")
        slow = sum(1 for x in f if x["peak_speed_mps"] < 12.0)
        out.append(f"- {label}: {len(f)} false detections = {rate:.2f} per 30 min (target <= 1); "
                   f"{slow} of them report under 12 m/s")
    by_motion: dict[str, int] = {}
    for x in false:
        if x["detector"] == "python":
            by_motion[x["motion"]] = by_motion.get(x["motion"], 0) + 1
    if by_motion:
        out.append("- python false detections by motion: " +
                   ", ".join(f"{k} {v}" for k, v in sorted(by_motion.items())))
    out.append("")
    out.append("Misses (truth throws no detection matched within +-0.5 s):")
    for r in rows:
        for label in ("python", "device"):
            if r[label] is None:
                out.append(f"- {label}: {r['session']} release {r['release_s']:.3f} s, {r['kind']}, "
                           f"{r['handedness']}, {r['peak_speed_mps']:.1f} m/s, peak accel "
                           f"{r['peak_accel_g']:.0f} g, gyro {r['peak_gyro_dps']:.0f} dps")
    out.append("")
    out.append("False detections:")
    for x in false:
        out.append(f"- {x['detector']}: {x['session']} release {x['release_s']:.3f} s, reported "
                   f"{x['peak_speed_mps']:.1f} m/s, during {x['motion']} (wrist peak "
                   f"{x['motion_peak_wrist_mps']:.1f} m/s)")
    out.append("")
    out.append("Intervals that miss the truth (python):")
    for r in rows:
        f = r["python"]
        if f is not None and not f["covered"]:
            d = f["det"]
            out.append(f"- {r['session']} {r['release_s']:.3f} s {r['kind']} truth "
                       f"{r['peak_speed_mps']:.2f} m/s, reported {d['peak_speed_mps']:.2f} "
                       f"[{d['peak_speed_low_mps']:.2f}, {d['peak_speed_high_mps']:.2f}] flags "
                       f"{','.join(d.get('flags', []))}")
    out.append("")
    out.append(f"Device vs Python: {agree['same_throws']}/{agree['sessions']} sessions with the same "
               f"throws; {agree['release_1_sample']}/{agree['pairs']} releases within one sample; "
               f"{agree['peak_1pct']}/{agree['pairs']} peaks within 1 %")
    for d in agree["disagreements"]:
        out.append(f"- {d}")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sessions_dir", type=Path)
    ap.add_argument("--devsim", type=Path, default=ROOT / "build/firmware/moladis-devsim")
    ap.add_argument("--json", type=Path, help="also write the per-throw rows here")
    ap.add_argument("--no-reach-defer", action="store_true",
                    help="both with round 9's reach cut instead of the deferred choice (moladis detect "
                    "--no-reach-defer, moladis-devsim --continuous --no-reach-defer)")
    args = ap.parse_args(argv)
    if not args.devsim.exists():
        print(f"expected the device simulator at {args.devsim}, found nothing: build it with "
              "cmake --build build/firmware --target moladis-devsim", file=sys.stderr)
        return 2
    result = score_sessions(args.sessions_dir, args.devsim,
                            ["--no-reach-defer"] if args.no_reach_defer else [])
    print(report(result))
    if args.json:
        for r in result["rows"]:
            for label in ("python", "device"):
                if r[label] is not None:
                    r[label] = {k: v for k, v in r[label].items() if k != "det"}
        args.json.write_text(json.dumps(result, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
