"""What the detector and the pipeline see in each window of a blind2 session (round 7 diagnosis).

    .venv/bin/python bench/blind2/analysis/windows.py SESSION.csv [--all] [--around T]

For every window the detector cuts (speed gate applied or not): the window, the turn core that
armed it, the still it opens in (or reversed), whether a still closed it, the pipeline's peak and
where it lands relative to the core, its flags and clipped axes, and the truth segment the
reported release falls in (kind, true peak wrist speed), from SESSION.truth.json. With --all,
windows under the speed gate are printed too; --around T prints only windows within 10 s of T.
Also prints, per window, the core's integrated turn (|sum of the gyro vector| over the core, in
degrees: the rotation a steady axis would give) and the largest 0.2 s vector-mean rate.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from moladis.detect import DEFAULT_SETTINGS, accepts, detect_windows, window_samples
from moladis.detect.features import compute_features
from moladis.kinematics import process_imu, read_capture_csv


def segment_at(segments: list[dict], time_s: float) -> dict | None:
    for s in segments:
        if s["start_s"] <= time_s < s["end_s"]:
            return s
    return None


def core_turn_deg(samples, a: int, b: int) -> float:
    t = samples.time_s
    dt = np.diff(t[a:b + 2])
    w = samples.gyro_dps[a:b + 1]
    return float(np.linalg.norm((w * dt[:, None]).sum(axis=0)))


def _last_still_before(still: np.ndarray, k: int, min_n: int) -> tuple[int, int] | None:
    j = k - 1
    while j >= 0:
        if still[j]:
            end = j
            while j >= 0 and still[j]:
                j -= 1
            if end - j >= min_n:
                return j + 1, end
        j -= 1
    return None


def describe(csv: Path, show_all: bool, around: float | None) -> list[dict]:
    samples = read_capture_csv(str(csv))
    truth_path = csv.with_name(csv.name.replace(".csv", ".truth.json"))
    truth = json.loads(truth_path.read_text()) if truth_path.exists() else {"segments": [], "throws": []}
    s = DEFAULT_SETTINGS
    f = compute_features(samples.accel_g, samples.gyro_dps, s)
    t = samples.time_s
    rows = []
    for w in detect_windows(samples, s):
        if around is not None and not (t[w.start] - 10 <= around <= t[w.end] + 10):
            continue
        r = process_imu(window_samples(samples, w, reverse=w.reversed))
        k = w.start + (w.end - w.start - r.peak_index if w.reversed else r.peak_index)
        accepted = accepts(r, s)
        if not accepted and not show_all:
            continue
        seg = segment_at(truth["segments"], float(t[k]))
        near = [th for th in truth["throws"] if abs(th["release_s"] - t[k]) <= 2.0]
        speed_fwd = np.asarray(r.speed_mps)[::-1] if w.reversed else np.asarray(r.speed_mps)
        # The last detector still of >= open_min_n before the core (whether in reach or not),
        # and the first still after the core (any length): why a window is reversed / timed out.
        before = _last_still_before(f.still, w.core_start, s.open_min_n)
        after = int(np.argmax(f.still[w.core_end:])) + w.core_end if f.still[w.core_end:].any() else None
        row = {
            "window_s": [round(float(t[w.start]), 3), round(float(t[w.end]), 3)],
            "core_s": [round(float(t[w.core_start]), 3), round(float(t[w.core_end]), 3)],
            "core_len_s": round(float(t[w.core_end] - t[w.core_start]), 3),
            "core_turn_deg": round(core_turn_deg(samples, w.core_start, w.core_end), 1),
            "core_max_box_dps": round(float(f.turn_dps[w.core_start:w.core_end + 1].max()), 1),
            "opening_still_s": None if w.opening_still is None else
            [round(float(t[w.opening_still[0]]), 3), round(float(t[w.opening_still[1]]), 3)],
            "reversed": w.reversed, "closed_by_still": w.closed_by_still,
            "release_s": round(float(t[k]), 3),
            "release_minus_core_end_s": round(float(t[k] - t[w.core_end]), 3),
            "peak_mps": round(r.peak_speed_mps, 2),
            "interval": [round(r.peak_speed_low_mps, 2), round(r.peak_speed_high_mps, 2)],
            "flags": list(r.flags), "clipped_axes": r.clipped_axes,
            "anchor_to_peak_s": round(r.anchor_to_peak_s, 3),
            "max_accel_g": round(float(np.abs(samples.accel_g[w.start:w.end + 1]).max()), 2),
            "max_gyro_dps": round(float(np.abs(samples.gyro_dps[w.start:w.end + 1]).max()), 1),
            "accepted": accepted,
            "last_still_before_core_s": None if before is None else
            [round(float(t[before[0]]), 3), round(float(t[before[1]]), 3)],
            "first_still_after_core_s": None if after is None else round(float(t[after]), 3),
            "truth_segment": None if seg is None else {
                "kind": seg["kind"], "s": [seg["start_s"], seg["end_s"]],
                "peak_wrist_mps": seg["peak_wrist_speed_mps"], "peak_accel_g": seg["peak_accel_g"]},
            "truth_throws_within_2s": [{"release_s": th["release_s"], "peak_mps": th["peak_speed_mps"],
                                        "peak_accel_g": th["peak_accel_g"],
                                        "kind": th["kind"]} for th in near],
        }
        # What-if (diagnosis only, not the detector): the speed peak searched only within one box
        # (0.2 s) either side of the core's fastest box, the delivery's whip.
        kb = w.core_start + int(np.argmax(f.turn_dps[w.core_start:w.core_end + 1]))
        lo_b, hi_b = max(w.start, kb - s.turn_box_n), min(w.end, kb + s.turn_box_n)
        seg_speed = speed_fwd[lo_b - w.start:hi_b - w.start + 1]
        kw = lo_b + int(np.argmax(seg_speed))
        row["whip_bounded"] = {"release_s": round(float(t[kw]), 3), "peak_mps": round(float(seg_speed.max()), 2)}
        if near:
            th = near[0]
            j = int(np.argmin(np.abs(t[w.start:w.end + 1] - th["release_s"])))
            row["pipeline_speed_at_truth_release_mps"] = round(float(speed_fwd[j]), 2)
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", type=Path)
    ap.add_argument("--all", action="store_true", help="also the windows under the speed gate")
    ap.add_argument("--around", type=float, help="only windows within 10 s of this session time")
    ap.add_argument("--brief", action="store_true", help="one short line a window instead of JSON")
    args = ap.parse_args(argv)
    for r in describe(args.csv, args.all, args.around):
        if not args.brief:
            print(json.dumps(r))
            continue
        ts = r["truth_segment"] or {}
        near = " ".join(f"truth {t['kind']} {t['release_s']:.3f} s {t['peak_mps']:.2f} m/s"
                        for t in r["truth_throws_within_2s"])
        print(f"{'acc' if r['accepted'] else 'rej'} win {r['window_s'][0]:.3f}-{r['window_s'][1]:.3f} "
              f"core {r['core_s'][0]:.3f}+{r['core_len_s']:.2f}s {r['core_turn_deg']:.0f}deg "
              f"box<={r['core_max_box_dps']:.0f}dps {'REV' if r['reversed'] else 'fwd'} "
              f"{'still-closed' if r['closed_by_still'] else 'TIMEOUT'} rel {r['release_s']:.3f} "
              f"({r['release_minus_core_end_s']:+.2f} s from core end) peak {r['peak_mps']:.2f} "
              f"[{r['interval'][0]:.1f},{r['interval'][1]:.1f}] ax{r['clipped_axes']} "
              f"anchor->peak {r['anchor_to_peak_s']:.2f}s {','.join(r['flags'])} "
              f"still<-{r['last_still_before_core_s']} still->{r['first_still_after_core_s']} | in {ts.get('kind')} "
              f"(true peak {ts.get('peak_wrist_mps')}) {near} "
              f"speed@truth {r.get('pipeline_speed_at_truth_release_mps', '-')} "
              f"whip-bounded peak {r['whip_bounded']['peak_mps']} at {r['whip_bounded']['release_s']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
