"""A kinematic discus turn: the hand on a moving, tilting, wobbling circle.

The hand is described in cylindrical terms about the body's rotation axis: a hand angle phi(t)
(integrated from a hand-speed profile), a radius r(t), a height z(t) and the axis' position c(t)
moving across the circle. Each of rotation rate, radius, height, centre x and y, forearm roll and
forearm pitch carries its own band-limited (0.5-4 Hz) random perturbation, drawn independently.

The rise of the hand to release comes from a tilted orbit: in the delivery the height follows
z_base + r * k * L * tanh((phi - phi_release) / L). Its slope at release is k (so the release angle
is about atan k), and it falls to L * r * k below z_base behind the thrower: the low point at the
back of the turn. k is calibrated so the measured release angle hits the drawn one; the release
hand-speed knot is calibrated so the measured peak speed hits the caller's target.
"""

from __future__ import annotations

import numpy as np

from .base import (
    Motion,
    band_limited_noise,
    cumulative_integral,
    draw_timeline,
    gaussian_blur,
    cached_profile,
    check_grid,
    progress_profile,
    mounting_rotation,
    peak_speed_mps,
    release_angle_deg,
    rot_x,
    rot_y,
    rot_z,
    smooth_window,
)

WRIST_HALF_THICKNESS_M = 0.025  # the sensor sits this far from the forearm axis, on its back
# The forearm is pointed from a point on the rotation axis at shoulder height: its rate of
# change is then that of the hand about the axis (v / r), as on a real tilted orbit. Pointing it
# from the shoulder itself (0.2 m off the axis) would exaggerate the elevation rate on the fast
# rise to release.
HEIGHT_SCALE_M = 1.0  # the height wobble is 5-15 % of this (the hand spans ~1 m in a throw)
ORBIT_BLUR_S = 0.02
PITCH_SCALE_DEG = 30.0  # forearm pitch range over a throw: the scale of the pitch wobble
SWING_PEAK_MPS = 8.0  # preliminary swings stay well below throwing speed ...
SWING_PEAK_OF_RELEASE = 0.4  # ... and below the turn's, on slow throws too


def motion(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> Motion:
    check_grid(time_s)
    if not 5.0 <= release_speed_mps <= 30.0:
        raise ValueError(f"release speed must be 5-30 m/s, got {release_speed_mps}")
    draw = _draw(rng, time_s, release_speed_mps)
    speed_knot = release_speed_mps * 0.95
    tilt_slope = np.tan(np.radians(draw["release_angle_target_deg"]))
    height_fix_m = 0.0  # cancels the height wobble at the release instant
    release_index = int(np.argmin(np.abs(time_s - draw["t_release_s"])))
    for iteration in range(12):
        position, rotation = _build(draw, time_s, speed_knot, tilt_slope, height_fix_m)
        peak = peak_speed_mps(time_s, position)
        angle = release_angle_deg(time_s, position, draw["t_release_s"])
        height_error_m = draw["height_release_m"] - position[release_index, 2]
        speed_ok = abs(peak / release_speed_mps - 1) < 0.003
        angle_ok = abs(angle - draw["release_angle_target_deg"]) < 0.2
        if speed_ok and angle_ok and abs(height_error_m) < 0.01:
            break
        speed_knot *= release_speed_mps / peak
        height_fix_m += height_error_m
        tilt_slope = np.tan(
            np.clip(np.arctan(tilt_slope) + np.radians(draw["release_angle_target_deg"] - angle), 0.1, 1.2)
        )
    params = {k: float(v) for k, v in draw.items() if np.isscalar(v) and not k.startswith("_")}
    params.update(
        release_height_fix_m=float(height_fix_m),
        release_hand_speed_knot_mps=float(speed_knot),
        calibration_iterations=float(iteration + 1),
        tilt_slope_at_release=float(tilt_slope),
        peak_speed_mps=peak,
        release_angle_deg=angle,
        release_height_m=float(position[release_index, 2]),
        low_point_height_m=float(
            position[(time_s > draw["t_windup_s"]) & (time_s < draw["t_release_s"]), 2].min()
        ),
    )
    return Motion(time_s, position, rotation, float(draw["t_release_s"]), params)


def _draw(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> dict:
    """Every random number of one throw, drawn up front so the calibration loop is deterministic."""
    tl = draw_timeline(rng, float(time_s[-1]))
    d: dict = dict(tl.as_params())
    d["timeline"] = tl
    d["release_angle_target_deg"] = rng.uniform(30.0, 42.0)
    # hand angle: start at the right side, swing forward across the front, back behind the body
    d["rest_angle_offset_deg"] = rng.uniform(0.0, 40.0)  # hand ahead of the right side at rest
    d["swing_front_deg"] = rng.uniform(0.0, 30.0)
    d["windup_back_deg"] = rng.uniform(100.0, 150.0)  # trunk 80-130 deg back plus the arm's lag
    d["reverse_deg"] = rng.uniform(10.0, 40.0)  # the athlete checks and turns back a little
    # hand speed about the axis (m/s): accelerating through the turn, most gained in delivery
    # (8-12 m/s at mid-turn for a ~24 m/s release, so as fractions of the release speed)
    d["speed_entry_frac"] = rng.uniform(0.22, 0.32)
    d["speed_mid_frac"] = rng.uniform(0.33, 0.45)
    d["release_speed_mps"] = release_speed_mps
    d["speed_entry_mps"] = d["speed_entry_frac"] * release_speed_mps
    d["speed_mid_mps"] = d["speed_mid_frac"] * release_speed_mps
    d["speed_flight_ratio"] = rng.uniform(0.95, 1.05)
    d["speed_power_ratio"] = rng.uniform(1.0, 1.12)
    d["delivery_gain_early"] = rng.uniform(0.65, 0.8)  # share of the delivery's gain by mid-way
    d["decel_time_s"] = rng.uniform(0.15, 0.3)
    d["decel_ratio"] = rng.uniform(0.7, 0.85)
    # radius of the hand about the rotation axis (m)
    d["radius_rest_m"] = rng.uniform(0.45, 0.7)
    d["radius_windup_m"] = rng.uniform(1.0, 1.25)
    d["radius_back_m"] = rng.uniform(1.1, 1.4)
    d["radius_release_m"] = rng.uniform(1.0, 1.35)
    d["radius_follow_m"] = rng.uniform(0.5, 0.8)
    d["radius_end_m"] = rng.uniform(0.3, 0.5)
    # heights (m above ground)
    d["height_rest_m"] = rng.uniform(0.95, 1.2)
    d["height_front_m"] = rng.uniform(1.1, 1.4)
    d["height_windup_m"] = rng.uniform(1.25, 1.55)
    d["height_turn_m"] = rng.uniform(1.3, 1.5)
    d["height_release_m"] = rng.uniform(1.45, 1.8)
    d["rise_after_m"] = rng.uniform(0.4, 0.6)  # the arm carries on upwards after release
    d["height_low_m"] = rng.uniform(0.85, 1.15)
    d["height_follow_m"] = rng.uniform(1.2, 1.5)
    d["height_end_m"] = rng.uniform(0.8, 1.0)
    d["shoulder_height_m"] = rng.uniform(1.45, 1.6)
    d["knee_dip_m"] = rng.uniform(0.08, 0.2)
    d["tilt_slope_turn"] = rng.uniform(0.05, 0.2)
    # the rotation axis crossing the circle (m), not at constant speed, with sideways wobble
    d["travel_m"] = rng.uniform(1.5, 2.2)
    # speed of the axis across the circle (m/s, relative: scaled to the travel): slow while
    # pivoting on the left foot, fastest in the airborne part, slowed by the left leg's block
    d["travel_speeds"] = [rng.uniform(0.3, 0.6), rng.uniform(0.8, 1.0), 1.0,
                          rng.uniform(0.6, 0.9), rng.uniform(0.1, 0.3), rng.uniform(0.0, 0.15)]
    d["travel_after_m"] = rng.uniform(0.0, 0.15)
    d["sideways_m"] = rng.uniform(-0.12, 0.12, 4)
    # forearm roll (pronation +) and pitch, each at its own pace
    d["roll_span_deg"] = rng.uniform(20.0, 60.0)
    d["roll_hz"] = rng.uniform(0.3, 1.0)
    d["roll_phase_rad"] = rng.uniform(0, 2 * np.pi)
    d["roll_bias_deg"] = rng.uniform(-20.0, 20.0)
    d["pitch_bias_deg"] = rng.uniform(-10.0, 10.0)
    # perturbations: relative peak amplitudes (5-15 %) and their independent noise signals
    for name in ("rate", "radius", "height", "roll", "pitch"):
        d[f"perturb_{name}_rel"] = rng.uniform(0.05, 0.15)
    d["perturb_centre_m"] = rng.uniform(0.05, 0.15, 2)  # peak, ~3-8 % of the travel
    d["noise"] = {
        name: band_limited_noise(rng, time_s)
        for name in ("rate", "radius", "height", "centre_x", "centre_y", "roll", "pitch")
    }
    d["sway"] = np.stack([band_limited_noise(rng, time_s, 0.1, 0.6, 4) for _ in range(3)], -1)
    d["sway_m"] = rng.uniform(0.0005, 0.0015)  # postural sway, well under 5 mm
    d["mount"], mount_info = mounting_rotation(rng, rng.uniform(-40.0, 40.0))
    d.update(mount_info)
    return d


def _build(d: dict, time_s: np.ndarray, speed_knot: float, tilt_slope: float, height_fix_m: float):
    """The hand for one guess of the calibrated triple (speed knot, tilt slope, height fix)."""
    tl = d["timeline"]
    t = time_s
    cache = d.setdefault("_profiles", {})

    def profile(knot_t, knot_v):
        return cached_profile(cache, t, knot_t, knot_v)

    active = smooth_window(t, tl.move_s, tl.rest_s, 0.25)  # perturbations only while moving

    def perturbed(value: np.ndarray, name: str) -> np.ndarray:
        return value * (1 + active * d[f"perturb_{name}_rel"] * d["noise"][name])

    radius = perturbed(_radius_profile(d, profile), "radius")
    phi = _hand_angle(d, t, profile, speed_knot, radius, perturbed)
    height = _height(d, t, profile, radius, phi, tilt_slope, height_fix_m)
    height = height + active * d["perturb_height_rel"] * HEIGHT_SCALE_M * d["noise"]["height"]
    centre_x, centre_y = _centre(d, t, profile)
    centre_x = centre_x + active * d["perturb_centre_m"][0] * d["noise"]["centre_x"]
    centre_y = centre_y + active * d["perturb_centre_m"][1] * d["noise"]["centre_y"]
    wrist = np.stack([centre_x + radius * np.cos(phi), centre_y + radius * np.sin(phi), height], -1)

    # forearm frame: x out along the forearm, z out of the back of the wrist (palm down holding
    # the discus), then roll and pitch at their own pace
    shoulder_z = profile(_dip_times(tl), [d["shoulder_height_m"], d["shoulder_height_m"] - d["knee_dip_m"],
                                          d["shoulder_height_m"] - d["knee_dip_m"], d["shoulder_height_m"]])
    elevation = np.arctan2(height - shoulder_z, radius)
    roll_wave = np.sin(2 * np.pi * d["roll_hz"] * (t - tl.move_s) + d["roll_phase_rad"])
    roll_deg = active * (d["roll_bias_deg"] + 0.5 * d["roll_span_deg"] * roll_wave)
    roll = perturbed(np.radians(roll_deg), "roll")
    pitch = active * np.radians(d["pitch_bias_deg"] + d["perturb_pitch_rel"] * PITCH_SCALE_DEG * d["noise"]["pitch"])
    forearm = rot_z(phi) @ rot_y(-elevation) @ rot_x(roll) @ rot_y(pitch)
    position = wrist + WRIST_HALF_THICKNESS_M * forearm[:, :, 2] + d["sway_m"] * d["sway"]
    return position, forearm @ d["mount"]


def _dip_times(tl) -> list[float]:
    return [tl.windup_s, tl.single1_end_s, tl.single2_end_s, tl.release_s]


def _radius_profile(d: dict, profile) -> np.ndarray:
    """Arm out for the swings and the turn, across the body after release, then hanging."""
    tl = d["timeline"]
    ext = tl.swing_extremes_s
    t_rel = tl.release_s
    knot_t = [tl.move_s, *ext, tl.entry_end_s, tl.single1_end_s, tl.single2_end_s,
              t_rel - 0.05, t_rel + 0.05, tl.follow_end_s, tl.rest_s]
    knot_v = [d["radius_rest_m"]] + [d["radius_windup_m"]] * len(ext) + [
        0.5 * (d["radius_windup_m"] + d["radius_back_m"]), d["radius_back_m"],
        0.5 * (d["radius_back_m"] + d["radius_release_m"]), d["radius_release_m"],
        d["radius_release_m"], d["radius_follow_m"], d["radius_end_m"]]
    return profile(knot_t, knot_v)


def _hand_angle(d: dict, t: np.ndarray, profile, speed_knot: float, radius, perturbed) -> np.ndarray:
    """Preliminary swings, the turn integrated from the hand speed, a small reverse (rad).

    Rotated so the hand is at -90 deg at release, i.e. the release velocity points along +x.
    """
    tl = d["timeline"]
    ext = tl.swing_extremes_s
    t_rel = tl.release_s
    # a preliminary swing is not a throw: its sweep is capped so the hand stays under the cap
    # (a rest-to-rest cubic peaks at 1.5x its mean speed)
    half_durations = np.diff([tl.move_s, *ext])
    cap_mps = min(SWING_PEAK_MPS, SWING_PEAK_OF_RELEASE * d["release_speed_mps"])
    max_sweep_deg = np.degrees(cap_mps / 1.5 * half_durations.min() / d["radius_windup_m"])
    sweep = min(d["swing_front_deg"] + d["windup_back_deg"], max_sweep_deg)
    front = d["swing_front_deg"] * sweep / (d["swing_front_deg"] + d["windup_back_deg"])
    swing_v = [0.0] + [front if i % 2 == 0 else front - sweep for i in range(len(ext))]
    swing_angle = np.radians(profile([tl.move_s, *ext], swing_v))
    speed_power = d["speed_mid_mps"] * d["speed_power_ratio"]
    speed_t = [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
               0.5 * (tl.single2_end_s + t_rel), t_rel, t_rel + d["decel_time_s"], tl.follow_end_s]
    speed_v = [0.0, d["speed_entry_mps"], d["speed_mid_mps"],
               d["speed_mid_mps"] * d["speed_flight_ratio"], speed_power,
               speed_power + d["delivery_gain_early"] * (speed_knot - speed_power), speed_knot,
               speed_knot * d["decel_ratio"], 0.0]
    hand_speed = perturbed(profile(speed_t, speed_v), "rate")
    turn_angle = cumulative_integral(t, hand_speed / radius)
    reverse = -np.radians(profile([tl.follow_end_s, tl.rest_s], [0.0, d["reverse_deg"]]))
    phi_rel_unshifted = np.interp(t_rel, t, swing_angle + turn_angle)
    return swing_angle + turn_angle + reverse - phi_rel_unshifted - np.pi / 2


def _height(d: dict, t: np.ndarray, profile, radius, phi, tilt_slope: float, height_fix_m: float) -> np.ndarray:
    """Knee dip in the turn, the tilted orbit rising to release, the arm down at the end."""
    tl = d["timeline"]
    ext = tl.swing_extremes_s
    t_rel = tl.release_s
    dip_t = _dip_times(tl)
    z_t = [tl.move_s, *ext, *dip_t[1:3], t_rel - 0.04, t_rel + 0.04, tl.follow_end_s, tl.rest_s]
    z_v = [d["height_rest_m"]] + [d["height_front_m"] if i % 2 == 0 else d["height_windup_m"]
                                  for i in range(len(ext))]
    z_v += [d["height_turn_m"] - d["knee_dip_m"], d["height_release_m"] - 0.5 * d["knee_dip_m"],
            d["height_release_m"], d["height_release_m"], d["height_follow_m"], d["height_end_m"]]
    z_base = profile(z_t, z_v)
    k = profile(
        [tl.windup_s, tl.entry_end_s, tl.flight_end_s, tl.single2_end_s, t_rel + 0.03,
         t_rel + 0.3, tl.follow_end_s],
        [0.0, d["tilt_slope_turn"], d["tilt_slope_turn"], tilt_slope, tilt_slope, 0.0, 0.0],
    )
    # tanh with its own scale on each side: slope k at release on both, so the join is C2
    drop = d["height_release_m"] - d["height_low_m"]
    u = phi + np.pi / 2  # hand angle past release
    scale_before = drop / (d["radius_release_m"] * tilt_slope)
    scale_after = d["rise_after_m"] / (d["radius_release_m"] * tilt_slope)
    scale = np.where(u < 0, scale_before, scale_after)
    # the two scales meet with a jump in jerk; a 20 ms blur rounds that corner of the acceleration
    orbit = gaussian_blur(t, radius * k * scale * np.tanh(u / scale), ORBIT_BLUR_S)
    # flat through release, so it moves the release height and not the release angle
    fix = profile([tl.single1_end_s, tl.single2_end_s, t_rel + 0.15, tl.follow_end_s],
                  [0.0, height_fix_m, height_fix_m, 0.0])
    return z_base + orbit + fix


def _centre(d: dict, t: np.ndarray, profile) -> tuple[np.ndarray, np.ndarray]:
    """Rotation axis: crosses the circle along +x during the turn, drifts sideways."""
    tl = d["timeline"]
    t_rel = tl.release_s
    cx_t = [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s, tl.single2_end_s,
            t_rel, tl.follow_end_s]
    travel = progress_profile(t, cx_t, [0.0, *d["travel_speeds"][:-1], 0.0],
                              d["travel_m"] + d["travel_after_m"])
    centre_y = profile([tl.windup_s, tl.single1_end_s, tl.flight_end_s, t_rel, tl.follow_end_s],
                       [0.0, *d["sideways_m"]])
    return travel - 0.5 * d["travel_m"] - 0.1, centre_y
