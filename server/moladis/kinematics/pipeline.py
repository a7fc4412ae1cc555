"""The moladis pipeline: calibrated samples -> trajectory, release metrics and quality flags."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from . import quaternion as quat
from .clipping import detect_clipping
from .interval_calibration import calibrated_interval, interval_ends
from .policy import POLICY, ReconstructionPolicy
from .reconstruction import Capture
from .integration import earth_accel_mps2, integrate_position, zupt_velocity
from .orientation import initial_orientation, smooth_orientation
from .stationary import (
    DEFAULT_STATIONARY,
    EarthStillSettings,
    StationarySettings,
    detect_stationary,
    detect_stationary_earth,
    runs,
)
from .types import ImuSamples, KinematicsResult

MIN_STILL_START_S = 0.30  # shorter: gyro bias and initial tilt are not trustworthy
MIN_STILL_END_S = 0.20
MIN_SAMPLES = 16
STILL_MEAN_SIGMA_FLOOR_DPS = 1e-3  # combined_gyro_bias: no still mean is surer than this
GYRO_OVER_RANGE = 0.995  # fraction of the nominal range
MAG_FIELD_RANGE_UT = (20.0, 75.0)  # earth's field anywhere; outside: something magnetic nearby
MAG_DEVIATION = 0.15  # relative change of |m| during the capture that counts as disturbed


def _mag_disturbed(mag_ut: np.ndarray, start_mean_ut: np.ndarray) -> bool:
    ref = float(np.linalg.norm(start_mean_ut))
    if not MAG_FIELD_RANGE_UT[0] <= ref <= MAG_FIELD_RANGE_UT[1]:
        return True
    norm = np.linalg.norm(mag_ut, axis=1)
    return bool(np.any(np.abs(norm - ref) > MAG_DEVIATION * ref))


def combined_gyro_bias(still_gyro_dps: np.ndarray, prior_dps, prior_sigma_dps: float) -> np.ndarray:
    """The gyro bias from a still's samples and a prior (mean, one sigma), per axis weighted by
    the inverse of their variances: the still's mean has its samples' variance over their count
    (floored at STILL_MEAN_SIGMA_FLOOR_DPS: samples one count apart still leave the quantisation).
    No still samples: the prior."""
    prior = np.asarray(prior_dps, dtype=float).reshape(3)
    n = len(still_gyro_dps)
    if n < 2:
        return prior
    mean = still_gyro_dps.mean(axis=0)
    var_mean = np.maximum(still_gyro_dps.var(axis=0, ddof=1) / n, STILL_MEAN_SIGMA_FLOOR_DPS**2)
    var_prior = max(float(prior_sigma_dps), 1e-9) ** 2
    return (mean * var_prior + prior * var_mean) / (var_prior + var_mean)


def release_metrics(time_s, position_m, velocity_mps, speed_mps):
    k = int(np.argmax(speed_mps))
    v = velocity_mps[k]
    angle = math.degrees(math.atan2(v[2], math.hypot(v[0], v[1]))) if speed_mps[k] > 0 else 0.0
    return k, float(speed_mps[k]), float(time_s[k]), float(position_m[k, 2]), angle


def _trajectory(accel_g, rot, t, still):
    """Velocity (zero-velocity updates at `still`), position, speed and release metrics."""
    velocity = zupt_velocity(earth_accel_mps2(rot, accel_g), t, still)
    position = integrate_position(velocity, t)
    speed = np.linalg.norm(velocity, axis=1)
    return velocity, position, speed, release_metrics(t, position, velocity, speed)


def process_moladis(
    samples: ImuSamples,
    *,
    accel_range_g: float = 16.0,
    gyro_range_dps: float = 2000.0,
    stationary: StationarySettings = DEFAULT_STATIONARY,
    reconstruct: bool = True,
    orientation: str | Callable[..., np.ndarray] = "smoother",
    zupt_still: EarthStillSettings | None = None,
    level_min_still_s: float = 0.0,
    highg_range_g: float = 200.0,
    use_highg: bool = True,
    still_mask: np.ndarray | None = None,
    calibrate_interval: bool = True,
    policy: ReconstructionPolicy = POLICY,
    gyro_bias_prior_dps: tuple[np.ndarray, float] | None = None,
) -> KinematicsResult:
    """`reconstruct=False` and `orientation=<function>` exist for the benchmark's ablation rows
    (what the clip reconstruction and the orientation smoother are each worth; the bench package's
    `moladis_bench.fusion.fusion_orientation` is x-io's Fusion AHRS).
    `zupt_still` (with Fusion's orientation) is x-io's walk rule
    (`walks.WALK_SETTINGS_XIO_RULES`): zero-velocity updates where the earth-frame acceleration is small
    instead of where `stationary` says; throws never use it (ALGORITHM.md, "Walk configuration").
    `level_min_still_s`: the orientation smoother re-levels only at still runs at least this long
    (the opening still always counts); 0 = every still run, as for throws.
    `samples.highg_g` (the high-g add-on, highg.py) replaces the IMU where it clips, unless the
    add-on clipped too or its mounting moved; `use_highg=False` ignores it (benchmark rows).
    `still_mask` replaces the detector's still mask (the walk benchmark's leave-one-stance-out).
    `policy` (policy.py) runs the reconstruction strategies and decides what they give.
    `gyro_bias_prior_dps` = (bias (3,), one sigma): a bias known from outside the capture,
    combined with the opening still's mean by their uncertainties (`combined_gyro_bias`); for
    bench_peak_parity's rows (the throw's true bias; the device's tracked bias), no product path
    passes one. None: the still's mean alone."""
    t = samples.time_s
    n = len(t)
    flags: list[str] = ["duplicate_samples"] if samples.duplicates_dropped else []
    dt = np.empty(n)
    dt[1:] = np.diff(t)
    dt[0] = dt[1]
    period_s = float(np.median(dt))
    accel, gyro_dps, mag = samples.accel_g, samples.gyro_dps, samples.mag_uT

    clip = detect_clipping(accel, accel_range_g)
    imu_clipped_any = clip.mask.any(axis=1)
    clipped_axes = clip.clipped_axes  # the interval's class
    if np.any(np.abs(gyro_dps) >= GYRO_OVER_RANGE * gyro_range_dps):
        flags.append("gyro_over_range")

    still = detect_stationary(accel, gyro_dps, period_s, stationary) if still_mask is None else still_mask
    still_runs = runs(still)
    has_start = bool(still_runs) and still_runs[0][0] == 0 and (
        t[still_runs[0][1]] - t[0] >= MIN_STILL_START_S
    )
    has_end = bool(still_runs) and still_runs[-1][1] == n - 1 and (
        t[-1] - t[still_runs[-1][0]] >= MIN_STILL_END_S
    )
    if not has_start:
        flags.append("no_still_start")
    if not has_end:
        flags.append("no_still_end")

    # Opening still: gyro bias, tilt and heading. Without one, use the first 0.1 s as best we can.
    first = slice(0, still_runs[0][1] + 1) if has_start else slice(0, max(2, int(0.1 / period_s)))
    gyro_bias_dps = gyro_dps[first].mean(axis=0) if has_start else np.zeros(3)
    if gyro_bias_prior_dps is not None:
        gyro_bias_dps = combined_gyro_bias(gyro_dps[first] if has_start else gyro_dps[:0], *gyro_bias_prior_dps)
    gyro_rps = np.radians(gyro_dps - gyro_bias_dps)
    mag_mean = None
    if mag is not None:
        mag_mean = mag[first].mean(axis=0)
        if _mag_disturbed(mag, mag_mean):
            flags.append("mag_disturbed")
            mag_mean = None
    # The add-on: where it measured, there is nothing left to reconstruct (policy rule 1).
    capture = Capture(t, accel, gyro_rps, still, first, None, samples.highg_g, highg_range_g)
    measured = policy.measure(capture, clip, use_highg)
    flags += measured.flags
    accel, fused = measured.accel_g, measured.fused
    q0 = initial_orientation(accel[first].mean(axis=0), mag_mean)
    if callable(orientation):
        q = orientation(q0, np.degrees(gyro_rps), accel, dt, gyro_range_dps)
    elif orientation != "smoother":
        raise ValueError(f"orientation: need 'smoother' or a function (q0, gyro_dps, accel_g, dt_s, "
                         f"gyro_range_dps) -> (N, 4) quaternions, got {orientation!r}")
    else:
        q_raw = quat.integrate_gyro(q0, gyro_rps, dt)
        level_runs = still_runs[:1] + [
            (a, b) for a, b in still_runs[1:] if t[b] - t[a] >= level_min_still_s
        ]
        q = smooth_orientation(q_raw, accel, gyro_rps, dt, level_runs if has_start else [])
    rot = quat.to_matrix(q)

    # Walks only: zero-velocity updates where the earth-frame force is small.
    still_after = None if zupt_still is None else (
        lambda a: detect_stationary_earth(earth_accel_mps2(rot, a), period_s, zupt_still))
    decision = policy.decide(capture.oriented(rot, accel), measured, lambda a, s: _trajectory(a, rot, t, s),
                             reconstruct=reconstruct, period_s=period_s, still_after=still_after)
    flags += decision.flags
    velocity, position, speed, (k, peak, peak_t, height, angle) = decision.trajectory
    # The IMU's own clipping, even where the add-on measured through it (shown, not flagged).
    clipped_ms = float(np.sum(dt[imu_clipped_any]) * 1e3)
    own_interval = decision.own_interval_mps
    low, high = own_interval
    # The class's ends: drift left at the peak grows with the time integrated from the anchoring still.
    anchor_to_peak_s = float(peak_t - t[min(first.stop, n) - 1])
    ends = interval_ends(has_end, anchor_to_peak_s, has_start)
    if calibrate_interval:  # the pipeline's own error too, by class of throw (issue 22)
        low, high = calibrated_interval(peak, low, high, clipped_axes, fused is not None, ends=ends)
    return KinematicsResult(
        peak_speed_low_mps=max(0.0, low), peak_speed_high_mps=high, peak_speed_reconstructed=decision.reconstructed,
        time_s=t, position_m=position, velocity_mps=velocity, speed_mps=speed,
        peak_speed_mps=peak, peak_time_s=peak_t, release_height_m=height, release_angle_deg=angle,
        clipped_ms=clipped_ms, flags=flags, method="moladis", peak_index=k, quaternion_wxyz=q,
        accel_source="highg" if fused is not None and imu_clipped_any.any() else "imu",
        highg_residual_g=measured.residual_g, clipped_axes=clipped_axes, highg_fused=fused is not None,
        own_interval_mps=own_interval, number_from=decision.number_from, interval_ends=ends,
        anchor_to_peak_s=anchor_to_peak_s,
    )
