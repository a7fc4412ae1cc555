"""Non-throw motion of the forearm as a rigid lever: the sensor sits r_m from a pivot (shoulder
or elbow) and the segment turns at a body rate w(t) (sensor frame). Specific force in the
sensor frame: w' x r + w x (w x r) + up * (1 + a_up / g), `up` being earth's z in the sensor
frame, carried along by dup/dt = -w x up. Heading does not matter without a magnetometer."""

from __future__ import annotations

import math

import numpy as np

G = 9.80665


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def rigid(up0: np.ndarray, w_dps: np.ndarray, r_m: np.ndarray, a_up_mps2: np.ndarray, dt_s: float):
    """(accel_g (n,3), gyro_dps (n,3), up at the end) for body rates w_dps (n,3) applied from
    the sensor-frame up vector up0; r_m (3,) sensor position from the pivot (sensor frame)."""
    n = len(w_dps)
    w = np.radians(w_dps)
    wdot = np.gradient(w, dt_s, axis=0) if n > 2 else np.zeros_like(w)
    up = np.empty((n, 3))
    ux, uy, uz = (float(v) for v in _unit(up0))
    # Exact rotation of up by -w dt (Rodrigues), so |up| stays 1 over a long session; plain
    # floats, as numpy's per-call cost dominates 3-vectors.
    for k, (wx, wy, wz) in enumerate(w.tolist()):
        up[k] = (ux, uy, uz)
        th = math.sqrt(wx * wx + wy * wy + wz * wz) * dt_s
        if th > 0.0:
            norm = th / dt_s
            ax, ay, az = wx / norm, wy / norm, wz / norm
            c, s_ = math.cos(th), math.sin(th)
            dot = (ax * ux + ay * uy + az * uz) * (1.0 - c)
            cx, cy, cz = ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux
            ux, uy, uz = ux * c - cx * s_ + ax * dot, uy * c - cy * s_ + ay * dot, uz * c - cz * s_ + az * dot
    u = np.array([ux, uy, uz])
    lin = np.cross(wdot, r_m) + np.cross(w, np.cross(w, r_m))
    accel = lin / G + up * (1.0 + a_up_mps2[:, None] / G)
    return accel, w_dps, u


def rotate_to(up_from: np.ndarray, up_to: np.ndarray, n: int, dt_s: float) -> np.ndarray:
    """Body rates (n,3) that carry the sensor-frame up vector from up_from to up_to with a
    smooth (raised-cosine) rate profile."""
    a, b = _unit(up_from), _unit(up_to)
    axis = np.cross(a, b)
    s = np.linalg.norm(axis)
    angle = np.arctan2(s, np.dot(a, b))
    if s < 1e-9:
        return np.zeros((n, 3))
    axis /= s
    prof = 1 - np.cos(2 * np.pi * (np.arange(n) + 0.5) / n)  # mean 1
    rate = angle / (n * dt_s) * prof  # rad/s
    return -np.degrees(rate)[:, None] * axis[None, :]
