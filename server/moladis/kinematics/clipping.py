"""Saturated accelerometer samples: detection, and the rigid lever-arm model two strategies share.

During the turn the sensor rides on a nearly rigid body (shoulders + arm) turning about the
thrower's axis. For a point at a constant lever arm r (body frame) from a pivot whose earth-frame
acceleration is c'', the specific force is

    f = w x (w x r) + w' x r + R^T (c'' / g0 + z)        [g, body frame]

The gyroscope gives w and w' (it does not saturate) and the orientation R, so f is linear in
the unknowns. A real arm is not one rigid body about one pivot (the shoulder is off the trunk's
axis and the arm lags, then whips ahead), so the effective lever arm is allowed to drift
quadratically in time, r(tau) = r0 + r1 tau + r2 tau^2, and c'' is constant + linear in time:
up to 15 unknowns (CANDIDATES). Two strategies fit this model: clip_leverarm.LeverArmFit
(moladis-1.5, unconstrained) and clip_constrained.ConstrainedFit (moladis-1.6, under the closing
still's velocity). This module only detects (`ClipReport`, which nobody writes after it) and
builds the model's columns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .quaternion import rotate_rows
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
POOR_FIT_RMS_G = 0.6  # held-out residual of the chosen model above this: flag clip_fit_poor

@dataclass(frozen=True)
class ClipReport:
    """Where the IMU saturated. Detection's output; the strategies read it, none writes it."""

    mask: np.ndarray  # (N, 3) True where the axis was saturated
    level_g: np.ndarray  # (3, 2) saturation level per axis, [negative, positive]; 0 = none

    @property
    def clipped_axes(self) -> int:
        """Axes that clipped at least once: the interval's class (interval_calibration.py)."""
        return int(np.count_nonzero(self.mask.any(axis=0)))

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



# --- The lever-arm model's columns, shared by moladis-1.5 and 1.6 ------------------------------
#
# For a point at lever arm r (body frame) on a body turning at w (the gyroscope, which does not
# saturate), the specific force is  f = w x (w x r) + w' x r + a_other  [g, body frame], linear
# in the unknowns. `a_other` and r are modelled at increasing complexity (the candidates below);
# each strategy decides from held-out samples how much complexity the data support.

# name: (columns, parameter count). Columns: arm r0, body-frame offset b0, earth-frame pivot
# acceleration c0 (rotated into the body frame), then their drifts in normalised time tau.
CANDIDATES: dict[str, tuple[tuple[str, ...], int]] = {
    "arm+offset": (("r", "b"), 6),
    "arm+pivot": (("r", "c"), 6),
    "arm+offset+pivot": (("r", "b", "c"), 9),
    "drifting arm+offset": (("r", "b", "tr", "tb"), 12),
    "drifting arm+pivot": (("r", "c", "tc", "tr", "ttr"), 15),
}
FIT_WINDOWS_S = (0.10, 0.25)  # unclipped data fitted on each side, beyond the held-out band
HELDOUT_BAND_FRACTION = 0.25  # of the stretch's duration, held out on each side ...
HELDOUT_BAND_S = (0.03, 0.10)  # ... within these limits
ACCEPT_RATIO = 1.5  # a candidate predicts "as well" if its held-out RMS <= 1.5 x best + ...
ACCEPT_FLOOR_G = 0.05  # ... a noise floor (sensor noise x a few)
DRIFT_RIDGE = 1e-3  # per fitted row, on the drift columns only (they would soak up noise)


def _columns(kind: str, lever, rt, eye, tau):
    if kind == "r":
        return lever
    if kind == "b":
        return eye
    if kind == "c":
        return rt
    if kind == "tr":
        return tau * lever
    if kind == "tb":
        return tau * eye
    if kind == "tc":
        return tau * rt
    if kind == "ttr":
        return tau * tau * lever
    raise ValueError(kind)


def merged_stretches(mask: np.ndarray, time_s: np.ndarray) -> list[list[int]]:
    any_clip = mask.any(axis=1)
    if not any_clip.any():
        return []
    stretches = runs(any_clip)
    merged = [list(stretches[0])]
    for s, e in stretches[1:]:
        if time_s[s] - time_s[merged[-1][1]] < MERGE_GAP_S:
            merged[-1][1] = e
        else:
            merged.append([s, e])
    return merged


def velocity_left_at_closing_still(accel_g, rot, time_s, still, stretch, base=None):
    """Velocity (m/s, earth) integrated over the motion run holding the stretch, at the still
    sample that closes it; None without one. `base` = (accelerometer, its value): only the
    stretch's rows differ, so only they are integrated again (the same trapezoid sums)."""
    s, e = stretch
    if base is not None:
        base_accel, base_left = base
        if base_left is None:
            return None
        lo, hi = max(s - 1, 0), min(e + 1, len(time_s) - 1)
        d = STANDARD_GRAVITY_MPS2 * rotate_rows(rot[lo:hi + 1], accel_g[lo:hi + 1] - base_accel[lo:hi + 1])
        return base_left + (0.5 * (d[1:] + d[:-1]) * np.diff(time_s[lo:hi + 1])[:, None]).sum(axis=0)
    run = next(((a, b) for a, b in runs(~still) if a <= s and e <= b), None)
    if run is None or run[1] + 1 >= len(time_s):
        return None
    a, b = run
    lo, hi = max(a - 1, 0), b + 1
    acc = STANDARD_GRAVITY_MPS2 * (rotate_rows(rot[lo:hi + 1], accel_g[lo:hi + 1]) - [0, 0, 1])
    return (0.5 * (acc[1:] + acc[:-1]) * np.diff(time_s[lo:hi + 1])[:, None]).sum(axis=0)
