"""Rigid-body model of a thrower's wrist: pose channels -> world hand path and sensor orientation.

Written blind from the physics brief (round 6): nothing here comes from the project's own
generators or detector.

World frame: z up, gravity (0, 0, -G). Trunk frame: x forward, y left, z up, origin at the feet.
The model is built for a RIGHT-handed athlete; a left-handed one is the mirror image about the
world x-z plane (see `mirror_left`), so a right-hander turns counter-clockwise seen from above and
a left-hander clockwise.

Arm chain (all angles in radians, channels sampled on a fine grid):
  upper arm  A_u = Rz(h) Rx(-a) Ry(-f) A_hang    (A_hang maps the arm axis e_x to straight down)
  forearm    A_f = A_u Ry(-e) Rx(roll)           (elbow flexion e, forearm roll about its axis)
  wrist      = hip + Ry(pitch) (shoulder - hip + L_u A_u e_x + L_f A_f e_x) + offset
  world      P = body + Rz(heading) wrist,  R_sensor = Rz(heading) Ry(pitch) A_f S
with h the horizontal swing of the arm about the shoulder (negative: behind the body), a the
abduction (90 deg: horizontal to the side), f the flexion (forward while hanging) and S the strap's
fixed rotation (sensor frame -> forearm frame). Angles are given directly as smooth functions of
time, never solved from a direction, so the chain's gimbal lock does not create rates.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

G_MPS2 = 9.80665
FINE_HZ = 10_000.0  # the model is differentiated on this grid, then sampled at the IMU's rate
HIP_HEIGHT_M = 1.0

CHANNELS = ("heading", "pitch", "h", "a", "f", "e", "roll")
NEUTRAL = {"heading": 0.0, "pitch": 0.0, "h": 0.0, "a": np.radians(10.0), "f": 0.0,
           "e": np.radians(10.0), "roll": 0.0}


@dataclass
class Athlete:
    handed: str            # "right" or "left"
    upper_arm_m: float     # shoulder to elbow
    forearm_m: float       # elbow to the sensor on the wrist
    shoulder_half_m: float  # lateral distance of the throwing shoulder from the body's axis
    shoulder_height_m: float
    strap: np.ndarray = field(default_factory=lambda: np.eye(3))  # sensor -> forearm rotation


@dataclass
class Track:
    """Pose channels of one motion segment on its fine grid (local time from 0).

    heading is relative to the segment's start; body_m (N,3) is the feet's displacement in the
    frame of the heading at the start; offset_m (N,3) an extra hand displacement in the trunk frame
    (bob of the gait, the small translation of a shake)."""
    t_s: np.ndarray
    ch: dict[str, np.ndarray]
    body_m: np.ndarray
    offset_m: np.ndarray


def rot_x(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_y(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rot_z(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def euler_xyz(rx: float, ry: float, rz: float) -> np.ndarray:
    return rot_z(np.array(rz)) @ rot_y(np.array(ry)) @ rot_x(np.array(rx))


A_HANG = rot_y(np.array(np.pi / 2))  # arm axis e_x -> -z (straight down), arm z -> forward


def pose(track: Track, ath: Athlete, heading0: float, body0: np.ndarray):
    """World wrist position (N,3) and sensor orientation (N,3,3) for a right-handed model."""
    c = track.ch
    n = len(track.t_s)
    heading = heading0 + c["heading"]
    a_u = rot_z(c["h"]) @ rot_x(-c["a"]) @ rot_y(-c["f"]) @ A_HANG
    a_f = a_u @ rot_y(-c["e"]) @ rot_x(c["roll"])
    shoulder = np.array([0.0, -ath.shoulder_half_m, ath.shoulder_height_m])
    hip = np.array([0.0, 0.0, HIP_HEIGHT_M])
    arm = ath.upper_arm_m * a_u[..., :, 0] + ath.forearm_m * a_f[..., :, 0]
    pitch = rot_y(c["pitch"])
    trunk = hip + np.einsum("nij,nj->ni", pitch, (shoulder - hip) + arm) + track.offset_m
    yaw = rot_z(heading)
    body = body0 + np.einsum("ij,nj->ni", rot_z(np.array(heading0)), track.body_m)
    p_world = body + np.einsum("nij,nj->ni", yaw, trunk)
    r_forearm = yaw @ pitch @ a_f
    assert p_world.shape == (n, 3)
    return p_world, r_forearm


MIRROR = np.diag([1.0, -1.0, 1.0])


def mirror_left(p_world: np.ndarray, r_forearm: np.ndarray):
    """The left-handed athlete: the world mirrored about x-z (a proper rotation stays one: M R M)."""
    return p_world @ MIRROR, MIRROR @ r_forearm @ MIRROR


def rotation_log(r: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices (N,3,3), accurate for small and large angles < pi."""
    tr = np.clip((np.trace(r, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    ang = np.arccos(tr)
    v = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], -1) / 2
    s = np.sin(ang)
    scale = np.where(s > 1e-9, ang / np.where(s > 1e-9, s, 1.0), 1.0)
    return v * scale[:, None]


@dataclass
class Ideal:
    """Noise-free, unclipped signals on the fine grid."""
    t_s: np.ndarray
    p_world_m: np.ndarray
    v_world_mps: np.ndarray
    a_world_mps2: np.ndarray
    accel_sensor_g: np.ndarray  # specific force (a - g) in the sensor frame, g
    gyro_sensor_dps: np.ndarray
    r_sensor: np.ndarray        # sensor -> world


def _active_samples(track: Track) -> np.ndarray:
    """Indices where the pose moves, dilated so every gap between them is bordered by rest."""
    parts = [np.stack(list(track.ch.values()), -1), track.body_m, track.offset_m]
    moving = np.zeros(len(track.t_s), bool)
    for x in parts:
        step = np.any(np.diff(x, axis=0) != 0.0, axis=1)
        moving[1:] |= step
        moving[:-1] |= step
    keep = moving.copy()
    for k in range(1, 4):
        keep[k:] |= moving[:-k]
        keep[:-k] |= moving[k:]
    keep[:3] = True
    keep[-3:] = True
    return np.flatnonzero(keep)


def _subset(track: Track, idx: np.ndarray) -> Track:
    return Track(track.t_s[idx], {k: v[idx] for k, v in track.ch.items()}, track.body_m[idx],
                 track.offset_m[idx])


def ideal_signals(track: Track, ath: Athlete, heading0: float, body0: np.ndarray) -> Ideal:
    """Signals on the fine grid. The pose is evaluated only where it moves: across a run of rest the
    differences below see equal neighbours (zero rate, zero acceleration), which is exact, and the
    rest is filled with the values held at the run's start."""
    idx = _active_samples(track)
    if len(idx) < len(track.t_s):
        sub = _ideal_contiguous(_subset(track, idx), ath, heading0, body0)
        fill = np.maximum.accumulate(np.where(np.isin(np.arange(len(track.t_s)), idx),
                                              np.arange(len(track.t_s)), 0))
        pos = np.searchsorted(idx, fill)
        return Ideal(track.t_s, sub.p_world_m[pos], sub.v_world_mps[pos], sub.a_world_mps2[pos],
                     sub.accel_sensor_g[pos], sub.gyro_sensor_dps[pos], sub.r_sensor[pos])
    return _ideal_contiguous(track, ath, heading0, body0)


def _ideal_contiguous(track: Track, ath: Athlete, heading0: float, body0: np.ndarray) -> Ideal:
    p, r_fore = pose(track, ath, heading0, body0)
    if ath.handed == "left":
        p, r_fore = mirror_left(p, r_fore)
    r = r_fore @ ath.strap
    dt = 1.0 / FINE_HZ
    v = np.gradient(p, dt, axis=0, edge_order=2)
    a = np.gradient(v, dt, axis=0, edge_order=2)
    f_world = a + np.array([0.0, 0.0, G_MPS2])
    f_sensor = np.einsum("nji,nj->ni", r, f_world) / G_MPS2
    # Body-frame rate: log(R_{k-1}^T R_{k+1}) / (2 dt), one-sided at the ends.
    w = np.zeros_like(p)
    rel = np.einsum("nji,njk->nik", r[:-2], r[2:])
    w[1:-1] = rotation_log(rel) / (2 * dt)
    w[0] = rotation_log(np.einsum("ji,jk->ik", r[0], r[1])[None])[0] / dt
    w[-1] = rotation_log(np.einsum("ji,jk->ik", r[-2], r[-1])[None])[0] / dt
    return Ideal(track.t_s, p, v, a, f_sensor, np.degrees(w), r)
