"""The thesis chain (MOLADIS master's thesis, firmware listing), kept for comparison only.

Steps, as in the thesis firmware: Madgwick (beta 0.1, with magnetometer if present) -> gravity
removed in the body frame with the quaternion -> rotated to earth -> EWMA (alpha 0.1) per axis
-> rectangle integration -> 2nd-order high-pass on velocity (libFilter, designed for 50 Hz at a
"sampling time" of 1e-5 s, which at 476 Hz is a 0.24 Hz cut-off) -> per axis, velocity forced to
0 over the last 61 samples whenever |a| < 1 m/s^2 for 60 consecutive samples -> rectangle
integration of position. Deviations, all harmless to the comparison: the 20 s warm-up is
replaced by starting Madgwick at the still orientation; the LSM9DS1 axis sign flips are not
needed (our input is one right-handed frame); the thesis leaves positions after sample N-60 at
0, we hold the last value so plots stay readable.
"""

from __future__ import annotations

import math

import numpy as np

from . import quaternion as quat
from .orientation import initial_orientation
from .pipeline import release_metrics
from .types import STANDARD_GRAVITY_MPS2, ImuSamples, KinematicsResult

MADGWICK_BETA = 0.1
EWMA_ALPHA = 0.1
HIGHPASS_HZ = 50.0
HIGHPASS_TS_S = 0.00001  # the thesis passes this, not the real sampling time
ZERO_LIMIT_MPS2 = 1.0
ZERO_SAMPLES = 60


def madgwick(q0, gyro_rps, accel_g, mag_ut, dt_s, beta=MADGWICK_BETA) -> np.ndarray:
    """Madgwick's MARG/IMU update as his reference code and the SensorFusion library (used by the
    thesis firmware) compute it, one quaternion per sample."""
    q0_, q1, q2, q3 = (float(v) for v in q0)
    out = []
    sqrt = math.sqrt
    g = gyro_rps.tolist()
    a_all = accel_g.tolist()
    m_all = mag_ut.tolist() if mag_ut is not None else None
    dts = dt_s.tolist()
    for k in range(len(g)):
        gx, gy, gz = g[k]
        ax, ay, az = a_all[k]
        dt = dts[k]
        qd0 = 0.5 * (-q1 * gx - q2 * gy - q3 * gz)
        qd1 = 0.5 * (q0_ * gx + q2 * gz - q3 * gy)
        qd2 = 0.5 * (q0_ * gy - q1 * gz + q3 * gx)
        qd3 = 0.5 * (q0_ * gz + q1 * gy - q2 * gx)
        an = sqrt(ax * ax + ay * ay + az * az)
        if an > 0.0:
            ax, ay, az = ax / an, ay / an, az / an
            mx = my = mz = 0.0
            if m_all is not None:
                mx, my, mz = m_all[k]
            mn = sqrt(mx * mx + my * my + mz * mz)
            if mn > 0.0:
                mx, my, mz = mx / mn, my / mn, mz / mn
                hx = mx * (q0_*q0_ + q1*q1 - q2*q2 - q3*q3) + 2*my*(q1*q2 - q0_*q3) + 2*mz*(q1*q3 + q0_*q2)
                hy = 2*mx*(q1*q2 + q0_*q3) + my*(q0_*q0_ - q1*q1 + q2*q2 - q3*q3) + 2*mz*(q2*q3 - q0_*q1)
                # Half of the field's earth-frame components, as in Madgwick's code and the
                # SensorFusion library the thesis used (its `_2bx = sqrt(hx*hx + hy*hy)` is 2*bx
                # with bx half the horizontal field): the gradient then weighs the magnetometer
                # half as much as the paper's derivation would. Kept, since the thesis ran it.
                bx = 0.5 * sqrt(hx * hx + hy * hy)
                bz = 0.5 * (2*mx*(q1*q3 - q0_*q2) + 2*my*(q2*q3 + q0_*q1) + mz*(q0_*q0_ - q1*q1 - q2*q2 + q3*q3))
                # Objective f and Jacobian J^T f for gravity (first three) and field (last three).
                f1 = 2 * (q1 * q3 - q0_ * q2) - ax
                f2 = 2 * (q0_ * q1 + q2 * q3) - ay
                f3 = 1 - 2 * (q1 * q1 + q2 * q2) - az
                f4 = 2*bx*(0.5 - q2*q2 - q3*q3) + 2*bz*(q1*q3 - q0_*q2) - mx
                f5 = 2*bx*(q1*q2 - q0_*q3) + 2*bz*(q0_*q1 + q2*q3) - my
                f6 = 2*bx*(q0_*q2 + q1*q3) + 2*bz*(0.5 - q1*q1 - q2*q2) - mz
                s0 = -2*q2*f1 + 2*q1*f2 - 2*bz*q2*f4 + (-2*bx*q3 + 2*bz*q1)*f5 + 2*bx*q2*f6
                s1 = 2*q3*f1 + 2*q0_*f2 - 4*q1*f3 + 2*bz*q3*f4 + (2*bx*q2 + 2*bz*q0_)*f5 + (2*bx*q3 - 4*bz*q1)*f6
                s2 = (-2*q0_*f1 + 2*q3*f2 - 4*q2*f3 + (-4*bx*q2 - 2*bz*q0_)*f4 + (2*bx*q1 + 2*bz*q3)*f5
                      + (2*bx*q0_ - 4*bz*q2)*f6)
                s3 = 2*q1*f1 + 2*q2*f2 + (-4*bx*q3 + 2*bz*q1)*f4 + (-2*bx*q0_ + 2*bz*q2)*f5 + 2*bx*q1*f6
            else:
                f1 = 2 * (q1 * q3 - q0_ * q2) - ax
                f2 = 2 * (q0_ * q1 + q2 * q3) - ay
                f3 = 1 - 2 * (q1 * q1 + q2 * q2) - az
                s0 = -2 * q2 * f1 + 2 * q1 * f2
                s1 = 2 * q3 * f1 + 2 * q0_ * f2 - 4 * q1 * f3
                s2 = -2 * q0_ * f1 + 2 * q3 * f2 - 4 * q2 * f3
                s3 = 2 * q1 * f1 + 2 * q2 * f2
            sn = sqrt(s0 * s0 + s1 * s1 + s2 * s2 + s3 * s3)
            if sn > 0.0:
                qd0 -= beta * s0 / sn
                qd1 -= beta * s1 / sn
                qd2 -= beta * s2 / sn
                qd3 -= beta * s3 / sn
        q0_ += qd0 * dt
        q1 += qd1 * dt
        q2 += qd2 * dt
        q3 += qd3 * dt
        qn = sqrt(q0_ * q0_ + q1 * q1 + q2 * q2 + q3 * q3)
        q0_, q1, q2, q3 = q0_ / qn, q1 / qn, q2 / qn, q3 / qn
        out.append((q0_, q1, q2, q3))
    return np.array(out)


def highpass_coefficients(hz: float = HIGHPASS_HZ, ts: float = HIGHPASS_TS_S):
    """libFilter's 2nd-order high-pass: bilinear transform of s^2 / (s^2 + w0 s + w0^2)."""
    k = 2.0 / ts
    w0 = 2.0 * math.pi * hz
    a0 = w0 * w0 + k * w0 + k * k
    a1 = 2.0 * w0 * w0 - 2.0 * k * k
    a2 = w0 * w0 - k * w0 + k * k
    b0, b1, b2 = k * k, -2.0 * k * k, k * k
    return b0 / a0, b1 / a0, b2 / a0, -a1 / a0, -a2 / a0


def highpass(x: np.ndarray) -> np.ndarray:
    j0, j1, j2, k1, k2 = highpass_coefficients()
    y = np.zeros_like(x)
    u1 = u2 = y1 = y2 = np.zeros(x.shape[1])
    for n in range(len(x)):
        u0 = x[n]
        y0 = k1 * y1 + k2 * y2 + j0 * u0 + j1 * u1 + j2 * u2
        y[n] = y0
        u2, u1, y2, y1 = u1, u0, y1, y0
    return y


def ewma(x: np.ndarray, alpha: float = EWMA_ALPHA) -> np.ndarray:
    """jonnieZG/EWMA per column: y_k = y_(k-1) + alpha (x_k - y_(k-1)), first output = first input."""
    y = np.empty_like(x)
    out = x[0].copy()
    for k in range(len(x)):
        out = out + alpha * (x[k] - out)
        y[k] = out
    return y


def zero_quiet_velocity(velocity: np.ndarray, accel_mps2: np.ndarray) -> np.ndarray:
    """The thesis's "aproximacion a 0": per axis, from sample 1 on, count consecutive samples
    with |a| < 1 m/s^2; the 60th zeroes the velocity over the last 61 samples (k-60..k) and
    restarts the count. The high-pass filter's state is not touched (it filters the raw
    velocity), exactly as the firmware does it."""
    out = velocity.copy()
    quiet = np.abs(accel_mps2) < ZERO_LIMIT_MPS2
    for axis in range(out.shape[1]):
        count = 0
        for k in range(1, len(out)):
            if quiet[k, axis]:
                count += 1
                if count == ZERO_SAMPLES and k - ZERO_SAMPLES >= 0:
                    out[k - ZERO_SAMPLES : k + 1, axis] = 0.0
                    count = 0
            else:
                count = 0
    return out


def process_thesis(samples: ImuSamples) -> KinematicsResult:
    t = samples.time_s
    n = len(t)
    dt = np.empty(n)
    dt[1:] = np.diff(t)
    dt[0] = dt[1]
    accel, mag = samples.accel_g, samples.mag_uT
    start = slice(0, min(n, 48))  # ~0.1 s to start from the still orientation
    q0 = initial_orientation(accel[start].mean(axis=0), None if mag is None else mag[start].mean(axis=0))
    q = madgwick(q0, np.radians(samples.gyro_dps), accel, mag, dt)
    gravity_body = quat.rotate_inverse(q, np.array([0.0, 0.0, 1.0]))
    accel_earth = quat.rotate(q, STANDARD_GRAVITY_MPS2 * (accel - gravity_body))
    smoothed = ewma(accel_earth)
    velocity_raw = np.zeros_like(smoothed)
    velocity_raw[1:] = np.cumsum(smoothed[1:] * dt[1:, None], axis=0)
    velocity = np.zeros_like(velocity_raw)
    velocity[1:] = highpass(velocity_raw[1:])
    velocity = zero_quiet_velocity(velocity, smoothed)
    position = np.zeros_like(velocity)
    last = max(1, n - ZERO_SAMPLES)
    position[1:last] = np.cumsum(velocity[1:last] * dt[1:last, None], axis=0)
    position[last:] = position[last - 1]
    speed = np.linalg.norm(velocity, axis=1)
    k, peak, peak_t, height, angle = release_metrics(t, position, velocity, speed)
    return KinematicsResult(
        time_s=t, position_m=position, velocity_mps=velocity, speed_mps=speed,
        peak_speed_mps=peak, peak_time_s=peak_t, release_height_m=height, release_angle_deg=angle,
        clipped_ms=0.0, flags=[], method="thesis", peak_index=k, quaternion_wxyz=q,
    )
