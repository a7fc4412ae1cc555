"""What an athlete does between throws. Each activity starts at the builder's cursor from
whatever posture the last one left, moves the channels smoothly, records its interval in the
ground truth and advances the cursor."""

from __future__ import annotations

import math

import numpy as np

from .builder import DEG, HANG_DEG, SessionBuilder


def stand(sb: SessionBuilder, duration_s: float, *, still: bool, posture: str = "standing") -> None:
    """Standing; `still` leaves only postural sway (a still interval), otherwise the athlete
    shifts weight, turns a little and moves the hanging arm now and then."""
    t0 = sb.t
    t1 = t0 + duration_s
    r = sb.rng
    if still:
        start = max(t0, sb.settled_after())
        sb.sway(start, t1)
        sb.still(start, t1, posture)
    else:
        t = t0 + r.uniform(0.3, 1.5)
        while t < t1 - 1.0:
            s = r.uniform(0.15, 0.4)
            which = r.integers(3)
            if which == 0:
                heading = sb.value("yaw") + r.uniform(-15, 15) * DEG
                sb.body.ch["yaw"].move_to(t, heading, s)
            elif which == 1:
                x, y = sb.position()
                sb.body.ch["bx"].move_to(t, x + r.uniform(-0.05, 0.05), s)
                sb.body.ch["by"].move_to(t, y + r.uniform(-0.05, 0.05), s)
            else:
                sb.pose_to(t, s, arm_el=HANG_DEG["arm_el"] + r.uniform(-8, 8),
                           elbow_flex=r.uniform(5, 40), pronation=r.uniform(-40, 40))
            t += r.uniform(0.8, 4.0)
        sb.pose_to(min(t, t1 - 0.8), 0.2, arm_el=HANG_DEG["arm_el"], elbow_flex=HANG_DEG["elbow_flex"])
    sb.activity("stand_still" if still else "stand", t0, t1)
    sb.t = t1


def walk_to(sb: SessionBuilder, x_m: float, y_m: float, speed_mps: float,
            kind: str = "walk") -> None:
    """Turn towards a point, walk there in a straight line with a natural arm swing, stop."""
    r = sb.rng
    t0 = sb.t
    x0, y0 = sb.position()
    dx, dy = x_m - x0, y_m - y0
    dist = math.hypot(dx, dy)
    if dist < 0.05:
        return
    heading = math.atan2(dy, dx)
    s_turn = r.uniform(0.25, 0.45)
    sb.hang(t0 + 0.4, 0.15)
    sb.face(t0 + 0.5, s_turn, heading)
    t_on = t0 + 0.5 + 2.5 * s_turn
    t_off = t_on + dist / speed_mps
    s_v = r.uniform(0.25, 0.4)
    ux, uy = dx / dist, dy / dist
    sb.body.ch["bx"].rate_pulse(t_on, s_v, t_off, s_v, speed_mps * ux)
    sb.body.ch["by"].rate_pulse(t_on, s_v, t_off, s_v, speed_mps * uy)
    # Gait: steps of 0.65-0.8 m; the hip rises and falls twice per stride, sways once, the arm
    # swings once per stride (forward with the opposite leg), the trunk counter-rotates.
    step_hz = speed_mps / r.uniform(0.65, 0.8)
    stride_hz = step_hz / 2
    if t_off - t_on > 1.0:
        ph = r.uniform(0, 2 * math.pi)
        ch = sb.body.ch
        ch["hip_z"].wave(t_on, t_off, s_v, r.uniform(0.015, 0.03), step_hz, ph)
        ch["hip_z"].wave(t_on, t_off, s_v, r.uniform(0.003, 0.008), 2 * step_hz, 2 * ph + 1.0)
        lat = r.uniform(0.01, 0.025)
        ch["bx"].wave(t_on, t_off, s_v, -uy * lat, stride_hz, ph / 2)
        ch["by"].wave(t_on, t_off, s_v, ux * lat, stride_hz, ph / 2)
        ch["yaw"].wave(t_on, t_off, s_v, r.uniform(2, 6) * DEG, stride_hz, ph / 2 + math.pi)
        swing = r.uniform(12, 28) * (speed_mps / 1.4)
        ch["arm_el"].wave(t_on, t_off, s_v, swing * DEG, stride_hz, ph / 2 + 0.3)
        ch["elbow_flex"].wave(t_on, t_off, s_v, r.uniform(3, 10) * DEG, stride_hz, ph / 2 + 0.6)
        ch["pronation"].wave(t_on, t_off, s_v, r.uniform(3, 10) * DEG, stride_hz, ph / 2 + 1.0)
    t_end = t_off + 3.0 * s_v
    sb.activity(kind, t0, t_end, distance_m=round(dist, 3), speed_mps=round(speed_mps, 3))
    sb.t = t_end


def pick_up(sb: SessionBuilder) -> None:
    """Bend (hips and knees) until the hand reaches the ground, grip, straighten."""
    r = sb.rng
    t0 = sb.t
    bend = r.uniform(55, 80)
    s = r.uniform(0.2, 0.32)
    t_down = t0 + 2.5 * s
    sb.pose_to(t_down, s, bend=bend, arm_az=r.uniform(-10, 10), arm_el=-(90 - bend) - r.uniform(0, 15),
               elbow_flex=r.uniform(5, 25), pronation=r.uniform(-60, 60))
    sb.body.ch["hip_z"].move_to(t_down, sb.athlete.hip_height_m - r.uniform(0.15, 0.35), s)
    t_up = t_down + 5 * s + r.uniform(0.3, 1.2)
    sb.hang(t_up, r.uniform(0.2, 0.32))
    t_end = t_up + 1.2
    sb.activity("pick_up", t0, t_end)
    sb.t = t_end


def shake_out(sb: SessionBuilder, duration_s: float) -> None:
    """Loosening the arm and wrist: fast small oscillations of the forearm, 3-7 Hz."""
    r = sb.rng
    t0 = sb.t
    raised = r.random() < 0.5
    s = 0.15
    if raised:
        sb.pose_to(t0 + 0.4, s, arm_el=r.uniform(-70, -40), elbow_flex=r.uniform(20, 60),
                   arm_az=r.uniform(-30, 10))
    on, off = t0 + 0.5, t0 + 0.5 + duration_s
    f = r.uniform(3.0, 7.0)
    ch = sb.body.ch
    ch["pronation"].wave(on, off, 0.1, r.uniform(10, 35) * DEG, f, r.uniform(0, 6.3))
    ch["elbow_flex"].wave(on, off, 0.1, r.uniform(3, 8) * DEG, f, r.uniform(0, 6.3))
    ch["arm_el"].wave(on, off, 0.1, r.uniform(2, 7) * DEG, f * r.uniform(0.5, 1.0), r.uniform(0, 6.3))
    ch["yaw"].wave(on, off, 0.1, r.uniform(1, 4) * DEG, f / 2, r.uniform(0, 6.3))
    sb.hang(off + 0.4, 0.2)
    t_end = off + 1.3
    sb.activity("shake_out", t0, t_end, frequency_hz=round(f, 2))
    sb.t = t_end


def talk(sb: SessionBuilder, duration_s: float) -> None:
    """Talking with gestures: the forearm raised and moved to new positions every half second
    to second and a half, sometimes held, the trunk turning to the listener."""
    r = sb.rng
    t0 = sb.t
    t1 = t0 + duration_s
    sb.face(t0 + 0.5, 0.3, sb.value("yaw") + r.uniform(-90, 90) * DEG)
    t = t0 + 1.0
    while t < t1 - 1.5:
        s = r.uniform(0.08, 0.25)
        if r.random() < 0.75:
            sb.pose_to(t, s, arm_az=r.uniform(-40, 50), arm_el=r.uniform(-80, -20),
                       elbow_flex=r.uniform(30, 110), pronation=r.uniform(-80, 80),
                       humeral=r.uniform(-40, 40))
        else:
            sb.pose_to(t, s, **HANG_DEG)
        t += max(5 * s, r.uniform(0.4, 1.5))
    sb.hang(t1 - 0.8, 0.15)
    sb.activity("talk", t0, t1)
    sb.t = t1


def sit(sb: SessionBuilder, duration_s: float) -> None:
    """Sitting down on a bench, resting the forearm on the thigh, getting up again."""
    r = sb.rng
    t0 = sb.t
    s = r.uniform(0.3, 0.45)
    t_down = t0 + 2.5 * s
    sb.pose_to(t_down - s, s, bend=r.uniform(20, 35))
    sb.body.ch["hip_z"].move_to(t_down, r.uniform(0.45, 0.52), s)
    sb.pose_to(t_down + 0.5, s, bend=r.uniform(0, 15), arm_el=r.uniform(-60, -40),
               elbow_flex=r.uniform(50, 80), arm_az=r.uniform(-10, 20))
    t_up = t0 + duration_s - 2.0
    rest_from = t_down + 0.5 + 4 * s
    if t_up - rest_from > 1.0:
        sb.sway(rest_from, t_up - 4 * s, amp_scale=0.5)
        sb.still(rest_from, t_up - 4 * s, "sitting")
    sb.pose_to(t_up - 0.4, s, bend=r.uniform(25, 40))
    sb.hang(t_up + 0.6, s)
    sb.activity("sit", t0, t0 + duration_s)
    sb.t = t0 + duration_s


def swing_moves(sb: SessionBuilder, heading_rad: float, n_swings: int, speed_mps: float,
                t_start: float) -> tuple[float, float, float]:
    """`n_swings` back-and-forth swings of the throwing arm about a stance facing heading_rad,
    beginning at t_start and ending with the arm swung back behind the trunk. The hand sweeps
    about 200 degrees round the body at up to `speed_mps`. Returns (centre of the first move,
    centre of the last back extreme, sigma)."""
    r = sb.rng
    a = sb.athlete
    trunk_back, trunk_front = r.uniform(45, 75), r.uniform(20, 45)
    arm_back, arm_front = r.uniform(-160, -140), r.uniform(-50, -25)
    sweep_rad = (trunk_back + trunk_front + arm_front - arm_back) * DEG
    radius = a.shoulder_half_width_m + a.arm_len_m * 0.95
    s = max(0.08, radius * sweep_rad * 0.399 / speed_mps)
    t_first = t = t_start + 2.5 * s
    extremes = ["back", "front"] * n_swings + ["back"]
    for i, which in enumerate(extremes):
        jitter = r.uniform(0.9, 1.1)
        if which == "back":
            sb.pose_to(t, s * jitter, yaw=(heading_rad / DEG) - trunk_back, arm_az=arm_back,
                       arm_el=r.uniform(-25, -10), humeral=-20.0, elbow_flex=r.uniform(8, 18),
                       pronation=-80.0, bend=r.uniform(5, 15))
        else:
            sb.pose_to(t, s * jitter, yaw=(heading_rad / DEG) + trunk_front, arm_az=arm_front,
                       arm_el=r.uniform(-30, -10), humeral=-20.0, elbow_flex=r.uniform(10, 30),
                       pronation=-80.0, bend=r.uniform(0, 10))
        if i < len(extremes) - 1:
            t += s * r.uniform(4.0, 5.5)
    return t_first, t, s


def ready(sb: SessionBuilder, t0: float) -> float:
    """From hanging to holding the discus at the side, ready to swing; returns when settled."""
    s = sb.rng.uniform(0.2, 0.35)
    sb.pose_to(t0 + 2.5 * s, s, arm_az=-95.0, arm_el=-45.0, humeral=-20.0, elbow_flex=15.0,
               pronation=-80.0)
    return t0 + 5 * s + 0.2


def dry_swings(sb: SessionBuilder) -> None:
    """Practice swings without a throw, then the arm back down."""
    r = sb.rng
    t0 = sb.t
    heading = sb.value("yaw")
    t = ready(sb, t0)
    n = int(r.integers(1, 4))
    speed = r.uniform(3.0, 7.0)
    _, t_last, s = swing_moves(sb, heading, n, speed, t)
    # Swing back to the front and let the arm drop.
    sb.pose_to(t_last + 4.5 * s, s * 1.2, yaw=heading / DEG, arm_az=-60.0, arm_el=-40.0)
    sb.hang(t_last + 4.5 * s + 6 * s, 0.3)
    t_end = t_last + 10.5 * s + 1.5
    sb.activity("dry_swings", t0, t_end, swings=n, target_speed_mps=round(speed, 2))
    sb.t = t_end


def heading_to(sb: SessionBuilder, x_m: float, y_m: float) -> float:
    x0, y0 = sb.position()
    return math.atan2(y_m - y0, x_m - x0)


def random_unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)
