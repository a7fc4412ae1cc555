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
    cumulative_integral,
    draw_timeline,
    cached_profile,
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
SWING_PEAK_MPS = 8.0  # preliminary swings stay well below throwing speed


def motion(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> Motion:
    d = _draw(rng, time_s)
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


def _draw(rng: np.random.Generator, time_s: np.ndarray) -> dict:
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
    return d


def _build(d: dict, time_s: np.ndarray, rate_knot: float, tilt_deg: float):
    tl = d["timeline"]
    t = time_s
    cache = d.setdefault("_profiles", {})

    def profile(knot_t, knot_v):
        return cached_profile(cache, t, knot_t, knot_v)

    ext = tl.swing_extremes_s
    t_rel = tl.release_s
    rad = np.radians
    # knot instants shared by the joint profiles: rest, swings, turn phases, release, after
    turn_t = [tl.entry_end_s, tl.single1_end_s, tl.single2_end_s]
    swing_pose = lambda front, back: [front if i % 2 == 0 else back for i in range(len(ext))]

    # trunk heading: swings (rest-to-rest cubics), the turn integrated from its rate, a reverse
    reach = d["pivot_offset_m"] + d["shoulder_offset_m"] + d["upper_arm_m"] + d["forearm_m"]
    half_durations = np.diff([tl.move_s, *ext])
    max_sweep = np.degrees(SWING_PEAK_MPS / 1.5 * half_durations.min() / reach)
    sweep = min(d["swing_front_deg"] + d["windup_deg"], max_sweep)
    front = d["swing_front_deg"] * sweep / (d["swing_front_deg"] + d["windup_deg"])
    psi_swing = profile([tl.move_s, *ext], [0.0, *swing_pose(front, front - sweep)])
    rate_t = [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
              0.5 * (tl.single2_end_s + t_rel), t_rel, t_rel + d["decel_time_s"], tl.follow_end_s]

    def turn_rate(mid: float) -> np.ndarray:
        power = mid * d["rate_power_ratio"]
        return profile(rate_t, [
            0.0, mid * d["rate_entry_ratio"], mid, mid * d["rate_flight_ratio"], power,
            power + d["delivery_gain_early"] * (rate_knot - power), rate_knot,
            rate_knot * d["decel_ratio"], 0.0])

    # the mid-turn rate that makes the turn ~1.5 revolutions whatever the release speed (a slow
    # thrower turns as far, with a weaker delivery), kept to 25-65 % of the release rate
    i_rel = int(np.argmin(np.abs(t - t_rel)))
    target = rad(d["trunk_turn_target_deg"])
    lo, hi = 0.25 * rate_knot, 0.65 * rate_knot
    turned_lo = cumulative_integral(t, turn_rate(lo))[i_rel]
    turned_hi = cumulative_integral(t, turn_rate(hi))[i_rel]
    mid = float(np.clip(lo + (target - turned_lo) * (hi - lo) / (turned_hi - turned_lo), lo, hi))
    psi_turn = cumulative_integral(t, turn_rate(mid))
    d["_rate_mid_frac"] = mid / rate_knot
    psi_reverse = -profile([tl.follow_end_s, tl.rest_s], [0.0, rad(d["reverse_deg"])])
    psi = rad(psi_swing) + psi_turn + psi_reverse
    d["_trunk_turn_deg"] = np.degrees(np.interp(t_rel, t, psi_turn))

    # arm lag (horizontal extension) and elevation (abduction - 90 deg), elbow flexion
    all_t = [tl.move_s, *ext, *turn_t, t_rel, tl.follow_end_s, tl.rest_s]
    # the whip: the lag held into the delivery, then closed fastest just before release
    lag_power = d["lag_turn_deg"][-1]
    lag = profile(
        [tl.move_s, *ext, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
         0.5 * (tl.single2_end_s + t_rel), t_rel, t_rel + 0.5 * d["decel_time_s"] + 0.05,
         tl.follow_end_s, tl.rest_s],
        [d["lag_rest_deg"], *swing_pose(d["lag_front_deg"], d["lag_windup_deg"]), *d["lag_turn_deg"],
         lag_power - d["whip_early"] * (lag_power - d["lag_release_deg"]), d["lag_release_deg"],
         d["lag_release_deg"] - d["lag_after_deg"], d["lag_follow_deg"], 0.0])
    elev = profile(
        all_t, [d["elev_rest_deg"], *swing_pose(*d["elev_swing_deg"]), *d["elev_turn_deg"],
                   d["elev_release_deg"], d["elev_follow_deg"], d["elev_end_deg"]])
    el_v = d["elbow_deg"]
    elbow = profile(all_t, [el_v[0], *swing_pose(el_v[1], el_v[1]), el_v[2], el_v[2], el_v[2],
                                    el_v[3], el_v[4], el_v[5]])

    # trunk posture and the spin axis' backward tilt (calibrated in the delivery)
    post_t = [tl.move_s, tl.windup_s, tl.single1_end_s, t_rel, tl.follow_end_s, tl.rest_s]
    lean = profile(post_t, d["lean_deg"])
    bend = profile(post_t, d["bend_deg"])
    tilt = profile(
        [tl.windup_s, tl.single1_end_s, tl.single2_end_s, t_rel + 0.02, tl.follow_end_s, tl.rest_s],
        [0.0, d["spin_tilt_turn_deg"], 0.7 * tilt_deg, tilt_deg, 0.3 * tilt_deg, 0.0])
    # (the tilt fades over the follow-through: the arm wraps round the body instead of circling
    # on up; any faster and the un-tilting itself would sweep the hand faster than at release)

    # world heading of the throw: rotate so the release velocity points along +x. The hand's
    # horizontal angle about the pivot at release, from the trunk-frame arm vector:
    lag_rel = rad(d["lag_release_deg"])
    arm_x = -np.sin(lag_rel) * (d["upper_arm_m"] + d["forearm_m"])
    arm_y = -(d["pivot_offset_m"] + d["shoulder_offset_m"]) - np.cos(lag_rel) * (d["upper_arm_m"] + d["forearm_m"])
    hand_angle_in_trunk = np.arctan2(arm_y, arm_x)
    psi_rel = np.interp(t_rel, t, psi)
    heading0 = -np.pi / 2 - hand_angle_in_trunk - psi_rel  # hand at -y at release: moving +x
    psi = psi + heading0

    # pivot: across the circle along +x, hip height with knee dip and the final extension
    travel = progress_profile(
        t, [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
            t_rel, tl.follow_end_s], [0.0, *d["travel_speeds"], 0.0],
        d["travel_m"] + d["travel_after_m"])
    active = smooth_window(t, tl.windup_s, tl.follow_end_s, 0.2)
    pivot_x = travel - 0.5 * d["travel_m"] - 0.1
    pivot_y = profile([tl.windup_s, tl.single1_end_s, tl.flight_end_s, t_rel, tl.follow_end_s],
                           [0.0, *d["sideways_m"]]) + active * d["wobble_m"] * d["wobble"]
    hip = d["hip_height_m"]
    pivot_z = profile(
        [tl.windup_s, tl.entry_end_s, tl.single2_end_s, t_rel, tl.follow_end_s],
        [hip - 0.3 * d["knee_dip_m"], hip - d["knee_dip_m"], hip - d["knee_dip_m"],
         hip + d["rise_release_m"], hip - 0.3 * d["knee_dip_m"]])
    pivot = np.stack([pivot_x, pivot_y, pivot_z], -1)

    # the chain
    tilt_axis = np.array([0.0, -1.0, 0.0])  # x cross z: tilts up towards -x, the release +x rises
    trunk = rot_axis(tilt_axis, rad(tilt)) @ rot_z(psi) @ rot_y(rad(lean)) @ rot_x(rad(bend))
    shoulder = pivot + np.einsum(
        "nij,j->ni", trunk, [0.0, -(d["pivot_offset_m"] + d["shoulder_offset_m"]), d["shoulder_above_hip_m"]])
    # upper-arm frame, T-pose reference: x along the arm (trunk -y), y forward, z up (back of hand)
    t_pose = rot_z(np.array(-np.pi / 2))
    upper = trunk @ rot_z(-rad(lag)) @ rot_x(-rad(elev)) @ t_pose
    elbow_pos = shoulder + d["upper_arm_m"] * upper[:, :, 0]
    roll_knots = d["roll_span_deg"] * np.asarray(d["roll_knots_frac"])
    roll_wave = d["roll_wave_deg"] * np.sin(2 * np.pi * d["roll_hz"] * (t - tl.move_s) + d["roll_phase_rad"])
    # knots ~0.5 s apart: pronation runs at its own, slower pace than the turn
    roll_t = [tl.move_s, tl.windup_s, tl.single1_end_s, t_rel, tl.follow_end_s, tl.rest_s]
    roll = profile(roll_t, roll_knots)
    roll = roll + smooth_window(t, tl.move_s, tl.rest_s, 0.3) * roll_wave
    forearm = upper @ rot_z(rad(elbow)) @ rot_x(rad(roll))
    wrist_t = [tl.move_s, tl.windup_s, tl.single2_end_s, t_rel, tl.rest_s]
    flex = profile(wrist_t, d["wrist_flex_deg"])
    dev = profile(wrist_t, d["wrist_dev_deg"])
    strap = rot_y(rad(d["wrist_share"] * flex)) @ rot_z(rad(d["wrist_share"] * dev))
    wrist = elbow_pos + d["forearm_m"] * forearm[:, :, 0]
    position = wrist + WRIST_HALF_THICKNESS_M * forearm[:, :, 2] + d["sway_m"] * d["sway"]
    rotation = forearm @ strap @ d["mount"]
    i_rel = int(np.argmin(np.abs(t - t_rel)))
    spin_axis = rot_axis(tilt_axis, rad(tilt[i_rel])) @ np.array([0.0, 0.0, 1.0])
    arm = position[i_rel] - pivot[i_rel]
    d["_radius_release_m"] = float(np.linalg.norm(arm - spin_axis * (arm @ spin_axis)))
    return position, rotation
