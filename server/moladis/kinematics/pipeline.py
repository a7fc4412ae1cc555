"""The moladis pipeline: calibrated samples -> trajectory, release metrics and quality flags."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from . import quaternion as quat
from . import highg as highg_addon
from .clipping import POOR_FIT_RMS_G, ClipReport, detect_clipping, reconstruct_clipped
from .clip_constrained import reconstruct_constrained
from .clip_smooth import reconstruct_smooth
from .interval import NOISE_Z, noise_half_width_mps, peak_interval
from .interval_calibration import calibrated_interval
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
from .types import STANDARD_GRAVITY_MPS2, ImuSamples, KinematicsResult

POOR_WIDTH = 0.08  # peak-speed range wider than 8 % of the speed: flag clip_fit_poor
MIN_STILL_START_S = 0.30  # shorter: gyro bias and initial tilt are not trustworthy
MIN_STILL_END_S = 0.20
MIN_SAMPLES = 16
GYRO_OVER_RANGE = 0.995  # fraction of the nominal range
MAG_FIELD_RANGE_UT = (20.0, 75.0)  # earth's field anywhere; outside: something magnetic nearby
MAG_DEVIATION = 0.15  # relative change of |m| during the capture that counts as disturbed


def _mag_disturbed(mag_ut: np.ndarray, start_mean_ut: np.ndarray) -> bool:
    ref = float(np.linalg.norm(start_mean_ut))
    if not MAG_FIELD_RANGE_UT[0] <= ref <= MAG_FIELD_RANGE_UT[1]:
        return True
    norm = np.linalg.norm(mag_ut, axis=1)
    return bool(np.any(np.abs(norm - ref) > MAG_DEVIATION * ref))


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
    `still_mask` replaces the detector's still mask (the walk benchmark's leave-one-stance-out)."""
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
    clipped_axes = int(np.count_nonzero(clip.mask.any(axis=0)))  # the interval's class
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
    gyro_rps = np.radians(gyro_dps - gyro_bias_dps)
    mag_mean = None
    if mag is not None:
        mag_mean = mag[first].mean(axis=0)
        if _mag_disturbed(mag, mag_mean):
            flags.append("mag_disturbed")
            mag_mean = None
    # The add-on: where it measured, there is nothing left to reconstruct.
    fused = None
    highg_residual_g = None
    if use_highg and samples.highg_g is not None:
        fused = highg_addon.fuse(accel, samples.highg_g, clip.mask, first, highg_range_g, gyro_rps, t)
        if fused is not None:
            highg_residual_g = fused.alignment.residual_g
            if fused.alignment.misaligned:
                flags.append("highg_misaligned")
                fused = None
    if fused is not None:
        accel = fused.accel_g
        clip = ClipReport(mask=np.zeros(accel.shape, dtype=bool), level_g=np.zeros((3, 2)))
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

    accel_fixed = accel
    if reconstruct:
        # The velocity constraint where a closing still gives one (clip_constrained), the
        # unconstrained lever-arm fit elsewhere (clipping.reconstruct_clipped).
        accel_fixed = reconstruct_constrained(accel, clip, t, gyro_rps, rot, still)
        rest = [f for f in clip.stretches if f.model == "none"]
        clip.stretches = [f for f in clip.stretches if f.model != "none"]
        if rest:
            accel_fixed = reconstruct_clipped(accel_fixed, clip, t, gyro_rps, rot, only=[(f.start, f.end) for f in rest])
            clip.stretches.sort(key=lambda f: f.start)
    clipped_any = clip.mask.any(axis=1)
    # The IMU's own clipping, even where the add-on measured through it (shown, not flagged).
    clipped_ms = float(np.sum(dt[imu_clipped_any]) * 1e3)
    if clipped_any.any():
        flags.append("accel_clipped")

    if zupt_still is not None:
        still = detect_stationary_earth(earth_accel_mps2(rot, accel_fixed), period_s, zupt_still)
    velocity, position, speed, (k, peak, peak_t, height, angle) = _trajectory(accel_fixed, rot, t, still)
    noise = noise_half_width_mps(accel[first], t, still)
    if fused is not None:
        noise = highg_addon.noise_half_width_mps(fused, ~still, period_s, NOISE_Z, STANDARD_GRAVITY_MPS2)
    low, high = peak_interval(peak, accel_fixed, accel, clip, rot, t, still, velocity, noise)
    refitted = False
    if reconstruct and clipped_any.any():
        # moladis-1.7: the number is the smoothest excess's (clip_smooth); the range is 1.6's
        # lever-arm alternatives widened to include it (the two priors' disagreement is doubt).
        smooth, refitted = reconstruct_smooth(accel_fixed, accel, clip, t, gyro_rps, rot, still)
        if refitted:
            accel_fixed = smooth
            velocity, position, speed, (k, peak, peak_t, height, angle) = _trajectory(accel_fixed, rot, t, still)
            low, high = min(low, peak), max(high, peak)
    if fused is not None:
        down, up = highg_addon.scale_doubt_mps(fused, peak, rot, t, still, velocity)
        low, high = low - down, high + up
    # The strategy that gave the number: the smooth refit, else a lever-arm model of 1.5/1.6.
    reconstructed = bool(refitted) or (reconstruct and any(f.model != "none" for f in clip.stretches))
    # Honest about it: nothing predicted the held-out samples, or the alternatives disagree by
    # too much to act on (the pipeline's own spread, before the class calibration below).
    if reconstruct and clipped_any.any() and (
            clip.fell_back or clip.fit_rms_g > POOR_FIT_RMS_G or high - low > POOR_WIDTH * max(peak, 1e-9)):
        flags.append("clip_fit_poor")
    own_interval = (max(0.0, low), high)
    if calibrate_interval:  # the pipeline's own error too, by class of throw (issue 22)
        low, high = calibrated_interval(peak, own_interval[0], high, clipped_axes, fused is not None)
    return KinematicsResult(
        peak_speed_low_mps=max(0.0, low), peak_speed_high_mps=high, peak_speed_reconstructed=reconstructed,
        time_s=t, position_m=position, velocity_mps=velocity, speed_mps=speed,
        peak_speed_mps=peak, peak_time_s=peak_t, release_height_m=height, release_angle_deg=angle,
        clipped_ms=clipped_ms, flags=flags, method="moladis", peak_index=k, quaternion_wxyz=q,
        accel_source="highg" if fused is not None and imu_clipped_any.any() else "imu",
        highg_residual_g=highg_residual_g, clipped_axes=clipped_axes, highg_fused=fused is not None,
        own_interval_mps=own_interval,
    )
