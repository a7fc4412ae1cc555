"""End-anchored captures (SPEC 4.7): a window with one still only, the one that closes it.

The reconstruction needs a still to start from, so it runs from the closing still backwards: the
samples played in reverse with the body rate negated (a rigid body's motion run backwards: the
rotation retraces itself, the specific force at each instant is the same). `forward_result` turns
what the pipeline gives on that reversed clock back into measured time, so a trajectory is
stored, drawn and compared forward: release after the wind-up.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .types import ImuSamples, KinematicsResult


def reverse_samples(samples: ImuSamples) -> ImuSamples:
    """The samples played backwards: order reversed, gyroscope negated, each step kept between
    the same two samples (the clock starts where the forward one did)."""
    t, a, g = samples.time_s, samples.accel_g, samples.gyro_dps
    m, h = samples.mag_uT, samples.highg_g
    return ImuSamples(t[0] + (t[-1] - t[::-1]), a[::-1], -g[::-1], None if m is None else m[::-1],
                      highg_g=None if h is None else h[::-1])


def forward_result(reversed_result: KinematicsResult) -> KinematicsResult:
    """A result computed on the reversed clock, in forward (measured) time.

    Sample j forward is sample n-1-j reversed: positions are the same points (still relative to
    the closing still, so the path ends near the origin), velocity changes sign, speed does not;
    the release time is T - t_reversed and the release angle changes sign with the velocity. The
    peak speed, its interval and the release height (above the closing still) are the
    pipeline's own, unchanged: the device reports the same."""
    r = reversed_result
    t = np.asarray(r.time_s, dtype=np.float64)
    n = len(t)
    if n == 0:
        return r
    return dataclasses.replace(
        r,
        time_s=t[0] + (t[-1] - t[::-1]),
        position_m=np.asarray(r.position_m)[::-1].copy(),
        velocity_mps=-np.asarray(r.velocity_mps)[::-1],
        speed_mps=np.asarray(r.speed_mps)[::-1].copy(),
        peak_index=n - 1 - int(r.peak_index),
        peak_time_s=float(t[0] + (t[-1] - r.peak_time_s)),
        release_angle_deg=-r.release_angle_deg if r.release_angle_deg != 0.0 else 0.0,
        quaternion_wxyz=None if r.quaternion_wxyz is None else np.asarray(r.quaternion_wxyz)[::-1].copy(),
    )


__all__ = ["forward_result", "reverse_samples"]
