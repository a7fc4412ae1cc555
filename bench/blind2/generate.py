"""Blind training-session generator (round 6): one wristband = one athlete, capture CSV + truth JSON.

    .venv/bin/python bench/blind2/generate.py OUT_DIR --sessions 12 --minutes 10 --seed 6200

Session k uses seed `seed + k`. Each session is a sequence of motion segments (motions.py) joined
at rest in the neutral pose; each segment is differentiated on a 10 kHz grid (kinematics.py) and
sampled at the IMU's jittered 476 Hz instants; then the sensor model: strap rotation, gravity,
bias (gyro: constant plus a random walk), noise, quantisation to the LSM9DS1's counts and
clipping at +-16 g / +-2000 dps.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    __package__ = "blind2"

from blind2 import motions as mo  # noqa: E402
from blind2.kinematics import Athlete, Ideal, euler_xyz, ideal_signals  # noqa: E402

ODR_HZ = 476.0
ACCEL_LSB_G = 0.000732   # LSM9DS1 +-16 g
GYRO_LSB_DPS = 0.070     # LSM9DS1 +-2000 dps
ACCEL_CLIP_COUNTS = int(16.0 / ACCEL_LSB_G)
GYRO_CLIP_COUNTS = int(round(2000.0 / GYRO_LSB_DPS))
ACCEL_NOISE_G = 0.003
GYRO_NOISE_DPS = 0.1
GYRO_WALK_DPS_PER_RTS = 0.02


@dataclass
class Segment:
    kind: str
    track: mo.Track
    info: dict


def make_athlete(rng: np.random.Generator) -> Athlete:
    handed = "left" if rng.random() < 0.35 else "right"
    radius = rng.uniform(0.8, 1.15)       # wrist's distance from the turning axis at the delivery
    half = rng.uniform(0.17, 0.22)
    arm = radius - half
    strap = euler_xyz(*(rng.uniform(-30, 30, 3) * mo.D))
    if rng.random() < 0.25:  # the device worn the other way round (flipped about the forearm)
        strap = euler_xyz(np.pi, 0.0, 0.0) @ strap
    return Athlete(handed, arm * 0.52, arm * 0.48, half, rng.uniform(1.35, 1.55), strap)


def between_throws(rng: np.random.Generator, ath: Athlete, heading: float, budget_s: float,
                   first: bool) -> list[Segment]:
    """Roughly budget_s of what happens between two throws, in a plausible order."""
    segs: list[Segment] = []
    if not first:
        d = rng.uniform(20, 60)
        jog = rng.random() < 0.12
        segs.append(Segment("jog" if jog else "walk", mo.walk(rng, d, jog), {"distance_m": d}))
        segs.append(Segment("pick_up", mo.pick_up(rng), {}))
        d2 = rng.uniform(20, 60)
        segs.append(Segment("walk", mo.walk(rng, d2), {"distance_m": d2}))
    options = ["gestures", "shake_out", "practice_swings", "still", "sit_down", "drink", "stretch"]
    weights = np.array([0.22, 0.2, 0.2, 0.16, 0.06, 0.08, 0.08])
    used, others = 0.0, 0
    while used < budget_s or others < 2:  # besides walking, at least two other things each gap
        kind = options[int(rng.choice(len(options), p=weights / weights.sum()))]
        info: dict = {}
        if kind == "gestures":
            tr = mo.gestures(rng, rng.uniform(8, 30))
        elif kind == "shake_out":
            tr = mo.shake_out(rng)
        elif kind == "practice_swings":
            tr, peak = mo.practice_swings(rng, ath, heading)
            info["peak_speed_mps"] = round(float(peak), 3)
        elif kind == "still":
            tr = mo.still(rng, rng.uniform(3, 20))
        elif kind == "sit_down":
            tr = mo.sit_down(rng)
        elif kind == "drink":
            tr = mo.drink(rng)
        else:
            tr = mo.stretch(rng)
        segs.append(Segment(kind, tr, info))
        used += len(tr.t_s) / mo.FINE_HZ
        others += 1
    segs.append(Segment("still", mo.still(rng, rng.uniform(2.0, 6.0)), {}))  # at the back of the ring
    return segs


def session_plan(rng: np.random.Generator, ath: Athlete, minutes: float) -> list[Segment]:
    level = rng.uniform(15.0, 25.0)  # the athlete's usual full-throw speed, m/s
    # Brief: 20-40 throws in 30-60 min with several athletes sharing the ring, so one athlete
    # throws every 45 s to 3 min; the walks out and back take 30-90 s of each gap.
    n_throws = max(3, int(round(minutes * rng.uniform(0.45, 0.8))))
    gap_s = minutes * 60.0 / n_throws - 6.0
    segs: list[Segment] = [Segment("still", mo.still(rng, rng.uniform(3.0, 6.0)), {})]
    heading = 0.0
    for i in range(n_throws):
        segs += between_throws(rng, ath, heading, rng.uniform(0.3, 0.7) * gap_s, i == 0)
        kind = "standing" if rng.random() < 0.3 else "turn"
        if kind == "turn":
            speed = float(np.clip(level + rng.normal(0, 1.5), 12.0, 26.0))
        else:
            speed = float(np.clip(0.72 * level + rng.normal(0, 1.0), 12.0, 18.0))
        tr, info = mo.throw(rng, ath, kind, speed, heading)
        info["target_speed_mps"] = speed
        segs.append(Segment("throw", tr, info))
    segs.append(Segment("still", mo.still(rng, rng.uniform(4.0, 8.0)), {}))
    return segs


def sample_times(rng: np.random.Generator, duration_s: float) -> np.ndarray:
    n = int(duration_s * ODR_HZ * 1.02) + 10
    dt = (1.0 / ODR_HZ) * (1.0 + rng.uniform(-0.01, 0.01, n))
    t = np.concatenate([[0.0], np.cumsum(dt)])
    return t[t < duration_s]


def _resample(t_fine: np.ndarray, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(t, t_fine, values[:, j]) for j in range(values.shape[1])], -1)


def synthesize(segs: list[Segment], ath: Athlete, rng: np.random.Generator):
    """Ideal sensor signals at the IMU instants plus the truth of every segment."""
    durations = [s.track.t_s[-1] for s in segs]
    total = float(np.sum(durations))
    t = sample_times(rng, total)
    accel = np.zeros((len(t), 3))
    gyro = np.zeros((len(t), 3))
    truth_throws, truth_segments = [], []
    heading, body, start = 0.0, np.zeros(3), 0.0
    for s in segs:
        ideal: Ideal = ideal_signals(s.track, ath, heading, body)
        end = start + s.track.t_s[-1]
        sel = (t >= start) & (t < end)
        accel[sel] = _resample(s.track.t_s + start, ideal.accel_sensor_g, t[sel])
        gyro[sel] = _resample(s.track.t_s + start, ideal.gyro_sensor_dps, t[sel])
        speed = np.linalg.norm(ideal.v_world_mps, axis=1)
        seg = {"kind": s.kind, "start_s": round(start, 4), "end_s": round(end, 4),
               "peak_wrist_speed_mps": round(float(speed.max()), 3),
               "peak_accel_g": round(float(np.abs(ideal.accel_sensor_g).max()), 2),
               "peak_gyro_dps": round(float(np.abs(ideal.gyro_sensor_dps).max()), 1)}
        seg.update({("throw_kind" if k == "kind" else k): v for k, v in s.info.items()
                    if k != "designed_release_local_s"})
        truth_segments.append(seg)
        if s.kind == "throw":
            k = int(np.argmax(speed))
            truth_throws.append({
                "release_s": round(start + float(s.track.t_s[k]), 5),
                "peak_speed_mps": round(float(speed[k]), 4),
                "kind": s.info["kind"], "handedness": ath.handed,
                "start_s": round(start, 4), "end_s": round(end, 4),
                "peak_accel_g": seg["peak_accel_g"], "peak_gyro_dps": seg["peak_gyro_dps"],
                "clipped": bool(np.abs(ideal.accel_sensor_g).max() >= 16.0
                                or np.abs(ideal.gyro_sensor_dps).max() >= 2000.0),
            })
        heading += float(s.track.ch["heading"][-1])
        body = body + _body_end(s, heading)
        start = end
    return t, accel, gyro, truth_throws, truth_segments


def _body_end(s: Segment, heading_after: float) -> np.ndarray:
    # The feet's displacement in the world frame (the segment's frame is its starting heading).
    h0 = heading_after - float(s.track.ch["heading"][-1])
    c, sn = np.cos(h0), np.sin(h0)
    d = s.track.body_m[-1]
    return np.array([c * d[0] - sn * d[1], sn * d[0] + c * d[1], d[2]])


def sensor_model(rng: np.random.Generator, t: np.ndarray, accel_g: np.ndarray, gyro_dps: np.ndarray):
    """Bias, noise, quantisation and clipping of an LSM9DS1 at +-16 g / +-2000 dps."""
    n = len(t)
    g_bias = rng.uniform(-3.0, 3.0, 3)
    dt = np.diff(t, prepend=t[0])
    walk = np.cumsum(rng.normal(0.0, 1.0, (n, 3)) * (GYRO_WALK_DPS_PER_RTS * np.sqrt(dt))[:, None], 0)
    a_bias = rng.uniform(-0.03, 0.03, 3)
    a = accel_g + a_bias + rng.normal(0.0, ACCEL_NOISE_G, (n, 3))
    w = gyro_dps + g_bias + walk + rng.normal(0.0, GYRO_NOISE_DPS, (n, 3))
    a_counts = np.clip(np.round(a / ACCEL_LSB_G), -ACCEL_CLIP_COUNTS, ACCEL_CLIP_COUNTS)
    w_counts = np.clip(np.round(w / GYRO_LSB_DPS), -GYRO_CLIP_COUNTS, GYRO_CLIP_COUNTS)
    return a_counts * ACCEL_LSB_G, w_counts * GYRO_LSB_DPS, {"gyro_bias_dps": g_bias.round(3).tolist(),
                                                            "accel_bias_g": a_bias.round(4).tolist()}


def write_session(out_dir: Path, name: str, seed: int, minutes: float) -> dict:
    rng = np.random.default_rng(seed)
    ath = make_athlete(rng)
    segs = session_plan(rng, ath, minutes)
    t, accel, gyro, throws, segments = synthesize(segs, ath, rng)
    a_meas, w_meas, bias = sensor_model(rng, t, accel, gyro)
    for th in throws:
        sel = (t >= th["start_s"]) & (t < th["end_s"])
        th["clipped"] = bool((np.abs(a_meas[sel]) >= ACCEL_CLIP_COUNTS * ACCEL_LSB_G).any()
                             or (np.abs(w_meas[sel]) >= GYRO_CLIP_COUNTS * GYRO_LSB_DPS).any())
    rows = np.column_stack([t, a_meas, w_meas])
    body = "\n".join(",".join(repr(v) for v in r) for r in rows.tolist())
    csv = out_dir / f"{name}.csv"
    csv.write_text("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n" + body + "\n", encoding="utf-8")
    non_throw_s = sum(s["end_s"] - s["start_s"] for s in segments if s["kind"] != "throw")
    truth = {"seed": seed, "handedness": ath.handed, "duration_s": round(float(t[-1]), 3),
             "non_throw_minutes": round(non_throw_s / 60.0, 3),
             "strap": np.round(ath.strap, 4).tolist(),
             "arm_m": round(ath.upper_arm_m + ath.forearm_m, 3), **bias,
             "throws": throws, "segments": segments}
    (out_dir / f"{name}.truth.json").write_text(json.dumps(truth, indent=1), encoding="utf-8")
    return truth


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir", type=Path)
    ap.add_argument("--sessions", type=int, default=12)
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=6200)
    args = ap.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    for k in range(args.sessions):
        seed = args.seed + k
        truth = write_session(args.out_dir, f"blind2-{seed}", seed, args.minutes)
        print(f"blind2-{seed}: {truth['handedness']}, {len(truth['throws'])} throws, "
              f"{truth['duration_s'] / 60:.1f} min, non-throw {truth['non_throw_minutes']:.1f} min",
              flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
