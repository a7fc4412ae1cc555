"""Accuracy metrics against ground truth (benchmark only)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from moladis.kinematics.types import KinematicsResult, Truth


def heading_alignment(estimate_m: np.ndarray, truth_m: np.ndarray) -> np.ndarray:
    """Rotation about z (3x3) that best maps the estimate onto the truth (both start at 0)."""
    ex, ey, tx, ty = estimate_m[:, 0], estimate_m[:, 1], truth_m[:, 0], truth_m[:, 1]
    angle = math.atan2(float(np.sum(ex * ty - ey * tx)), float(np.sum(ex * tx + ey * ty)))
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass
class ThrowErrors:
    peak_speed_pct: float  # signed
    rmse_m: float
    release_point_m: float
    release_height_m: float  # signed
    release_angle_deg: float  # signed
    peak_time_s: float  # signed


def throw_errors(result: KinematicsResult, truth: Truth) -> ThrowErrors:
    rot = heading_alignment(result.position_m, truth.position_m)
    aligned = result.position_m @ rot.T
    rmse = float(np.sqrt(np.mean(np.sum((aligned - truth.position_m) ** 2, axis=1))))
    release = float(np.linalg.norm(aligned[result.peak_index] - truth.release_position_m))
    return ThrowErrors(
        peak_speed_pct=100.0 * (result.peak_speed_mps / truth.peak_speed_mps - 1.0),
        rmse_m=rmse,
        release_point_m=release,
        release_height_m=result.release_height_m - truth.release_height_m,
        release_angle_deg=result.release_angle_deg - truth.release_angle_deg,
        peak_time_s=result.peak_time_s - truth.peak_time_s,
    )
