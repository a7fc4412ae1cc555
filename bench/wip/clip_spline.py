"""NOT LANDED (bench/wip): clipped-stretch reconstruction as the smoothest force that lets the
athlete stop. See bench/wip/README.md for what it measured and why it is not in the pipeline.

Two things hold on any throw, whatever its kinematic structure: the saturated axis read at
least the clip level, and the hand is at rest at the closing still. Integrated forward from the
opening still the velocity is good up to the clip start; integrated backward from the closing
still it is good back to the clip end. Their difference is the earth-frame impulse the missing
excess over the clip level must supply: three numbers.

The excess of each clipped axis is a cubic B-spline over that axis's clipped run, and of all
excesses we take the one whose force (measured samples next to the stretch included, so the
measured slopes carry on into it) has the least curvature, subject to leaving no more velocity
at the stretch's end than the closing still's own drift (the discrepancy principle: the
smoothest excess the data allow, not the one that fits the drift). Nothing here models an arm
or a pivot: the previous reconstructions (moladis-1.5/1.6) fitted rigid lever arms to the
samples next to the stretch and extrapolated them across it, and on throws from generators
they were not written with that extrapolation was what failed (bench/accuracy.md).

The same Gaussian model gives the interval: the posterior spread of the excess, carried to the
peak speed (`peak_doubt_mps`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moladis.kinematics.clip_smooth import cubic_bspline as _cubic_bspline
from moladis.kinematics.clip_smooth import trapezoid_weights as _trapezoid_weights
from moladis.kinematics.clipping import StretchFit, merged_stretches
from moladis.kinematics.integration import earth_accel_mps2
from moladis.kinematics.stationary import runs
from moladis.kinematics.types import STANDARD_GRAVITY_MPS2

MARGIN_S = 0.05  # measured samples each side whose curvature counts with the excess's
KNOT_S = 0.025  # B-spline knot spacing (the excess's features last 50-100 ms) ...
MAX_COEFFICIENTS = 24  # ... but at most this many per axis (the device solves them densely)
DRIFT_MPS = 0.3  # velocity the closing still leaves on unclipped throws (median, moladis-1.5)
# Discrepancy principle: the stretch's end may keep sqrt(3) x DRIFT_MPS (three axes of drift).
RESIDUAL_TARGET_MPS = DRIFT_MPS * np.sqrt(3.0)
WEIGHTS = np.logspace(-4, 6, 41)  # data weights tried, smoothest first (relative to the penalty)
PASSES = 2  # each stretch is fitted again once every other stretch is reconstructed


@dataclass
class SplineFit:
    """One axis of one stretch: its basis on the clipped samples and the solved pieces."""

    axis: int
    rows: np.ndarray  # capture indices of the axis's clipped samples
    sign: np.ndarray  # sign of the reading there (the excess has it)
    basis: np.ndarray  # (len(rows), m) B-spline values
    normal: np.ndarray  # (m, m) curvature penalty A
    impulse: np.ndarray  # (3, m) earth-frame velocity change at the stretch's end per coefficient
    coefficients: np.ndarray = field(default_factory=lambda: np.zeros(0))
    free: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))  # not held at 0


@dataclass
class SplineStretch:
    start: int
    end: int
    axes: list[SplineFit]
    weight: float  # data weight chosen by the discrepancy principle (0: no closing still)
    residual_mps: float  # velocity still left at the stretch's end
    coupling: np.ndarray  # (3, 3) sum of J A^-1 J^T over the axes


def bspline_basis(time_s: np.ndarray, t0: float, t1: float, count: int) -> np.ndarray:
    """`count` cubic B-splines with uniform knots spanning [t0, t1] (centres t0 .. t1)."""
    step = (t1 - t0) / (count - 1)
    centres = t0 + step * np.arange(count)
    return _cubic_bspline((time_s[:, None] - centres[None, :]) / step)


def _boundary_velocities(accel_g, rot, time_s, still, s, e):
    """(velocity just before the stretch from the still before it, velocity just after it from
    the closing still or None, the motion run)."""
    run = next(((p, q) for p, q in runs(~still) if p <= s and e <= q), None)
    if run is None:
        return None, None, None
    p, q = run
    acc = earth_accel_mps2(rot, accel_g)
    lo = max(p - 1, 0)
    w = _trapezoid_weights(time_s, lo, s - 1)
    v_before = (acc * w[:, None]).sum(axis=0)
    if q + 1 >= len(time_s):
        return v_before, None, run
    w = _trapezoid_weights(time_s, e + 1, q + 1)
    v_after = -(acc * w[:, None]).sum(axis=0)
    return v_before, v_after, run


RATE2 = None  # per-sample multiplier of the basis (|w|^2 normalised), experiments
COEF_PENALTY = False


def _axis_fit(accel_g, mask, rot, time_s, s, e, axis, lo, hi, a, b):
    """Basis, curvature penalty and impulse of one axis's excess; None if it barely clipped."""
    rows = np.flatnonzero(mask[s:e + 1, axis]) + s
    if len(rows) < 2:
        return None, None
    t = time_s
    first, last = rows[0] - 1, rows[-1] + 1
    count = int(np.clip(round((t[last] - t[first]) / KNOT_S) + 3, 4, MAX_COEFFICIENTS))
    basis = bspline_basis(t[rows], t[first], t[last], count)
    if RATE2 is not None:
        basis = basis * RATE2[rows][:, None]
    sign = np.sign(accel_g[rows, axis])
    # The force on the window lo..hi: measured (or at the level) plus the excess on `rows`.
    window = np.zeros((hi - lo + 1, count))
    window[rows - lo] = sign[:, None] * basis
    d2 = window[2:] - 2.0 * window[1:-1] + window[:-2]
    f0 = accel_g[lo:hi + 1, axis]
    d2f0 = f0[2:] - 2.0 * f0[1:-1] + f0[:-2]
    normal = d2.T @ d2
    rhs = -d2.T @ d2f0
    if RATE2 is not None and COEF_PENALTY:
        dc = np.diff(np.eye(count), 2, axis=0)
        normal = dc.T @ dc + 1e-6 * np.eye(count)
        rhs = np.zeros(count)
    wab = _trapezoid_weights(t, a, b)
    impulse = STANDARD_GRAVITY_MPS2 * np.einsum("k,ki,k,km->im", wab[rows], rot[rows][:, :, axis], sign, basis)
    return SplineFit(axis=axis, rows=rows, sign=sign, basis=basis, normal=normal, impulse=impulse), rhs


def _solve(normal, rhs):
    """Symmetric positive definite solve, scaled to a unit diagonal, with a tiny ridge."""
    scale = 1.0 / np.sqrt(np.maximum(np.diag(normal), 1e-300))
    scaled = normal * scale[:, None] * scale[None, :] + 1e-10 * np.eye(len(scale))
    return (np.linalg.solve(scaled, rhs * scale[:, None] if rhs.ndim == 2 else rhs * scale).T * scale).T


def choose_weight(coupling, d0):
    """The data weight w = tau^2 / sigma^2 under which the velocity the excess must supply is
    most probable: d0 ~ N(0, DRIFT^2 (I + w M)), M = J A^-1 J^T (empirical Bayes). The
    discrepancy principle (smallest w leaving <= RESIDUAL_TARGET_MPS) was tried too: it
    over-smooths (the hump comes out low) and its sd under-covers."""
    best, best_ll = WEIGHTS[0], -np.inf
    for w in WEIGHTS:
        cov = DRIFT_MPS**2 * (np.eye(3) + w * coupling)
        _, logdet = np.linalg.slogdet(cov)
        ll = -0.5 * logdet - 0.5 * float(d0 @ np.linalg.solve(cov, d0))
        if ll > best_ll:
            best, best_ll = w, ll
    return float(best)


def fit_stretch(accel_g, mask, rot, time_s, still, s, e) -> SplineStretch | None:
    n = len(time_s)
    if s < 1 or e + 1 >= n:
        return None
    a, b = s - 1, e + 1
    margin = int(round(MARGIN_S / float(np.median(np.diff(time_s)))))
    lo, hi = max(a - margin, 0), min(b + margin, n - 1)
    axes, rhs = [], []
    for axis in range(3):
        fit, r = _axis_fit(accel_g, mask, rot, time_s, s, e, axis, lo, hi, a, b)
        if fit is not None:
            axes.append(fit)
            rhs.append(r)
    if not axes:
        return None
    v_before, v_after, _ = _boundary_velocities(accel_g, rot, time_s, still, s, e)
    needed = None
    if v_before is not None and v_after is not None:
        acc0 = earth_accel_mps2(rot, accel_g)
        wab = _trapezoid_weights(time_s, a, b)
        # What the excess must supply: the closing still's velocity minus the level's.
        needed = v_after - (v_before + (acc0 * wab[:, None]).sum(axis=0))
    # The excess is >= 0 (the truth read at least the level): B-spline coefficients that come
    # out negative are fixed at 0 and the rest solved again (an active set that only grows).
    # Samples where the excess comes out negative are pinned to the level (a heavy penalty on
    # their excess, rows added to A) and the rest solved again: an active set that only grows.
    free = [np.ones(len(f.normal), dtype=bool) for f in axes]
    base = [f.normal.copy() for f in axes]
    pinned = [np.zeros(len(f.rows), dtype=bool) for f in axes]
    for _ in range(NONNEGATIVE_ROUNDS):
        weight, residual, coupling = _solve_free(axes, rhs, free, needed)
        negative = [(f.basis @ f.coefficients) < -1e-6 for f in axes]
        if not any((n & ~p).any() for n, p in zip(negative, pinned)):
            break
        for f, b0, n, p in zip(axes, base, negative, pinned):
            p |= n
            rows = f.basis[p]
            f.normal = b0 + PIN_WEIGHT * np.trace(b0) / len(b0) * rows.T @ rows
    for f, fr in zip(axes, free):
        f.free = fr
    return SplineStretch(s, e, axes, weight, residual, coupling)


NONNEGATIVE_ROUNDS = 6
PIN_WEIGHT = 100.0  # relative to the penalty's mean diagonal


def _solve_free(axes, rhs, free, needed):
    """Coefficients (written into each fit) with only the `free` ones solved, the others 0;
    returns (weight, velocity left at the stretch's end, coupling J A^-1 J^T)."""
    x0, k = [], []
    for fit, r, fr in zip(axes, rhs, free):
        sol = np.zeros((len(fr), 4))
        if fr.any():
            sol[fr] = _solve(fit.normal[np.ix_(fr, fr)], np.column_stack([r[fr], fit.impulse[:, fr].T]))
        x0.append(sol[:, 0])
        k.append(sol[:, 1:])
    coupling = sum(f.impulse @ kk for f, kk in zip(axes, k))
    if needed is None:
        for fit, x in zip(axes, x0):
            fit.coefficients = x
        return 0.0, float("nan"), coupling
    d0 = needed - sum(f.impulse @ x for f, x in zip(axes, x0))
    weight = choose_weight(coupling, d0)
    mu = np.linalg.solve(np.eye(3) / weight + coupling, d0)
    for fit, x, kk in zip(axes, x0, k):
        fit.coefficients = x + kk @ mu
    return float(weight), float(np.linalg.norm(d0 - coupling @ mu)), coupling


def apply_stretch(fixed_g, accel_raw_g, level_g, st: SplineStretch) -> np.ndarray:
    """The excess added on the clipped samples, never taking a reading below the clip level."""
    out = fixed_g.copy()
    for fit in st.axes:
        excess = fit.basis @ fit.coefficients
        value = fit.sign * (fit.sign * accel_raw_g[fit.rows, fit.axis] + excess)
        floor = level_g[fit.axis, (fit.sign > 0).astype(int)]
        out[fit.rows, fit.axis] = fit.sign * np.maximum(fit.sign * value, floor)
    return out


def reconstruct_spline(accel_raw_g, clip, time_s, rot, still):
    """Accelerometer with every clipped stretch's excess; `clip.stretches` records each fit
    (model "smoothest excess", or "smoothest excess, no closing still") and `clip.spline` the
    pieces the interval needs."""
    fixed = accel_raw_g.copy()
    merged = merged_stretches(clip.mask, time_s)
    fits: dict[tuple[int, int], SplineStretch] = {}
    for _ in range(PASSES):
        for s, e in merged:
            st = fit_stretch(fixed_level(fixed, accel_raw_g, clip.mask, s, e), clip.mask, rot, time_s, still, s, e)
            if st is None:
                continue
            fits[(s, e)] = st
            fixed = apply_stretch(fixed_level(fixed, accel_raw_g, clip.mask, s, e), accel_raw_g, clip.level_g, st)
    clip.spline = list(fits.values())
    for st in clip.spline:
        name = "smoothest excess" if st.weight > 0 else "smoothest excess, no closing still"
        clip.stretches.append(StretchFit(start=st.start, end=st.end, model=name, heldout_rms_g=0.0))
    if merged:
        clip.longest_stretch_s = max(float(time_s[e] - time_s[s]) for s, e in merged)
    clip.fell_back = any(st.weight == 0 for st in clip.spline) or len(clip.spline) < len(merged)
    return fixed


def fixed_level(fixed_g, accel_raw_g, mask, s, e):
    """`fixed_g` with the stretch s..e back at the raw (level) readings, to fit it again."""
    out = fixed_g.copy()
    rows = slice(s, e + 1)
    out[rows] = np.where(mask[rows], accel_raw_g[rows], fixed_g[rows])
    return out


def peak_doubt_mps(clip, rot, time_s, still, velocity, peak_index) -> tuple[float, float]:
    """(down, up) m/s: one posterior standard deviation of the peak speed over every stretch's
    excess. Prior scale from the chosen weight (tau^2 = weight x DRIFT^2); without a closing
    still the excess is only the smooth bridge between the measured slopes, and its whole size
    is the doubt."""
    k = int(peak_index)
    speed = float(np.linalg.norm(velocity[k]))
    if speed <= 0.0:
        return 0.0, 0.0
    unit = velocity[k] / speed
    var, bridge = 0.0, 0.0
    for st in getattr(clip, "spline", []):
        run = next(((p, q) for p, q in runs(~still) if p <= st.start and st.end <= q), None)
        if run is None or not (run[0] <= k <= run[1] + 1):
            continue
        p, q = run
        anchor, stop = max(p - 1, 0), min(q + 1, len(time_s) - 1)
        frac = (time_s[k] - time_s[anchor]) / max(time_s[stop] - time_s[anchor], 1e-9)
        grads = []
        for fit in st.axes:
            upto = fit.rows <= k
            partial = STANDARD_GRAVITY_MPS2 * np.einsum(
                "k,ki,k,km->im", _trapezoid_weights(time_s, st.start - 1, st.end + 1)[fit.rows[upto]],
                rot[fit.rows[upto]][:, :, fit.axis], fit.sign[upto], fit.basis[upto])
            # zupt_velocity removes the velocity left at the closing still linearly in time.
            g = unit @ (partial - (frac * fit.impulse if q + 1 < len(time_s) else 0.0))
            grads.append(g)
        if st.weight > 0:
            tau2 = st.weight * DRIFT_MPS**2
            a_inv_g = []
            for fit, g in zip(st.axes, grads):
                ag = np.zeros(len(g))
                if fit.free.any():
                    ag[fit.free] = _solve(fit.normal[np.ix_(fit.free, fit.free)], g[fit.free])
                a_inv_g.append(ag)
            h = sum(fit.impulse @ ag for fit, ag in zip(st.axes, a_inv_g))
            quad = sum(float(g @ ag) for g, ag in zip(grads, a_inv_g))
            quad -= float(h @ np.linalg.solve(np.eye(3) / st.weight + st.coupling, h))
            var += tau2 * max(quad, 0.0)
        else:
            bridge += abs(sum(float(g @ fit.coefficients) for g, fit in zip(grads, st.axes)))
    sd = float(np.sqrt(var))
    return sd + bridge, sd + bridge


def reconstruct_spline6(accel_raw_g, clip, time_s, gyro_rps, rot, still):
    """reconstruct_spline with reconstruct_constrained's signature (eval_method.py)."""
    return reconstruct_spline(accel_raw_g, clip, time_s, rot, still)


def fit_run(accel_g, mask, rot, time_s, still, stretches, run):
    """Every stretch of one motion run at once: one closing still, one impulse to supply."""
    n = len(time_s)
    p, q = run
    axes, rhs = [], []
    for s, e in stretches:
        if s < 1 or e + 1 >= n:
            continue
        a, b = s - 1, e + 1
        margin = int(round(MARGIN_S / float(np.median(np.diff(time_s)))))
        lo, hi = max(a - margin, 0), min(b + margin, n - 1)
        for axis in range(3):
            fit, r = _axis_fit(accel_g, mask, rot, time_s, s, e, axis, lo, hi, a, b)
            if fit is not None:
                axes.append(fit)
                rhs.append(r)
    if not axes:
        return None
    needed = None
    if q + 1 < n:
        acc0 = earth_accel_mps2(rot, accel_g)
        w = _trapezoid_weights(time_s, max(p - 1, 0), q + 1)
        needed = -(acc0 * w[:, None]).sum(axis=0)
    free = [np.ones(len(f.normal), dtype=bool) for f in axes]
    base = [f.normal.copy() for f in axes]
    pinned = [np.zeros(len(f.rows), dtype=bool) for f in axes]
    for _ in range(NONNEGATIVE_ROUNDS):
        weight, residual, coupling = _solve_free(axes, rhs, free, needed)
        negative = [(f.basis @ f.coefficients) < -1e-6 for f in axes]
        if not any((n_ & ~p_).any() for n_, p_ in zip(negative, pinned)):
            break
        for f, b0, n_, p_ in zip(axes, base, negative, pinned):
            p_ |= n_
            rows = f.basis[p_]
            f.normal = b0 + PIN_WEIGHT * np.trace(b0) / len(b0) * rows.T @ rows
    for f, fr in zip(axes, free):
        f.free = fr
    return SplineStretch(stretches[0][0], stretches[-1][1], axes, weight, residual, coupling)


def reconstruct_spline_joint(accel_raw_g, clip, time_s, gyro_rps, rot, still):
    fixed = accel_raw_g.copy()
    merged = merged_stretches(clip.mask, time_s)
    clip.spline = []
    done = 0
    for run in runs(~still):
        inside = [(s, e) for s, e in merged if run[0] <= s and e <= run[1]]
        if not inside:
            continue
        st = fit_run(fixed, clip.mask, rot, time_s, still, inside, run)
        if st is None:
            continue
        done += len(inside)
        clip.spline.append(st)
        fixed = apply_stretch(fixed, accel_raw_g, clip.level_g, st)
        name = "smoothest excess" if st.weight > 0 else "smoothest excess, no closing still"
        for s, e in inside:
            clip.stretches.append(StretchFit(start=s, end=e, model=name, heldout_rms_g=0.0))
    clip.fell_back = any(st.weight == 0 for st in clip.spline) or done < len(merged)
    return fixed


def reconstruct_omega(accel_raw_g, clip, time_s, gyro_rps, rot, still):
    """The joint fit with the excess = |w|^2 x a smooth lever (experiment)."""
    global RATE2
    w2 = np.sum(gyro_rps**2, axis=1)
    RATE2 = w2 / max(float(np.median(w2[clip.mask.any(axis=1)])), 1e-9)
    try:
        return reconstruct_spline_joint(accel_raw_g, clip, time_s, gyro_rps, rot, still)
    finally:
        RATE2 = None


def reconstruct_omega_coef(accel_raw_g, clip, time_s, gyro_rps, rot, still):
    global COEF_PENALTY
    COEF_PENALTY = True
    try:
        return reconstruct_omega(accel_raw_g, clip, time_s, gyro_rps, rot, still)
    finally:
        COEF_PENALTY = False
