"""NOT LANDED (bench/wip): the clipped excess as whatever keeps the hand's velocity, seen from the
sensor, smoothest.

Kinematics, exactly: the sensor's specific force is f = dv_b/dt + w x v_b + g_b, with v_b the
sensor's velocity expressed in its own frame and w the (measured) body rate. When the arm whips,
w changes fast and so does f, but v_b (the hand moving along the forearm's normal) does not. So
instead of a smooth excess (clip_spline.py) or a rigid lever arm (moladis-1.6), take the excess
that makes v_b = R^T v_earth least curved over the stretch and its margins, the measured axes and
samples exact, the opening and closing stills' velocities as soft ends.
"""

from __future__ import annotations

import numpy as np

from clip_spline import _axis_fit, _trapezoid_weights, fixed_level
from moladis.kinematics.clipping import StretchFit, merged_stretches
from moladis.kinematics.stationary import runs
from moladis.kinematics.types import STANDARD_GRAVITY_MPS2

import os

MARGIN_S = float(os.environ.get("BV_MARGIN", "0.08"))
START_SD_MPS = float(os.environ.get("BV_START_SD", "0.5"))
END_SD_MPS = float(os.environ.get("BV_END_SD", "0.3"))
JERK_SD = float(os.environ.get("BV_JERK", "300.0"))  # m/s^3 rms of v_b'' allowed (prior scale)
PASSES = 2
NONNEGATIVE_ROUNDS = 6


def _cumtrapz(acc, t):
    """(n,3) velocity change from sample 0 (trapezoid, as zupt_velocity integrates)."""
    h = np.diff(t)[:, None]
    out = np.zeros_like(acc)
    out[1:] = np.cumsum(0.5 * h * (acc[1:] + acc[:-1]), axis=-2 if acc.ndim == 2 else -2)
    return out


def _cumtrapz_cols(acc, t):
    """acc (m, n, 3) -> (m, n, 3) cumulative trapezoid along n."""
    h = np.diff(t)[None, :, None]
    out = np.zeros_like(acc)
    out[:, 1:] = np.cumsum(0.5 * h * (acc[:, 1:] + acc[:, :-1]), axis=1)
    return out


def fit_stretch(accel_g, mask, rot, time_s, still, s, e):
    n = len(time_s)
    run = next(((p, q) for p, q in runs(~still) if p <= s and e <= q), None)
    if run is None or s < 1 or e + 1 >= n:
        return None
    p, q = run
    period = float(np.median(np.diff(time_s)))
    margin = int(round(MARGIN_S / period))
    lo, hi = max(s - 1 - margin, max(p - 1, 0)), min(e + 1 + margin, min(q + 1, n - 1))
    a, b = s - 1, e + 1
    axes = []
    for axis in range(3):
        fit, _ = _axis_fit(accel_g, mask, rot, time_s, s, e, axis, lo, hi, a, b)
        if fit is not None:
            axes.append(fit)
    if not axes:
        return None
    acc = STANDARD_GRAVITY_MPS2 * (np.einsum("nij,nj->ni", rot, accel_g) - [0.0, 0.0, 1.0])
    # Velocity at lo from the opening still, at hi from the closing still (None without one).
    w = _trapezoid_weights(time_s, max(p - 1, 0), lo)
    v_lo = (acc * w[:, None]).sum(axis=0)
    v_hi = None
    if q + 1 < n:
        w = _trapezoid_weights(time_s, hi, q + 1)
        v_hi = -(acc * w[:, None]).sum(axis=0)
    t = time_s[lo:hi + 1]
    nw = hi - lo + 1
    rw = rot[lo:hi + 1]
    # Columns: 3 for the velocity at lo, then every axis's coefficients.
    cols = [np.broadcast_to(np.eye(3)[c], (nw, 3)).copy() for c in range(3)]
    sizes = []
    for fit in axes:
        m = fit.basis.shape[1]
        sizes.append(m)
        ex = np.zeros((m, nw, 3))
        k = fit.rows - lo
        ex[:, k, :] = (STANDARD_GRAVITY_MPS2 * rot[fit.rows][:, :, fit.axis] * fit.sign[:, None])[None] * fit.basis.T[:, :, None]
        cols.extend(_cumtrapz_cols(ex, t))
    vel = np.stack(cols)  # (nz, nw, 3) earth velocity per unit column
    base = _cumtrapz_cols(acc[lo:hi + 1][None], t)[0]  # earth velocity from the level readings
    body = np.einsum("nji,znj->zni", rw, vel)
    body0 = np.einsum("nji,nj->ni", rw, base)
    h = period
    d2 = (body[:, 2:] - 2 * body[:, 1:-1] + body[:, :-2]) / h**2
    d20 = (body0[2:] - 2 * body0[1:-1] + body0[:-2]) / h**2
    # Smoothness rows: sqrt(h) / JERK_SD per sample and component.
    sw = np.sqrt(h) / JERK_SD
    A = [d2.reshape(len(cols), -1).T * sw]
    y = [-d20.reshape(-1) * sw]
    A.append(np.hstack([np.eye(3), np.zeros((3, len(cols) - 3))]) / START_SD_MPS)
    y.append(v_lo / START_SD_MPS)
    if v_hi is not None:
        A.append(vel[:, -1, :].T / END_SD_MPS)
        y.append((v_hi - base[-1]) / END_SD_MPS)
    A = np.vstack(A)
    y = np.concatenate(y)
    pins = []
    offs = np.cumsum([3] + sizes)
    for _ in range(NONNEGATIVE_ROUNDS):
        rows_a, rows_y = [A], [y]
        for j, pin in pins:
            fit = axes[j]
            blk = np.zeros((int(pin.sum()), len(cols)))
            blk[:, offs[j]:offs[j] + sizes[j]] = fit.basis[pin] * 30.0
            rows_a.append(blk)
            rows_y.append(np.zeros(int(pin.sum())))
        M = np.vstack(rows_a)
        z = np.linalg.lstsq(M, np.concatenate(rows_y), rcond=None)[0]
        grew = False
        for j, fit in enumerate(axes):
            fit.coefficients = z[offs[j]:offs[j] + sizes[j]]
            neg = (fit.basis @ fit.coefficients) < -1e-6
            old = next((pp for jj, pp in pins if jj == j), np.zeros(len(neg), bool))
            if (neg & ~old).any():
                pins = [(jj, pp) for jj, pp in pins if jj != j] + [(j, neg | old)]
                grew = True
        if not grew:
            break
    for fit in axes:
        fit.free = np.ones(len(fit.coefficients), bool)
    return axes, v_hi is not None


def apply(fixed_g, accel_raw_g, level_g, axes):
    out = fixed_g.copy()
    for fit in axes:
        excess = fit.basis @ fit.coefficients
        value = fit.sign * (fit.sign * accel_raw_g[fit.rows, fit.axis] + excess)
        floor = level_g[fit.axis, (fit.sign > 0).astype(int)]
        out[fit.rows, fit.axis] = fit.sign * np.maximum(fit.sign * value, floor)
    return out


def reconstruct_bodyvel(accel_raw_g, clip, time_s, gyro_rps, rot, still):
    fixed = accel_raw_g.copy()
    merged = merged_stretches(clip.mask, time_s)
    done = {}
    for _ in range(PASSES):
        for s, e in merged:
            base = fixed_level(fixed, accel_raw_g, clip.mask, s, e)
            out = fit_stretch(base, clip.mask, rot, time_s, still, s, e)
            if out is None:
                continue
            axes, closed = out
            done[(s, e)] = closed
            fixed = apply(base, accel_raw_g, clip.level_g, axes)
    for (s, e), closed in done.items():
        clip.stretches.append(StretchFit(start=s, end=e, model="smoothest body velocity", heldout_rms_g=0.0))
    clip.fell_back = not all(done.values()) or len(done) < len(merged)
    return fixed
