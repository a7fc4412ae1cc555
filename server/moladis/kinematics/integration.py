"""Velocity with zero-velocity updates and drift removal; position."""

from __future__ import annotations

import numpy as np

from . import fit_kernels
from .quaternion import rotate_rows
from .stationary import runs
from .types import STANDARD_GRAVITY_MPS2

# zupt_velocity and integrate_position run in fit_kernels (compiled, bit for bit the numpy
# references below); False: numpy.
COMPILED = True


def earth_accel_mps2(rot_body_to_earth: np.ndarray, accel_g: np.ndarray) -> np.ndarray:
    """Earth-frame acceleration (m/s^2, gravity removed) of body-frame specific force in g."""
    return STANDARD_GRAVITY_MPS2 * (rotate_rows(rot_body_to_earth, accel_g) - [0.0, 0.0, 1.0])


def zupt_velocity(accel_earth_mps2: np.ndarray, time_s: np.ndarray, still: np.ndarray) -> np.ndarray:
    """`zupt_velocity_reference`, compiled (fit_kernels: the same sums, bit for bit) when COMPILED."""
    if COMPILED and accel_earth_mps2.shape == (len(time_s), 3) and len(time_s) and still.shape == time_s.shape:
        moving = np.array(runs(~still), dtype=np.int64).reshape(-1, 2)
        return fit_kernels.zupt_velocity(np.ascontiguousarray(accel_earth_mps2, dtype=float),
                                         np.ascontiguousarray(time_s, dtype=float),
                                         np.ascontiguousarray(still, dtype=np.bool_), moving)
    return zupt_velocity_reference(accel_earth_mps2, time_s, still)


def zupt_velocity_reference(accel_earth_mps2: np.ndarray, time_s: np.ndarray, still: np.ndarray) -> np.ndarray:
    """Trapezoid-integrated velocity, zero on still samples.

    Each motion stretch starts from zero at the still sample before it; the velocity left over at
    the still sample after it is drift (bias, tilt error) and is removed linearly in time, as in
    x-io's Gait-Tracking. A stretch that runs to the end of the capture keeps its drift.
    """
    n = len(time_s)
    dt = np.diff(time_s)
    increment = np.zeros_like(accel_earth_mps2)
    increment[1:] = 0.5 * (accel_earth_mps2[1:] + accel_earth_mps2[:-1]) * dt[:, None]
    velocity = np.zeros_like(accel_earth_mps2)
    for start, end in runs(~still):
        anchor = max(start - 1, 0)  # last still sample (velocity 0)
        stop = min(end + 1, n - 1)  # first still sample after the stretch
        v = np.cumsum(increment[anchor + 1 : stop + 1], axis=0)
        if end + 1 < n and stop > anchor:
            frac = (time_s[anchor + 1 : stop + 1] - time_s[anchor]) / (time_s[stop] - time_s[anchor])
            v -= frac[:, None] * v[-1]
        velocity[anchor + 1 : stop + 1] = v
        if end + 1 < n:
            velocity[stop] = 0.0
    velocity[still] = 0.0
    return velocity


def integrate_position(velocity_mps: np.ndarray, time_s: np.ndarray) -> np.ndarray:
    if COMPILED and velocity_mps.shape == (len(time_s), 3) and len(time_s):
        return fit_kernels.integrate_position(np.ascontiguousarray(velocity_mps, dtype=float),
                                              np.ascontiguousarray(time_s, dtype=float))
    return integrate_position_reference(velocity_mps, time_s)


def integrate_position_reference(velocity_mps: np.ndarray, time_s: np.ndarray) -> np.ndarray:
    dt = np.diff(time_s)
    position = np.zeros_like(velocity_mps)
    position[1:] = np.cumsum(0.5 * (velocity_mps[1:] + velocity_mps[:-1]) * dt[:, None], axis=0)
    return position
