"""Stationary detection: which samples may be treated as zero velocity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StationarySettings:
    gyro_threshold_dps: float = 20.0  # body rate above this is motion
    accel_threshold_g: float = 0.08  # | |f| - 1 g | above this is motion
    smooth_s: float = 0.02  # moving average of |f| first, so high-g sensor noise does not count
    margin_before_s: float = 0.10  # motion starts before it is visible in the thresholds
    margin_after_s: float = 0.20  # and settles after
    min_still_s: float = 0.10  # shorter still runs are treated as motion


DEFAULT_STATIONARY = StationarySettings()


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1:
        return x
    c = np.concatenate(([0.0], np.cumsum(x)))
    half = n // 2
    lo = np.clip(np.arange(len(x)) - half, 0, len(x))
    hi = np.clip(np.arange(len(x)) + half + 1, 0, len(x))
    return (c[hi] - c[lo]) / (hi - lo)


def _dilate(flags: np.ndarray, before_n: int, after_n: int) -> np.ndarray:
    """out[k] is True if flags is True anywhere in [k - after_n, k + before_n]."""
    n = len(flags)
    c = np.concatenate(([0], np.cumsum(flags.astype(np.int64))))
    idx = np.arange(n)
    lo = np.clip(idx - after_n, 0, n)
    hi = np.clip(idx + before_n + 1, 0, n)
    return (c[hi] - c[lo]) > 0


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive (start, end) index pairs of the True runs of a boolean array."""
    m = np.concatenate(([False], mask.astype(bool), [False]))
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def detect_stationary(
    accel_g: np.ndarray,
    gyro_dps: np.ndarray,
    sample_period_s: float,
    settings: StationarySettings = DEFAULT_STATIONARY,
) -> np.ndarray:
    """Boolean (N,): True where the sensor is still."""
    smooth_n = max(1, int(round(settings.smooth_s / sample_period_s)) | 1)
    accel_norm = _moving_average(np.linalg.norm(accel_g, axis=1), smooth_n)
    moving = (np.linalg.norm(gyro_dps, axis=1) > settings.gyro_threshold_dps) | (
        np.abs(accel_norm - 1.0) > settings.accel_threshold_g
    )
    return _still_from_moving(moving, sample_period_s, settings)


@dataclass(frozen=True)
class EarthStillSettings:
    """Still = gravity-removed (earth-frame) acceleration small; x-io's Gait-Tracking rule.

    For a foot, not a wrist: in stance the foot rolls at 20-40 dps while its linear acceleration
    stays small, so a gyro threshold cuts stances short or misses them (turns), and the norm of
    the specific force hides tilt. Needs an orientation first, so it only replaces the ZUPT mask;
    the opening still (gyro bias, initial tilt) still comes from `detect_stationary`.
    """

    accel_threshold_mps2: float = 3.0  # |a_earth| above this is motion
    margin_before_s: float = 0.10
    margin_after_s: float = 0.10
    min_still_s: float = 0.0  # shorter still runs are treated as motion (x-io keeps all: 0)


def detect_stationary_earth(
    accel_earth_mps2: np.ndarray, sample_period_s: float, settings: EarthStillSettings
) -> np.ndarray:
    """Boolean (N,): True where |gravity-removed earth acceleration| stays under the threshold,
    with motion widened by the margins (same widening as `detect_stationary`)."""
    moving = np.linalg.norm(accel_earth_mps2, axis=1) > settings.accel_threshold_mps2
    return _still_from_moving(moving, sample_period_s, settings)


def _still_from_moving(
    moving: np.ndarray, sample_period_s: float, settings: StationarySettings | EarthStillSettings
) -> np.ndarray:
    """Widen motion by the margins, then drop still runs shorter than the minimum."""
    moving = _dilate(
        moving,
        int(round(settings.margin_before_s / sample_period_s)),
        int(round(settings.margin_after_s / sample_period_s)),
    )
    still = ~moving
    min_n = int(round(settings.min_still_s / sample_period_s))
    for start, end in runs(still):
        if end - start + 1 < min_n:
            still[start : end + 1] = False
    return still
