"""Saturated accelerometer samples: detection, and reconstruction from a rigid lever arm.

During the turn the sensor rides on a nearly rigid body (shoulders + arm) turning about the
thrower's axis. For a point at a constant lever arm r (body frame) from a pivot whose earth-frame
acceleration is c'', the specific force is

    f = w x (w x r) + w' x r + R^T (c'' / g0 + z)        [g, body frame]

The gyroscope gives w and w' (it does not saturate) and the orientation R, so f is linear in
the unknowns. A real arm is not one rigid body about one pivot (the shoulder is off the trunk's
axis and the arm lags, then whips ahead), so the effective lever arm is allowed to drift
quadratically in time, r(tau) = r0 + r1 tau + r2 tau^2, and c'' is constant + linear in time:
15 unknowns, fitted by ridge-regularised least squares (ridge on everything but r0 and the
constant c'') on every unclipped axis sample in a window around the clipped stretch. The model
replaces the clipped axes, never below the clip level, which the truth exceeds. Fitting the
drift terms gave 0.4 % instead of 1.6-3 % median peak-speed error on +-16 g throws (held-out
seeds 100-123, see bench/accuracy.md for the benchmark seeds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .stationary import runs
from .types import STANDARD_GRAVITY_MPS2

CLIP_NEAR_RANGE = 0.95  # a flat top at >= 95 % of the nominal range is saturation
CLIP_TOLERANCE = 1e-4  # relative (2-3 LSB): saturated readings repeat the same count
CLIP_MIN_SAMPLES = 3  # a smooth unclipped peak rarely has 3 samples that close to its top
# A capture processed with the wrong --accel-range-g (an 8 g sensor read as 16 g) still shows
# its flat top: accept one anywhere above 2 g if it is longer and the top is at least 1000
# LSB (on a coarse high-g part, a smooth peak repeats its top count by chance).
CLIP_ANY_RANGE_MIN_G = 2.0
CLIP_ANY_RANGE_SAMPLES = 5
CLIP_ANY_RANGE_MIN_LSB = 1000
MERGE_GAP_S = 0.10  # clipped stretches closer than this share one fit
FIT_MARGIN_S = 0.10  # unclipped data on each side of a stretch used by the fit
SLOPE_RIDGE = 1e-3  # per row, on the drift terms: keeps them from soaking up noise
POOR_FIT_RMS_G = 0.6  # fit residual above this: flag clip_fit_poor
# The residual hardly predicts the error; the clipped duration does (benchmark: median error
# 0.6 % for 200-400 ms stretches, 5 % beyond 550 ms). Longer than this: flag clip_fit_poor.
LONG_STRETCH_S = 0.5


@dataclass
class ClipReport:
    mask: np.ndarray  # (N, 3) True where the axis was saturated
    level_g: np.ndarray  # (3, 2) saturation level per axis, [negative, positive]; 0 = none
    fit_rms_g: float = 0.0  # worst fit residual over the stretches
    longest_stretch_s: float = 0.0  # longest merged clipped stretch, first to last sample
    lever_arm_m: list[np.ndarray] | None = None


def detect_clipping(accel_g: np.ndarray, accel_range_g: float) -> ClipReport:
    mask = np.zeros(accel_g.shape, dtype=bool)
    level = np.zeros((3, 2))
    for axis in range(3):
        for side, sign in enumerate((-1.0, 1.0)):
            x = sign * accel_g[:, axis]
            top = float(x.max())
            if top < CLIP_ANY_RANGE_MIN_G:
                continue
            sel = x >= top * (1.0 - CLIP_TOLERANCE)
            if top >= CLIP_NEAR_RANGE * accel_range_g:
                clipped = np.count_nonzero(sel) >= CLIP_MIN_SAMPLES
            else:
                clipped = (np.count_nonzero(sel) >= CLIP_ANY_RANGE_SAMPLES
                           and top >= CLIP_ANY_RANGE_MIN_LSB * _lsb_estimate(accel_g[:, axis]))
            if clipped:
                mask[sel, axis] = True
                level[axis, side] = top
    return ClipReport(mask=mask, level_g=level)


def _lsb_estimate(x: np.ndarray) -> float:
    """Smallest step between distinct readings: the LSB, for quantised data."""
    steps = np.diff(np.unique(x))
    return float(steps.min()) if len(steps) else 0.0


def _skew(v: np.ndarray) -> np.ndarray:
    z = np.zeros(len(v))
    x, y, w = v[:, 0], v[:, 1], v[:, 2]
    return np.stack((np.stack((z, -w, y), -1), np.stack((w, z, -x), -1), np.stack((-y, x, z), -1)), -2)


def angular_acceleration(time_s: np.ndarray, gyro_rps: np.ndarray) -> np.ndarray:
    alpha = np.empty_like(gyro_rps)
    alpha[1:-1] = (gyro_rps[2:] - gyro_rps[:-2]) / (time_s[2:] - time_s[:-2])[:, None]
    alpha[0] = (gyro_rps[1] - gyro_rps[0]) / (time_s[1] - time_s[0])
    alpha[-1] = (gyro_rps[-1] - gyro_rps[-2]) / (time_s[-1] - time_s[-2])
    return alpha


def solve_ridge(a: np.ndarray, y: np.ndarray, ridge: float) -> np.ndarray:
    """Normal equations (A^T A + ridge on columns 6..) x = A^T y, Jacobi-scaled, Cholesky.

    Written the way the firmware does it: accumulate the 15x15 system, scale by its diagonal
    (the columns differ by ~100x in size), factor. Scaling keeps float32 factoring stable.
    """
    normal = a.T @ a
    normal[6:, 6:] += ridge * np.eye(a.shape[1] - 6)
    rhs = a.T @ y
    scale = 1.0 / np.sqrt(np.maximum(np.diag(normal), 1e-300))
    scaled = normal * scale[:, None] * scale[None, :]
    chol = np.linalg.cholesky(scaled + 1e-12 * np.eye(len(scale)))
    z = np.linalg.solve(chol.T, np.linalg.solve(chol, rhs * scale))
    return z * scale


def reconstruct_clipped(
    accel_g: np.ndarray,
    report: ClipReport,
    time_s: np.ndarray,
    gyro_rps: np.ndarray,
    rot_body_to_earth: np.ndarray,
) -> np.ndarray:
    """Accelerometer with the clipped axis samples replaced by the lever-arm model."""
    fixed = accel_g.copy()
    any_clip = report.mask.any(axis=1)
    if not any_clip.any():
        return fixed
    stretches = runs(any_clip)
    merged = [list(stretches[0])]
    for s, e in stretches[1:]:
        if time_s[s] - time_s[merged[-1][1]] < MERGE_GAP_S:
            merged[-1][1] = e
        else:
            merged.append([s, e])
    n = len(time_s)
    alpha = angular_acceleration(time_s, gyro_rps)
    arms = []
    worst = 0.0
    for s, e in merged:
        lo = int(np.searchsorted(time_s, time_s[s] - FIT_MARGIN_S))
        hi = int(np.searchsorted(time_s, time_s[e] + FIT_MARGIN_S, side="right"))
        lo, hi = max(lo, 0), min(hi, n)
        w = gyro_rps[lo:hi]
        sw = _skew(w)
        lever = (sw @ sw + _skew(alpha[lo:hi])) / STANDARD_GRAVITY_MPS2  # (m, 3, 3) acting on r
        rt = np.transpose(rot_body_to_earth[lo:hi], (0, 2, 1))  # earth -> body
        tau = (time_s[lo:hi] - 0.5 * (time_s[s] + time_s[e]))[:, None, None]
        # Columns: r0, c''0, c''1, r1, r2 (3 each).
        design = np.concatenate((lever, rt, tau * rt, tau * lever, tau * tau * lever), axis=2)
        target = accel_g[lo:hi] - rt[:, :, 2]  # minus gravity's direction (z column of R^T)
        ok = ~report.mask[lo:hi]
        a_rows, y_rows = design[ok], target[ok]
        # Ridge on the slope terms only; sqrt weighting by row count keeps it scale-free.
        solution = solve_ridge(a_rows, y_rows, SLOPE_RIDGE * len(y_rows))
        model = np.einsum("mij,j->mi", design, solution) + rt[:, :, 2]
        if len(y_rows):
            worst = max(worst, float(np.sqrt(np.mean((a_rows @ solution - y_rows) ** 2))))
        arms.append(solution[:3])
        clipped = report.mask[lo:hi]
        for axis in range(3):
            rows = np.flatnonzero(clipped[:, axis])
            if not len(rows):
                continue
            sign = np.sign(accel_g[lo + rows, axis])
            floor = report.level_g[axis, (sign > 0).astype(int)]
            # The truth is at least as large as the saturated reading, and has its sign.
            fixed[lo + rows, axis] = sign * np.maximum(sign * model[rows, axis], floor)
    report.fit_rms_g = worst
    report.longest_stretch_s = max(float(time_s[e] - time_s[s]) for s, e in merged)
    report.lever_arm_m = arms
    return fixed
