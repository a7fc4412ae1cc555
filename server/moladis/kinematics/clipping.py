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

moladis-1.6: where a still closes the motion, clip_constrained fits the same candidates under
the velocity that closing still implies, and this module's fit (`reconstruct_clipped`) is
used only for the stretches without one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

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
POOR_FIT_RMS_G = 0.6  # held-out residual of the chosen model above this: flag clip_fit_poor
@dataclass
class StretchFit:
    """What the model selection decided for one merged clipped stretch."""

    start: int  # first and last clipped sample (indices into the capture)
    end: int
    model: str  # the chosen candidate, or "none" (fell back: clipped samples left at the level)
    heldout_rms_g: float  # the chosen candidate's residual on held-out unclipped samples
    # Every candidate the cross-validation accepted: {name: accelerometer rows start..end}.
    alternatives: dict = field(default_factory=dict)
    scores: dict = field(default_factory=dict)  # {name: held-out RMS g} for every candidate tried
    unexplained_mps: float = 0.0  # velocity (m/s) the fit still leaves at the closing still


@dataclass
class ClipReport:
    mask: np.ndarray  # (N, 3) True where the axis was saturated
    level_g: np.ndarray  # (3, 2) saturation level per axis, [negative, positive]; 0 = none
    fit_rms_g: float = 0.0  # worst held-out residual over the stretches
    longest_stretch_s: float = 0.0  # longest merged clipped stretch, first to last sample
    lever_arm_m: list[np.ndarray] | None = None
    stretches: list[StretchFit] = field(default_factory=list)
    fell_back: bool = False  # some stretch had no model that predicted: left at the clip level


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



# --- Reconstruction: candidate models chosen by how well they predict held-out samples ---------
#
# For a point at lever arm r (body frame) on a body turning at w (the gyroscope, which does not
# saturate), the specific force is  f = w x (w x r) + w' x r + a_other  [g, body frame], linear
# in the unknowns. A real arm is not one rigid body about one fixed pivot, so `a_other` and r
# are modelled at increasing complexity, and the data decide how much complexity they support:
# each candidate is fitted on unclipped samples away from the stretch and scored on the ones it
# did not see (a band next to the stretch, where the force is closest to what clipped, and the
# unclipped axes inside the stretch). The simplest candidate that predicts about as well as the
# best is used; the others that also predicted are kept for the interval. A candidate whose
# lever arm leaves the body's reach, or that predicts worse than FALLBACK_RMS_G, is refused; if
# none is left the clipped samples stay at the clip level (fall back rather than invent).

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
FALLBACK_RMS_G = 2.0  # no candidate predicts held-out samples better than this: none applied (left at the level)
ARM_REACH_M = 2.0  # shoulder-axis offset + arm + hand: a fitted lever arm beyond this is invented
ARM_DRIFT_M = 0.4  # the arm may bend/extend this much over a stretch, no more
DRIFT_RIDGE = 1e-3
RIDGE = 1e-6  # relative, after scaling the normal matrix to a unit diagonal: conditioning only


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


def solve_least_squares(a: np.ndarray, y: np.ndarray, n_fixed: int | None = None) -> np.ndarray:
    """Normal equations, scaled to a unit diagonal (columns differ ~100x), Cholesky.

    Columns from `n_fixed` on are drift terms: a ridge of DRIFT_RIDGE per row keeps them from
    soaking up noise. Written the way the firmware does it: accumulate the p x p system, scale,
    factor."""
    normal = a.T @ a
    if n_fixed is not None and n_fixed < a.shape[1]:
        normal[n_fixed:, n_fixed:] += DRIFT_RIDGE * len(y) * np.eye(a.shape[1] - n_fixed)
    rhs = a.T @ y
    scale = 1.0 / np.sqrt(np.maximum(np.diag(normal), 1e-300))
    scaled = normal * scale[:, None] * scale[None, :] + RIDGE * np.eye(len(scale))
    chol = np.linalg.cholesky(scaled)
    z = np.linalg.solve(chol.T, np.linalg.solve(chol, rhs * scale))
    return z * scale


def _n_fixed(kinds) -> int:
    return 3 * sum(1 for k in kinds if not k.startswith("t"))


def _arm_ok(kinds, solution, tau_gap) -> bool:
    """The lever arm r(tau) over the stretch stays within reach and drifts no more than a body can."""
    parts = dict(zip(kinds, solution.reshape(-1, 3)))
    r = parts["r"][None, :] + tau_gap[:, None] * parts.get("tr", np.zeros(3))
    r = r + (tau_gap**2)[:, None] * parts.get("ttr", np.zeros(3))
    return bool(np.linalg.norm(r, axis=1).max() <= ARM_REACH_M
                and np.linalg.norm(r - parts["r"], axis=1).max() <= ARM_DRIFT_M)


def _fit_stretch(accel_g, mask, time_s, gyro_rps, alpha, rot, s: int, e: int):
    """(StretchFit, {name: model rows lo..hi}, lo, hi) for the clipped stretch s..e."""
    t = time_s
    duration = float(t[e] - t[s])
    band = float(np.clip(HELDOUT_BAND_FRACTION * duration, *HELDOUT_BAND_S))
    outer = band + max(FIT_WINDOWS_S)
    lo = int(np.searchsorted(t, t[s] - outer))
    hi = int(np.searchsorted(t, t[e] + outer, side="right"))
    tt = t[lo:hi]
    sw = _skew(gyro_rps[lo:hi])
    lever = (sw @ sw + _skew(alpha[lo:hi])) / STANDARD_GRAVITY_MPS2
    rt = np.transpose(rot[lo:hi], (0, 2, 1))  # earth -> body
    eye = np.broadcast_to(np.eye(3), lever.shape)
    half = 0.5 * duration + outer
    tau = ((tt - 0.5 * (t[s] + t[e])) / half)[:, None, None]
    target = accel_g[lo:hi] - rt[:, :, 2]  # minus gravity's direction (z column of R^T)
    ok = ~mask[lo:hi]
    # Distance (s) of each sample outside the stretch; 0 inside.
    gap_dist = np.maximum(np.maximum(t[s] - tt, tt - t[e]), 0.0)
    inside_band = gap_dist <= band
    heldout = ok & inside_band[:, None]
    tau_gap = tau[(tt >= t[s]) & (tt <= t[e]), 0, 0]
    designs = {name: np.concatenate([_columns(k, lever, rt, eye, tau) for k in kinds], axis=2)
               for name, (kinds, _) in CANDIDATES.items()}
    scores: dict[str, float] = {}
    windows: dict[str, float] = {}
    for name, (kinds, p) in CANDIDATES.items():
        for window in FIT_WINDOWS_S:
            train = ok & (~inside_band & (gap_dist <= band + window))[:, None]
            if np.count_nonzero(train) < 4 * p or not heldout.any():
                continue
            sol = solve_least_squares(designs[name][train], target[train], _n_fixed(kinds))
            if not _arm_ok(kinds, sol, tau_gap):
                continue
            resid = designs[name][heldout] @ sol - target[heldout]
            key = f"{name} {window:g}s"
            scores[key] = float(np.sqrt(np.mean(resid**2)))
            windows[key] = (name, window)
    fit = StretchFit(start=s, end=e, model="none", heldout_rms_g=float("nan"), scores=scores)
    if not scores:
        return fit, {}, lo, hi, None
    floor_score = min(scores.values())
    if floor_score > FALLBACK_RMS_G:
        accepted = list(scores)  # none predicts: not applied, only the interval's upper side
    else:
        accepted = [n for n, v in scores.items() if v <= ACCEPT_RATIO * floor_score + ACCEPT_FLOOR_G]
    # Simplest first (fewest unknowns), then the better held-out score; the first is used.
    accepted.sort(key=lambda n: (CANDIDATES[windows[n][0]][1], scores[n]))
    models = {}
    arm = None
    for key in accepted:
        name, window = windows[key]
        kinds = CANDIDATES[name][0]
        fit_rows = ok & (gap_dist <= window)[:, None]
        sol = solve_least_squares(designs[name][fit_rows], target[fit_rows], _n_fixed(kinds))
        if not _arm_ok(kinds, sol, tau_gap):
            continue
        models[key] = np.einsum("mij,j->mi", designs[name], sol) + rt[:, :, 2]
        if arm is None:
            arm = sol[:3]
    if not models:
        return fit, {}, lo, hi, None
    if floor_score > FALLBACK_RMS_G:
        fit.heldout_rms_g = floor_score
        return fit, models, lo, hi, None
    fit.model = next(iter(models))
    fit.heldout_rms_g = scores[fit.model]
    return fit, models, lo, hi, arm


def _apply_model(fixed, accel_g, mask, level_g, model_rows, lo, start, end):
    """Replace the clipped axis samples start..end (model rows from lo) by the model, never
    below the clip level."""
    out = fixed.copy()
    clipped = np.zeros((len(model_rows), 3), dtype=bool)
    clipped[start - lo:end - lo + 1] = mask[start:end + 1]
    for axis in range(3):
        rows = np.flatnonzero(clipped[:, axis])
        if not len(rows):
            continue
        sign = np.sign(accel_g[lo + rows, axis])
        floor = level_g[axis, (sign > 0).astype(int)]
        # The truth is at least as large as the saturated reading, and has its sign.
        out[lo + rows, axis] = sign * np.maximum(sign * model_rows[rows, axis], floor)
    return out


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


def reconstruct_clipped(
    accel_g: np.ndarray,
    report: ClipReport,
    time_s: np.ndarray,
    gyro_rps: np.ndarray,
    rot_body_to_earth: np.ndarray,
    only: list | None = None,
) -> np.ndarray:
    """Accelerometer with the clipped axis samples replaced by the chosen model of each stretch.

    `report.stretches[i].alternatives` gets, for every candidate the cross-validation accepted,
    the accelerometer rows start..end it gives (the interval is their spread). `only`: fit just
    these [start, end] stretches (moladis-1.6: those without a closing still; the others are
    clip_constrained's)."""
    fixed = accel_g.copy()
    merged = merged_stretches(report.mask, time_s) if only is None else [list(x) for x in only]
    if not merged:
        return fixed
    alpha = angular_acceleration(time_s, gyro_rps)
    arms, fits, worst = [], [], 0.0
    for s, e in merged:
        fit, models, lo, hi, arm = _fit_stretch(accel_g, report.mask, time_s, gyro_rps, alpha,
                                                rot_body_to_earth, s, e)
        fits.append((fit, models, lo))
        if arm is not None:
            arms.append(arm)
        if fit.model != "none":
            fixed = _apply_model(fixed, accel_g, report.mask, report.level_g, models[fit.model], lo, s, e)
            worst = max(worst, fit.heldout_rms_g)
        else:
            report.fell_back = True
    for fit, models, lo in fits:
        for name, rows in models.items():
            variant = _apply_model(fixed, accel_g, report.mask, report.level_g, rows, lo, fit.start, fit.end)
            fit.alternatives[name] = variant[fit.start:fit.end + 1]
        report.stretches.append(fit)
    report.fit_rms_g = max(report.fit_rms_g, worst)
    report.longest_stretch_s = max([report.longest_stretch_s] + [float(time_s[e] - time_s[s]) for s, e in merged])
    report.lever_arm_m = (report.lever_arm_m or []) + arms
    return fixed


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
        d = STANDARD_GRAVITY_MPS2 * np.einsum("nij,nj->ni", rot[lo:hi + 1], accel_g[lo:hi + 1] - base_accel[lo:hi + 1])
        return base_left + (0.5 * (d[1:] + d[:-1]) * np.diff(time_s[lo:hi + 1])[:, None]).sum(axis=0)
    run = next(((a, b) for a, b in runs(~still) if a <= s and e <= b), None)
    if run is None or run[1] + 1 >= len(time_s):
        return None
    a, b = run
    lo, hi = max(a - 1, 0), b + 1
    acc = STANDARD_GRAVITY_MPS2 * (np.einsum("nij,nj->ni", rot[lo:hi + 1], accel_g[lo:hi + 1]) - [0, 0, 1])
    return (0.5 * (acc[1:] + acc[:-1]) * np.diff(time_s[lo:hi + 1])[:, None]).sum(axis=0)
