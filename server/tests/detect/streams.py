"""Closed-form test streams: stills, dry swings, shake-outs and walking arm swing, stitched with
the project's simulated throws. Every motion here is a rotation about one sensor axis, so the
specific force has a closed form (no integration): a lever r along the sensor's x turning about
z at rate w gives f = (-r w^2, r w', 0) / g + gravity, and gravity stays (0, 0, 1) when the axis
is vertical."""

from __future__ import annotations

import numpy as np

from moladis.kinematics import ImuSamples, simulate_throw

ODR_HZ = 476.0
DT = 1.0 / ODR_HZ
G = 9.80665


def _t(seconds: float) -> np.ndarray:
    return np.arange(int(round(seconds * ODR_HZ))) * DT


def still(seconds: float, up=(0.0, 0.0, 1.0)):
    n = len(_t(seconds))
    return np.tile(np.asarray(up, float), (n, 1)), np.zeros((n, 3))


def swings(cycles: int, freq_hz: float, hand_speed_mps: float, radius_m: float = 0.7):
    """The arm swung back and forth about the vertical (dry swings, a wind-up)."""
    t = _t(cycles / freq_hz)
    amp = hand_speed_mps / (radius_m * 2 * np.pi * freq_hz)
    w = amp * 2 * np.pi * freq_hz * np.sin(2 * np.pi * freq_hz * t)  # rad/s
    wdot = amp * (2 * np.pi * freq_hz) ** 2 * np.cos(2 * np.pi * freq_hz * t)
    accel = np.stack((-radius_m * w * w / G, radius_m * wdot / G, np.ones_like(t)), -1)
    gyro = np.stack((np.zeros_like(t), np.zeros_like(t), np.degrees(w)), -1)
    return accel, gyro


def spin(seconds: float, rate_dps: float, radius_m: float = 0.3):
    """A steady rotation about the vertical: a sustained rate without the throw's force."""
    t = _t(seconds)
    w = np.radians(rate_dps) * np.clip(t / 0.2, 0, 1) * np.clip((t[-1] - t) / 0.2, 0, 1)
    accel = np.stack((-radius_m * w * w / G, np.gradient(w, DT) * radius_m / G, np.ones_like(t)), -1)
    gyro = np.stack((np.zeros_like(t), np.zeros_like(t), np.degrees(w)), -1)
    return accel, gyro


def shake(seconds: float, freq_hz: float, amp_deg: float):
    """Shaking the wrist out: pronation about the forearm (x), so gravity turns in y-z."""
    t = _t(seconds)
    theta = np.radians(amp_deg) * np.sin(2 * np.pi * freq_hz * t)
    rate = np.gradient(theta, DT)
    accel = np.stack((np.zeros_like(t), np.sin(theta), np.cos(theta)), -1)
    gyro = np.stack((np.degrees(rate), np.zeros_like(t), np.zeros_like(t)), -1)
    return accel, gyro


def walk(seconds: float):
    """Walking: the arm swings +-30 deg at 0.9 Hz about y (pendulum, the sensor 0.6 m down)."""
    t = _t(seconds)
    theta = np.radians(30) * np.sin(2 * np.pi * 0.9 * t)
    w = np.gradient(theta, DT)
    wdot = np.gradient(w, DT)
    # Hanging along -z from the shoulder, swinging about y: gravity tilts in x-z.
    r = 0.6
    accel = np.stack((np.sin(theta) - r * wdot / G, np.zeros_like(t), np.cos(theta) + r * w * w / G), -1)
    gyro = np.stack((np.zeros_like(t), np.degrees(w), np.zeros_like(t)), -1)
    return accel, gyro


def throw(seed: int, speed_mps: float, skip_still_s: float = 0.0):
    """(accel, gyro, truth, skip samples) of a simulated throw, its opening still cut short."""
    s, truth = simulate_throw(seed, "lsm9ds1_16g", speed_mps)
    skip = int(round(skip_still_s * ODR_HZ))
    return s.accel_g[skip:], s.gyro_dps[skip:], truth, skip, s


def stitch(parts) -> ImuSamples:
    """Parts are (accel, gyro) of closed-form motion, which gets sensor noise, or (accel, gyro,
    False): a simulated capture, which has its own (noise on its clipped samples would hide
    the clipping from the pipeline)."""
    rng = np.random.default_rng(7)
    accel, gyro = [], []
    for p in parts:
        noisy = len(p) < 3 or p[2]
        accel.append(p[0] + (rng.normal(0, 0.003, p[0].shape) if noisy else 0.0))
        gyro.append(p[1] + (rng.normal(0, 0.1, p[1].shape) if noisy else 0.0))
    accel, gyro = np.concatenate(accel), np.concatenate(gyro)
    t = np.round(np.arange(len(accel)) * DT * 1e6) / 1e6
    return ImuSamples(t, accel, gyro)
