"""Per-sample features of the stream, vectorised; each is a causal quantity the streaming port
computes sample by sample (still flags with a 0.1 s lookahead, which the port gets by deciding
48 samples late)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .settings import DetectSettings


@dataclass
class Features:
    still: np.ndarray  # (N,) bool: no motion within [k - still_after_n, k + still_before_n]
    hot: np.ndarray  # (N,) bool: 0.2 s vector-averaged gyro magnitude >= hot_dps
    turn_dps: np.ndarray  # (N,) that averaged magnitude
    accel_norm_g: np.ndarray  # (N,) |f|


def _trailing_sum(x: np.ndarray, n: int) -> np.ndarray:
    """sum of x[max(0, k - n + 1) .. k] along axis 0."""
    c = np.concatenate((np.zeros((1,) + x.shape[1:]), np.cumsum(x, axis=0)))
    k = np.arange(len(x))
    lo = np.maximum(0, k - n + 1)
    return c[k + 1] - c[lo]


def compute_features(accel_g: np.ndarray, gyro_dps: np.ndarray, s: DetectSettings) -> Features:
    n = len(accel_g)
    gyro_norm = np.sqrt(np.sum(gyro_dps * gyro_dps, axis=1))
    accel_norm = np.sqrt(np.sum(accel_g * accel_g, axis=1))
    count = np.minimum(np.arange(n) + 1, s.still_smooth_n)
    accel_mean = _trailing_sum(accel_norm, s.still_smooth_n) / count
    moving = (gyro_norm > s.still_gyro_dps) | (np.abs(accel_mean - 1.0) > s.still_accel_g)
    # still[k]: no moving sample in [k - after, k + before] (clipped to the stream).
    cm = np.concatenate(([0], np.cumsum(moving.astype(np.int64))))
    k = np.arange(n)
    lo = np.maximum(0, k - s.still_after_n)
    hi = np.minimum(n, k + s.still_before_n + 1)
    still = (cm[hi] - cm[lo]) == 0
    box = _trailing_sum(gyro_dps, s.turn_box_n) / s.turn_box_n
    turn = np.sqrt(np.sum(box * box, axis=1))
    return Features(still=still, hot=turn >= s.hot_dps, turn_dps=turn, accel_norm_g=accel_norm)
