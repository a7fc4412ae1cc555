"""Orientation: from the opening still period, carried by the gyroscope, re-levelled at stills.

Why not a causal AHRS (Madgwick, Fusion) during the throw: any accelerometer correction while
the hand carries 10-50 g of centripetal load pulls the estimate off, and Fusion's rejection lets
in samples whose error is under its threshold (the slow wind-up). The capture is processed as a
whole, so we can do better than a causal filter: integrate the gyroscope (it does not saturate)
and, at every still period, compute the tilt error the accelerometer reveals and spread it back
over the preceding motion in proportion to the angle turned (gyro scale error grows with angle).
The result is a smoother: still periods are levelled exactly, heading is left to the gyroscope.
"""

from __future__ import annotations

import math

import numpy as np

from . import quaternion as quat

UP = np.array([0.0, 0.0, 1.0])


def initial_orientation(accel_mean_g: np.ndarray, mag_mean_ut: np.ndarray | None = None) -> np.ndarray:
    """Body -> earth quaternion whose z is up. Heading: magnetic north on +x (NWU) with a
    magnetometer, otherwise the body x axis projected on the horizontal is +x."""
    q_tilt = quat.from_two_vectors(accel_mean_g, UP)
    if mag_mean_ut is not None:
        ref = quat.rotate(q_tilt, mag_mean_ut)
    else:
        ref = quat.rotate(q_tilt, np.array([1.0, 0.0, 0.0]))
        if math.hypot(ref[0], ref[1]) < 0.2:  # x nearly vertical: use y, rotated to +y
            ref = quat.rotate(q_tilt, np.array([0.0, 1.0, 0.0]))
            ref = np.array([ref[1], -ref[0], 0.0])
    heading = math.atan2(ref[1], ref[0])
    return quat.multiply(quat.about_z(-heading), q_tilt)


def tilt_correction(q: np.ndarray, accel_g: np.ndarray) -> np.ndarray:
    """Earth-frame rotation vector (horizontal) that makes the measured gravity vertical.

    q and accel_g are one sample or matching (n, 4), (n, 3) arrays: each reading is rotated to
    the earth frame with its own orientation before averaging, because a foot in stance still
    rolls (10 degrees in 0.25 s) and averaging in the body frame would blur that into tilt.
    """
    measured_up_e = np.atleast_2d(quat.rotate(q, accel_g)).mean(axis=0)
    measured_up_e = measured_up_e / np.linalg.norm(measured_up_e)
    axis = np.cross(measured_up_e, UP)
    s = np.linalg.norm(axis)
    if s < 1e-12:
        return np.zeros(3)
    return axis / s * math.atan2(s, float(np.dot(measured_up_e, UP)))


def smooth_orientation(
    q_raw: np.ndarray,
    accel_g: np.ndarray,
    gyro_rps: np.ndarray,
    dt_s: np.ndarray,
    still_runs: list[tuple[int, int]],
) -> np.ndarray:
    """Apply the still-period tilt corrections to a gyro-only orientation track."""
    q = q_raw.copy()
    if len(still_runs) < 2:
        return q
    correction = np.array([1.0, 0.0, 0.0, 0.0])  # earth-frame correction applied so far
    turned = np.concatenate(([0.0], np.cumsum(np.linalg.norm(gyro_rps[1:], axis=1) * dt_s[1:])))
    for (_, prev_end), (start, end) in zip(still_runs[:-1], still_runs[1:]):
        q_here = quat.multiply(correction, q_raw[start : end + 1])
        delta = tilt_correction(q_here, accel_g[start : end + 1])
        span = turned[start] - turned[prev_end]
        seg = slice(prev_end + 1, start)
        if span > 1e-9:
            weight = (turned[seg] - turned[prev_end]) / span
        else:
            weight = np.linspace(0.0, 1.0, start - prev_end + 1)[1:-1]
        partial = quat.from_rotation_vector(weight[:, None] * delta)
        q[seg] = quat.multiply(partial, quat.multiply(correction, q_raw[seg]))
        correction = quat.multiply(quat.from_rotation_vector(delta), correction)
        q[start : end + 1] = quat.multiply(correction, q_raw[start : end + 1])
    last_end = still_runs[-1][1]
    q[last_end + 1 :] = quat.multiply(correction, q_raw[last_end + 1 :])
    return q
