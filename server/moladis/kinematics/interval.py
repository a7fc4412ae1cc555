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

from .stationary import runs
from .types import STANDARD_GRAVITY_MPS2

RESIDUAL_Z = 1.0  # the held-out residual is already a one-sided prediction error
NOISE_Z = 2.0  # two sigma of the noise random walk
# Of the velocity still left at the closing still, how much the peak may carry (the linear
# drift removal already takes out part of it). Chosen on our simulator (+-16 g clipped throws,
# seeds 0-23 / 100-123): 0.5 gives coverage 0.94 / 0.94 at median width 3.6 / 4.6 %; 1.0 gave
# 0.97 / 0.97 at 5.9 / 6.1 %; without this term 0.84 / 0.86 at 3.3 / 4.0 %.
UNEXPLAINED_Z = 0.5  # (moladis-1.5's choice; moladis-1.6 keeps it)


class PeakProbe:
    """Peak speed of `velocity` when accelerometer rows change, for many changes of one capture.

    Velocity is linear in the force, so a change costs one integration (integration.zupt_velocity's
    arithmetic) of its own difference, and only over the motion runs that contain it: elsewhere it
    adds exactly zero. A change and its negative give exactly opposite differences, so both signs
    cost one integration."""

    def __init__(self, rot, time_s, still, velocity):
        self.rot, self.time_s, self.velocity = rot, time_s, velocity
        self.speed = np.linalg.norm(velocity, axis=1)
        self.index = np.arange(len(time_s))
        self.moving_runs = runs(~still)

    def peaks(self, deltas_body_g, rows, signs=(1.0,)) -> list[float]:
        """Peak speed for each change in `deltas_body_g` ((k, m, 3) g, or a list of (m, 3)) of the
        accelerometer rows `rows` (a slice or an index array of m rows), each with every sign."""
        deltas = np.asarray(deltas_body_g, dtype=float)
        index = self.index[rows]
        if len(deltas) == 0:
            return []
        if len(index) == 0:
            return [float(self.speed.max())] * (len(deltas) * len(signs))
        t, n = self.time_s, len(self.time_s)
        first, last = int(index[0]), int(index[-1])
        # Runs whose integrated samples (anchor + 1 .. stop) meet an increment the change makes
        # (samples first .. last + 1); the others get exactly zero.
        touched = []
        for start, end in self.moving_runs:
            anchor, stop = max(start - 1, 0), min(end + 1, n - 1)
            if anchor + 1 <= last + 1 and stop >= first:
                touched.append((anchor, stop, end))
        if not touched:
            return [float(self.speed.max())] * (len(deltas) * len(signs))
        lo, hi = touched[0][0], touched[-1][1]
        delta = np.zeros((len(deltas), hi - lo + 1, 3))
        earth = STANDARD_GRAVITY_MPS2 * np.einsum("nij,knj->kni", self.rot[rows], deltas)
        inside = (index >= lo) & (index <= hi)  # rows outside lo..hi reach no touched run
        delta[:, index[inside] - lo] = earth[:, inside]
        dv = np.zeros_like(delta)
        for anchor, stop, end in touched:
            a, b = anchor - lo, stop - lo
            v = np.cumsum(0.5 * (delta[:, a + 1:b + 1] + delta[:, a:b]) * np.diff(t[anchor:stop + 1])[None, :, None],
                          axis=1)
            if end + 1 < n and stop > anchor:
                frac = (t[anchor + 1:stop + 1] - t[anchor]) / (t[stop] - t[anchor])
                v -= frac[None, :, None] * v[:, -1:]
            dv[:, a + 1:b + 1] = v
            if end + 1 < n:
                dv[:, b] = 0.0
        outside = max(float(self.speed[:lo].max(initial=0.0)), float(self.speed[hi + 1:].max(initial=0.0)))
        velocity = self.velocity[lo:hi + 1]
        out = []
        for k in range(len(deltas)):
            for sign in signs:
                peak = np.linalg.norm(velocity + sign * dv[k], axis=1).max()
                out.append(float(np.maximum(peak, outside)))  # NaN stays NaN, as in one max over all
        return out


def _peak_with(delta_body_g, rows, rot, time_s, still, velocity):
    """Peak speed when the accelerometer rows `rows` change by `delta_body_g`."""
    return PeakProbe(rot, time_s, still, velocity).peaks([delta_body_g], rows)[0]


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
    probe = PeakProbe(rot, time_s, still, velocity) if stretches else None
    for fit in stretches:
        rows = slice(fit.start, fit.end + 1)
        base = accel_fixed_g[rows]
        peaks = probe.peaks([alt - base for alt in fit.alternatives.values()], rows)
        # A velocity-constrained fit's residual is already an alternative (clip_constrained: the
        # profile's timing); a free bias of that size would break the constraint it meets.
        if fit.model != "none" and np.isfinite(fit.heldout_rms_g) and "constrained" not in fit.model:
            mask = clip_mask[rows]
            unit = np.where(mask, np.sign(accel_raw_g[rows]), 0.0) * fit.heldout_rms_g * RESIDUAL_Z
            peaks += probe.peaks([unit], rows, signs=(1.0, -1.0))
        if peaks:
            unexplained = UNEXPLAINED_Z * fit.unexplained_mps
            down += max(0.0, peak_mps - min(peaks), unexplained)
            up += max(0.0, max(peaks) - peak_mps, unexplained)
    return peak_mps - down - noise_mps, peak_mps + up + noise_mps
