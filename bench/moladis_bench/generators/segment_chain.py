"""Forward kinematics of a thrower's segment chain, from the pivot foot's axis to the wrist.

    pivot (over the left leg, crossing the circle, hip height dipping with knee bend)
      -> spin-axis tilt (world-fixed: the trunk leans back from the throw in the delivery)
      -> trunk heading psi about that axis (wind-up, then ~1.5 turns)
      -> trunk posture (forward lean, side bend)
      -> right shoulder (girdle offset) -> upper arm (abduction, horizontal lag behind the trunk)
      -> elbow (nearly extended) -> forearm roll (pronation) -> sensor on the back of the wrist,
         which follows a share of the wrist's flexion/deviation (the strap sits over the joint)

Segment lengths are fractions of body height (Winter, Biomechanics and Motor Control of Human
Movement: upper arm 0.186 H, forearm 0.146 H); the athlete is 1.85-2.02 m tall, as throwers are.
Joint angles are monotone cubics through phase knots, blurred by 25 ms. The trunk-rate knot of
the delivery is calibrated so the measured peak sensor speed hits the target, and the spin-axis
tilt in the delivery so the measured release angle hits the drawn one.
"""

from __future__ import annotations

import numpy as np

from .base import (
    Motion,
    band_limited_noise,
    cached_profile,
    check_grid,
    cumulative_integral,
    draw_timeline,
    mounting_rotation,
    peak_speed_mps,
    progress_profile,
    release_angle_deg,
    rot_axis,
    rot_x,
    rot_y,
    rot_z,
    smooth_window,
)

WRIST_HALF_THICKNESS_M = 0.025  # forearm axis to the sensor on the back of the wrist
SENSOR_PROXIMAL_M = 0.03  # the unit sits just above the wrist joint, on the forearm
SWING_PEAK_MPS = 8.0  # preliminary swings stay well below throwing speed ...
SWING_PEAK_OF_RELEASE = 0.4  # ... and below the turn's, on slow throws too


def motion(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> Motion:
    check_grid(time_s)
    if not 5.0 <= release_speed_mps <= 30.0:
        raise ValueError(f"release speed must be 5-30 m/s, got {release_speed_mps}")
    d = _draw(rng, time_s, release_speed_mps)
    reach = d["pivot_offset_m"] + d["shoulder_offset_m"] + d["upper_arm_m"] + d["forearm_m"]
    rate_knot = release_speed_mps / reach  # rad/s of trunk heading at release, first guess
    tilt_deg = d["release_angle_target_deg"] - 10.0
    for iteration in range(12):
        position, rotation = _build(d, time_s, rate_knot, tilt_deg)
        peak = peak_speed_mps(time_s, position)
        angle = release_angle_deg(time_s, position, d["t_release_s"])
        if abs(peak / release_speed_mps - 1) < 0.003 and abs(angle - d["release_angle_target_deg"]) < 0.2:
            break
        rate_knot *= release_speed_mps / peak
        tilt_deg = float(np.clip(tilt_deg + d["release_angle_target_deg"] - angle, 0.0, 50.0))
    release_index = int(np.argmin(np.abs(time_s - d["t_release_s"])))
    turn = (time_s > d["t_windup_s"]) & (time_s < d["t_release_s"])
    params = {k: float(v) for k, v in d.items() if np.isscalar(v) and not k.startswith("_")}
    params.update(
        trunk_rate_release_dps=float(np.degrees(rate_knot)),
        spin_axis_tilt_release_deg=tilt_deg,
        calibration_iterations=float(iteration + 1),
        peak_speed_mps=peak,
        release_angle_deg=angle,
        release_height_m=float(position[release_index, 2]),
        low_point_height_m=float(position[turn, 2].min()),
        trunk_turn_deg=float(d["_trunk_turn_deg"]),
        rate_mid_frac=float(d["_rate_mid_frac"]),
        radius_release_m=float(d["_radius_release_m"]),
    )
    return Motion(time_s, position, rotation, float(d["t_release_s"]), params)


def _draw(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> dict:
    tl = draw_timeline(rng, float(time_s[-1]))
    d: dict = dict(tl.as_params())
    d["timeline"] = tl
    d["release_angle_target_deg"] = rng.uniform(30.0, 42.0)
    # anthropometry (m)
    height = rng.uniform(1.85, 2.02)
    d["body_height_m"] = height
    d["upper_arm_m"] = 0.186 * height * rng.uniform(0.97, 1.03)
    d["forearm_m"] = 0.146 * height * rng.uniform(0.97, 1.03) - SENSOR_PROXIMAL_M
    d["hip_height_m"] = 0.53 * height
    d["shoulder_above_hip_m"] = (0.818 - 0.53) * height
    d["shoulder_offset_m"] = rng.uniform(0.18, 0.25)  # shoulder joint off the trunk's axis
    # the turn is about the left leg and, in the delivery, the blocking left side: the trunk's
    # own axis is about a shoulder half-width off the axis the hand circles
    d["pivot_offset_m"] = rng.uniform(0.18, 0.32)
    d["knee_dip_m"] = rng.uniform(0.08, 0.2)
    d["rise_release_m"] = rng.uniform(0.0, 0.06)  # legs extend, up on the toes at release
    # trunk heading (deg): wind-up back 80-130, swings forward 20-50, turn rate fractions
    d["windup_deg"] = rng.uniform(80.0, 130.0)
    d["swing_front_deg"] = rng.uniform(20.0, 50.0)
    d["trunk_turn_target_deg"] = rng.uniform(500.0, 580.0)  # wind-up extreme to release
    d["rate_entry_ratio"] = rng.uniform(0.6, 0.8)  # of the mid-turn rate
    d["rate_flight_ratio"] = rng.uniform(0.95, 1.08)
    d["rate_power_ratio"] = rng.uniform(1.0, 1.15)
    d["delivery_gain_early"] = rng.uniform(0.5, 0.7)
    d["decel_time_s"] = rng.uniform(0.12, 0.25)
    d["decel_ratio"] = rng.uniform(0.55, 0.75)
    d["reverse_deg"] = rng.uniform(10.0, 40.0)
    # arm: horizontal lag behind the trunk (deg, + = behind), elevation above horizontal (deg)
    d["lag_rest_deg"] = rng.uniform(-20.0, 10.0)
    d["lag_windup_deg"] = rng.uniform(35.0, 60.0)
    d["lag_front_deg"] = rng.uniform(-60.0, -30.0)
    d["lag_turn_deg"] = rng.uniform(20.0, 45.0, 4)
    d["lag_release_deg"] = rng.uniform(-10.0, 5.0)  # the arm whips through to square
    d["whip_early"] = rng.uniform(0.3, 0.5)  # share of the whip done by mid-delivery
    d["lag_after_deg"] = rng.uniform(15.0, 30.0)  # carries on across the body, braking
    d["lag_follow_deg"] = rng.uniform(-100.0, -70.0)  # across the body
    d["elev_rest_deg"] = rng.uniform(-75.0, -60.0)  # abduction 15-30 deg: holding the discus low
    d["elev_swing_deg"] = rng.uniform(-10.0, 10.0, 2)
    d["elev_turn_deg"] = rng.uniform([-10, -20, -20], [5, -5, -5])  # abduction 70-95 deg
    d["elev_release_deg"] = rng.uniform(-5.0, 5.0)
    d["elev_follow_deg"] = rng.uniform(-20.0, 10.0)
    d["elev_end_deg"] = rng.uniform(-80.0, -70.0)
    d["elbow_deg"] = rng.uniform([10, 10, 5, 0, 25, 10], [30, 25, 20, 8, 60, 25])
    # trunk posture (deg): forward lean, side bend (+ = right shoulder down)
    d["lean_deg"] = rng.uniform([0, 10, 15, -5, 10, 0], [8, 20, 30, 10, 25, 8])
    # (a left bend at release lifts the right shoulder but also brings it in towards the axis)
    d["bend_deg"] = rng.uniform([-3, 0, 5, -12, -10, -3], [3, 10, 15, -3, 0, 3])
    d["spin_tilt_turn_deg"] = rng.uniform(0.0, 8.0)
    # forearm roll (pronation +) and wrist: own knots, plus a slow wave at the roll's own pace
    d["roll_span_deg"] = rng.uniform(20.0, 60.0)
    d["roll_knots_frac"] = rng.uniform(-0.5, 0.5, 6)
    d["roll_wave_deg"] = rng.uniform(5.0, 15.0)
    d["roll_hz"] = rng.uniform(0.3, 1.0)
    d["roll_phase_rad"] = rng.uniform(0, 2 * np.pi)
    d["wrist_flex_deg"] = rng.uniform(-20.0, 20.0, 5)
    d["wrist_dev_deg"] = rng.uniform(-15.0, 15.0, 5)
    d["wrist_share"] = rng.uniform(0.2, 0.4)
    # the pivot's path across the circle: relative speeds per phase, sideways wobble
    d["travel_m"] = rng.uniform(1.5, 2.2)
    d["travel_after_m"] = rng.uniform(0.0, 0.15)
    d["travel_speeds"] = [rng.uniform(0.3, 0.6), rng.uniform(0.8, 1.0), 1.0,
                          rng.uniform(0.6, 0.9), rng.uniform(0.1, 0.3)]
    d["sideways_m"] = rng.uniform(-0.12, 0.12, 4)
    d["wobble_m"] = rng.uniform(0.01, 0.04)
    d["wobble"] = band_limited_noise(rng, time_s, 0.5, 3.0)
    d["sway"] = np.stack([band_limited_noise(rng, time_s, 0.1, 0.6, 4) for _ in range(3)], -1)
    d["sway_m"] = rng.uniform(0.0005, 0.0015)
    d["mount"], mount_info = mounting_rotation(rng, rng.uniform(-40.0, 40.0))
    d.update(mount_info)
    d["swing_scale"] = _swing_scale(d, release_speed_mps)
    return d


def _swing_scale(d: dict, release_speed_mps: float) -> float:
    """Shrinks the preliminary swings so the hand stays under the swing speed cap.

    The biggest half swing goes front -> back: the trunk's sweep on the whole reach plus the
    arm's lag sweep on the arm; a rest-to-rest cubic peaks at 1.5x its mean speed.
    """
    tl = d["timeline"]
    cap_mps = min(SWING_PEAK_MPS, SWING_PEAK_OF_RELEASE * release_speed_mps)
    arm_m = d["upper_arm_m"] + d["forearm_m"]
    reach_m = d["pivot_offset_m"] + d["shoulder_offset_m"] + arm_m
    path_m = (np.radians(d["swing_front_deg"] + d["windup_deg"]) * reach_m
              + np.radians(d["lag_windup_deg"] - d["lag_front_deg"]) * arm_m)
    shortest_half_s = float(np.diff([tl.move_s, *tl.swing_extremes_s]).min())
    return float(min(1.0, cap_mps * shortest_half_s / 1.5 / path_m))


def _build(d: dict, time_s: np.ndarray, rate_knot: float, tilt_deg: float):
    """The chain for one guess of the calibrated pair (release trunk rate, delivery tilt)."""
    tl = d["timeline"]
    t = time_s
    cache = d.setdefault("_profiles", {})

    def profile(knot_t, knot_v):
        return cached_profile(cache, t, knot_t, knot_v)

    rad = np.radians
    psi = _trunk_heading(d, t, profile, rate_knot)
    lag, elev, elbow = _arm_angles(d, profile)
    lean = profile(_posture_times(tl), d["lean_deg"])
    bend = profile(_posture_times(tl), d["bend_deg"])
    # the spin axis' backward tilt: calibrated in the delivery, faded over the follow-through
    # (the arm wraps round the body instead of circling on up; any faster and the un-tilting
    # itself would sweep the hand faster than at release)
    tilt = profile(
        [tl.windup_s, tl.single1_end_s, tl.single2_end_s, tl.release_s + 0.02, tl.follow_end_s, tl.rest_s],
        [0.0, d["spin_tilt_turn_deg"], 0.7 * tilt_deg, tilt_deg, 0.3 * tilt_deg, 0.0])
    psi = psi + _heading_for_throw_along_x(d, t, psi)
    pivot = _pivot_path(d, t, profile)

    tilt_axis = np.array([0.0, -1.0, 0.0])  # rotating +x towards +z: the hand rises at release
    trunk = rot_axis(tilt_axis, rad(tilt)) @ rot_z(psi) @ rot_y(rad(lean)) @ rot_x(rad(bend))
    shoulder_in_trunk = [0.0, -(d["pivot_offset_m"] + d["shoulder_offset_m"]), d["shoulder_above_hip_m"]]
    shoulder = pivot + np.einsum("nij,j->ni", trunk, shoulder_in_trunk)
    # upper-arm frame, T-pose reference: x along the arm (trunk -y), y forward, z up (back of hand)
    t_pose = rot_z(np.array(-np.pi / 2))
    upper = trunk @ rot_z(-rad(lag)) @ rot_x(-rad(elev)) @ t_pose
    elbow_pos = shoulder + d["upper_arm_m"] * upper[:, :, 0]
    forearm = upper @ rot_z(rad(elbow)) @ rot_x(rad(_forearm_roll_deg(d, t, profile)))
    wrist = elbow_pos + d["forearm_m"] * forearm[:, :, 0]
    position = wrist + WRIST_HALF_THICKNESS_M * forearm[:, :, 2] + d["sway_m"] * d["sway"]
    rotation = forearm @ _strap_on_wrist(d, profile) @ d["mount"]

    i_rel = int(np.argmin(np.abs(t - tl.release_s)))
    spin_axis = rot_axis(tilt_axis, rad(tilt[i_rel])) @ np.array([0.0, 0.0, 1.0])
    arm = position[i_rel] - pivot[i_rel]
    d["_radius_release_m"] = float(np.linalg.norm(arm - spin_axis * (arm @ spin_axis)))
    return position, rotation


def _swing_pose(tl, front: float, back: float) -> list[float]:
    """Values at the preliminary swings' extremes: front, back, (front, back)."""
    return [front if i % 2 == 0 else back for i in range(len(tl.swing_extremes_s))]


def _posture_times(tl) -> list[float]:
    return [tl.move_s, tl.windup_s, tl.single1_end_s, tl.release_s, tl.follow_end_s, tl.rest_s]


def _trunk_heading(d: dict, t: np.ndarray, profile, rate_knot: float) -> np.ndarray:
    """Trunk heading (rad): swings (rest-to-rest cubics), the integrated turn, a small reverse."""
    tl = d["timeline"]
    ext = tl.swing_extremes_s
    t_rel = tl.release_s
    k = d["swing_scale"]  # a preliminary swing is not a throw
    psi_swing = profile([tl.move_s, *ext], [0.0, *_swing_pose(tl, k * d["swing_front_deg"], -k * d["windup_deg"])])
    rate_t = [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
              0.5 * (tl.single2_end_s + t_rel), t_rel, t_rel + d["decel_time_s"], tl.follow_end_s]

    def turn_rate(mid: float) -> np.ndarray:
        power = mid * d["rate_power_ratio"]
        return profile(rate_t, [
            0.0, mid * d["rate_entry_ratio"], mid, mid * d["rate_flight_ratio"], power,
            power + d["delivery_gain_early"] * (rate_knot - power), rate_knot,
            rate_knot * d["decel_ratio"], 0.0])

    # the mid-turn rate that makes the turn ~1.5 revolutions whatever the release speed (a slow
    # thrower turns as far, with a weaker delivery), kept to 25-55 % of the release rate so
    # most of the speed is still gained in the delivery
    i_rel = int(np.argmin(np.abs(t - t_rel)))
    target = np.radians(d["trunk_turn_target_deg"])
    lo, hi = 0.25 * rate_knot, 0.55 * rate_knot
    turned_lo = cumulative_integral(t, turn_rate(lo))[i_rel]
    turned_hi = cumulative_integral(t, turn_rate(hi))[i_rel]
    mid = float(np.clip(lo + (target - turned_lo) * (hi - lo) / (turned_hi - turned_lo), lo, hi))
    psi_turn = cumulative_integral(t, turn_rate(mid))
    d["_rate_mid_frac"] = mid / rate_knot
    d["_trunk_turn_deg"] = float(np.degrees(psi_turn[i_rel]))
    psi_reverse = -profile([tl.follow_end_s, tl.rest_s], [0.0, np.radians(d["reverse_deg"])])
    return np.radians(psi_swing) + psi_turn + psi_reverse


def _arm_angles(d: dict, profile) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arm lag (horizontal extension, deg), elevation (abduction - 90, deg), elbow flexion (deg)."""
    tl = d["timeline"]
    ext = tl.swing_extremes_s
    t_rel = tl.release_s
    all_t = [tl.move_s, *ext, tl.entry_end_s, tl.single1_end_s, tl.single2_end_s, t_rel,
             tl.follow_end_s, tl.rest_s]
    # the whip: the lag held into the delivery, then closed fastest around release
    lag_power = d["lag_turn_deg"][-1]
    lag = profile(
        [tl.move_s, *ext, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
         0.5 * (tl.single2_end_s + t_rel), t_rel, t_rel + 0.5 * d["decel_time_s"] + 0.05,
         tl.follow_end_s, tl.rest_s],
        [d["lag_rest_deg"], *_swing_pose(tl, d["swing_scale"] * d["lag_front_deg"],
                                         d["swing_scale"] * d["lag_windup_deg"]),
         *d["lag_turn_deg"], lag_power - d["whip_early"] * (lag_power - d["lag_release_deg"]),
         d["lag_release_deg"], d["lag_release_deg"] - d["lag_after_deg"], d["lag_follow_deg"], 0.0])
    elev = profile(
        all_t, [d["elev_rest_deg"], *_swing_pose(tl, *d["elev_swing_deg"]), *d["elev_turn_deg"],
                d["elev_release_deg"], d["elev_follow_deg"], d["elev_end_deg"]])
    e = d["elbow_deg"]
    elbow = profile(all_t, [e[0], *_swing_pose(tl, e[1], e[1]), e[2], e[2], e[2], e[3], e[4], e[5]])
    return lag, elev, elbow


def _heading_for_throw_along_x(d: dict, t: np.ndarray, psi: np.ndarray) -> float:
    """Constant heading offset putting the hand at -y at release, so it moves along +x.

    Uses the trunk-frame arm vector at release (lag only): the tilt is about the y axis, so
    the throw direction must be known before the chain is built.
    """
    lag_rel = np.radians(d["lag_release_deg"])
    arm_m = d["upper_arm_m"] + d["forearm_m"]
    arm_x = -np.sin(lag_rel) * arm_m
    arm_y = -(d["pivot_offset_m"] + d["shoulder_offset_m"]) - np.cos(lag_rel) * arm_m
    psi_rel = np.interp(d["timeline"].release_s, t, psi)
    return float(-np.pi / 2 - np.arctan2(arm_y, arm_x) - psi_rel)


def _pivot_path(d: dict, t: np.ndarray, profile) -> np.ndarray:
    """Pivot across the circle along +x; hip height with knee dip and the final extension."""
    tl = d["timeline"]
    t_rel = tl.release_s
    travel = progress_profile(
        t, [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
            t_rel, tl.follow_end_s], [0.0, *d["travel_speeds"], 0.0],
        d["travel_m"] + d["travel_after_m"])
    active = smooth_window(t, tl.windup_s, tl.follow_end_s, 0.2)
    x = travel - 0.5 * d["travel_m"] - 0.1
    y = profile([tl.windup_s, tl.single1_end_s, tl.flight_end_s, t_rel, tl.follow_end_s],
                [0.0, *d["sideways_m"]]) + active * d["wobble_m"] * d["wobble"]
    hip, dip = d["hip_height_m"], d["knee_dip_m"]
    z = profile([tl.windup_s, tl.entry_end_s, tl.single2_end_s, t_rel, tl.follow_end_s],
                [hip - 0.3 * dip, hip - dip, hip - dip, hip + d["rise_release_m"], hip - 0.3 * dip])
    return np.stack([x, y, z], -1)


def _forearm_roll_deg(d: dict, t: np.ndarray, profile) -> np.ndarray:
    """Pronation: knots ~0.5 s apart plus a slow wave, at its own pace rather than the turn's."""
    tl = d["timeline"]
    roll_t = [tl.move_s, tl.windup_s, tl.single1_end_s, tl.release_s, tl.follow_end_s, tl.rest_s]
    roll = profile(roll_t, d["roll_span_deg"] * np.asarray(d["roll_knots_frac"]))
    wave = d["roll_wave_deg"] * np.sin(2 * np.pi * d["roll_hz"] * (t - tl.move_s) + d["roll_phase_rad"])
    return roll + smooth_window(t, tl.move_s, tl.rest_s, 0.3) * wave


def _strap_on_wrist(d: dict, profile) -> np.ndarray:
    """The share of wrist flexion/deviation the unit follows (its strap sits over the joint)."""
    tl = d["timeline"]
    wrist_t = [tl.move_s, tl.windup_s, tl.single2_end_s, tl.release_s, tl.rest_s]
    flex = profile(wrist_t, d["wrist_flex_deg"])
    dev = profile(wrist_t, d["wrist_dev_deg"])
    return rot_y(np.radians(d["wrist_share"] * flex)) @ rot_z(np.radians(d["wrist_share"] * dev))
