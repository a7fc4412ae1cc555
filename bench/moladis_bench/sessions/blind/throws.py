"""A discus throw: stance, wind-up swings, (for a rotational throw) a 1.25-turn rotation across
the ring with the arm trailing, the delivery, the follow-through and the reverse.

Right-handed thrower (the mirror is taken in body.py): the athlete rotates anticlockwise seen
from above, throwing towards +x. At release the hand is at the athlete's right side, moving
along +x, at a launch angle set by tilting the hand's path (body.DeliveryPlane). The delivery's
rates are scaled, and the plane's tilt adjusted, until the true peak hand speed and the launch
angle at that instant match what was asked for (within 0.2 % and 0.3 degrees).
"""

from __future__ import annotations

import math

import numpy as np

from .activities import ready, swing_moves
from .body import DeliveryPlane, true_signals, velocity
from .builder import DEG, SessionBuilder

RING_BACK_X_M = -0.75  # where the rotation axis starts (ring radius 1.25 m)
RING_FRONT_X_M = 0.35  # stance of a standing throw
EVAL_STEP_S = 2.5e-4
DEBUG = False
EL_GAIN_CAP = 1.6  # rad: the arm's elevation swing about release (low point 90 deg below it)


def stance_position(rotational: bool) -> tuple[float, float]:
    return (RING_BACK_X_M, 0.0) if rotational else (RING_FRONT_X_M, 0.0)


def _delivery(sb: SessionBuilder, p: dict, k: float, el_gain: float, psi_rel: float,
              t_rel: float) -> None:
    """The turn's rate and the terms from the power position on; `k` scales the delivery: the
    trunk's extra rate as
    k^1.5, the arm's sweep rate as k^0.5 (a slower thrower's arm still whips through in a
    quarter of a second or so)."""
    ch = sb.body.ch
    t_p = p["t_power"]
    # A slow thrower (k < 1) also turns slower: the turn's rate scales as sqrt(k).
    w1 = p["turn_rate"] * min(1.0, k) ** 0.5
    if w1:
        ch["yaw"].ramp(p["t_unwind"], w1, 0.1)
    w2 = k**1.5 * p["delivery_rate"]
    ch["yaw"].ramp(t_p, w2, 0.05)
    ch["yaw"].ramp(t_rel + p["decel_delay"], -(w1 + w2), p["decel_sigma"])
    # The arm catches up with the trunk and wraps across the body.
    ch["arm_az"].move_to(t_rel + p["arm_lead"] / k**0.5, p["arm_end"] * DEG, p["arm_sigma"] / k**0.5)
    ch["arm_az"].step(t_rel + 0.28, p["wrap_deg"] * DEG, 0.1)
    ch["hip_z"].step(t_rel - 0.06, p["leg_drive_m"], 0.06)  # the legs extend into the throw
    ch["bend"].move_to(t_rel - 0.1, p["bend_release"] * DEG, 0.08)
    ch["arm_el"].move_to(t_rel + 0.1, (p["el_release"] + p["el_after"]) * DEG, 0.08)
    # The reverse: the athlete steps through, the arm comes down, the axis returns to the feet.
    # (Part of the calibrated build: the tails of these moves reach back to the release.)
    x, y = sb.position()
    ch["bx"].move_to(t_rel + 0.35, x + p["fwd_m"], 0.15)
    ch["hip_z"].step(t_rel + 0.25, -p["dip_m"], 0.1)
    ch["yaw"].step(t_rel + 0.6, p["yaw_reverse_deg"] * DEG, 0.2)
    ch["arm_el"].move_to(t_rel + 0.45, p["el_reverse"] * DEG, 0.15)
    t_down = t_rel + p["down_delay_s"]
    sb.hang(t_down, p["down_sigma"])
    x, y = sb.position()
    yaw = sb.value("yaw")
    back = -(p["shoulder_off"] - sb.athlete.shoulder_half_width_m)
    ch["bx"].move_to(t_down, x + back * -math.sin(yaw), 0.25)
    ch["by"].move_to(t_down, y + back * math.cos(yaw), 0.25)
    sb.body.planes.append(DeliveryPlane(t_on=t_rel - 0.2, s_on=0.04, t_off=t_rel + 0.22,
                                        s_off=0.06, psi_release=psi_rel,
                                        el_release=p["el_release"] * DEG, el_gain=el_gain))


def _measure(sb: SessionBuilder, t_from: float, t_to: float) -> dict:
    """Peak of the true hand speed in [t_from, t_to): time, speed, launch angle, azimuth."""
    t = np.arange(t_from, t_to, EVAL_STEP_S)
    vel = velocity(sb.body, t)
    speed = np.linalg.norm(vel, axis=1)
    i = int(np.argmax(speed))
    v = vel[i]
    ch = sb.body.ch
    ti = np.array([t[i]])
    psi = float(ch["yaw"](ti)[0] + ch["arm_az"](ti)[0])
    vy = -v[1] if sb.athlete.left_handed else v[1]  # in the right-handed frame
    return {"t_rel": float(t[i]), "speed": float(speed[i]), "psi": psi,
            "direction": math.atan2(vy, v[0]),
            "launch_deg": math.degrees(math.atan2(v[2], math.hypot(v[0], v[1]))),
            "edge": i in (0, len(t) - 1)}


def _build(sb: SessionBuilder, *, rotational: bool, speed_mps: float, launch_deg: float,
           still_before_s: float, n_swings: int, swing_speed_mps: float, heading_off: float,
           k: float, el_gain: float) -> dict:
    """One attempt at the throw from the stance on, facing `heading_off` off the nominal."""
    r = sb.rng
    a = sb.athlete
    ch = sb.body.ch
    t0 = sb.t
    heading0 = (math.pi if rotational else -math.pi / 2) + heading_off
    sb.face(t0 + 0.4, 0.25, heading0)
    heading = sb.value("yaw")
    t_ready = ready(sb, t0 + 0.2)
    # The rotation axis moves to the pivot foot (the left for a right-hander): the throwing
    # shoulder ends 0.4-0.6 m from it, so the hand runs 1.0-1.2 m from the axis at release.
    radius_m = r.uniform(1.0, 1.2)
    shoulder_off = radius_m - 0.97 * a.arm_len_m
    shift = shoulder_off - a.shoulder_half_width_m
    left = (-math.sin(heading), math.cos(heading))
    x0, y0 = sb.position()
    ch["shoulder_off"].move_to(t_ready - 0.5, shoulder_off, 0.2)
    ch["bx"].move_to(t_ready - 0.5, x0 + shift * left[0], 0.2)
    ch["by"].move_to(t_ready - 0.5, y0 + shift * left[1], 0.2)
    t_start = t_ready + 0.3
    if still_before_s > 0:
        still_from = max(t_ready, sb.settled_after())
        t_start = still_from + still_before_s
        sb.sway(still_from, t_start)
        sb.still(still_from, t_start, "stance")
    else:  # settling the grip and feet right up to the first swing: no still
        ch["pronation"].step(t_ready - 0.1, r.uniform(-15, 15) * DEG, 0.15)
        ch["bend"].step(t_ready, r.uniform(3, 10) * DEG, 0.2)
    t_first, t_last, s_sw = swing_moves(sb, heading, n_swings, swing_speed_mps, t_start)
    windup_start = t_first - 2.5 * s_sw
    p = {"arm_end": r.uniform(25, 40), "wrap_deg": r.uniform(10, 30), "arm_sigma": 0.12,
         "arm_lead": r.uniform(-0.03, 0.0), "decel_delay": r.uniform(0.08, 0.16),
         "decel_sigma": r.uniform(0.08, 0.12), "leg_drive_m": r.uniform(0.03, 0.08),
         "bend_release": r.uniform(-5, 5), "el_after": r.uniform(15, 30),
         "el_release": r.uniform(-10, 5), "fwd_m": r.uniform(0.2, 0.5),
         "dip_m": r.uniform(0.04, 0.1), "yaw_reverse_deg": r.uniform(10, 40),
         "el_reverse": r.uniform(-60, -35), "down_delay_s": 0.9 + r.uniform(0.0, 1.4),
         "down_sigma": r.uniform(0.2, 0.35), "shoulder_off": shoulder_off}
    if rotational:
        turn_s = r.uniform(1.2, 1.6)
        t_unwind = t_last + 2.0 * s_sw
        turn_start = t_unwind - 2.0 * 0.1
        turn_deg = r.uniform(440, 500)
        p["t_power"] = t_unwind + turn_s
        p["turn_rate"] = turn_deg * DEG / turn_s
        p["delivery_rate"] = r.uniform(3.0, 5.0)
        p["t_unwind"] = t_unwind
        ch["arm_az"].move_to(t_unwind + 0.3, r.uniform(-165, -150) * DEG, 0.15)  # trailing
        ch["arm_el"].move_to(t_unwind + 0.3, r.uniform(-25, -10) * DEG, 0.15)
        dist = r.uniform(1.4, 1.9)  # across the ring, towards +x
        ch["bx"].rate_pulse(t_unwind + 0.35, 0.12, p["t_power"], 0.08,
                            dist / (p["t_power"] - t_unwind - 0.35))
        ch["hip_z"].step(t_unwind + 0.4, -r.uniform(0.06, 0.14), 0.15)  # sitting into the turn
        ch["bend"].move_to(t_unwind + 0.4, r.uniform(5, 15) * DEG, 0.2)
    else:
        turn_s = 0.0
        turn_start = None
        p["t_power"] = t_last + 2.0 * s_sw
        p["turn_rate"] = 0.0
        p["delivery_rate"] = r.uniform(7.0, 10.0)
        ch["hip_z"].step(t_last, -r.uniform(0.06, 0.14), s_sw)  # knees bend in the wind-up
    t_rel = p["t_power"] + r.uniform(0.22, 0.3)  # the speed peaks some 0.07 s before this anchor
    mark = sb.body.mark()
    ti = np.array([t_rel])
    _delivery(sb, p, k, el_gain, 0.0, t_rel)  # a first build, for the hand's azimuth at release
    psi_rel = float(ch["yaw"](ti)[0] + ch["arm_az"](ti)[0])
    target_tan = math.tan(launch_deg * DEG)
    full = (p["t_power"] - 0.3, p["t_power"] + 0.9)
    window = full
    best = None  # (speed error, launch error, k, el_gain, psi_rel) of the closest attempt
    for it in range(30):
        sb.body.rollback(mark)
        _delivery(sb, p, k, el_gain, psi_rel, t_rel)
        m = _measure(sb, *window)
        if m["edge"]:
            window = full
            m = _measure(sb, *window)
        window = (m["t_rel"] - 0.05, m["t_rel"] + 0.05)
        speed_err = m["speed"] / speed_mps - 1.0
        launch_err = m["launch_deg"] - launch_deg
        # At the cap the arm cannot swing lower: keep the launch angle reached (reported).
        launch_ok = abs(launch_err) < 0.3 or (el_gain >= EL_GAIN_CAP and launch_err < 0)
        if abs(speed_err) < 0.002 and launch_ok and abs(m["psi"] - psi_rel) < 0.02:
            # The narrow window may hold only a local peak: the release is the global one.
            m_full = _measure(sb, *full)
            if abs(m_full["t_rel"] - m["t_rel"]) < 0.002:
                break
            m = m_full
            speed_err = m["speed"] / speed_mps - 1.0
            launch_err = m["launch_deg"] - launch_deg
            window = (m["t_rel"] - 0.05, m["t_rel"] + 0.05)
        if best is None or (abs(speed_err), abs(launch_err)) < best[:2]:
            best = (abs(speed_err), abs(launch_err), k, el_gain, psi_rel)
        if DEBUG:
            print(f"  it {it}: k {k:.4f} gain {el_gain:.4f} speed {m['speed']:.3f} "
                  f"launch {m['launch_deg']:.2f} psi {m['psi']:.4f}/{psi_rel:.4f}")
        damp = 1.0 if it < 10 else 0.5  # the speed and the angle pull on each other
        k *= (speed_mps / m["speed"]) ** damp
        if m["launch_deg"] > 1.0:
            el_gain *= (target_tan / math.tan(m["launch_deg"] * DEG)) ** damp
        else:
            el_gain *= 1.5
        el_gain = min(el_gain, EL_GAIN_CAP)
        psi_rel = m["psi"]
    else:
        # No attempt met every tolerance: rebuild the closest one; its speed must still be
        # within 0.5 % (the angle reached is what the truth reports).
        _, _, k, el_gain, psi_rel = best
        sb.body.rollback(mark)
        _delivery(sb, p, k, el_gain, psi_rel, t_rel)
        m = _measure(sb, *full)
        if abs(m["speed"] / speed_mps - 1.0) > 0.005:
            raise RuntimeError(f"throw at {t0:.1f} s did not reach {speed_mps:.2f} m/s at "
                               f"{launch_deg:.1f} deg: got {m['speed']:.2f} m/s at "
                               f"{m['launch_deg']:.1f} deg")
    return {"m": m, "it": it, "k": k, "el_gain": el_gain, "windup_start": windup_start,
            "turn_start": turn_start, "turn_s": turn_s, "p": p, "shoulder_off": shoulder_off}


def throw(sb: SessionBuilder, *, rotational: bool, speed_mps: float, launch_deg: float,
          still_before_s: float, n_swings: int, swing_speed_mps: float) -> dict:
    """Adds one throw at the cursor (the athlete already stands at the stance position) and
    returns its ground truth; the cursor ends where the athlete is at rest again."""
    r = sb.rng
    a = sb.athlete
    ch = sb.body.ch
    # The same draws for every attempt: the attempts differ only in the facing direction
    # (turned until the release goes along +x, into the sector) and the delivery's scale.
    seed_local = int(r.integers(2**62))
    mark0 = sb.body.mark()
    n_stills = len(sb.truth.stills)
    heading_off, k, el_gain = 0.0, 1.0, 1.0
    for _ in range(6):
        sb.body.rollback(mark0)
        del sb.truth.stills[n_stills:]
        sb.rng = np.random.default_rng(seed_local)
        try:
            b = _build(sb, rotational=rotational, speed_mps=speed_mps, launch_deg=launch_deg,
                       still_before_s=still_before_s, n_swings=n_swings,
                       swing_speed_mps=swing_speed_mps, heading_off=heading_off, k=k,
                       el_gain=el_gain)
        finally:
            sb.rng = r
        k, el_gain = b["k"], b["el_gain"]
        if abs(b["m"]["direction"]) < 3 * DEG:
            break
        heading_off -= b["m"]["direction"]
    m, it, p = b["m"], b["it"], b["p"]
    windup_start, turn_start, turn_s = b["windup_start"], b["turn_start"], b["turn_s"]
    shoulder_off = b["shoulder_off"]
    rest_start = sb.settled_after()
    t_after = np.arange(m["t_rel"] - 1.0, rest_start, EVAL_STEP_S)
    sig = true_signals(sb.body, t_after)
    speed = sig.speed_mps
    i = int(np.argmin(np.abs(t_after - m["t_rel"])))
    below = np.nonzero(speed[i:] < 1.0)[0]
    ti = np.array([m["t_rel"]])
    hip = np.array([sb.body.ch["bx"](ti), sb.body.ch["by"](ti)]).ravel()
    pos = sig.position_m[i] * (np.array([1, -1, 1]) if a.left_handed else 1)
    truth = {
        "kind": "rotational" if rotational else "standing",
        "hand": "left" if a.left_handed else "right",
        "windup_start_s": round(windup_start, 4),
        "turn_start_s": None if turn_start is None else round(turn_start, 4),
        "delivery_start_s": round(p["t_power"], 4),
        "release_s": round(m["t_rel"], 5),
        "follow_through_end_s": round(float(sig.time_s[i + below[0]]), 4) if len(below) else None,
        "rest_start_s": round(rest_start, 4),
        "requested_speed_mps": round(speed_mps, 4),
        "peak_speed_mps": round(m["speed"], 4),
        "launch_angle_deg": round(m["launch_deg"], 2),
        "release_height_m": round(float(sig.position_m[i, 2]), 3),
        "release_radius_m": round(float(math.hypot(pos[0] - hip[0], pos[1] - hip[1])), 3),
        "turn_duration_s": round(turn_s, 3) if rotational else None,
        "windup_swings": n_swings,
        "still_before_s": round(still_before_s, 3),
        "peak_specific_force_g": round(float(np.linalg.norm(sig.specific_force_g, axis=1).max()), 2),
        "peak_gyro_dps": round(float(np.linalg.norm(sig.gyro_dps, axis=1).max()), 1),
        "calibration_iterations": it + 1,
    }
    sb.truth.throws.append(truth)
    sb.activity("throw", windup_start, rest_start, index=len(sb.truth.throws) - 1)
    sb.t = rest_start
    return truth
