"""Key-framed wrist path in world space, walked by arc length, with the arm solved by IK.

Structure (different from segment_chain's joint chain and perturbed_turn's cylinder):

    phase events (rest, swings, wind-up, entry, single support, flight, single support, release,
    follow-through, rest) -> 3-D key positions of the WRIST, each jittered, grouped into moves
    between the points where the hand stops or reverses:
      * rest -> swings -> wind-up: keys placed from the shoulder (arm azimuth off the trunk's
        right side, elevation, reach share);
      * the turn: keys round the body's rotation axis at the angle a speed schedule gives for
        their time, at the distance from the axis where an arm of the drawn reach meets a
        shoulder that leads the hand by the drawn angle; heights from the wind-up down to a low
        point 120 deg before release, then two parabolas (the "orbit") meeting at release with
        the calibrated slope; then across the body to the follow-through's end;
      * back to rest.
    -> per move a natural cubic spline in space through its keys (chord parameter), walked by
       arc length: the turn at the speed schedule itself (0 at the wind-up, a solved mid-turn
       level, the last rise to the release speed, down again after), the others by a cubic
       Hermite s(t) through the keys' times (blurred 15 ms); the moves' displacements are summed
    -> + smooth random deviations off the spline (1.5-3.5 cm, 1-5 Hz) and a mm of sway
    -> the trunk FOLLOWS the walked hand: heading = the hand's angle round the axis + the lead;
       the right shoulder sits 0.18-0.25 m off a trunk centre 0.25-0.35 m off the axis, tilting
       with the hand's height; where the hand is out of reach the shoulder follows it
    -> ELBOW by two-link inverse kinematics; the elbow's direction (a low reference carried
       along the arm) turned by a smooth swivel angle
    -> smoothing (C2 in practice, < 1e-6 of the energy above 50 Hz): the wrist path blurred round
       the rotation axis, the arm vector's length and direction blurred apart (_blur_round_axis,
       _blur_arm_vector), the heading and elbow reference de-kinked
    -> sensor frame: x along the forearm (elbow -> wrist), rolled about it (pronation) at its
       own pace, tilted by part of the wrist's flexion/deviation, then a fixed mounting rotation;
       the sensor 2-4 cm above the wrist on the back of the forearm.

Calibrated (3-8 builds): the release speed knot so the peak sensor speed is within 0.3 % of the
target, the orbit's slope so the release angle is within 0.5 deg of the drawn one, and the
release key's height so the sensor's release height is within 3 cm of the drawn one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Motion, check_grid, gaussian_blur, knot_profile, mounting_rotation, smooth_window
from .keyframe_ik_arm import TABLE_BLUR_S, _arm_and_sensor, _deviations
from .keyframe_ik_path import SpacePath, hermite_progress, key_speeds

HEADING_BLEND_S = 0.2  # the heading hands over from its own knots to the hand's in this time
PROGRESS_BLUR_S = 0.015  # blur of s(t): the Hermite is only C1, the blur makes it C-infinity
SENSOR_PROXIMAL_M = (0.02, 0.04)  # the unit sits this far above the wrist ...
SENSOR_HEIGHT_M = (0.018, 0.025)  # ... and this far off the forearm axis, on its back


# --- the draw ---------------------------------------------------------------------------------


@dataclass
class Move:
    key_t: np.ndarray  # (K,) times the wrist passes the keys
    key_p: np.ndarray  # (K, 3) wrist positions
    wanted_v: np.ndarray  # (K,) hand speed wanted at a key (m/s), NaN = from the secants
    progress: np.ndarray | None = None  # s(t) on the grid, when not the Hermite through the keys
    key_angle_deg: np.ndarray | None = None  # the turn's keys: angle round the rotation axis


def _draw(rng: np.random.Generator, release_speed_mps: float) -> dict:
    """Every random number of one throw, drawn up front: the calibration loop is deterministic."""
    d: dict = {}
    v = release_speed_mps
    slow = float(np.clip((24.0 - v) / 10.0, 0.0, 1.0))  # slow throwers turn a little slower
    d["height_m"] = rng.uniform(1.75, 2.05)
    d["upper_arm_m"] = 0.19 * d["height_m"] * rng.uniform(0.97, 1.03)
    d["forearm_m"] = 0.15 * d["height_m"] * rng.uniform(0.97, 1.03)
    # timeline
    d["t_move_s"] = rng.uniform(0.95, 1.3)
    lo = np.array([0.25, 0.25, 0.05, 0.15, 0.15])
    hi = np.array([0.45, 0.40, 0.15, 0.30, 0.25])
    phases = lo + (hi - lo) * (0.35 * slow + 0.65 * rng.uniform(0, 1, 5))
    phases *= np.clip(phases.sum(), 1.0, 1.4) / phases.sum()
    follow, back = rng.uniform(0.4, 0.8), rng.uniform(0.4, 0.6)
    n_halves = 2 * int(rng.integers(1, 3))
    halves = rng.uniform(0.45, 0.6, n_halves)
    budget = 6.0 - 1.05 - d["t_move_s"] - phases.sum() - follow - back
    if halves.sum() > budget and n_halves == 4:
        halves = halves[2:]
    if halves.sum() > budget:  # make room by shortening the follow-through and the return
        short = halves.sum() - budget
        follow, back = follow - short * 0.6, back - short * 0.4
    d["n_swings"] = float(len(halves) / 2)
    extremes = d["t_move_s"] + np.cumsum(halves)
    d["_extremes_s"] = extremes
    events = extremes[-1] + np.cumsum(phases)
    for name, t in zip(["entry_end", "single1_end", "flight_end", "single2_end", "release"], events):
        d[f"t_{name}_s"] = float(t)
    d["t_windup_s"] = float(extremes[-1])
    d["t_follow_end_s"] = d["t_release_s"] + follow
    d["t_rest_s"] = d["t_follow_end_s"] + back
    d["turn_duration_s"] = float(phases.sum())
    # trunk heading (deg; 180 = facing back, away from the throw; counter-clockwise turn)
    d["psi_rest_deg"] = 180.0 + rng.uniform(-10, 10)
    d["psi_front_deg"] = 180.0 + rng.uniform(0, 20)
    d["windup_back_deg"] = max(80.0, rng.uniform(80, 130) - 40.0 * slow)  # slow: less wound up
    d["release_direction_deg"] = rng.uniform(-5, 5)  # of the hand's velocity, off +x
    d["trunk_after_release_deg"] = rng.uniform(40, 70)
    d["trunk_back_at_rest_deg"] = rng.uniform(-20, 10)
    # pivot (body's rotation axis) crossing the circle, trunk and shoulder offsets from it
    d["travel_m"] = rng.uniform(1.5, 2.2)
    d["pivot_start_x_m"] = -0.5 * d["travel_m"] - rng.uniform(0.05, 0.2)
    d["_pivot_y_m"] = rng.uniform(-0.08, 0.08, 6)
    d["trunk_offset_m"] = rng.uniform(0.25, 0.35)  # trunk centre to the right of the pivot
    d["shoulder_offset_m"] = rng.uniform(0.18, 0.25)  # right shoulder off the trunk centre
    d["shoulder_height_m"] = 0.815 * d["height_m"] * rng.uniform(0.98, 1.02)
    d["knee_dip_m"] = rng.uniform(0.10, 0.18)
    d["toe_lift_m"] = rng.uniform(0.0, 0.06)
    d["shoulder_tilt_share"] = rng.uniform(0.5, 0.65)
    # wrist keys at wind-up, entry, single support, flight, single support: how far the shoulder
    # leads the hand round the rotation axis (deg), the arm's elevation (deg), reach shares
    d["_turn_lag_deg"] = np.array([rng.uniform(30, 45), rng.uniform(25, 45), rng.uniform(25, 45),
                                   rng.uniform(20, 40), rng.uniform(20, 40)])
    # (only the wind-up's elevation is used: the turn's heights come from the orbit below)
    d["_turn_elev_deg"] = np.array([rng.uniform(-5, 10), rng.uniform(-18, -5), rng.uniform(-32, -18),
                                    rng.uniform(-32, -18), rng.uniform(-28, -12)])
    d["_turn_reach"] = rng.uniform(0.9, 0.97, 5)
    d["_turn_height_jitter_m"] = rng.uniform(-0.03, 0.03, 5)
    d["release_lag_deg"] = rng.uniform(-12, 3)  # the hand has whipped past the shoulder
    d["release_reach"] = rng.uniform(0.975, 0.99)
    d["release_height_target_m"] = rng.uniform(1.5, 1.8)
    d["release_angle_target_deg"] = rng.uniform(30, 42)
    rng.uniform(75, 100, 2)  # spare draws: they keep every seed's throw as measured in README
    d["follow1_reach"] = rng.uniform(0.85, 0.95)
    d["follow1_rise_m"] = rng.uniform(0.05, 0.25)  # the hand still rising after release
    rng.uniform(100, 150)  # spare draw (as above)
    d["follow_end_elev_deg"] = rng.uniform(-30, 0)
    d["follow_end_reach"] = rng.uniform(0.75, 0.9)
    d["_swing_back_lag_deg"] = rng.uniform(20, 40, 2)
    d["_swing_back_elev_deg"] = rng.uniform(-5, 10, 2)
    d["_swing_front_deg"] = rng.uniform(10, 40, 2)
    d["_swing_front_elev_deg"] = rng.uniform(-10, 10, 2)
    d["_swing_mid_elev_deg"] = rng.uniform(-20, -5, 4)  # the arm dips between the extremes
    d["_rest_az_deg"] = rng.uniform(0, 40, 2)  # hanging arm, a little forward of the side
    d["_rest_elev_deg"] = rng.uniform(-60, -50, 2)
    d["_rest_reach"] = rng.uniform(0.92, 0.97, 2)
    # the hand's speed schedule round the turn (knots; the mid-turn level is solved)
    d["_turn_speed_shape"] = np.array([rng.uniform(0.6, 0.8), rng.uniform(0.9, 1.0), rng.uniform(0.85, 0.95),
                                       rng.uniform(0.95, 1.05), rng.uniform(1.0, 1.1)])
    d["ramp_s"] = rng.uniform(0.15, 0.3)  # the last rise to release speed
    d["decel_s"] = rng.uniform(0.1, 0.15)  # after release the speed falls to a level (solved
    # so the hand goes follow_deg further round) this long after, then to rest
    d["follow_deg"] = rng.uniform(150, 210)
    # deviations off the spline, sway, swivel, roll, wrist
    d["deviation_m"] = rng.uniform(0.015, 0.035)
    d["_deviation"] = rng.integers(0, 2**31, 3)
    d["_sway"] = rng.integers(0, 2**31, 3)
    d["sway_m"] = rng.uniform(0.0008, 0.002)
    d["_swivel_deg"] = rng.uniform(0, 30, 6)
    d["roll_bias_deg"] = rng.uniform(-20, 20)
    d["roll_span_deg"] = rng.uniform(20, 60)
    d["_roll_knots"] = rng.uniform(-0.5, 0.5, 16)
    d["_roll_pace_s"] = rng.uniform(0.35, 0.7, 15)
    d["_wrist_knots_deg"] = rng.uniform(-20, 20, (2, 16))
    d["strap_follow"] = rng.uniform(0.2, 0.4)
    d["sensor_proximal_m"] = rng.uniform(*SENSOR_PROXIMAL_M)
    d["sensor_height_m"] = rng.uniform(*SENSOR_HEIGHT_M)
    d["_mount"], info = mounting_rotation(rng, rng.uniform(-40, 40))
    d.update(info)
    d["release_speed_mps"] = v
    return d


# --- the body: pivot, trunk heading, shoulder -------------------------------------------------


def _turn_times(d: dict) -> list[float]:
    return [d[f"t_{n}_s"] for n in ("windup", "entry_end", "single1_end", "flight_end", "single2_end")]


def _nominal_radius_m(d: dict) -> float:
    """Wrist distance from the rotation axis for a typical turn key (lead 30 deg, arm 15 deg
    down, reach 0.95): converts the speed schedule (m/s) into the hand's angle round the axis."""
    q = d["trunk_offset_m"] + d["shoulder_offset_m"]
    h = 0.95 * (d["upper_arm_m"] + d["forearm_m"]) * np.cos(np.radians(15))
    lead = np.radians(30)
    return float(q * np.cos(lead) + np.sqrt(h * h - (q * np.sin(lead)) ** 2))


def _orbit_slope(x_rad: np.ndarray, rise_m: float) -> np.ndarray:
    """dz/dx (m per rad) of the orbit heights, x in rad past release: rising linearly from 0 at
    the low point (ORBIT_LOW_DEG before release) to rise_m at release, back to 0 at the high
    point ORBIT_HIGH_DEG after it; flat outside. Its integral is orbit_height."""
    lo, hi = np.radians(ORBIT_LOW_DEG), np.radians(ORBIT_HIGH_DEG)
    up = rise_m * (1 + x_rad / lo)
    down = rise_m * (1 - x_rad / hi)
    return np.where(x_rad < -lo, 0.0, np.where(x_rad <= 0, up, np.where(x_rad <= hi, down, 0.0)))


def orbit_height(x_rad: float, z_release_m: float, rise_m: float) -> float:
    """Height on the orbit x rad past release: two parabolas meeting at release with slope rise_m."""
    lo, hi = np.radians(ORBIT_LOW_DEG), np.radians(ORBIT_HIGH_DEG)
    x = float(np.clip(x_rad, -lo, hi))
    return z_release_m + rise_m * (x + x * x / (2 * lo) if x <= 0 else x - x * x / (2 * hi))


def _hand_schedule(d: dict, time_s: np.ndarray, v_release: float, radius: float, rise_m: float):
    """The hand's angle round the rotation axis (deg, on the grid) from the wind-up to the end of
    the follow-through, and its speed along the path (m/s). The speed schedule: 0 at the wind-up,
    accelerating through the entry, level (slight dip in the flight) at a mid-turn speed solved
    so the hand arrives at release pointing its velocity along +x, the last rise to the release
    speed over ramp_s, then down to a level solved so the hand goes follow_deg further. Speed
    becomes angle through the path's metres per radian: the radius and the orbit's climb.
    Only the keys' times, angles and speeds are read from it."""
    t_w, t_e, t_s1, t_fl, t_s2 = _turn_times(d)
    t_r, t_fe = d["t_release_s"], d["t_follow_end_s"]
    t_ramp = max(t_r - d["ramp_s"], t_fl + 0.03)
    shape = d["_turn_speed_shape"]
    a_w = d["psi_rest_deg"] - d["windup_back_deg"] - 90.0 - d["_turn_lag_deg"][0]
    a_r = 630.0 + d["release_direction_deg"]  # hand at the thrower's right, moving along +x
    a_grid = np.linspace(a_w - 5.0, a_r + d["follow_deg"] + 60.0, 6000)
    per_rad = radius * np.sqrt(1 + (_orbit_slope(np.radians(a_grid - a_r), rise_m) / radius) ** 2)
    dist_of_a = np.concatenate([[0.0], np.cumsum(0.5 * (per_rad[1:] + per_rad[:-1]) * np.radians(np.diff(a_grid)))])
    need_pre = np.interp(a_r, a_grid, dist_of_a) - np.interp(a_w, a_grid, dist_of_a)
    need_post = np.interp(a_r + d["follow_deg"], a_grid, dist_of_a) - np.interp(a_r, a_grid, dist_of_a)
    dt = float(time_s[1] - time_s[0])
    i_r = int(np.argmin(np.abs(time_s - t_r)))
    with_s2 = t_s2 < t_ramp - 0.03

    def speed(v_mid: float, after_frac: float) -> np.ndarray:
        kt = [t_w, t_e, t_s1, t_fl] + ([t_s2] if with_s2 else []) + [t_ramp, t_r, t_r + d["decel_s"], t_fe]
        kv = [0.0, *(v_mid * shape[:3])] + ([v_mid * shape[3]] if with_s2 else []) + [
            v_mid * shape[4], v_release, after_frac * v_release, 0.0]
        v = knot_profile(time_s, kt, kv)
        v[time_s < t_w] = 0.0
        return v

    def spans(v: np.ndarray) -> tuple[float, float]:
        walked = np.cumsum(v) * dt
        return walked[i_r], walked[-1] - walked[i_r]

    v_mid = _solve(lambda x: spans(speed(x, 0.4))[0], need_pre, 1.0, 0.9 * v_release / shape[4])
    f = _solve(lambda x: spans(speed(v_mid, x))[1], need_post, 0.05, 0.9)
    v = speed(v_mid, f)
    walked = np.cumsum(v) * dt
    walked += np.interp(a_r, a_grid, dist_of_a) - walked[i_r]  # at the release angle at release
    return np.interp(walked, dist_of_a, a_grid), v, v_mid


def _body(d: dict, time_s: np.ndarray, hand_deg: np.ndarray, psi_rad: np.ndarray | None = None) -> dict:
    """Pivot (the body's rotation axis), trunk heading and right shoulder on the grid. In the
    turn the heading is the hand's angle round the axis plus the shoulder's lead over it: first
    from the schedule (to place the keys), then (psi_rad) from the walked wrist itself."""
    ext = list(d["_extremes_s"])
    t_turn = _turn_times(d)
    t_r, t_fe, t_rest = d["t_release_s"], d["t_follow_end_s"], d["t_rest_s"]
    # heading: swings alternate front/back, the last back extreme is the wind-up
    psi_w = d["psi_rest_deg"] - d["windup_back_deg"]
    swing_psi = [d["psi_front_deg"] if i % 2 == 0 else d["psi_rest_deg"] - 0.6 * d["windup_back_deg"]
                 for i in range(len(ext))]
    swing_psi[-1] = psi_w
    after = d["trunk_after_release_deg"]
    turn_psi = [_at(time_s, hand_deg, t) + 90.0 + lag for t, lag in zip(t_turn[1:], d["_turn_lag_deg"][1:])]
    psi_r = _at(time_s, hand_deg, t_r) + 90.0 + d["release_lag_deg"]
    psi_t = [0.0, d["t_move_s"], *ext, *t_turn[1:], t_r, t_r + 0.1, t_fe, t_rest]
    psi_v = [d["psi_rest_deg"], d["psi_rest_deg"], *swing_psi, *turn_psi, psi_r, psi_r + 0.6 * after,
             psi_r + after, psi_r + after + d["trunk_back_at_rest_deg"]]
    psi = np.radians(knot_profile(time_s, psi_t, psi_v)) if psi_rad is None else psi_rad
    # pivot: still in the swings, then across the circle along +x with a little sideways wander
    x0, travel, wy = d["pivot_start_x_m"], d["travel_m"], d["_pivot_y_m"]
    piv_t = [0.0, d["t_move_s"], ext[-1], *t_turn[1:], t_r, t_fe, t_rest]
    piv_x = x0 + travel * np.array([0, 0, -0.03, 0.12, 0.45, 0.65, 0.82, 0.95, 1.0, 1.0])
    piv_y = np.array([0, 0, wy[0], wy[1], wy[2], wy[3], wy[4], wy[5], wy[5], wy[5]]) * 0.5
    pivot = np.stack([knot_profile(time_s, piv_t, piv_x), knot_profile(time_s, piv_t, piv_y)], -1)
    # shoulder height: knee bend in the turn, up on the toes at release
    h0, dip = d["shoulder_height_m"], d["knee_dip_m"]
    z_t = [0.0, d["t_move_s"], ext[-1], *t_turn[1:], t_r, t_fe, t_rest]
    z_v = [h0, h0, h0 - 0.5 * dip, h0 - dip, h0 - dip, h0 - 0.8 * dip, h0 - 0.9 * dip,
           h0 + d["toe_lift_m"], h0 - 0.04, h0]
    forward = np.stack([np.cos(psi), np.sin(psi)], -1)
    right = np.stack([np.sin(psi), -np.cos(psi)], -1)
    shoulder_xy = pivot + right * (d["trunk_offset_m"] + d["shoulder_offset_m"])
    shoulder = np.column_stack([shoulder_xy, knot_profile(time_s, z_t, z_v)])
    return {"psi": psi, "pivot": pivot, "forward": forward, "shoulder": shoulder, "hand_deg": hand_deg,
            "time_s": time_s}


def _shoulder_tilt_m(d: dict, time_s, hand_z_m, t=None):
    """The right shoulder drops with the hand at the back of the turn and rises with it after
    release (the shoulder axis tilts): a share of the hand's height off the release height, in
    the turn only. hand_z_m and t: one key (floats), or t=None and arrays on the grid."""
    t = time_s if t is None else t
    w = smooth_window(np.atleast_1d(np.asarray(t, dtype=float)), d["t_windup_s"], d["t_follow_end_s"], 0.2)
    tilt = d["shoulder_tilt_share"] * (np.asarray(hand_z_m) - d["release_height_target_m"]) * w
    return tilt if np.ndim(hand_z_m) else float(tilt[0])


def _lead_of_angle(d: dict, body: dict):
    """The shoulder's lead over the hand round the axis (deg) as a smooth function of the hand's
    angle: the drawn leads at the phase events' angles (from the schedule), the whip through to
    the release lead, the hand well ahead at the follow-through's end. A function of angle, not
    time, so a key and the trunk that later follows the walked hand agree wherever it is."""
    time_s, hand = body["time_s"], body["hand_deg"]
    times = [*_turn_times(d), d["t_release_s"], d["t_follow_end_s"]]
    knot_a = np.array([_at(time_s, hand, t) for t in times])
    knot_a = np.maximum.accumulate(knot_a + np.arange(len(knot_a)) * 1e-3)
    lead_fe = d["release_lag_deg"] + d["trunk_after_release_deg"] - d["follow_deg"]
    knot_v = [*d["_turn_lag_deg"], d["release_lag_deg"], max(lead_fe, -40.0)]
    grid = np.linspace(knot_a[0] - 30.0, knot_a[-1] + 30.0, 4000)
    smooth = knot_profile(grid - grid[0], knot_a - grid[0], knot_v, sigma_s=8.0)  # blurred over 8 deg

    def lead(a_deg: np.ndarray) -> np.ndarray:
        return np.interp(a_deg, grid, smooth)

    return lead


def _heading_from_hand(d: dict, time_s: np.ndarray, turn: Move, turn_path: SpacePath, body: dict) -> np.ndarray:
    """Trunk heading in the turn = the walked wrist's angle round the rotation axis + the
    shoulder's lead over the hand at that angle; the knots' heading outside the turn."""
    t_w, t_fe = d["t_windup_s"], d["t_follow_end_s"]
    # the hand's angle from how far it has walked: each key's angle at its arc length, joined
    # by a blurred monotone cubic in arc length (no atan2 of a hand passing near the axis)
    s_grid = np.linspace(0.0, turn_path.length, 4000)
    a_of_s = knot_profile(s_grid, turn_path.key_s, turn.key_angle_deg, sigma_s=0.03)
    hand_az = np.interp(turn.progress, s_grid, a_of_s)
    i = int(np.argmin(np.abs(time_s - (t_w + HEADING_BLEND_S))))
    psi_hand = hand_az + 90.0 + _lead_of_angle(d, body)(hand_az)
    psi_knots = np.degrees(body["psi"])
    psi_hand += 360.0 * np.round((psi_knots[i] - psi_hand[i]) / 360.0)
    # offset of the hand's heading from the knots': faded in over the wind-up, and held at its
    # follow-through-end value afterwards (the trunk's return to rest is the knots', shifted)
    offset = psi_hand - psi_knots
    end = offset[int(np.argmin(np.abs(time_s - t_fe)))]
    fade_in = smooth_window(time_s, t_w, time_s[-1] + 1.0, HEADING_BLEND_S)
    hold = smooth_window(time_s, -1.0, t_fe, HEADING_BLEND_S)
    psi = np.radians(psi_knots + fade_in * (hold * offset + (1 - hold) * end))
    # the tables above are read by linear interpolation: a kink every few mm of path, which at
    # 20 m/s put 4 % of the shoulder's acceleration energy above 50 Hz; a 10 ms blur removes them
    return gaussian_blur(time_s, psi, TABLE_BLUR_S)


# --- the wrist path: keys, moves, arc-length progress -----------------------------------------


def _at(time_s: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    """A profile on the grid, read at one instant."""
    if values.ndim == 1:
        return np.interp(t, time_s, values)
    return np.array([np.interp(t, time_s, values[:, j]) for j in range(values.shape[1])])


class Keys:
    """Wrist key positions from the shoulder at the key's instant, an azimuth and a reach."""

    def __init__(self, d: dict, body: dict, time_s: np.ndarray):
        self.d, self.body, self.time_s = d, body, time_s
        self.arm_m = d["upper_arm_m"] + d["forearm_m"]

    def psi_deg(self, t: float) -> float:
        return float(np.degrees(_at(self.time_s, self.body["psi"], t)))

    def by_elevation(self, t: float, az_deg: float, elev_deg: float, reach: float) -> np.ndarray:
        s = _at(self.time_s, self.body["shoulder"], t)
        r, az, el = reach * self.arm_m, np.radians(az_deg), np.radians(elev_deg)
        return s + r * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])

    def by_height(self, t: float, az_deg: float, z_m: float, reach: float) -> np.ndarray:
        s = _at(self.time_s, self.body["shoulder"], t)
        sin_el = np.clip((z_m - s[2]) / (reach * self.arm_m), -0.9, MAX_ARM_SIN)
        return self.by_elevation(t, az_deg, float(np.degrees(np.arcsin(sin_el))), reach)

    def round_axis_lead(self, t: float, az_deg: float, z_m: float, reach: float, lead_deg: float) -> np.ndarray:
        """The wrist at angle az_deg round the rotation axis, height z_m, at reach from a
        shoulder that leads it round the axis by lead_deg at the shoulder's radius (that is where
        the trunk will be put when the hand gets there, whatever the time)."""
        pivot = _at(self.time_s, self.body["pivot"], t)
        sz = _at(self.time_s, self.body["shoulder"][:, 2], t) + _shoulder_tilt_m(self.d, self.time_s, z_m, t)
        top, soft = MAX_ARM_SIN * reach * self.arm_m, 0.05
        rise = top - soft * np.logaddexp(0.0, (top - (z_m - sz)) / soft)  # smooth cap
        rise = max(rise, -0.9 * reach * self.arm_m)
        h2 = (reach * self.arm_m) ** 2 - rise**2
        r_s = self.d["trunk_offset_m"] + self.d["shoulder_offset_m"]
        lead = np.radians(lead_deg)
        rho = r_s * np.cos(lead) + np.sqrt(max(h2 - (r_s * np.sin(lead)) ** 2, 0.01))
        u = np.array([np.cos(np.radians(az_deg)), np.sin(np.radians(az_deg))])
        return np.array([*(pivot + rho * u), sz + rise])

    def height(self, t: float, elev_deg: float, reach: float) -> float:
        return float(_at(self.time_s, self.body["shoulder"][:, 2], t) + reach * self.arm_m * np.sin(np.radians(elev_deg)))

    def side_az(self, t: float) -> float:
        """Azimuth of the thrower's right side at t (the arm's neutral direction in the turn)."""
        return self.psi_deg(t) - 90.0


MAX_ARM_SIN = 0.8  # sin of the highest arm elevation at a key (~53 deg)
MAX_KEY_GAP_DEG = 45.0
ORBIT_LOW_DEG = 120.0  # the hand's low point, this far round before release ...
ORBIT_HIGH_DEG = 75.0  # ... and its high point after it
ORBIT_KEYS_DEG = (-120, -100, -80, -62, -46, -30, -15, 0, 15, 30, 45, 60, 75, 90)  # keys, off release  # keys closer than this round the turn keep the spline near a circle


def _move(keys: Keys, spec: list[tuple[float, float, float, float]], release_v: float | None = None,
          release_index: int | None = None) -> Move:
    """A move from key specs (time s, azimuth off the right side deg, elevation deg, reach share),
    with keys added between any two that are more than MAX_KEY_GAP_DEG apart round the body
    (time, side-relative azimuth, elevation and reach interpolated linearly)."""
    rows: list[tuple[float, float, float, float]] = []
    wanted: list[float] = []
    for j, (a, b) in enumerate(zip(spec[:-1], spec[1:])):
        gap = abs((keys.side_az(b[0]) + b[1]) - (keys.side_az(a[0]) + a[1]))
        parts = max(1, int(np.ceil(gap / MAX_KEY_GAP_DEG)))
        for q in range(parts):
            f = q / parts
            rows.append(tuple(x + f * (y - x) for x, y in zip(a, b)))
            wanted.append(release_v if (q == 0 and j == release_index) else np.nan)
    rows.append(spec[-1])
    wanted.append(np.nan)
    wanted[0] = wanted[-1] = 0.0
    key_p = np.array([keys.by_elevation(t, keys.side_az(t) + rel, el, r) for t, rel, el, r in rows])
    return Move(np.array([r[0] for r in rows]), key_p, np.array(wanted))


def _moves(d: dict, body: dict, time_s: np.ndarray, gain: float, rise_after_m: float) -> list[Move]:
    keys = Keys(d, body, time_s)
    v_release = d["release_speed_mps"] * gain
    ext = list(d["_extremes_s"])
    last = len(ext) - 1

    def extreme(j: int) -> tuple[float, float, float, float]:
        if j == last:  # the wind-up: arm back behind the trunk at about shoulder height
            return ext[j], -d["_turn_lag_deg"][0], d["_turn_elev_deg"][0], d["_turn_reach"][0]
        if j % 2 == 0:  # front: arm across the front of the chest
            return ext[j], d["_swing_front_deg"][j // 2], d["_swing_front_elev_deg"][j // 2], 0.85
        return ext[j], -d["_swing_back_lag_deg"][j // 2], d["_swing_back_elev_deg"][j // 2], 0.94

    rest0 = (d["t_move_s"], d["_rest_az_deg"][0], d["_rest_elev_deg"][0], d["_rest_reach"][0])
    moves: list[Move] = []
    prev = rest0
    for j in range(len(ext)):  # rest -> front, then the half swings, each through a low mid key
        e = extreme(j)
        t_mid = 0.5 * (prev[0] + e[0])
        mid_el = -35.0 if j == 0 else d["_swing_mid_elev_deg"][j]
        moves.append(_move(keys, [prev, (t_mid, 0.5 * (prev[1] + e[1]), mid_el, 0.92), e]))
        prev = e
    moves.append(_turn_move(d, body, keys, prev, v_release, rise_after_m))
    fe_key = moves[-1].key_p[-1]
    t_fe = d["t_follow_end_s"]
    moves.append(_back_to_rest(d, body, time_s, moves[-1].key_p[-1]))
    return moves


def _back_to_rest(d: dict, body: dict, time_s: np.ndarray, fe_key: np.ndarray) -> Move:
    """From the follow-through's end back to the hanging rest pose, placed from the body that
    will hold the arm (built again once the trunk has followed the walked hand)."""
    keys = Keys(d, body, time_s)
    t_fe, t_rest = d["t_follow_end_s"], d["t_rest_s"]
    rel, elev, reach = d["_rest_az_deg"][1], d["_rest_elev_deg"][1], d["_rest_reach"][1]
    t_mid = 0.5 * (t_fe + t_rest)
    rest_key = keys.by_elevation(t_rest, keys.side_az(t_rest) + rel, elev, reach)
    mid_key = 0.5 * (fe_key + rest_key)  # the arm drops back down, kept out from the body:
    s_mid = _at(time_s, body["shoulder"], t_mid)  # a hand passing close to the shoulder would
    out = mid_key[:2] - s_mid[:2]  # fold the elbow shut
    mid_key[:2] = s_mid[:2] + out * max(1.0, 0.5 * keys.arm_m / max(float(np.linalg.norm(out)), 1e-3))
    return Move(np.array([t_fe, t_mid, t_rest]), np.array([fe_key, mid_key, rest_key]), np.array([0.0, np.nan, 0.0]))


def _layout(d: dict, name: str, decide):
    """The turn's key layout (which keys, how many between two) is decided on the first build
    and kept: the calibration then moves keys smoothly instead of adding or dropping one."""
    memo = d.setdefault("_layout", {})
    if name not in memo:
        memo[name] = decide()
    return memo[name]


def _turn_move(d: dict, body: dict, keys: Keys, windup, v_release: float, slope_factor: float) -> Move:
    """Wind-up to the end of the follow-through. Keys sit round the rotation axis at the angle
    the hand's schedule gives for their time: at the phase events (heights from drawn arm
    elevations), then from 90 deg before release on every 20 deg on a tilted orbit (low point
    at the back, rising through release at the calibrated slope, levelling off after it), then
    every MAX_KEY_GAP_DEG down to the follow-through's end across the body."""
    time_s, hand = keys.time_s, body["hand_deg"]
    t_r, t_fe = d["t_release_s"], d["t_follow_end_s"]
    a_r = _at(time_s, hand, t_r)
    z_r = d["release_height_target_m"]
    turn = (time_s >= d["t_windup_s"]) & (time_s <= t_fe)
    t_turn, a_turn = time_s[turn], np.maximum.accumulate(hand[turn])

    def when(a_deg: float) -> float:
        return float(np.interp(a_deg, a_turn, t_turn))

    radius = _nominal_radius_m(d)
    rise_m = radius * slope_factor * np.tan(np.radians(d["release_angle_target_deg"]))  # per rad

    def orbit_z(x_deg: float) -> float:
        return orbit_height(np.radians(x_deg), z_r, rise_m)

    # (time, angle, height, reach) of each key
    w_t = windup[0]
    spec = [(w_t, _at(time_s, hand, w_t), keys.height(w_t, windup[2], windup[3]), windup[3])]
    a_low = a_r - ORBIT_LOW_DEG
    a_w, z_w, z_low = spec[0][1], spec[0][2], orbit_z(-ORBIT_LOW_DEG)
    for k, name in enumerate(["entry_end", "single1_end", "flight_end", "single2_end"], start=1):
        t = d[f"t_{name}_s"]
        a = _at(time_s, hand, t)
        if _layout(d, f"event{k}", lambda: a < a_low - 30.0):  # down to the low point at the back
            z = z_low + (z_w - z_low) * 0.5 * (1 + np.cos(np.pi * (a - a_w) / (a_low - a_w)))
            spec.append((t, a, z + d["_turn_height_jitter_m"][k], d["_turn_reach"][k]))
    orbit = [(a_r + x, orbit_z(x)) for x in ORBIT_KEYS_DEG]
    for a, z in orbit:
        x = a - a_r
        reach = (0.95 + (d["release_reach"] - 0.95) * (1 + x / ORBIT_LOW_DEG)) if x <= 0 else (
            d["release_reach"] - (d["release_reach"] - d["follow1_reach"]) * x / 80.0)
        spec.append((when(a), a, z, reach))
    a_fe = _at(time_s, hand, t_fe)
    z_fe = keys.height(t_fe, d["follow_end_elev_deg"], d["follow_end_reach"])
    last = spec[-1]
    parts = _layout(d, "follow_parts", lambda: max(1, int(np.ceil((a_fe - last[1]) / MAX_KEY_GAP_DEG))))
    for q in range(1, parts + 1):
        f = q / parts
        a = last[1] + f * (a_fe - last[1])
        spec.append((when(a) if q < parts else t_fe, a, last[2] + f * (z_fe - last[2]),
                     last[3] + f * (d["follow_end_reach"] - last[3])))
    # fill the early turn's gaps (wind-up to the low point) at MAX_KEY_GAP_DEG
    filled = [spec[0]]
    for b in spec[1:]:
        a0 = filled[-1]
        parts = _layout(d, f"parts{len(filled)}", lambda: max(1, int(np.ceil((b[1] - a0[1]) / MAX_KEY_GAP_DEG))))
        for q in range(1, parts):
            f = q / parts
            ang = a0[1] + f * (b[1] - a0[1])
            filled.append((when(ang), ang, a0[2] + f * (b[2] - a0[2]), a0[3] + f * (b[3] - a0[3])))
        filled.append(b)
    key_t = np.array([x[0] for x in filled])
    keep = _layout(d, "keep", lambda: np.concatenate([[True], np.diff(key_t) > 1e-3]))  # flat ends
    filled = [x for x, k in zip(filled, keep) if k]
    key_t = np.array([x[0] for x in filled])
    lead = _lead_of_angle(d, body)
    rows = [keys.round_axis_lead(t, a, z, r, float(lead(np.array([a]))[0])) for t, a, z, r in filled]
    rows[0] = keys.by_elevation(w_t, keys.side_az(w_t) + windup[1], windup[2], windup[3])
    wanted = np.interp(key_t, time_s, body["hand_speed"])  # the schedule's speed at each key
    wanted[0] = wanted[-1] = 0.0
    return Move(key_t, np.array(rows), wanted, key_angle_deg=np.array([x[1] for x in filled]))


def _solve(f, target: float, lo: float, hi: float, steps: int = 5) -> float:
    """x in [lo, hi] with f(x) = target for an increasing, nearly linear f (clamped secant)."""
    f_lo, f_hi = f(lo), f(hi)
    if target <= f_lo:
        return lo
    if target >= f_hi:
        return hi
    for _ in range(steps):
        x = lo + (target - f_lo) * (hi - lo) / (f_hi - f_lo)
        fx = f(x)
        if abs(fx - target) < 1e-4 * abs(target):
            return float(x)
        if fx < target:
            lo, f_lo = x, fx
        else:
            hi, f_hi = x, fx
    return float(x)


def _turn_progress(d: dict, time_s: np.ndarray, v_release: float, release_s_m: float, length_m: float):
    """Distance along the turn's spline over time, walked at the speed schedule of _hand_schedule
    (now in m/s along the path): its mid-turn level is solved so the hand is at the release key
    at the release instant, its follow-through level so it stops at the path's end."""
    t_w, t_e, t_s1, t_fl, t_s2 = _turn_times(d)
    t_r, t_fe = d["t_release_s"], d["t_follow_end_s"]
    t_ramp = max(t_r - d["ramp_s"], t_fl + 0.03)
    shape = d["_turn_speed_shape"]
    with_s2 = t_s2 < t_ramp - 0.03
    dt = float(time_s[1] - time_s[0])
    i_r = int(np.argmin(np.abs(time_s - t_r)))

    def distance(v_mid: float, after_frac: float) -> np.ndarray:
        kt = [t_w, t_e, t_s1, t_fl] + ([t_s2] if with_s2 else []) + [t_ramp, t_r, t_r + d["decel_s"], t_fe]
        kv = [0.0, *(v_mid * shape[:3])] + ([v_mid * shape[3]] if with_s2 else []) + [
            v_mid * shape[4], v_release, after_frac * v_release, 0.0]
        return np.cumsum(knot_profile(time_s, kt, kv)) * dt

    cap = 0.9 * v_release / shape[4]  # the mid turn stays below the release speed
    v_mid = _solve(lambda v: distance(v, 0.3)[i_r], release_s_m, 1.0, cap)
    after = _solve(lambda f: (lambda w: w[-1] - w[i_r])(distance(v_mid, f)), length_m - release_s_m, 0.05, 0.9)
    s = distance(v_mid, after)
    return s * (length_m / s[-1])


def _wrist_path(moves: list[Move], time_s: np.ndarray, start_m: np.ndarray | None = None) -> np.ndarray:
    """The keys' start plus each move's displacement along its arc-length-walked spline."""
    wrist = np.tile(moves[0].key_p[0] if start_m is None else start_m, (len(time_s), 1))
    for mv in moves:
        path = SpacePath(mv.key_p)
        if mv.progress is not None:
            s = mv.progress
        else:
            v = key_speeds(mv.key_t, path.key_s, mv.wanted_v)
            s = gaussian_blur(time_s, hermite_progress(time_s, mv.key_t, path.key_s, v), PROGRESS_BLUR_S)
        eps = 1e-12 * path.length  # the FFT blur leaves ~1e-16 ripples on the flat ends
        moving = (s > eps) & (s < path.length - eps)
        wrist[moving] += path.at_arc_length(s[moving]) - mv.key_p[0]
        wrist[s >= path.length - eps] += mv.key_p[-1] - mv.key_p[0]
    return wrist


def _build(d: dict, time_s: np.ndarray, gain: float, rise_after_m: float, cache: dict):
    if "deviation" not in cache:  # these do not depend on the calibrated numbers
        cache["sway"] = _deviations(d, time_s, d["_sway"], d["sway_m"], 0.1, 0.6, np.ones(len(time_s)))
        window = smooth_window(time_s, d["t_move_s"] + 0.02, d["t_rest_s"] - 0.02, 0.3)
        cache["deviation"] = _deviations(d, time_s, d["_deviation"], d["deviation_m"], 1.0, 5.0, window)
    radius = _nominal_radius_m(d)
    rise_m = radius * rise_after_m * np.tan(np.radians(d["release_angle_target_deg"]))
    v_release = d["release_speed_mps"] * gain
    hand_deg, hand_speed, cache["mid_turn_speed_mps"] = _hand_schedule(d, time_s, v_release, radius, rise_m)
    t_r = d["t_release_s"]
    body = _body(d, time_s, hand_deg)
    body["hand_speed"] = hand_speed
    moves = _moves(d, body, time_s, gain, rise_after_m)
    turn = moves[-2]
    path = SpacePath(turn.key_p)
    i_r = int(np.argmin(np.abs(turn.key_t - t_r)))
    # walk the turn's path at the speed schedule, at the release key at the release instant
    turn.progress = _turn_progress(d, time_s, v_release, float(path.key_s[i_r]), path.length)
    wrist = _wrist_path(moves, time_s)
    # the hand walked the path at its own pace: the trunk now follows it (the shoulder leads
    # the hand round the axis by the drawn angles), so the keys' body poses are only a start
    body = _body(d, time_s, hand_deg, _heading_from_hand(d, time_s, turn, path, body))
    body["shoulder"][:, 2] += _shoulder_tilt_m(d, time_s, wrist[:, 2])
    old_back = moves[-1]
    moves[-1] = _back_to_rest(d, body, time_s, turn.key_p[-1])
    wrist += _wrist_path([moves[-1]], time_s, np.zeros(3)) - _wrist_path([old_back], time_s, np.zeros(3))
    body["sway"] = cache["sway"]
    cache["body"] = body
    wrist = wrist + cache["deviation"] + body["sway"]
    return _arm_and_sensor(d, body, wrist, time_s)


def _measure(time_s: np.ndarray, position: np.ndarray, t_release: float):
    velocity = np.gradient(position, time_s, axis=0)
    speed = np.linalg.norm(velocity, axis=1)
    near = np.flatnonzero(np.abs(time_s - t_release) < 0.04)
    i = int(near[np.argmax(speed[near])])  # the release: the speed peak next to the release key
    angle = float(np.degrees(np.arctan2(velocity[i, 2], np.hypot(velocity[i, 0], velocity[i, 1]))))
    return float(speed.max()), i, angle


def motion_and_arm(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float):
    """The Motion plus the arm's joint centres (for tests of the inverse kinematics)."""
    check_grid(time_s)
    if not 5.0 <= release_speed_mps <= 30.0:
        raise ValueError(f"release speed must be 5-30 m/s, got {release_speed_mps}")
    d = _draw(rng, release_speed_mps)
    target_angle = d["release_angle_target_deg"]
    gain, rise = 1.0, 1.0
    height_wanted = d["release_height_target_m"]
    cache: dict = {}
    history: list[tuple[float, float]] = []  # (rise, angle): secant steps on the angle
    for iteration in range(8):
        position, rotation, arm = _build(d, time_s, gain, rise, cache)
        peak, i, angle = _measure(time_s, position, d["t_release_s"])
        height_error = height_wanted - position[i, 2]
        if abs(peak / release_speed_mps - 1) < 0.003 and abs(angle - target_angle) < 0.5 and abs(height_error) < 0.03:
            break
        d["release_height_target_m"] = float(np.clip(d["release_height_target_m"] + 0.8 * height_error, 1.3, 2.0))
        history.append((rise, angle))
        slope = 25.0  # deg of release angle per unit of the slope factor, a first guess
        if len(history) >= 2 and abs(history[-1][0] - history[-2][0]) > 1e-4:
            measured = (history[-1][1] - history[-2][1]) / (history[-1][0] - history[-2][0])
            slope = measured if measured > 2.0 else slope
        rise = float(np.clip(rise + 0.8 * (target_angle - angle) / slope, 0.2, 3.0))
        gain *= release_speed_mps / peak
    for _ in range(4):  # finish on the speed alone if the three together did not settle
        if abs(peak / release_speed_mps - 1) < 0.003:
            break
        gain *= release_speed_mps / peak
        position, rotation, arm = _build(d, time_s, gain, rise, cache)
        peak, i, angle = _measure(time_s, position, d["t_release_s"])
    d["release_height_key_m"] = d["release_height_target_m"]
    d["release_height_target_m"] = height_wanted
    params = {k: float(v) for k, v in d.items() if np.isscalar(v) and not k.startswith("_")}
    release_time = float(time_s[i])
    turn = (time_s > d["t_windup_s"]) & (time_s < release_time)
    params.update(
        speed_gain=float(gain), release_slope_factor=rise, mid_turn_speed_mps=float(cache["mid_turn_speed_mps"]), calibration_iterations=float(iteration + 1),
        peak_speed_mps=peak, release_angle_deg=angle, release_height_m=float(position[i, 2]),
        low_point_height_m=float(position[turn, 2].min()),
        release_radius_m=float(np.hypot(*(arm.wrist_m[i, :2] - cache["body"]["pivot"][i]))),
    )
    return Motion(time_s, position, rotation, release_time, params), arm


def motion(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> Motion:
    return motion_and_arm(rng, time_s, release_speed_mps)[0]
