"""The sensor stage every throw generator shares: motion on a fine grid -> capture + truth.

A motion is a hand position (world frame, z up) and a sensor orientation (sensor -> world) on a
fine time grid (FINE_STEPS points per sample). The stage differentiates it numerically, so the
gyroscope reads the body rate of the very orientation the truth uses and the accelerometer reads
the specific force R^T (p'' + g z); then applies the sensor model's errors last: scale /
cross-axis error, residual bias, white noise, saturation at the model's clip level, int16
quantisation, and the MCU's late, jittery microsecond timestamps.

`simulator.simulate_throw` (our own generator) and `simulate_from_motion` (any generator's
`Motion`, e.g. `generators.GENERATORS`) both end here, so every generator meets the same sensors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import quaternion as quat
from .sensors import MOUNT_MISALIGNMENT_SIGMA_DEG, MOUNT_OFFSET_M, MOUNT_OFFSET_SIGMA_M, SensorModel, split_sensor
from .types import STANDARD_GRAVITY_MPS2, ImuSamples, Truth

CAPTURE_S = 6.0
FINE_STEPS = 8  # fine-grid points per sample; second differences on it err by < 0.01 m/s^2
EARTH_FIELD_UT = 45.0
EARTH_DIP_DEG = 55.0  # inclination in Madrid
MCU_STAMP_DELAY_S = 40e-6  # the MCU stamps each reading when it reads it, tens of us late
MCU_CLOCK_ERROR = 0.003  # one sigma, relative: crystal + sensor ODR tolerance


@dataclass
class Motion:
    """What a generator hands the sensor stage (the `generators` package returns the same fields)."""

    time_s: np.ndarray  # (m,) fine grid, uniform
    hand_position_m: np.ndarray  # (m, 3) world frame, z up
    sensor_to_world: np.ndarray  # (m, 3, 3)
    release_time_s: float
    params: dict = field(default_factory=dict)


def fine_grid(sample_period_s: float, capture_s: float = CAPTURE_S, fine_steps: int = FINE_STEPS):
    """(fine time grid, number of samples) for a capture of `capture_s` at `sample_period_s`."""
    n = int(round(capture_s / sample_period_s))
    step_s = sample_period_s / fine_steps
    return np.arange((n - 1) * fine_steps + 1) * step_s, n


def derivatives(x: np.ndarray, step_s: float) -> tuple[np.ndarray, np.ndarray]:
    v = np.gradient(x, step_s, axis=0, edge_order=2)
    a = np.empty_like(x)
    a[1:-1] = (x[2:] - 2 * x[1:-1] + x[:-2]) / step_s**2
    a[0], a[-1] = a[1], a[-2]
    return v, a


def matrix_to_quaternion(m: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) to unit quaternions, robust branch by largest diagonal."""
    m = np.asarray(m)
    out = np.empty(m.shape[:-2] + (4,))
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    cases = np.stack((tr, m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]), -1).argmax(-1)
    for case in range(4):
        sel = cases == case
        if not np.any(sel):
            continue
        r = m[sel]
        if case == 0:
            s = np.sqrt(1.0 + r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2]) * 2
            q = np.stack((0.25 * s, (r[:, 2, 1] - r[:, 1, 2]) / s, (r[:, 0, 2] - r[:, 2, 0]) / s,
                          (r[:, 1, 0] - r[:, 0, 1]) / s), -1)
        elif case == 1:
            s = np.sqrt(1.0 + r[:, 0, 0] - r[:, 1, 1] - r[:, 2, 2]) * 2
            q = np.stack(((r[:, 2, 1] - r[:, 1, 2]) / s, 0.25 * s, (r[:, 0, 1] + r[:, 1, 0]) / s,
                          (r[:, 0, 2] + r[:, 2, 0]) / s), -1)
        elif case == 2:
            s = np.sqrt(1.0 + r[:, 1, 1] - r[:, 0, 0] - r[:, 2, 2]) * 2
            q = np.stack(((r[:, 0, 2] - r[:, 2, 0]) / s, (r[:, 0, 1] + r[:, 1, 0]) / s, 0.25 * s,
                          (r[:, 1, 2] + r[:, 2, 1]) / s), -1)
        else:
            s = np.sqrt(1.0 + r[:, 2, 2] - r[:, 0, 0] - r[:, 1, 1]) * 2
            q = np.stack(((r[:, 1, 0] - r[:, 0, 1]) / s, (r[:, 0, 2] + r[:, 2, 0]) / s,
                          (r[:, 1, 2] + r[:, 2, 1]) / s, 0.25 * s), -1)
        out[sel] = q
    out *= np.where(out[..., :1] < 0, -1.0, 1.0)
    return out


def body_rate(rot: np.ndarray, step_s: float) -> np.ndarray:
    """Body angular rate (n,3) rad/s from log(R[k-1]^T R[k+1]) / (2 step)."""
    rel = np.einsum("nji,njk->nik", rot[:-2], rot[2:])
    rv = quat.to_rotation_vector(matrix_to_quaternion(rel)) / (2 * step_s)
    return np.concatenate((rv[:1], rv, rv[-1:]))


def _apply_errors(rng, value, noise, scale_sigma, cross_sigma, bias_sigma):
    n = len(value)
    m = np.eye(3) + np.diag(rng.normal(0.0, scale_sigma, 3))
    m += rng.normal(0.0, cross_sigma, (3, 3)) * (1 - np.eye(3))
    bias = rng.normal(0.0, bias_sigma, 3)
    return value @ m.T + bias + rng.normal(0.0, noise, (n, 3))


def _quantise(value: np.ndarray, lsb: float, clip_counts: int) -> np.ndarray:
    counts = np.clip(np.rint(value / lsb), -clip_counts, clip_counts)
    # Rounded to 12 decimals so the CSV reads 0.903288, not 0.9032880000000001; still the
    # nearest float to count * LSB for every scale in the table.
    return np.round(counts * lsb, 12)


def sense(
    model: SensorModel,
    sensor_rng: np.random.Generator,
    step_s: float,
    fine_steps: int,
    hand_m: np.ndarray,
    rot: np.ndarray,
    *,
    stamp_scale: float = 1.0,
    ideal: bool = False,
    params: dict | None = None,
) -> tuple[ImuSamples, Truth]:
    """The sensor stage proper. `hand_m`/`rot` on a uniform fine grid of `step_s`; one sample
    every `fine_steps` points. `stamp_scale`: the MCU clock's rate relative to true time.
    `ideal=True` (tests only): no sensor errors, no quantisation or saturation, exact stamps."""
    period_s = step_s * fine_steps
    n = (len(hand_m) - 1) // fine_steps + 1
    vel, acc = derivatives(hand_m, step_s)
    omega = body_rate(rot, step_s)

    idx = np.arange(n) * fine_steps
    rot_s, vel_s, acc_s, omega_s = rot[idx], vel[idx], acc[idx], omega[idx]
    gravity = np.array([0.0, 0.0, STANDARD_GRAVITY_MPS2])
    specific_force_g = np.einsum("nji,nj->ni", rot_s, acc_s + gravity) / STANDARD_GRAVITY_MPS2

    accel = _apply_errors(sensor_rng, specific_force_g, model.accel_noise_g, model.accel_scale_sigma, 0.001,
                          model.accel_bias_sigma_g)
    gyro = _apply_errors(sensor_rng, np.degrees(omega_s), model.gyro_noise_dps, 0.002, 0.001, 0.3)
    accel_q = _quantise(accel, model.accel_g_per_lsb, model.accel_clip_counts)
    gyro_q = _quantise(gyro, model.gyro_dps_per_lsb, model.gyro_clip_counts)
    if ideal:
        accel_q, gyro_q = specific_force_g, np.degrees(omega_s)
    clipped = np.any(np.abs(np.rint(accel / model.accel_g_per_lsb)) >= model.accel_clip_counts, axis=1)
    mag_q = None
    if model.has_mag:
        dip = math.radians(EARTH_DIP_DEG)
        field_e = EARTH_FIELD_UT * np.array([math.cos(dip), 0.0, -math.sin(dip)])
        mag = np.einsum("nji,j->ni", rot_s, field_e) + sensor_rng.normal(0.0, 1.0, 3)
        mag += sensor_rng.normal(0.0, model.mag_noise_ut, mag.shape)
        mag_q = _quantise(mag, model.mag_ut_per_lsb, 32767)
        if ideal:
            mag_q = np.einsum("nji,j->ni", rot_s, field_e)

    true_time_s = np.arange(n) * period_s
    stamp_s = true_time_s * stamp_scale + np.abs(sensor_rng.normal(0.0, MCU_STAMP_DELAY_S, n))
    stamp_s = np.maximum.accumulate(np.round(stamp_s * 1e6)) / 1e6
    if ideal:
        stamp_s = true_time_s

    position = hand_m[idx] - hand_m[0]
    speed = np.linalg.norm(vel_s, axis=1)
    k = int(np.argmax(speed))
    v = vel_s[k]
    truth = Truth(
        time_s=true_time_s,
        position_m=position,
        velocity_mps=vel_s,
        speed_mps=speed,
        peak_speed_mps=float(speed[k]),
        peak_time_s=float(true_time_s[k]),
        peak_index=k,
        release_position_m=position[k].copy(),
        release_height_m=float(position[k, 2]),
        release_angle_deg=float(math.degrees(math.atan2(v[2], math.hypot(v[0], v[1])))),
        clipped_ms=float(clipped.sum() * period_s * 1e3),
        quaternion_wxyz=matrix_to_quaternion(rot_s),
        params=dict(params or {},
                    peak_accel_g=float(np.linalg.norm(specific_force_g, axis=1).max()),
                    peak_gyro_dps=float(np.degrees(np.linalg.norm(omega_s, axis=1)).max())),
    )
    return ImuSamples(stamp_s, accel_q, gyro_q, mag_q), truth


SENSOR_INDEX = ("lsm9ds1_8g", "lsm9ds1_16g", "bmi270", "lsm6dso32", "highg")


def mount_rotation(rng: np.random.Generator, sigma_deg: float = MOUNT_MISALIGNMENT_SIGMA_DEG) -> np.ndarray:
    """Add-on frame -> IMU frame: a few degrees about every axis."""
    rv = np.radians(rng.normal(0.0, sigma_deg, 3))
    return quat.to_matrix(quat.from_rotation_vector(rv))


def sense_pair(sensor: str, imu_rng, seed: int, step_s: float, fine_steps: int, hand_m, rot, *,
               stamp_scale: float = 1.0, ideal: bool = False, params: dict | None = None):
    """`sense` for a plain IMU name; for '<imu>+<add-on>' the IMU exactly as alone (same error
    stream) plus the add-on's samples at the same instants, through its own mounting rotation,
    errors, saturation and quantisation."""
    model, addon = split_sensor(sensor)
    samples, truth = sense(model, imu_rng, step_s, fine_steps, hand_m, rot, stamp_scale=stamp_scale,
                           ideal=ideal, params=params)
    if addon is None:
        return samples, truth
    addon_rng = np.random.default_rng([seed, 0x48494748, sum(map(ord, sensor))])
    mount = np.eye(3) if ideal else mount_rotation(addon_rng)
    offset_m = np.zeros(3) if ideal else addon_rng.normal(MOUNT_OFFSET_M, MOUNT_OFFSET_SIGMA_M)
    # The add-on's own point on the wrist, a few cm from the IMU's: it reads that point's force.
    addon_hand_m = hand_m + np.einsum("nij,j->ni", rot, offset_m)
    addon_samples, _ = sense(addon, addon_rng, step_s, fine_steps, addon_hand_m, rot @ mount, ideal=ideal)
    samples.highg_g = addon_samples.accel_g
    truth.params["highg_offset_m"] = offset_m.tolist()
    truth.params["highg_mount_deg"] = float(np.degrees(np.arccos(np.clip((np.trace(mount) - 1) / 2, -1, 1))))
    return samples, truth


def sensor_rng_for(seed: int, sensor: str, salt: int = 0) -> np.random.Generator:
    """Each sensor model gets its own error stream; `salt` keeps generators' streams apart."""
    key = [seed, 0x53454E53, SENSOR_INDEX.index(sensor)]
    return np.random.default_rng(key + [salt] if salt else key)


def simulate_from_motion(motion, sensor: str, seed: int, *, ideal: bool = False) -> tuple[ImuSamples, Truth]:
    """Any generator's motion through the shared sensor stage.

    The fine grid must be uniform with a whole number of points per sample period of the model.
    The generator fixed the true sample rate, so the MCU's clock error shows in the timestamps
    (they run fast or slow against true time) instead of in the sample spacing."""
    model, _ = split_sensor(sensor)
    t = np.asarray(motion.time_s, dtype=float)
    step_s = float(np.median(np.diff(t)))
    fine_steps = int(round(1.0 / (model.odr_hz * step_s)))
    if fine_steps < 2 or abs(fine_steps * step_s * model.odr_hz - 1.0) > 0.02:
        raise ValueError(f"motion grid step {step_s:g} s is not a whole fraction of the {model.odr_hz:g} Hz "
                         f"sample period of {sensor}")
    rng = sensor_rng_for(seed, model.name, salt=0x4D4F54)
    stamp_scale = 1.0 + rng.normal(0.0, MCU_CLOCK_ERROR)
    params = dict(getattr(motion, "params", {}) or {}, sensor=sensor, seed=seed)
    return sense_pair(sensor, rng, seed, step_s, fine_steps, np.asarray(motion.hand_position_m, dtype=float),
                      np.asarray(motion.sensor_to_world, dtype=float), stamp_scale=stamp_scale,
                      ideal=ideal, params=params)
