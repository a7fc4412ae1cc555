"""Measured properties of the generated sessions, seeds 0-9 (the README's table).

    PYTHONPATH=bench .venv/bin/python -m moladis_bench.sessions.blind.measure [--minutes 20]

Every figure is measured here from the session: speeds and angles from the closed-form pose on a
0.1 ms grid (not read back from the generator's own truth numbers), clipping from the recorded
counts, stillness from the true signals inside the truth's still intervals."""

from __future__ import annotations

import argparse
import time
from collections import Counter

import numpy as np

from .body import true_signals, velocity
from .session import generate_session


def _rng(values, fmt="{:.1f}") -> str:
    if not len(values):
        return "-"
    lo, hi = min(values), max(values)
    return fmt.format(lo) if lo == hi else f"{fmt.format(lo)}–{fmt.format(hi)}"


def measure_seed(seed: int, minutes: float) -> dict:
    hand = "left" if seed % 2 else "right"
    t0 = time.process_time()
    s = generate_session(seed=seed, minutes=minutes, hand=hand)
    cpu_s = time.process_time() - t0
    body, rec = s.body, s.recording
    t_rec = rec.time_us * 1e-6
    peaks, errs, launch, height, radius, load, clip, gyro_peak, nyq = [], [], [], [], [], [], [], [], []
    turn_speed, windup_speed, delivery_s = [], [], []
    for tr in s.truth.throws:
        t = np.arange(tr["release_s"] - 0.4, tr["release_s"] + 0.4, 1e-4)
        vel = velocity(body, t)
        speed = np.linalg.norm(vel, axis=1)
        i = int(np.argmax(speed))
        peaks.append(speed[i])
        errs.append(abs(speed[i] / tr["requested_speed_mps"] - 1) * 100)
        launch.append(np.degrees(np.arctan2(vel[i, 2], np.hypot(vel[i, 0], vel[i, 1]))))
        pos, _ = body.pose(t[i:i + 1])
        height.append(pos[0, 2])
        radius.append(tr["release_radius_m"])
        tf = np.arange(tr["windup_start_s"] - 1, tr["rest_start_s"] + 1, 1 / (476 * 8))
        sig = true_signals(body, tf)
        load.append(np.abs(sig.specific_force_g).max())
        gyro_peak.append(np.abs(sig.gyro_dps).max())
        freq = np.fft.rfftfreq(len(tf), tf[1] - tf[0])
        x = (sig.specific_force_g - sig.specific_force_g.mean(0)) * np.hanning(len(tf))[:, None]
        e = (np.abs(np.fft.rfft(x, axis=0)) ** 2).sum(1)
        nyq.append(e[freq > 238].sum() / e.sum())
        sel = (t_rec >= tr["windup_start_s"]) & (t_rec <= tr["rest_start_s"])
        clip.append(int(rec.accel_clipped[sel].sum()))
        delivery_s.append(tr["release_s"] - tr["delivery_start_s"])
        in_fine = (tf >= tr["windup_start_s"]) & (tf < (tr["turn_start_s"] or tr["delivery_start_s"]))
        windup_speed.append(sig.speed_mps[in_fine].max())
        if tr["turn_start_s"] is not None:
            in_turn = (tf >= tr["turn_start_s"] + 0.3) & (tf < tr["delivery_start_s"])
            turn_speed.append(sig.speed_mps[in_turn].max())
    releases = np.array([tr["release_s"] for tr in s.truth.throws])
    gaps_min = np.diff(releases) / 60
    kinds = Counter(a["kind"] for a in s.truth.activities)
    walk_m = sum(a.get("distance_m", 0.0) for a in s.truth.activities)
    other_load, other_rate = [], []
    for a in s.truth.activities:
        if a["kind"] in ("throw", "stand_still") or a["end_s"] - a["start_s"] < 0.1:
            continue
        ta = np.arange(a["start_s"], a["end_s"], 1 / 476)
        sig = true_signals(body, ta)
        other_load.append(np.linalg.norm(sig.specific_force_g, axis=1).max())
        other_rate.append(np.linalg.norm(sig.gyro_dps, axis=1).max())
    still_rate = []
    for st in s.truth.stills:
        ts = np.arange(st["start_s"], st["end_s"], 1 / 476)
        still_rate.append(np.linalg.norm(true_signals(body, ts).gyro_dps, axis=1).max())
    kinds_count = Counter(tr["kind"] for tr in s.truth.throws)
    return {
        "seed": seed, "hand": hand, "min": s.duration_s / 60, "samples": len(rec.time_us),
        "throws": f"{kinds_count['rotational']}+{kinds_count['standing']}",
        "peak": _rng(peaks), "err": max(errs) if errs else 0.0, "launch": _rng(launch),
        "height": _rng(height, "{:.2f}"), "radius": _rng(radius, "{:.2f}"),
        "load": _rng(load, "{:.0f}"), "clip": _rng(clip, "{:.0f}"),
        "gyro": _rng(gyro_peak, "{:.0f}"), "gap": _rng(gaps_min, "{:.1f}"),
        "walk": walk_m, "pick": kinds["pick_up"], "shake": kinds["shake_out"],
        "talk": kinds["talk"], "sit": kinds["sit"], "dry": kinds["dry_swings"],
        "stills": len(s.truth.stills), "still_s": sum(x["end_s"] - x["start_s"] for x in s.truth.stills),
        "still_dps": max(still_rate) if still_rate else 0.0,
        "nyq": max(nyq) if nyq else 0.0, "cpu": cpu_s,
        "gyro_clip": int(rec.gyro_clipped.sum()),
        "windup": _rng(windup_speed), "turn": _rng(turn_speed), "deliv": _rng(delivery_s, "{:.2f}"),
        "other_g": max(other_load) if other_load else 0.0,
        "other_dps": max(other_rate) if other_rate else 0.0,
    }


COLUMNS = [
    ("seed", "seed", "{}"), ("hand", "hand", "{}"), ("min", "minutes", "{:.1f}"),
    ("throws", "throws rot+stand", "{}"), ("peak", "peak speed m/s", "{}"),
    ("err", "max peak error %", "{:.2f}"), ("launch", "launch °", "{}"),
    ("height", "release height m", "{}"), ("radius", "release radius m", "{}"),
    ("load", "peak true axis load g", "{}"), ("clip", "clipped samples per throw", "{}"),
    ("gyro", "peak true axis rate dps", "{}"), ("gyro_clip", "gyro clipped samples", "{}"),
    ("windup", "wind-up peak speed m/s", "{}"), ("turn", "turn peak speed m/s", "{}"),
    ("deliv", "power position to release s", "{}"),
    ("gap", "release-to-release min", "{}"), ("walk", "walked m", "{:.0f}"),
    ("pick", "pick-ups", "{}"), ("shake", "shake-outs", "{}"), ("talk", "talks", "{}"),
    ("sit", "sits", "{}"), ("dry", "dry swings", "{}"), ("stills", "still intervals", "{}"),
    ("still_s", "still s", "{:.0f}"), ("still_dps", "max true rate in stills dps", "{:.2f}"),
    ("other_g", "max true norm of f between throws g", "{:.1f}"),
    ("other_dps", "max true norm of rate between throws dps", "{:.0f}"),
    ("nyq", "max energy above 238 Hz (throws)", "{:.1e}"), ("cpu", "CPU s", "{:.0f}"),
]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--seeds", type=int, default=10)
    args = ap.parse_args(argv)
    rows = [measure_seed(seed, args.minutes) for seed in range(args.seeds)]
    print(f"Sessions of {args.minutes:g} minutes, throws drawn (20-40 per hour), LSM9DS1, "
          "odd seeds left-handed.\n")
    print("| " + " | ".join(title for _, title, _ in COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for row in rows:
        print("| " + " | ".join(fmt.format(row[key]) for key, _, fmt in COLUMNS) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
