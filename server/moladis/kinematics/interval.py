"""The peak-speed interval: how far the peak could move given what the data could not pin down.

Two sources, both measured on the capture itself, never a fixed +-x %:
- clip reconstruction: each stretch's alternatives (clip_constrained: the other lever-arm
  candidates and windows, one-sided fits, the constraint moved by the closing still's drift, the
  held-out residual as a timing perturbation; all meeting the velocity constraint) each give a
  peak: their spread, and at least UNEXPLAINED_Z x the velocity the fit still leaves at the
  closing still. A stretch without a closing still (clip_leverarm.LeverArmFit) also
  gets the held-out residual as a free bias of either sign on the clipped axes.
- sensor noise: white accelerometer noise (its spread on the opening still) integrated over the
  motion, as a random walk; this is the whole interval when nothing clipped.
Velocity is linear in the acceleration, so each alternative costs one integration of its
difference from the chosen reconstruction.
"""

from __future__ import annotations

import numpy as np

from .integration import zupt_velocity
from .types import STANDARD_GRAVITY_MPS2

RESIDUAL_Z = 1.0  # the held-out residual is already a one-sided prediction error
NOISE_Z = 2.0  # two sigma of the noise random walk
# Of the velocity still left at the closing still, how much the peak may carry (the linear
# drift removal already takes out part of it). Chosen on our simulator (+-16 g clipped throws,
# seeds 0-23 / 100-123): 0.5 gives coverage 0.94 / 0.94 at median width 3.6 / 4.6 %; 1.0 gave
# 0.97 / 0.97 at 5.9 / 6.1 %; without this term 0.84 / 0.86 at 3.3 / 4.0 %.
UNEXPLAINED_Z = 0.5  # (moladis-1.5's choice; moladis-1.6 keeps it)


def _peak_with(delta_body_g, rows, rot, time_s, still, velocity):
    """Peak speed when the accelerometer rows `rows` change by `delta_body_g`."""
    delta = np.zeros((len(time_s), 3))
    delta[rows] = STANDARD_GRAVITY_MPS2 * np.einsum("nij,nj->ni", rot[rows], delta_body_g)
    dv = zupt_velocity(delta, time_s, still)
    return float(np.linalg.norm(velocity + dv, axis=1).max())


def noise_half_width_mps(accel_still_g: np.ndarray, time_s: np.ndarray, still: np.ndarray) -> float:
    if len(accel_still_g) < 3:
        return 0.0
    sigma_g = float(np.mean(np.std(accel_still_g, axis=0)))
    period_s = float(np.median(np.diff(time_s)))
    moving_s = float(np.count_nonzero(~still) * period_s)
    return NOISE_Z * sigma_g * STANDARD_GRAVITY_MPS2 * float(np.sqrt(moving_s * period_s))


def peak_interval(peak_mps, accel_fixed_g, accel_raw_g, stretches, clip_mask, rot, time_s, still, velocity,
                  noise_mps):
    """(low, high) m/s around `peak_mps`: each lever-arm stretch's alternatives (`stretches`, the
    policy's), the held-out residual where no constraint holds the fit, and the noise."""
    down = up = 0.0
    for fit in stretches:
        rows = slice(fit.start, fit.end + 1)
        base = accel_fixed_g[rows]
        peaks = [_peak_with(alt - base, rows, rot, time_s, still, velocity) for alt in fit.alternatives.values()]
        # A velocity-constrained fit's residual is already an alternative (clip_constrained: the
        # profile's timing); a free bias of that size would break the constraint it meets.
        if fit.model != "none" and np.isfinite(fit.heldout_rms_g) and "constrained" not in fit.model:
            mask = clip_mask[rows]
            unit = np.where(mask, np.sign(accel_raw_g[rows]), 0.0) * fit.heldout_rms_g * RESIDUAL_Z
            peaks += [_peak_with(unit, rows, rot, time_s, still, velocity),
                      _peak_with(-unit, rows, rot, time_s, still, velocity)]
        if peaks:
            unexplained = UNEXPLAINED_Z * fit.unexplained_mps
            down += max(0.0, peak_mps - min(peaks), unexplained)
            up += max(0.0, max(peaks) - peak_mps, unexplained)
    return peak_mps - down - noise_mps, peak_mps + up + noise_mps
