"""Synthetic discus throws with ground truth.

The trunk turns about the thrower's axis, which travels across the 2.5 m circle; the throwing
shoulder sits 0.18-0.25 m off that axis and the arm hangs from it, lagging the trunk by up to
35 degrees through the turn and whipping ahead just before release. The sensor rides on the
wrist, so a single rigid lever arm only approximates the motion (as on a real athlete). Everything is built on a fine time grid
(FINE_STEPS points per sample) from smooth profiles, then differentiated numerically, so the
gyroscope reads the body rate of the very orientation the truth uses and the accelerometer reads
the specific force R^T (p'' + g z). Sensor errors are applied last: scale/cross-axis error,
residual bias, white noise, saturation at the model's clip level and int16 quantisation.
"""

from __future__ import annotations

import math

import numpy as np

from . import quaternion as quat
from .sensor_stage import CAPTURE_S, FINE_STEPS, derivatives, sense_pair, sensor_rng_for
from .sensors import DEFAULT_SENSOR, SensorModel, split_sensor
from .types import ImuSamples, Truth

SMOOTH_S = 0.03  # Gaussian smoothing of the piecewise-linear profiles (muscle force is smooth)


def _smooth(values: np.ndarray, step_s: float) -> np.ndarray:
    sigma = SMOOTH_S / step_s
    half = int(4 * sigma)
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / sigma) ** 2)
    kernel /= kernel.sum()
    padded = np.concatenate((np.full(half, values[0]), values, np.full(half, values[-1])))
    return np.convolve(padded, kernel, mode="valid")


def _rot_x(a: np.ndarray) -> np.ndarray:
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack((np.stack((o, z, z), -1), np.stack((z, c, -s), -1), np.stack((z, s, c), -1)), -2)


def _rot_y(a: np.ndarray) -> np.ndarray:
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack((np.stack((c, z, s), -1), np.stack((z, o, z), -1), np.stack((-s, z, c), -1)), -2)


def _rot_z(a: np.ndarray) -> np.ndarray:
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack((np.stack((c, -s, z), -1), np.stack((s, c, z), -1), np.stack((z, z, o), -1)), -2)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return quat.to_matrix(q / np.linalg.norm(q))


class _Profiles:
    """Scalar motion profiles on the fine grid; knots are (time_s, value), linear then smoothed."""

    def __init__(self, t: np.ndarray, step_s: float) -> None:
        self.t = t
        self.step_s = step_s

    def knots(self, times: list[float], values: list[float]) -> np.ndarray:
        return _smooth(np.interp(self.t, times, values), self.step_s)


def _throw_kinematics(rng: np.random.Generator, t: np.ndarray, step_s: float, release_speed_mps: float):
    """Hand position (n,3) and sensor orientation (n,3,3) on the fine grid, plus parameters."""
    prof = _Profiles(t, step_s)
    still_start_s = rng.uniform(0.9, 1.2)
    windup_s = rng.uniform(0.9, 1.2)
    follow_s = rng.uniform(0.5, 0.7)
    arm_m = rng.uniform(1.0, 1.5)  # axis-to-hand radius with the arm in line
    shoulder_m = rng.uniform(0.18, 0.25)  # axis to throwing shoulder
    lag_rad = math.radians(rng.uniform(15.0, 35.0))  # arm lag behind the trunk in the turn
    arm_wobble_m = rng.uniform(0.02, 0.05)  # the arm is not perfectly rigid
    windup_rad = math.radians(rng.uniform(80.0, 120.0))
    turn_start_rps = rng.uniform(2.5, 3.5)
    exponent = rng.uniform(1.2, 1.8)
    tilt_rad = math.radians(rng.uniform(20.0, 38.0))  # tilt of the hand's plane at release
    heading_rad = rng.uniform(-math.pi, math.pi)
    travel_m = rng.uniform(1.4, 2.0)  # pivot travel across the circle
    mount = _random_rotation(rng)  # how the sensor sits on the wrist
    roll_amp_rad = math.radians(rng.uniform(10.0, 30.0))

    def build(rate_scale: float):
        peak_rps = rate_scale * release_speed_mps / arm_m
        turn_s = 3.0 * math.pi / (turn_start_rps + (peak_rps - turn_start_rps) / (exponent + 1.0))
        t_w0 = still_start_s
        t_turn0 = t_w0 + windup_s
        t_rel = t_turn0 + turn_s
        t_end = t_rel + follow_s
        back_rps = 2.0 * windup_rad / (0.7 * windup_s)
        u = np.linspace(0.0, 1.0, 40)
        k_times = [0.0, t_w0, t_w0 + 0.35 * windup_s, t_w0 + 0.7 * windup_s, t_turn0]
        k_rates = [0.0, 0.0, -back_rps, 0.0, turn_start_rps]
        k_times += list(t_turn0 + u[1:] * turn_s)
        k_rates += list(turn_start_rps + (peak_rps - turn_start_rps) * u[1:] ** exponent)
        k_times += list(t_rel + u[1:] * follow_s) + [CAPTURE_S + 1.0]
        k_rates += list(peak_rps * (1.0 - u[1:]) ** 2) + [0.0]
        psi_rate = prof.knots(k_times, k_rates)
        psi = np.concatenate(([0.0], np.cumsum(0.5 * (psi_rate[1:] + psi_rate[:-1]) * step_s)))
        psi_at_release = np.interp(t_rel, t, psi)
        # Arm elevation: hangs at rest, raised during the wind-up, level in the turn, drops after.
        elev = prof.knots(
            [0.0, t_w0, t_turn0, t_rel - 0.3, t_rel, t_end, t_end + 0.3, CAPTURE_S + 1.0],
            [-0.7, -0.7, -0.25, -0.05, 0.05, -0.4, -0.5, -0.5],
        )
        tilt = prof.knots([0.0, t_turn0, t_rel - 0.4, t_rel, t_end, CAPTURE_S + 1.0],
                          [0.0, 0.0, tilt_rad, tilt_rad, 0.3 * tilt_rad, 0.3 * tilt_rad])
        envelope = prof.knots([0.0, t_w0, t_w0 + 0.3, t_end, t_end + 0.3, CAPTURE_S + 1.0],
                              [0.0, 0.0, 1.0, 1.0, 0.0, 0.0])
        arm = arm_m - shoulder_m + arm_wobble_m * envelope * np.sin(2 * math.pi * 0.8 * (t - t_w0))
        lag = prof.knots([0.0, t_turn0, t_turn0 + 0.5 * turn_s, t_rel - 0.25, t_rel, t_end, CAPTURE_S + 1.0],
                         [0.0, 0.0, -lag_rad, -lag_rad, 0.2 * lag_rad, 0.0, 0.0])
        roll = roll_amp_rad * envelope * np.sin(2 * math.pi * 0.7 * (t - t_w0))
        # Pivot: shoulder height, knees bend in the turn, travels across the circle.
        s = np.clip((t - t_turn0) / (t_rel - t_turn0 + 0.2), 0.0, 1.0)
        smoothstep = s**3 * (10 - 15 * s + 6 * s * s)
        dip = prof.knots([0.0, t_w0, t_turn0, t_rel, t_end, CAPTURE_S + 1.0], [0, 0, -0.1, -0.05, 0, 0])
        sway = 0.003 * np.sin(2 * math.pi * 0.4 * t)  # nobody stands perfectly still
        along = travel_m * smoothstep  # along the throw direction
        pivot = np.stack((along * math.cos(heading_rad) + sway, along * math.sin(heading_rad) + sway,
                          1.45 + dip), -1)
        # Trunk frame: heading, plane tilt (about the throw-line axis), turn. Arm: lag, elevation.
        phase = psi - psi_at_release  # release with the arm along the tilt axis: velocity rises
        r_trunk = (_rot_z(np.full_like(t, heading_rad)) @ _rot_z(np.full_like(t, -0.5 * math.pi))
                   @ _rot_x(tilt) @ _rot_z(phase))
        r_arm = r_trunk @ _rot_z(lag) @ _rot_y(-elev)
        shoulder = pivot + r_trunk[:, :, 0] * shoulder_m
        hand = shoulder + r_arm[:, :, 0] * arm[:, None]
        rot_sensor = r_arm @ _rot_x(roll) @ mount
        return hand, rot_sensor, t_rel

    params = dict(arm_m=arm_m, shoulder_m=shoulder_m, lag_deg=math.degrees(lag_rad), tilt_deg=math.degrees(tilt_rad), travel_m=travel_m,
                  still_start_s=still_start_s)
    return build, params


def simulate_throw(
    seed: int,
    sensor: str = DEFAULT_SENSOR,
    release_speed_mps: float | None = None,
    *,
    ideal: bool = False,
) -> tuple[ImuSamples, Truth]:
    """One seeded throw: (capture as the sensor would report it, ground truth).

    `ideal=True` (tests only): no sensor errors, no quantisation or saturation, exact timestamps.
    """
    model: SensorModel = split_sensor(sensor)[0]  # "<imu>+<add-on>": the add-on rides along (sense_pair)
    # The motion depends on the seed only, so every sensor model sees the same throw.
    rng = np.random.default_rng([seed, 0x4D4F4C41])
    if release_speed_mps is None:
        release_speed_mps = float(rng.uniform(12.0, 26.0))
    else:
        rng.uniform(12.0, 26.0)  # keep the stream aligned
    clock_error = rng.normal(0.0, 0.003)
    period_s = 1.0 / (model.odr_hz * (1.0 + clock_error))
    n = int(round(CAPTURE_S * model.odr_hz))
    step_s = period_s / FINE_STEPS
    t_fine = np.arange((n - 1) * FINE_STEPS + 1) * step_s
    build, params = _throw_kinematics(rng, t_fine, step_s, release_speed_mps)

    # The pivot's own speed adds to the arm's: rescale the turn rate until the peak matches.
    rate_scale = 1.0
    for _ in range(4):
        hand, rot, t_rel = build(rate_scale)
        vel, _ = derivatives(hand, step_s)
        peak = np.linalg.norm(vel[::FINE_STEPS], axis=1).max()
        rate_scale *= release_speed_mps / peak
    hand, rot, t_rel = build(rate_scale)

    params = dict(params, sensor=sensor, seed=seed, release_speed_mps=release_speed_mps)
    return sense_pair(sensor, sensor_rng_for(seed, model.name), seed, step_s, FINE_STEPS, hand, rot, ideal=ideal,
                      params=params)
