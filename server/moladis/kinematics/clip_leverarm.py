"""moladis-1.5's strategy: the lever-arm model fitted without a velocity constraint.

The policy (policy.py) uses it only on clipped stretches without a closing still, where
moladis-1.6's constrained fit has no constraint to meet (a capture that ends in motion).
The model and its columns are clipping.py's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .clipping import (
    ACCEPT_FLOOR_G,
    ACCEPT_RATIO,
    CANDIDATES,
    DRIFT_RIDGE,
    FIT_WINDOWS_S,
    HELDOUT_BAND_FRACTION,
    HELDOUT_BAND_S,
    ClipReport,
    _columns,
    _skew,
    angular_acceleration,
    merged_stretches,
)
from .reconstruction import Capture, Reconstruction, StretchFit
from .solver import solve_scaled_spd
from .types import STANDARD_GRAVITY_MPS2

# Candidate models chosen by how well they predict held-out samples.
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

@dataclass(frozen=True)
class LeverArmSettings:
    candidates: dict = field(default_factory=lambda: dict(CANDIDATES))
    fit_windows_s: tuple = FIT_WINDOWS_S  # unclipped data fitted on each side, beyond the held-out band
    heldout_band_fraction: float = HELDOUT_BAND_FRACTION
    heldout_band_s: tuple = HELDOUT_BAND_S
    accept_ratio: float = ACCEPT_RATIO
    accept_floor_g: float = ACCEPT_FLOOR_G
    # No candidate predicts held-out samples better than this: none applied (left at the level).
    fallback_rms_g: float = 2.0
    arm_reach_m: float = 2.0  # shoulder-axis offset + arm + hand: a fitted lever arm beyond this is invented
    arm_drift_m: float = 0.4  # the arm may bend/extend this much over a stretch, no more
    drift_ridge: float = DRIFT_RIDGE
    ridge: float = 1e-6  # solver.py's conditioning ridge


def solve_least_squares(a: np.ndarray, y: np.ndarray, n_fixed: int | None = None,
                        cfg: LeverArmSettings | None = None) -> np.ndarray:
    """Normal equations (solver.py). Columns from `n_fixed` on are drift terms: a ridge of
    `drift_ridge` per row keeps them from soaking up noise. Written the way the firmware does it:
    accumulate the p x p system, scale, factor."""
    cfg = cfg or LeverArmSettings()
    normal = a.T @ a
    if n_fixed is not None and n_fixed < a.shape[1]:
        normal[n_fixed:, n_fixed:] += cfg.drift_ridge * len(y) * np.eye(a.shape[1] - n_fixed)
    return solve_scaled_spd(normal, a.T @ y, cfg.ridge)


def _n_fixed(kinds) -> int:
    return 3 * sum(1 for k in kinds if not k.startswith("t"))


def _arm_ok(kinds, solution, tau_gap, cfg: LeverArmSettings) -> bool:
    """The lever arm r(tau) over the stretch stays within reach and drifts no more than a body can."""
    parts = dict(zip(kinds, solution.reshape(-1, 3)))
    r = parts["r"][None, :] + tau_gap[:, None] * parts.get("tr", np.zeros(3))
    r = r + (tau_gap**2)[:, None] * parts.get("ttr", np.zeros(3))
    return bool(np.linalg.norm(r, axis=1).max() <= cfg.arm_reach_m
                and np.linalg.norm(r - parts["r"], axis=1).max() <= cfg.arm_drift_m)


def _fit_stretch(accel_g, mask, time_s, gyro_rps, alpha, rot, s: int, e: int, cfg: LeverArmSettings):
    """(StretchFit, {name: model rows lo..hi}, lo, hi) for the clipped stretch s..e."""
    t = time_s
    duration = float(t[e] - t[s])
    band = float(np.clip(cfg.heldout_band_fraction * duration, *cfg.heldout_band_s))
    outer = band + max(cfg.fit_windows_s)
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
               for name, (kinds, _) in cfg.candidates.items()}
    scores: dict[str, float] = {}
    windows: dict[str, float] = {}
    for name, (kinds, p) in cfg.candidates.items():
        for window in cfg.fit_windows_s:
            train = ok & (~inside_band & (gap_dist <= band + window))[:, None]
            if np.count_nonzero(train) < 4 * p or not heldout.any():
                continue
            sol = solve_least_squares(designs[name][train], target[train], _n_fixed(kinds), cfg)
            if not _arm_ok(kinds, sol, tau_gap, cfg):
                continue
            resid = designs[name][heldout] @ sol - target[heldout]
            key = f"{name} {window:g}s"
            scores[key] = float(np.sqrt(np.mean(resid**2)))
            windows[key] = (name, window)
    fit = StretchFit(start=s, end=e, model="none", heldout_rms_g=float("nan"), scores=scores)
    if not scores:
        return fit, {}, lo, hi, None
    floor_score = min(scores.values())
    if floor_score > cfg.fallback_rms_g:
        accepted = list(scores)  # none predicts: not applied, only the interval's upper side
    else:
        accepted = [n for n, v in scores.items() if v <= cfg.accept_ratio * floor_score + cfg.accept_floor_g]
    # Simplest first (fewest unknowns), then the better held-out score; the first is used.
    accepted.sort(key=lambda n: (cfg.candidates[windows[n][0]][1], scores[n]))
    models = {}
    arm = None
    for key in accepted:
        name, window = windows[key]
        kinds = cfg.candidates[name][0]
        fit_rows = ok & (gap_dist <= window)[:, None]
        sol = solve_least_squares(designs[name][fit_rows], target[fit_rows], _n_fixed(kinds), cfg)
        if not _arm_ok(kinds, sol, tau_gap, cfg):
            continue
        models[key] = np.einsum("mij,j->mi", designs[name], sol) + rt[:, :, 2]
        if arm is None:
            arm = sol[:3]
    if not models:
        return fit, {}, lo, hi, None
    if floor_score > cfg.fallback_rms_g:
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



@dataclass(frozen=True)
class LeverArmFit:
    """Each merged stretch (or only those of `only`) fitted on `base`'s force (the capture as
    measured without one): the chosen model written, the accepted candidates its alternatives."""

    settings: LeverArmSettings = field(default_factory=LeverArmSettings)
    name: str = "lever_arm_fit"

    def reconstruct(self, capture: Capture, clip: ClipReport, base: Reconstruction | None = None,
                    only: list | None = None) -> Reconstruction:
        cfg = self.settings
        accel_g = capture.accel_g if base is None else base.accel_g
        time_s = capture.time_s
        fixed = accel_g.copy()
        merged = merged_stretches(clip.mask, time_s) if only is None else [list(x) for x in only]
        out = Reconstruction(self.name, fixed)
        if not merged:
            return out
        alpha = angular_acceleration(time_s, capture.gyro_rps)
        fits, worst = [], 0.0
        for s, e in merged:
            fit, models, lo, hi, arm = _fit_stretch(accel_g, clip.mask, time_s, capture.gyro_rps, alpha,
                                                    capture.rot, s, e, cfg)
            fits.append((fit, models, lo))
            if arm is not None:
                out.diagnostics.lever_arm_m.append(arm)
            if fit.model != "none":
                fixed = _apply_model(fixed, accel_g, clip.mask, clip.level_g, models[fit.model], lo, s, e)
                worst = max(worst, fit.heldout_rms_g)
            else:
                out.diagnostics.fell_back = True
        for fit, models, lo in fits:
            for key, rows in models.items():
                variant = _apply_model(fixed, accel_g, clip.mask, clip.level_g, rows, lo, fit.start, fit.end)
                fit.alternatives[key] = variant[fit.start:fit.end + 1]
            out.stretches.append(fit)
        out.accel_g = fixed
        out.diagnostics.fit_rms_g = worst
        return out
