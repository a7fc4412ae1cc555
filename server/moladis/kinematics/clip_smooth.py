"""moladis-1.7's point estimate on clipped throws: the smoothest missing excess that lets the
athlete stop, in the shape the gyroscope gives it.

Why this and not moladis-1.6's lever arms alone: a rigid lever arm extrapolated across a 0.3-0.6 s
stretch is right on throws built like our simulator and wrong by 10-17 % on throws from blind
generators (bench/accuracy.md); `bench/identifiability.md` shows the recording cannot decide
between them, so the choice is a prior. This one assumes only what any rotating arm does: the
missing excess on a saturated axis is |w|^2 (measured) times a smooth lever, of all such
excesses the one whose force is least curved, weighted against the velocity the closing still
says it must supply (empirical Bayes over that weight, closing-still drift 0.3 m/s). Every
clipped stretch of one motion run is fitted at once: they share that closing still.

On a run without a closing still this does nothing (moladis-1.6's unconstrained fit stays).
The interval is 1.6's (its alternatives and noise) widened to include this estimate.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import fit_kernels
from .clipping import ClipReport, merged_stretches, velocity_left_at_closing_still
from .reconstruction import Capture, Reconstruction
from .solver import solve_scaled_spd
from .stationary import runs
from .types import STANDARD_GRAVITY_MPS2

MARGIN_S = 0.05  # measured samples each side whose curvature counts with the excess's
KNOT_S = 0.025  # B-spline knot spacing (the excess's features last 50-100 ms) ...
MAX_COEFFICIENTS = 24  # ... but at most this many per axis (the device solves them densely)
DRIFT_MPS = 0.3  # velocity the closing still leaves on unclipped throws (median, moladis-1.5)
WEIGHTS = np.logspace(-4.0, 6.0, 41)  # data weights tried (relative to the curvature penalty)
NONNEGATIVE_ROUNDS = 6  # active-set rounds pinning samples whose excess came out negative
PIN_WEIGHT = 100.0  # a pinned sample's penalty, relative to the curvature penalty's mean diagonal
RIDGE = 1e-10  # solver.py's ridge: the curvature penalty has a null space, so a flat axis still solves


@dataclass(frozen=True)
class SmoothSettings:
    margin_s: float = MARGIN_S
    knot_s: float = KNOT_S
    max_coefficients: int = MAX_COEFFICIENTS
    drift_mps: float = DRIFT_MPS
    weights: tuple = tuple(WEIGHTS)
    nonnegative_rounds: int = NONNEGATIVE_ROUNDS
    pin_weight: float = PIN_WEIGHT
    ridge: float = RIDGE


DEFAULT_SETTINGS = SmoothSettings()
COMPILED = True  # axis_fit's impulse in fit_kernels (bit for bit the einsum); False: numpy


@dataclass
class AxisFit:
    axis: int
    rows: np.ndarray  # capture indices of the axis's clipped samples
    sign: np.ndarray  # sign of the reading there (the excess has it)
    basis: np.ndarray  # (len(rows), m): |w|^2-scaled cubic B-splines
    normal: np.ndarray  # (m, m) curvature penalty (+ pins)
    rhs: np.ndarray  # (m,) the measured margins' curvature pulling on the excess
    impulse: np.ndarray  # (3, m) earth-frame velocity each coefficient adds over the run
    coefficients: np.ndarray | None = None


def cubic_bspline(u: np.ndarray) -> np.ndarray:
    """The uniform cubic B-spline centred at 0 (support [-2, 2])."""
    a = np.abs(u)
    return np.where(a < 1.0, (4.0 - 6.0 * a**2 + 3.0 * a**3) / 6.0,
                    np.where(a < 2.0, (2.0 - a) ** 3 / 6.0, 0.0))


def trapezoid_weights(time_s: np.ndarray, a: int, b: int) -> np.ndarray:
    """Weights w with sum(w * x) = trapezoid integral of x over samples a..b."""
    w = np.zeros(len(time_s))
    h = np.diff(time_s[a:b + 1])
    w[a:b] += 0.5 * h
    w[a + 1:b + 1] += 0.5 * h
    return w


def axis_fit(accel_g, mask, rot, time_s, rate2, s, e, axis, cfg: SmoothSettings = DEFAULT_SETTINGS) -> AxisFit | None:
    """One axis of one stretch; None if it clipped on fewer than two samples."""
    rows = np.flatnonzero(mask[s:e + 1, axis]) + s
    if len(rows) < 2:
        return None
    n = len(time_s)
    first, last = rows[0] - 1, rows[-1] + 1
    count = int(np.clip(round((time_s[last] - time_s[first]) / cfg.knot_s) + 3, 4, cfg.max_coefficients))
    step = (time_s[last] - time_s[first]) / (count - 1)
    centres = time_s[first] + step * np.arange(count)
    basis = cubic_bspline((time_s[rows, None] - centres[None, :]) / step) * rate2[rows, None]
    sign = np.sign(accel_g[rows, axis])
    # Curvature of the force on lo..hi: the measured margins plus the level and the excess.
    margin = int(round(cfg.margin_s / float(np.median(np.diff(time_s)))))
    lo, hi = max(s - 1 - margin, 0), min(e + 1 + margin, n - 1)
    window = np.zeros((hi - lo + 1, count))
    window[rows - lo] = sign[:, None] * basis
    d2 = window[2:] - 2.0 * window[1:-1] + window[:-2]
    f0 = accel_g[lo:hi + 1, axis]
    d2f0 = f0[2:] - 2.0 * f0[1:-1] + f0[:-2]
    w = trapezoid_weights(time_s, s - 1, e + 1)
    if COMPILED:  # fit_kernels: numpy's einsum, bit for bit (test), without its generic loop
        impulse = STANDARD_GRAVITY_MPS2 * fit_kernels.weighted_impulse(
            w[rows], np.ascontiguousarray(rot[rows][:, :, axis]), np.ascontiguousarray(sign),
            np.ascontiguousarray(basis))
    else:
        impulse = STANDARD_GRAVITY_MPS2 * np.einsum("k,ki,k,km->im", w[rows], rot[rows][:, :, axis], sign, basis)
    return AxisFit(axis, rows, sign, basis, d2.T @ d2, -d2.T @ d2f0, impulse)


def choose_weight(coupling: np.ndarray, d0: np.ndarray, cfg: SmoothSettings = DEFAULT_SETTINGS) -> float:
    """The weight w under which the velocity the excess must supply is most probable:
    d0 ~ N(0, DRIFT^2 (I + w M)), M = sum J A^-1 J^T (empirical Bayes). Every weight at once
    (one stack of 3 x 3 systems); the first of equally likely weights wins."""
    weights = np.asarray(cfg.weights, dtype=float)
    cov = cfg.drift_mps**2 * (np.eye(3) + weights[:, None, None] * coupling)
    _, logdet = np.linalg.slogdet(cov)
    solved = np.linalg.solve(cov, d0)
    ll = -0.5 * logdet - 0.5 * (d0[0] * solved[:, 0] + d0[1] * solved[:, 1] + d0[2] * solved[:, 2])
    ll = np.where(np.isnan(ll), -np.inf, ll)  # a NaN likelihood never wins
    return float(weights[int(np.argmax(ll))])


def solve_run(fits: list[AxisFit], needed: np.ndarray, cfg: SmoothSettings = DEFAULT_SETTINGS) -> None:
    """Coefficients of every axis: the curvature-only solution x0 plus K mu, mu from the
    closing-still equations at the chosen weight."""
    x0, k = [], []
    for f in fits:
        sol = solve_scaled_spd(f.normal, np.column_stack([f.rhs, f.impulse.T]), cfg.ridge)
        x0.append(sol[:, 0])
        k.append(sol[:, 1:])
    coupling = sum(f.impulse @ kk for f, kk in zip(fits, k))
    d0 = needed - sum(f.impulse @ x for f, x in zip(fits, x0))
    weight = choose_weight(coupling, d0, cfg)
    mu = np.linalg.solve(np.eye(3) / weight + coupling, d0)
    for f, x, kk in zip(fits, x0, k):
        f.coefficients = x + kk @ mu


def fit_run(accel_g, mask, rot, time_s, rate2, stretches, needed, cfg: SmoothSettings = DEFAULT_SETTINGS) -> list[AxisFit]:
    """`needed`: the earth-frame velocity the excess must supply for the run to end at rest."""
    n = len(time_s)
    fits = [f for s, e in stretches if s >= 1 and e + 1 < n
            for f in (axis_fit(accel_g, mask, rot, time_s, rate2, s, e, axis, cfg) for axis in range(3)) if f]
    if not fits:
        return []
    base = [f.normal.copy() for f in fits]
    pinned = [np.zeros(len(f.rows), dtype=bool) for f in fits]
    for _ in range(cfg.nonnegative_rounds):
        solve_run(fits, needed, cfg)
        negative = [(f.basis @ f.coefficients) < -1e-6 for f in fits]
        if not any((neg & ~pin).any() for neg, pin in zip(negative, pinned)):
            break
        # Samples whose excess came out negative are pinned to the level (the truth read at
        # least the level there): an active set that only grows.
        for f, b0, neg, pin in zip(fits, base, negative, pinned):
            pin |= neg
            f.normal = b0 + cfg.pin_weight * np.trace(b0) / len(b0) * f.basis[pin].T @ f.basis[pin]
    return fits


@dataclass(frozen=True)
class SmoothRefit:
    """`base` (moladis-1.6's reconstruction) with every motion run that has a closing still
    refitted; `diagnostics.refitted_runs` says how many (0: the force is `base`'s)."""

    settings: SmoothSettings = field(default_factory=SmoothSettings)
    name: str = "smooth_refit"

    def reconstruct(self, capture: Capture, clip: ClipReport, base: Reconstruction | None = None) -> Reconstruction:
        cfg = self.settings
        fixed_g = capture.accel_g if base is None else base.accel_g
        accel_raw_g, time_s, gyro_rps, rot, still = (capture.accel_g, capture.time_s, capture.gyro_rps,
                                                     capture.rot, capture.still)
        merged = merged_stretches(clip.mask, time_s)
        if not merged:
            return Reconstruction(self.name, fixed_g)
        rate2 = np.sum(gyro_rps**2, axis=1)
        rate2 = rate2 / max(float(np.median(rate2[clip.mask.any(axis=1)])), 1e-9)
        out = fixed_g.copy()
        refitted = 0
        for run in runs(~still):
            inside = [(s, e) for s, e in merged if run[0] <= s and e <= run[1]]
            if not inside:
                continue
            level = out.copy()
            for s, e in inside:
                rows = slice(s, e + 1)
                level[rows] = np.where(clip.mask[rows], accel_raw_g[rows], out[rows])
            left = velocity_left_at_closing_still(level, rot, time_s, still, inside[0])
            if left is None:
                continue  # no closing still: 1.6's unconstrained fit stays
            fits = fit_run(level, clip.mask, rot, time_s, rate2, inside, -left, cfg)
            if not fits:
                continue
            out = level
            for f in fits:
                value = f.sign * accel_raw_g[f.rows, f.axis] + f.basis @ f.coefficients
                floor = np.abs(clip.level_g[f.axis, (f.sign > 0).astype(int)])
                out[f.rows, f.axis] = f.sign * np.maximum(value, floor)
            refitted += 1
        result = Reconstruction(self.name, out)
        result.diagnostics.refitted_runs = refitted
        return result
