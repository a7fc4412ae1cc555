"""keyframe_ik's arm and sensor: soft reach limit, two-link IK, the sensor frame on the forearm,
and the small deviations of a throw (split from keyframe_ik.py unchanged, to keep files under 800 lines)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import band_limited_noise, gaussian_blur, knot_profile, rot_x, rot_y, rot_z, smooth_window

ELBOW_PULL_S = 0.08  # the elbow reference settles back to 'down' over about this time
TABLE_BLUR_S = 0.01  # blur of profiles read from tables by linear interpolation (their kinks)
JOINT_BLUR_S = 0.02  # blur of the wrist path and the shoulder's following (see _blur_round_axis)
RADIUS_BLUR_S = 0.01  # ... its distance from the axis only 10 ms: it falls fast after release
# (30 cm in 60 ms), and a 20 ms blur pulled the release radius in and bent the elbow to 40 deg
MIN_REACH = 0.4  # the wrist-shoulder distance is kept above this share of the arm length ...
MAX_REACH = 0.995  # ... and soft-limited to this share of the arm length
REACH_SOFTNESS = 0.008  # share of the arm length over which the soft limit bends


# --- arm: soft reach limit, two-link IK, sensor frame -----------------------------------------


@dataclass
class Arm:
    """Joint centres on the grid (world frame, m), exposed so tests can check the IK."""

    shoulder_m: np.ndarray
    elbow_m: np.ndarray
    wrist_m: np.ndarray
    upper_arm_m: float
    forearm_m: float


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _shoulder_follows(shoulder: np.ndarray, wrist: np.ndarray, arm_m: float) -> np.ndarray:
    """Where the path runs out of reach the shoulder follows the hand (trunk leaning into the
    throw): a smooth (softplus) cap on |wrist - shoulder|; the hand path itself is kept."""
    offset = wrist - shoulder
    dist = np.linalg.norm(offset, axis=1)
    cap, soft = MAX_REACH * arm_m, REACH_SOFTNESS * arm_m
    limited = cap - soft * np.logaddexp(0.0, (cap - dist) / soft)
    floor = MIN_REACH * arm_m  # and backs off where the hand comes too close (elbow folded shut)
    limited = floor + soft * np.logaddexp(0.0, (limited - floor) / soft)
    return wrist - offset * (limited / dist)[:, None]


def _blur_round_axis(time_s: np.ndarray, wrist: np.ndarray, pivot_xy: np.ndarray) -> np.ndarray:
    """The wrist path blurred in cylindrical coordinates round the body's rotation
    axis (angle, distance, height), so the blur does not pull a fast circle inwards (in x, y, z
    it would, by a * sigma^2 / 2: 8 cm at 40 g, bending the elbow at release).
    Why blur at all: every step above is C2 only in the mathematical sense (the spline's
    curvature is piecewise linear in its parameter, so walked at 20+ m/s the acceleration kinks
    at a key every 10-20 ms), leaving 3e-4 of the acceleration's energy above 50 Hz, which
    human motion does not have and a 476 Hz IMU cannot carry."""
    rel = wrist[:, :2] - pivot_xy
    angle = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    cyl = [angle, np.hypot(rel[:, 0], rel[:, 1]), wrist[:, 2]]
    angle, radius, z = (gaussian_blur(time_s, c, sigma) for c, sigma in zip(cyl, (JOINT_BLUR_S, RADIUS_BLUR_S, JOINT_BLUR_S)))
    return np.column_stack([pivot_xy + radius[:, None] * np.column_stack([np.cos(angle), np.sin(angle)]), z])


def _blur_arm_vector(time_s: np.ndarray, arm_vec: np.ndarray) -> np.ndarray:
    """Shoulder-to-wrist vectors with their length and their direction blurred apart: the soft
    reach limit bends over 5 mm (a sharp feature at 25 m/s), a blurred length stays below the
    limit, and a blurred unit vector, renormalised, keeps the direction of an arm swinging at an
    even rate (blurring the vector itself would shorten a swinging arm)."""
    length = np.linalg.norm(arm_vec, axis=1)
    direction = arm_vec / length[:, None]
    length = gaussian_blur(time_s, length, JOINT_BLUR_S)
    direction = _unit(np.column_stack([gaussian_blur(time_s, direction[:, j], JOINT_BLUR_S) for j in range(3)]))
    return length[:, None] * direction


def _elbow_reference(time_s: np.ndarray, n: np.ndarray, t_rest_s: float) -> np.ndarray:
    """Unit vectors perpendicular to the shoulder-wrist direction n, low: carried from sample to
    sample with the least turning (so an arm passing through vertical does not flip it) and
    pulled towards 'down' with a time constant of ELBOW_PULL_S. Computed every few samples and
    interpolated (then re-projected)."""
    step = 4
    dt = float(time_s[1] - time_s[0]) * step
    # the pull fades out over the return to rest: with the hanging arm near vertical it is weak,
    # and a reference still settling kept the elbow drifting (up to 0.15 m/s, 80 dps) through
    # the final stillness; faded out, the arm holds whatever pose the return ended in
    pull = dt / ELBOW_PULL_S * smooth_window(time_s[::step], -1.0, t_rest_s, 0.3)
    coarse = n[::step]
    out = np.empty_like(coarse)
    bx, by, bz = 0.0, 0.0, -1.0
    for k, (nx, ny, nz) in enumerate(coarse.tolist()):
        bz -= pull[k] * (1.0 - abs(nz))  # towards down, weaker as the arm nears vertical
        dot = bx * nx + by * ny + bz * nz
        bx, by, bz = bx - dot * nx, by - dot * ny, bz - dot * nz
        norm = (bx * bx + by * by + bz * bz) ** 0.5
        bx, by, bz = bx / norm, by / norm, bz / norm
        out[k] = (bx, by, bz)
    t_coarse = time_s[::step]  # linear between the coarse samples: blurred, or a kink every 4
    b = np.column_stack([gaussian_blur(time_s, np.interp(time_s, t_coarse, out[:, j]), TABLE_BLUR_S)
                         for j in range(3)])
    return _unit(b - np.sum(b * n, axis=1, keepdims=True) * n)


def _knots_from(t0: float, t1: float, pace_s: np.ndarray) -> np.ndarray:
    t = t0 + np.concatenate([[0.0], np.cumsum(pace_s)])
    return np.append(t[t < t1 - 0.15], t1)


def _arm_and_sensor(d: dict, body: dict, wrist: np.ndarray, time_s: np.ndarray):
    l1, l2 = d["upper_arm_m"], d["forearm_m"]
    shoulder = body["shoulder"] + body["sway"]
    wrist = _blur_round_axis(time_s, wrist, body["pivot"])
    shoulder = wrist - _blur_arm_vector(time_s, wrist - _shoulder_follows(shoulder, wrist, l1 + l2))
    to_wrist = wrist - shoulder
    dist = np.linalg.norm(to_wrist, axis=1)
    n = to_wrist / dist[:, None]
    # swivel: the elbow hangs low (a reference carried along with the arm, pulled towards the
    # downward direction off the shoulder-wrist line), turned about that line by a smooth swivel
    t_move, t_rest = d["t_move_s"], d["t_rest_s"]
    sw_t = [t_move, d["t_windup_s"], d["t_single1_end_s"], d["t_release_s"], d["t_follow_end_s"], t_rest]
    swivel = np.radians(knot_profile(time_s, sw_t, d["_swivel_deg"]))
    b0 = _elbow_reference(time_s, n, t_rest)
    b = np.cos(swivel)[:, None] * b0 + np.sin(swivel)[:, None] * np.cross(n, b0)
    cos_a = np.clip((l1**2 + dist**2 - l2**2) / (2 * l1 * dist), -1.0, 1.0)
    elbow = shoulder + l1 * (cos_a[:, None] * n + np.sqrt(1 - cos_a**2)[:, None] * b)
    # forearm frame: x elbow -> wrist, y towards the elbow's side of the shoulder-wrist line
    x = _unit(wrist - elbow)
    y = _unit(b - np.sum(b * x, axis=1, keepdims=True) * x)
    forearm = np.stack([x, y, np.cross(x, y)], axis=-1)  # columns: forearm axes in world
    # pronation/supination at its own pace, wrist flexion/deviation partly followed by the strap
    kt = _knots_from(t_move, t_rest, d["_roll_pace_s"])
    roll_v = d["roll_bias_deg"] + d["roll_span_deg"] * d["_roll_knots"][: len(kt)]
    roll = np.radians(knot_profile(time_s, kt, roll_v))
    flex = np.radians(knot_profile(time_s, kt, d["_wrist_knots_deg"][0][: len(kt)]))
    dev = np.radians(knot_profile(time_s, kt, d["_wrist_knots_deg"][1][: len(kt)]))
    rolled = forearm @ rot_x(roll)
    strap = rot_x(np.radians(d["mount_strap_roll_deg"]))
    back_of_forearm = (rolled @ strap)[:, :, 2]
    k = d["strap_follow"]
    sensor_to_world = rolled @ rot_y(k * flex) @ rot_z(k * dev) @ d["_mount"]
    position = wrist - d["sensor_proximal_m"] * x + d["sensor_height_m"] * back_of_forearm
    return position, sensor_to_world, Arm(shoulder, elbow, wrist, l1, l2)


# --- build and calibrate ----------------------------------------------------------------------


def _deviations(d: dict, time_s: np.ndarray, seeds, amplitude_m: float, low_hz: float, high_hz: float,
                window: np.ndarray) -> np.ndarray:
    cols = [band_limited_noise(np.random.default_rng(int(s)), time_s, low_hz, high_hz) for s in seeds]
    return amplitude_m * np.column_stack(cols) * window[:, None]
