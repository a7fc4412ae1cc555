"""Motion segments: throws and everything an athlete does between throws.

Each segment starts and ends in the neutral pose (arm hanging, at rest), so segments join with
continuous position, velocity and acceleration. Angles in degrees in the code below are turned
into radians once (`D`). All randomness comes from the caller's seeded generator.
"""

from __future__ import annotations

import numpy as np

from .kinematics import FINE_HZ, NEUTRAL, Athlete, Track, mirror_left, pose

STEER_EVERY = 5  # the speed that steers a throw to its target is sampled at 2 kHz (targeting only)


def peak_speed(track: Track, ath: Athlete, heading0: float) -> float:
    """Approximate peak wrist speed (m/s) on a 2 kHz subset: only used to aim at a target speed;
    the truth is computed on the full grid afterwards."""
    idx = np.arange(0, len(track.t_s), STEER_EVERY)
    sub = Track(track.t_s[idx], {k: v[idx] for k, v in track.ch.items()}, track.body_m[idx],
                track.offset_m[idx])
    p, r = pose(sub, ath, heading0, np.zeros(3))
    if ath.handed == "left":
        p, r = mirror_left(p, r)
    v = np.gradient(p, STEER_EVERY / FINE_HZ, axis=0)
    return float(np.linalg.norm(v, axis=1).max())

D = np.pi / 180.0


def smoother(u: np.ndarray) -> np.ndarray:
    """Quintic 0->1 with zero slope and curvature at both ends (minimum-jerk shape)."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * u * (10 - 15 * u + 6 * u * u)


def keyframes(t: np.ndarray, times: list[float], values: list[float]) -> np.ndarray:
    """Minimum-jerk moves between keyframes (at rest at each); held outside."""
    out = np.full_like(t, values[0], dtype=float)
    for (t0, v0), (t1, v1) in zip(zip(times, values), zip(times[1:], values[1:])):
        if t1 <= t0:
            continue
        out = np.where(t >= t0, v0 + (v1 - v0) * smoother((t - t0) / (t1 - t0)), out)
    return out


def envelope(t: np.ndarray, t0: float, t1: float, ramp_s: float) -> np.ndarray:
    """1 inside [t0, t1], smooth ramps of ramp_s at both ends, 0 outside."""
    return smoother((t - t0) / ramp_s) * smoother((t1 - t) / ramp_s)


def new_track(duration_s: float) -> Track:
    n = int(round(duration_s * FINE_HZ)) + 1
    t = np.arange(n) / FINE_HZ
    ch = {k: np.full(n, v) for k, v in NEUTRAL.items()}
    return Track(t, ch, np.zeros((n, 3)), np.zeros((n, 3)))


def integrate(rate: np.ndarray) -> np.ndarray:
    dt = 1.0 / FINE_HZ
    return np.concatenate([[0.0], np.cumsum((rate[1:] + rate[:-1]) * dt / 2)])


# ---------------------------------------------------------------- throws


def _throw_track(rng: np.random.Generator, kind: str, w_pk: float, plan: dict) -> tuple[Track, float]:
    """A throw with the heading rate peaking at w_pk (rad/s) at the release; returns the track and
    the designed release time. `plan` holds the random choices so a re-scaled w_pk keeps them."""
    p = plan
    t_raise0 = p["still0"]
    t_swing0 = t_raise0 + 0.8
    # Preliminary swings: heading keyframes back (-), forward (+), ..., ending wound up at -A_w.
    sw_times, sw_vals = [t_swing0], [0.0]
    for i, (amp, dur) in enumerate(p["swings"]):
        sw_times.append(sw_times[-1] + dur)
        sw_vals.append(-amp if i % 2 == 0 else amp * 0.6)
    t_turn0 = sw_times[-1]
    wound = sw_vals[-1]
    tau = 0.25
    if kind == "turn":
        theta = p["revs"] * 2 * np.pi
        t_ramp = 0.4
        w_mid = min(p["q"] * w_pk, 0.85 * w_pk)
        t_turn = (theta - (w_pk - w_mid) * tau / 2) / w_mid + t_ramp / 2
        t_turn = float(np.clip(t_turn, 1.1, 1.8))
    else:
        t_turn = p["t_del"]
    t_rel = t_turn0 + t_turn
    w_ft = p["ft_angle"]
    t_ft = p["t_ft"]
    pw = max(2.0, w_pk * t_ft / w_ft - 1.0)
    t_ft_end = t_rel + t_ft
    t_steady_end = t_ft_end + p["steady"]
    t_end = t_steady_end + 0.9 + 0.3
    tr = new_track(t_end)
    t = tr.t_s
    rate = np.zeros_like(t)
    for (a0, a1), (b0, b1) in zip(zip(sw_times, sw_times[1:]), zip(sw_vals, sw_vals[1:])):
        u = (t - a0) / (a1 - a0)
        inside = (u >= 0) & (u < 1)
        rate += np.where(inside, (b1 - b0) / (a1 - a0) * 30 * u**2 * (1 - u) ** 2, 0.0)
    lt = t - t_turn0
    if kind == "turn":
        # The clipped duration fixes the cruise rate: theta = w_mid (T - ramp/2 - tau/2) + w_pk tau/2.
        w_mid = (theta - w_pk * tau / 2) / (t_turn - t_ramp / 2 - tau / 2)
        w_mid = float(np.clip(w_mid, 0.2 * w_pk, 0.85 * w_pk))
        turn = w_mid * smoother(lt / t_ramp) + (w_pk - w_mid) * smoother((lt - (t_turn - tau)) / tau)
    else:
        turn = w_pk * smoother(lt / t_turn)
    rate += np.where((lt >= 0) & (t < t_rel), turn, 0.0)
    uf = (t - t_rel) / t_ft
    rate += np.where((uf >= 0) & (uf < 1), w_pk * (1 - np.clip(uf, 0, 1)) ** pw, 0.0)
    tr.ch["heading"] = integrate(rate)
    # Arm: raised holding the discus, trailing behind in the swings and the turn, rising to the
    # release, wrapping across the front in the follow-through, then back to hanging.
    # The arm's own whip (h forward, a up) is one move centred on the release, so its rate adds
    # to the body's at the release instant and the wrist speed peaks there.
    half = 0.12
    k_t = [t_raise0, t_swing0, t_turn0, t_rel - half, t_rel + half, t_ft_end, t_steady_end,
           t_steady_end + 0.9]
    n_h, n_a, n_e = NEUTRAL["h"], NEUTRAL["a"], NEUTRAL["e"]
    tr.ch["h"] = keyframes(t, k_t, [n_h, -20 * D, p["trail"], p["trail"] - 10 * D,
                                    p["trail"] - 10 * D + p["whip"], 35 * D, 10 * D, n_h])
    k_a = [t_raise0, t_swing0, t_turn0, t_turn0 + 0.5 * t_turn, t_rel + 0.05, t_ft_end,
           t_steady_end, t_steady_end + 0.9]
    tr.ch["a"] = keyframes(t, k_a, [n_a, 80 * D, 80 * D, p["low"], 90 * D + p["rise"], 60 * D,
                                    30 * D, n_a])
    tr.ch["e"] = keyframes(t, k_t, [n_e, 15 * D, 15 * D, 12 * D, 8 * D, 45 * D, 30 * D, n_e])
    tr.ch["roll"] = keyframes(t, k_t, [0.0, -25 * D, -25 * D, -30 * D, -5 * D, 30 * D, 10 * D, 0.0])
    tr.ch["pitch"] = keyframes(t, k_t, [0.0, 0.1, 0.2, 0.15, 0.05, 0.25, 0.05, 0.0])
    if kind == "turn":  # the body travels across the ring and stops at the delivery
        tr.body_m[:, 0] = p["travel"] * smoother(lt / t_turn)
    if p["hop"]:
        for k in range(2):
            c0 = t_ft_end + 0.05 + 0.35 * k
            bump = np.clip((t - c0) / 0.3, 0, 1)
            tr.body_m[:, 2] += p["hop_m"] * np.where((t >= c0) & (t < c0 + 0.3),
                                                     np.sin(np.pi * bump) ** 2, 0.0)
    return tr, t_rel


def throw(rng: np.random.Generator, ath: Athlete, kind: str, speed_mps: float,
          heading0: float) -> tuple[Track, dict]:
    """A throw whose ground-frame wrist speed peaks at speed_mps (the designed release)."""
    n_sw = int(rng.integers(1, 4)) if kind == "turn" else 1
    swings = []
    for _ in range(n_sw):
        amp = rng.uniform(90, 130) * D
        v_sw = rng.uniform(5.0, 8.0)
        dur = float(np.clip(1.875 * 0.95 * 1.6 * amp / v_sw, 0.6, 1.2))
        swings.append((amp, dur))
    if n_sw % 2 == 0:  # always end wound up (an odd keyframe count)
        swings.append((rng.uniform(90, 130) * D, rng.uniform(0.6, 1.2)))
    plan = {
        "still0": rng.uniform(0.3, 1.0), "swings": swings, "revs": rng.uniform(1.5, 1.75),
        "q": rng.uniform(0.35, 0.65), "t_del": rng.uniform(0.4, 0.6),
        "ft_angle": rng.uniform(90, 270) * D, "t_ft": rng.uniform(0.3, 0.8),
        "steady": rng.uniform(0.5, 2.0), "trail": rng.uniform(-50, -30) * D,
        "low": rng.uniform(70, 80) * D, "rise": rng.uniform(10, 30) * D,
        "travel": rng.uniform(1.8, 2.2), "hop": bool(rng.random() < 0.5),
        "hop_m": rng.uniform(0.05, 0.12), "whip": rng.uniform(15, 30) * D,
    }
    w_pk = speed_mps / 1.0
    for _ in range(3):  # rescale the peak rate until the simulated peak hits the target
        tr, t_rel = _throw_track(rng, kind, w_pk, plan)
        w_pk *= speed_mps / peak_speed(tr, ath, heading0)
    tr, t_rel = _throw_track(rng, kind, w_pk, plan)
    info = {"kind": kind, "designed_release_local_s": t_rel, "peak_heading_rate_dps": np.degrees(w_pk)}
    return tr, info


# ---------------------------------------------------------------- between throws


def still(rng: np.random.Generator, duration_s: float) -> Track:
    return new_track(duration_s)


def walk(rng: np.random.Generator, distance_m: float, jog: bool = False) -> Track:
    f_step = rng.uniform(2.6, 3.0) if jog else rng.uniform(1.6, 2.0)
    speed = f_step * (rng.uniform(1.0, 1.2) if jog else rng.uniform(0.65, 0.8))
    turn = rng.uniform(-180, 180) * D
    t_turn = 1.2
    ramp = 1.0
    t_walk = distance_m / speed + ramp
    dur = t_turn + t_walk + 0.5
    tr = new_track(dur)
    t = tr.t_s
    tr.ch["heading"] = keyframes(t, [0.2, t_turn], [0.0, turn])
    env = envelope(t, t_turn, t_turn + t_walk, ramp)
    # Feet travel along the new heading (in the segment-start frame).
    dist = integrate(speed * env)
    tr.body_m[:, 0] = dist * np.cos(turn)
    tr.body_m[:, 1] = dist * np.sin(turn)
    tw = t - t_turn
    bob = (0.05 if jog else 0.025) * rng.uniform(0.8, 1.2)
    tr.offset_m[:, 2] = bob * env * np.sin(2 * np.pi * f_step * tw)
    tr.offset_m[:, 1] = 0.01 * env * np.sin(np.pi * f_step * tw)
    swing = (rng.uniform(30, 45) if jog else rng.uniform(15, 28)) * D
    tr.ch["f"] = swing * env * np.sin(np.pi * f_step * tw)
    if jog:
        tr.ch["e"] = NEUTRAL["e"] + 70 * D * smoother(t / 1.0) * smoother((dur - t) / 1.0)
    return tr


def pick_up(rng: np.random.Generator) -> Track:
    hold = rng.uniform(0.5, 1.5)
    tr = new_track(2.4 + hold + 0.4)
    t = tr.t_s
    k = [0.2, 1.2, 1.2 + hold, 2.4 + hold]
    tr.ch["pitch"] = keyframes(t, k, [0.0, rng.uniform(60, 80) * D, rng.uniform(60, 80) * D, 0.0])
    tr.ch["f"] = keyframes(t, k, [0.0, 25 * D, 20 * D, 0.0])
    tr.body_m[:, 2] = keyframes(t, k, [0.0, -0.25, -0.25, 0.0])
    return tr


GESTURE_EXTENDED: list[float] = []  # how much each squeezed gesture segment was lengthened (s)


def gestures(rng: np.random.Generator, duration_s: float) -> Track:
    times, vals = [0.2], [dict(NEUTRAL)]
    while times[-1] < duration_s - 2.0:
        if rng.random() < 0.3:  # a pause, arm where it is or back down
            times.append(times[-1] + rng.uniform(0.5, 2.0))
            vals.append(dict(vals[-1]) if rng.random() < 0.5 else dict(NEUTRAL))
            continue
        new = {"heading": vals[-1]["heading"], "pitch": 0.0,
               "h": rng.uniform(-20, 60) * D, "a": rng.uniform(10, 80) * D,
               "f": rng.uniform(0, 70) * D, "e": rng.uniform(20, 110) * D,
               "roll": rng.uniform(-70, 70) * D}
        # A wave lasts long enough that the summed joint rates peak at 250-450 dps (brief: arm
        # waves up to ~300-500 dps, 1-2 g): a minimum-jerk move peaks at 1.875 x its mean rate.
        span = np.sqrt(sum((new[k] - vals[-1][k]) ** 2 for k in ("h", "a", "f", "e", "roll")))
        limit = rng.uniform(200, 350) * D
        times.append(times[-1] + max(0.6, 1.875 * span / limit))
        vals.append(new)
    # The arm goes back to hanging at the same rate limit as any wave. (Fixed after the first
    # results: this move used to end at duration_s - 0.2 whatever time was left, and a move
    # squeezed into tens of ms gave an 18 g / 1270 dps spike in blind2-6210.)
    span = np.sqrt(sum((NEUTRAL[k] - vals[-1][k]) ** 2 for k in ("h", "a", "f", "e", "roll")))
    need = max(0.6, 1.875 * span / (300 * D))
    if times[-1] + need > duration_s - 0.2:
        GESTURE_EXTENDED.append(times[-1] + need + 0.2 - duration_s)
        duration_s = times[-1] + need + 0.2
    times.append(duration_s - 0.2)
    vals.append(dict(NEUTRAL))
    tr = new_track(duration_s)
    t = tr.t_s
    for key in ("h", "a", "f", "e", "roll"):
        tr.ch[key] = keyframes(t, times, [v[key] for v in vals])
    return tr


def shake_out(rng: np.random.Generator) -> Track:
    dur = rng.uniform(2.0, 5.0)
    freq = rng.uniform(5.0, 9.0)
    rate_dps = rng.uniform(400, 800)
    accel_g = rng.uniform(2.0, 4.0)
    tr = new_track(dur + 1.4)
    t = tr.t_s
    tr.ch["a"] = keyframes(t, [0.2, 0.7, dur + 0.7, dur + 1.2], [NEUTRAL["a"], 25 * D, 25 * D, NEUTRAL["a"]])
    env = envelope(t, 0.7, dur + 0.7, 0.3)
    wt = 2 * np.pi * freq * (t - 0.7)
    tr.ch["roll"] = env * (rate_dps * D / (2 * np.pi * freq)) * np.sin(wt)
    amp_m = accel_g * 9.80665 / (2 * np.pi * freq) ** 2
    tr.offset_m[:, 0] = env * amp_m * 0.8 * np.sin(wt + 0.5)
    tr.offset_m[:, 1] = env * amp_m * 0.6 * np.sin(wt)
    return tr


def practice_swings(rng: np.random.Generator, ath: Athlete, heading0: float) -> tuple[Track, float]:
    """The wind-up alone, no turn; the hardest reach 8-11 m/s. Returns the track and the speed it
    was aimed at (the truth JSON records the simulated peak of every segment)."""
    n = int(rng.integers(1, 4))
    target = rng.uniform(8.0, 11.0) if rng.random() < 0.5 else rng.uniform(4.0, 8.0)
    amps = [rng.uniform(90, 130) * D for _ in range(2 * n)]
    scale = 1.0
    for _ in range(3):
        tr = _swing_track(amps, scale)
        scale *= target / peak_speed(tr, ath, heading0)
    tr = _swing_track(amps, scale)
    return tr, target


def _swing_track(amps: list[float], rate_scale: float) -> Track:
    durs = [max(0.25, 1.875 * 1.6 * a / (6.0 * rate_scale)) for a in amps]
    times = [1.0]
    vals = [0.0]
    for i, (amp, dur) in enumerate(zip(amps, durs)):
        times.append(times[-1] + dur)
        vals.append(-amp if i % 2 == 0 else amp * 0.6)
    times.append(times[-1] + 1.0)
    vals.append(0.0)
    tr = new_track(times[-1] + 1.2)
    t = tr.t_s
    tr.ch["heading"] = keyframes(t, times, vals)
    k = [0.2, 1.0, times[-2], times[-1] + 0.8]
    tr.ch["a"] = keyframes(t, k, [NEUTRAL["a"], 80 * D, 80 * D, NEUTRAL["a"]])
    tr.ch["h"] = keyframes(t, k, [0.0, -25 * D, -25 * D, 0.0])
    tr.ch["pitch"] = keyframes(t, k, [0.0, 0.15, 0.15, 0.0])
    return tr


def sit_down(rng: np.random.Generator) -> Track:
    seated = rng.uniform(10, 60)
    tr = new_track(seated + 4.0)
    t = tr.t_s
    k = [0.3, 1.8, 1.8 + seated, 3.5 + seated]
    tr.body_m[:, 2] = keyframes(t, k, [0.0, -0.5, -0.5, 0.0])
    tr.ch["pitch"] = keyframes(t, [0.3, 1.0, 1.8, 1.8 + seated, 2.6 + seated, 3.5 + seated],
                               [0.0, 0.5, 0.1, 0.1, 0.5, 0.0])
    tr.ch["f"] = keyframes(t, k, [0.0, 40 * D, 40 * D, 0.0])
    tr.ch["e"] = keyframes(t, k, [NEUTRAL["e"], 60 * D, 60 * D, NEUTRAL["e"]])
    return tr


def drink(rng: np.random.Generator) -> Track:
    hold = rng.uniform(2.0, 4.0)
    tr = new_track(hold + 3.0)
    t = tr.t_s
    k = [0.2, 1.2, 1.2 + hold, 2.4 + hold]
    tr.ch["f"] = keyframes(t, [0.2, 1.2, 1.2 + hold / 2, 1.2 + hold, 2.4 + hold],
                           [0.0, 50 * D, 75 * D, 70 * D, 0.0])
    tr.ch["e"] = keyframes(t, k, [NEUTRAL["e"], 120 * D, 125 * D, NEUTRAL["e"]])
    tr.ch["roll"] = keyframes(t, k, [0.0, 60 * D, 60 * D, 0.0])
    tr.ch["pitch"] = keyframes(t, k, [0.0, -0.15, -0.2, 0.0])
    return tr


def stretch(rng: np.random.Generator) -> Track:
    hold = rng.uniform(3.0, 8.0)
    tr = new_track(hold + 3.0)
    t = tr.t_s
    k = [0.2, 1.4, 1.4 + hold, 2.7 + hold]
    tr.ch["a"] = keyframes(t, k, [NEUTRAL["a"], rng.uniform(160, 175) * D, 170 * D, NEUTRAL["a"]])
    tr.ch["h"] = keyframes(t, k, [0.0, 20 * D, 30 * D, 0.0])
    tr.ch["e"] = keyframes(t, k, [NEUTRAL["e"], 20 * D, 60 * D, NEUTRAL["e"]])
    return tr
