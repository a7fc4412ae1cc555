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

from . import quaternion as quat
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

    Velocity is linear in the force, so a change adds the zero-velocity-update integral of its own
    difference (integration.zupt_velocity's arithmetic): over each motion run that holds it, the
    trapezoid sum C of its increments (0 before the change, its total T after it), less the
    drift ramp frac * T when the run ends still. Elsewhere it adds exactly zero. The peak needs
    that sum only where it can win: a sample whose speed plus the largest change any
    alternative can make there stays below what every alternative reaches at the unchanged
    peak is skipped, so each alternative costs its changed rows and a few samples near the peak.
    The values are those of integrating the whole capture (same sums in the same order)."""

    MARGIN = 1e-9  # m/s and relative: the bound's own rounding, far below any peak's digits

    def __init__(self, rot, time_s, still, velocity):
        self.rot, self.time_s, self.velocity = rot, time_s, velocity
        self.speed = np.linalg.norm(velocity, axis=1)
        self.peak_at = int(np.argmax(self.speed))
        self.finite = bool(np.all(np.isfinite(self.speed)))
        self.index = np.arange(len(time_s))
        self.dt = np.diff(time_s)
        self.moving_runs = runs(~still)

    def peaks(self, deltas_body_g, rows, signs=(1.0,)) -> list[float]:
        """Peak speed for each change in `deltas_body_g` ((k, m, 3) g, or a list of (m, 3)) of the
        accelerometer rows `rows` (a slice or an increasing index array of m rows), with each
        sign in `signs` (all changes with the first sign, then with the next)."""
        deltas = np.asarray(deltas_body_g, dtype=float)
        if len(deltas) == 0:
            return []
        if tuple(signs) != (1.0,):
            deltas = np.concatenate([sign * deltas for sign in signs])
        k, t, n = len(deltas), self.time_s, len(self.time_s)
        index = self.index[rows]
        if len(index) == 0:
            return [float(self.speed.max())] * k
        first, last = int(index[0]), int(index[-1])
        # The change's earth-frame force on first - 1 .. last + 1 (zero around and between rows).
        padded = np.zeros((k, last - first + 3, 3))
        padded[:, index - first + 1] = STANDARD_GRAVITY_MPS2 * quat.rotate_rows_many(self.rot[rows], deltas)
        parts = []
        for start, end in self.moving_runs:
            anchor, stop = max(start - 1, 0), min(end + 1, n - 1)
            r0, r1 = max(first, anchor + 1), min(last + 1, stop)  # where the run's increments change
            if r0 > r1:
                continue
            inc = 0.5 * (padded[:, r0 - first + 1:r1 - first + 2] + padded[:, r0 - first:r1 - first + 1]) \
                * self.dt[r0 - 1:r1][None, :, None]
            partial = np.cumsum(inc, axis=1)
            parts.append(_RunChange(t, anchor, stop, end + 1 < n, r0, r1, partial))
        out = np.full(k, -np.inf)
        changed = np.zeros(n, dtype=bool)
        for part in parts:
            changed[part.anchor + 1:part.stop + 1] = True
        if not changed.all():
            out[:] = self.speed[~changed].max()
        # What every alternative reaches at the unchanged peak: a lower bound of its own peak.
        at = np.array([self.peak_at])
        reach = np.full(k, self.speed[self.peak_at])
        for part in parts:
            if part.anchor < self.peak_at <= part.stop:
                reach = part.speeds(self.velocity, at)[:, 0]
        out = np.maximum(out, reach)
        floor = float(reach.min())
        for part in parts:
            idx = np.arange(part.anchor + 1, part.stop + 1)
            bound = self.speed[idx] + part.bound() * (1.0 + self.MARGIN) + self.MARGIN
            if self.finite and part.finite and np.isfinite(floor):
                idx = idx[bound >= floor]
            if len(idx):
                out = np.maximum(out, part.speeds(self.velocity, idx).max(axis=1))
        return [float(v) for v in out]


class _RunChange:
    """One motion run's share of a change (PeakProbe): the trapezoid sums `partial` on r0 .. r1
    (0 before, their total after), less frac * total when the run ends still."""

    def __init__(self, time_s, anchor, stop, closes, r0, r1, partial):
        self.anchor, self.stop, self.closes, self.r0, self.r1 = anchor, stop, closes, r0, r1
        self.partial = partial  # (k, r1 - r0 + 1, 3)
        self.total = partial[:, -1]
        # As zupt_velocity: a run that ends still loses its end velocity linearly in time.
        self.ramp = (time_s[anchor + 1:stop + 1] - time_s[anchor]) / (time_s[stop] - time_s[anchor]) \
            if closes and stop > anchor else None
        self.finite = bool(np.all(np.isfinite(partial)))

    def bound(self) -> np.ndarray:
        """At each sample anchor + 1 .. stop, at least the largest |change of velocity| (m/s) of any alternative."""
        largest_total = float(np.linalg.norm(self.total, axis=1).max())
        size = np.zeros(self.stop - self.anchor)
        size[self.r0 - self.anchor - 1:self.r1 - self.anchor] = np.linalg.norm(self.partial, axis=2).max(axis=0)
        size[self.r1 - self.anchor:] = largest_total
        if self.ramp is not None:  # |C - frac T| <= |C| + frac |T|; after the change (1 - frac) |T|
            size = size + self.ramp * largest_total
            size[self.r1 - self.anchor:] = (1.0 - self.ramp[self.r1 - self.anchor:]) * largest_total
        return size

    def speeds(self, velocity, idx) -> np.ndarray:
        """(k, len(idx)) speed with each alternative at the samples idx (within anchor + 1 .. stop)."""
        summed = np.zeros((len(self.total), len(idx), 3))
        inside = (idx >= self.r0) & (idx <= self.r1)
        summed[:, inside] = self.partial[:, idx[inside] - self.r0]
        summed[:, idx > self.r1] = self.total[:, None]
        if self.ramp is not None:
            summed -= self.ramp[idx - self.anchor - 1][None, :, None] * self.total[:, None]
            summed[:, idx == self.stop] = 0.0
        return np.linalg.norm(velocity[idx] + summed, axis=2)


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
