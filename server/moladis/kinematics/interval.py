"""The peak-speed interval: how far the peak could move given what the data could not pin down.

Two sources, both measured on the capture itself, never a fixed +-x %:
- clip reconstruction: every model the cross-validation accepted gives its own peak (their
  spread), and the chosen model's residual on held-out unclipped samples, applied as a bias of
  either sign on the clipped axes, moves the peak by `RESIDUAL_Z` x that residual's effect;
  the end-still scale's doubt gives two more. A stretch no model predicted (smooth excess)
  spans its shapes and the models, and at least the velocity it still leaves unexplained at
  the closing still, either way.
- sensor noise: white accelerometer noise (its spread on the opening still) integrated over the
  motion, as a random walk; this is the whole interval when nothing clipped.
Velocity is linear in the acceleration, so each alternative costs one integration of its
difference from the chosen reconstruction.
"""

from __future__ import annotations

import numpy as np

from .clipping import EXCESS_SHAPES, end_scaled, excess_over_level, smooth_excess, velocity_left_at_closing_still
from .integration import zupt_velocity
from .types import STANDARD_GRAVITY_MPS2

RESIDUAL_Z = 1.0  # the held-out residual is already a one-sided prediction error
NOISE_Z = 2.0  # two sigma of the noise random walk
# Of the velocity still left at the closing still, how much the peak may carry (the linear
# drift removal already takes out part of it). Chosen on our simulator (+-16 g clipped throws,
# seeds 0-23 / 100-123): 0.5 gives coverage 0.94 / 0.94 at median width 3.6 / 4.6 %; 1.0 gave
# 0.97 / 0.97 at 5.9 / 6.1 %; without this term 0.84 / 0.86 at 3.3 / 4.0 %.
UNEXPLAINED_Z = 0.5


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


def peak_interval(peak_mps, accel_fixed_g, accel_raw_g, clip, rot, time_s, still, velocity, noise_mps):
    """(low, high) m/s around `peak_mps`."""
    down = up = 0.0
    for fit in clip.stretches:
        rows = slice(fit.start, fit.end + 1)
        base = accel_fixed_g[rows]
        peaks = [_peak_with(alt - base, rows, rot, time_s, still, velocity) for alt in fit.alternatives.values()]
        if fit.model != "none" and np.isfinite(fit.heldout_rms_g):
            mask = clip.mask[rows]
            unit = np.where(mask, np.sign(accel_raw_g[rows]), 0.0) * fit.heldout_rms_g * RESIDUAL_Z
            peaks += [_peak_with(unit, rows, rot, time_s, still, velocity),
                      _peak_with(-unit, rows, rot, time_s, still, velocity)]
        if peaks:
            unexplained = UNEXPLAINED_Z * getattr(fit, "unexplained_mps", 0.0)
            down += max(0.0, peak_mps - min(peaks), unexplained)
            up += max(0.0, max(peaks) - peak_mps, unexplained)
    return peak_mps - down - noise_mps, peak_mps + up + noise_mps


def calibrate_to_end_still(accel_fixed_g, accel_raw_g, clip, rot, time_s, still):
    """Each reconstructed stretch (and each accepted alternative) rescaled so the athlete ends at
    rest (clipping.end_still_scale). The scale's doubt becomes two more alternatives."""
    for fit in clip.stretches:
        stretch = (fit.start, fit.end)
        rows = slice(fit.start, fit.end + 1)
        base = (accel_fixed_g, velocity_left_at_closing_still(accel_fixed_g, rot, time_s, still, stretch))
        for name, alt in list(fit.alternatives.items()):
            variant = accel_fixed_g.copy()
            variant[rows] = alt
            rms = fit.scores.get(name, fit.heldout_rms_g)
            fit.alternatives[name] = end_scaled(variant, accel_raw_g, clip.mask, rot, time_s, still, stretch, rms,
                                                base)[0][rows]
        if fit.model == "none":
            accel_fixed_g = _smooth_fallback(fit, accel_fixed_g, accel_raw_g, clip, rot, time_s, still)
            continue
        accel_fixed_g, beta, doubt, fit.unexplained_mps = end_scaled(accel_fixed_g, accel_raw_g, clip.mask, rot, time_s, still, stretch,
                                                fit.heldout_rms_g, base)
        fit.end_scale, fit.end_scale_doubt = beta, doubt
        excess = excess_over_level(accel_fixed_g[rows], accel_raw_g[rows], clip.mask[rows]) / (1.0 + beta)
        for sign in (-1.0, 1.0):
            fit.alternatives[f"end scale {sign * doubt:+.2f}"] = accel_fixed_g[rows] + sign * doubt * excess
    return accel_fixed_g


def _smooth_fallback(fit, accel_fixed_g, accel_raw_g, clip, rot, time_s, still):
    """No lever-arm model predicted: the smallest smooth excess that stops the athlete
    (clipping.smooth_excess). The first shape is used, the others are alternatives; the other
    models stay alternatives too. Without a closing still the clip level stays."""
    rows = slice(fit.start, fit.end + 1)
    shaped, left_after = {}, []
    for shape in EXCESS_SHAPES:
        found = smooth_excess(accel_fixed_g, accel_raw_g, clip.mask, rot, time_s, still, (fit.start, fit.end), shape)
        if found is not None:
            shaped[f"smooth excess ({shape})"] = found[0]
            left_after.append(found[1])
    if not shaped:
        return accel_fixed_g
    fit.model = next(iter(shaped))
    # The velocity the chosen shape still leaves at the closing still: nothing explains it, so
    # the peak may be off by as much, either way.
    fit.unexplained_mps = left_after[0]
    fit.alternatives.update(shaped)
    out = accel_fixed_g.copy()
    out[rows] = shaped[fit.model]
    return out
