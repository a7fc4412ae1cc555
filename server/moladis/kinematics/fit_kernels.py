"""Compiled kernels of the constrained lever-arm fit (moladis-1.6, clip_constrained.py).

The fit is hundreds of tiny systems (6x6 to 15x15) per clipped stretch: its normal equations,
then up to three active-set rounds of a KKT-like solve each. In numpy every one of those is a
handful of calls on small arrays, and the calls' overhead, not the arithmetic, was half of an
upload's decode + pipeline CPU (issue 25, rounds 6-7). Here each batch is one compiled loop
(numba, `cache=True`: compiled once per machine, loaded from the cache by later processes).

These kernels do the same arithmetic as `clip_constrained._Stretch`'s numpy methods, which stay
as the readable reference and as the fallback wherever a system is singular (LAPACK's error
decides which fits fail, exactly as before); tests/kinematics/test_fit_kernels.py checks the two
against each other. Sums run in another order than BLAS's, so results agree within rounding
(about 1e-12 relative), not bit for bit.

Also here, each bit for bit the numpy it replaces (whole-capture loops whose numpy form is a
dozen array passes, or an einsum's generic loop): quaternion.integrate_gyro's prefix product;
quaternion multiply / to_matrix / the per-row rotations; integration's zero-velocity-update
velocity and position; clip_smooth.axis_fit's impulse. Each caller keeps its numpy reference
behind a `COMPILED` switch, and the tests compare the two exactly. They live in this one file
so that `make setup`'s .kernels-stamp (which depends on it) compiles all of them.

The solver is solver.py's: scale to a unit diagonal, add the ridge, then an LU factorisation
with partial pivoting (LAPACK's gesv algorithm) and the same singular test (a zero pivot).
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path


def _cache_dir() -> str:
    """NUMBA_CACHE_DIR if set; else <venv>/var/cache/numba (sys.prefix: set up by `make setup`,
    so a clean clone compiles once); if that is not writable (a read-only install), a per-user
    directory under the system temp dir. Numba would otherwise write next to the sources."""
    for place in (Path(sys.prefix) / "var" / "cache" / "numba",
                  Path(tempfile.gettempdir()) / f"moladis-numba-{os.getuid()}"):
        try:
            place.mkdir(parents=True, exist_ok=True)
            probe = place / ".writable"
            probe.touch()
            return str(place)
        except OSError:
            continue
    return ""


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = _cache_dir()

import numba  # noqa: E402 - after NUMBA_CACHE_DIR, which numba reads at import
import numpy as np  # noqa: E402

jit = numba.njit(cache=True, nogil=True)


@jit
def _solve_scaled(a, r, p, ridge, x):
    """x[:p] with (a + ridge diag(a)) x = r, scaled as solver.ScaledSpd; False if singular."""
    s = np.empty(p)
    m = np.empty((p, p))
    y = np.empty(p)
    for i in range(p):
        s[i] = 1.0 / np.sqrt(max(a[i, i], 1e-300))
    for i in range(p):
        for j in range(p):
            m[i, j] = a[i, j] * s[i] * s[j]
        m[i, i] += ridge
        y[i] = r[i] * s[i]
    for k in range(p):
        piv = k
        best = abs(m[k, k])
        for i in range(k + 1, p):
            if abs(m[i, k]) > best:
                best = abs(m[i, k])
                piv = i
        if m[piv, k] == 0.0:
            return False
        if piv != k:
            for j in range(p):
                m[k, j], m[piv, j] = m[piv, j], m[k, j]
            y[k], y[piv] = y[piv], y[k]
        inv = 1.0 / m[k, k]
        for i in range(k + 1, p):
            f = m[i, k] * inv
            m[i, k] = f
            for j in range(k + 1, p):
                m[i, j] -= f * m[k, j]
            y[i] -= f * y[k]
    for i in range(p - 1, -1, -1):
        v = y[i]
        for j in range(i + 1, p):
            v -= m[i, j] * x[j]
        x[i] = v / m[i, i]
    for i in range(p):
        x[i] *= s[i]
    return True


@jit
def normal_equations(design, target, rows, n_fixed, drift_ridge, ridge, fit_sigma_g, correlated_rows):
    """`fit_normal_equations` for each row set of `rows` (k, n, 3) on one candidate's design
    (n, 3, p) and target (n, 3): (normal (k, p, p), rhs (k, p), status (k,)), status 1 formed,
    0 too few rows (< 4 p), -1 a singular plain fit (the caller redoes those with LAPACK).

    The row sets overlap (the windows are nested), so each sample's products are summed once
    into the group of samples that belong to the same sets, and each set's sums are the sum of
    its groups': half the work of summing every set on its own."""
    n, _, p = design.shape
    k = rows.shape[0]
    normal = np.zeros((k, p, p))
    rhs = np.zeros((k, p))
    status = np.zeros(k, np.int64)
    counts = np.zeros(k, np.int64)
    x0 = np.empty(p)
    groups = 1 << k
    member = np.zeros((n, 3), np.int64)
    for i in range(n):
        for j in range(3):
            g = 0
            for b in range(k):
                if rows[b, i, j]:
                    g |= 1 << b
                    counts[b] += 1
            member[i, j] = g
    gram = np.zeros((groups, p, p))
    pull = np.zeros((groups, p))
    used = np.zeros(groups, np.bool_)
    for i in range(n):
        for j in range(3):
            g = member[i, j]
            if g == 0:
                continue
            used[g] = True
            nm = gram[g]
            y = target[i, j]
            for q in range(p):
                dq = design[i, j, q]
                pull[g, q] += dq * y
                for u in range(q, p):
                    nm[q, u] += dq * design[i, j, u]
    for b in range(k):
        if counts[b] < 4 * p:
            continue
        nm = normal[b]
        r = rhs[b]
        for g in range(1, groups):
            if used[g] and (g >> b) & 1:
                for q in range(p):
                    r[q] += pull[g, q]
                    for u in range(q, p):
                        nm[q, u] += gram[g, q, u]
        for q in range(p):
            for u in range(q + 1, p):
                nm[u, q] = nm[q, u]
        for q in range(n_fixed, p):
            nm[q, q] += drift_ridge * counts[b]
        if not _solve_scaled(nm, r, p, ridge, x0):
            status[b] = -1
            continue
        total = 0.0
        for i in range(n):
            for j in range(3):
                if rows[b, i, j]:
                    v = 0.0
                    for q in range(p):
                        v += design[i, j, q] * x0[q]
                    v -= target[i, j]
                    total += v * v
        sigma_g = max(np.sqrt(total / counts[b]), fit_sigma_g)
        w = 1.0 / (sigma_g**2 * correlated_rows)
        for q in range(p):
            r[q] *= w
            for u in range(p):
                nm[q, u] *= w
        status[b] = 1
    return normal, rhs, status


@jit
def _constraint(design, weighted_rot, gravity_body, raw, active, p, jac, j0):
    """_Stretch.constraint: J (3, p) and j0 (3,) of the `active` clipped entries."""
    m = design.shape[0]
    jac[:, :] = 0.0
    j0[:] = 0.0
    for n in range(m):
        for j in range(3):
            if active[n, j]:
                one = gravity_body[n, j] - raw[n, j]
                for i in range(3):
                    w = weighted_rot[n, i, j]
                    for q in range(p):
                        jac[i, q] += w * design[n, j, q]
                    j0[i] += w * one


@jit
def active_set_fits(normal_w, rhs_w, which, sizes, shift, left, designs, gravity_body, weighted_rot, raw, clip,
                    sign, floor, sigma2, ridge, iterations):
    """_Stretch.fit_batch's rounds for each fit b of the stack: normal_w (b, W, W) and rhs_w
    (b, W) hold its weighted normal equations (padded to W), `which` its candidate, designs
    (candidates, m, 3, W) the stretch's design rows (padded with zeros). Returns (x (b, W),
    stretch rows (b, m, 3), solved (b,) bool, singular): singular True when some system had a
    zero pivot, and then the caller solves the whole stack with LAPACK instead."""
    b_count, width = rhs_w.shape
    m = clip.shape[0]
    x_all = np.zeros((b_count, width))
    rows_all = np.zeros((b_count, m, 3))
    solved = np.zeros(b_count, np.bool_)
    jac = np.empty((3, width))
    j0 = np.empty(3)
    d = np.empty(3)
    system = np.empty((width, width))
    r = np.empty(width)
    model = np.empty((m, 3))
    active = np.empty((m, 3), np.bool_)
    for b in range(b_count):
        c = which[b]
        p = sizes[c]
        design = designs[c]
        x = x_all[b]
        active[:, :] = clip
        for round_ in range(iterations):
            _constraint(design, weighted_rot, gravity_body, raw, active, p, jac, j0)
            for i in range(3):
                d[i] = -(left[i] + j0[i]) + shift[b, i]
            for q in range(p):
                for u in range(p):
                    v = 0.0
                    for i in range(3):
                        v += jac[i, q] * jac[i, u]
                    system[q, u] = normal_w[b, q, u] + v / sigma2
                v = 0.0
                for i in range(3):
                    v += jac[i, q] * d[i]
                r[q] = rhs_w[b, q] + v / sigma2
            if not _solve_scaled(system, r, p, ridge, x):
                return x_all, rows_all, solved, True
            moved = False
            for n in range(m):
                for j in range(3):
                    if clip[n, j]:
                        v = 0.0
                        for q in range(p):
                            v += x[q] * design[n, j, q]
                        model[n, j] = v + gravity_body[n, j]
                        below = sign[n, j] * model[n, j] < floor[n, j]
                        if below and active[n, j]:
                            moved = True
                        active[n, j] = not below
                    else:
                        active[n, j] = False
            if not moved or round_ == iterations - 1:
                for n in range(m):
                    for j in range(3):
                        if clip[n, j]:
                            v = sign[n, j] * model[n, j]
                            if v < floor[n, j]:
                                v = floor[n, j]
                            rows_all[b, n, j] = sign[n, j] * v
                        else:
                            rows_all[b, n, j] = raw[n, j]
                solved[b] = True
                break
    return x_all, rows_all, solved, False


@jit
def rms_residual(design, target, x):
    """sqrt(mean((design @ x - target)^2)): a candidate's held-out score (design (N, p))."""
    total = 0.0
    for i in range(design.shape[0]):
        v = 0.0
        for q in range(design.shape[1]):
            v += design[i, q] * x[q]
        v -= target[i]
        total += v * v
    return np.sqrt(total / design.shape[0])


@jit
def prefix_product(w, x, y, z):
    """quaternion.integrate_gyro's parallel prefix product, in place on the four components:
    the same passes and, term for term, the same IEEE operations in the same order (no
    contraction), so bit for bit the numpy passes' result. Each pass runs k downwards, so
    q[k - offset] is still the previous pass's value when q[k] reads it."""
    n = len(w)
    offset = 1
    while offset < n:
        for k in range(n - 1, offset - 1, -1):
            pw, px, py, pz = w[k - offset], x[k - offset], y[k - offset], z[k - offset]
            qw, qx, qy, qz = w[k], x[k], y[k], z[k]
            w[k] = pw * qw - px * qx - py * qy - pz * qz
            x[k] = pw * qx + px * qw + py * qz - pz * qy
            y[k] = pw * qy - px * qz + py * qw + pz * qx
            z[k] = pw * qz + px * qy - py * qx + pz * qw
        offset *= 2


# --- Rotations of whole captures (quaternion.py, integration.py, clipping.py) ------------------
# numpy forms each of these as a dozen whole-array passes with their temporaries; one compiled
# loop does the same IEEE operations per element, in the same order (no contraction), so the
# results are numpy's bit for bit (tests/kinematics/test_fit_kernels.py).


@jit
def quat_multiply(p, q):
    """quaternion.multiply of (n, 4) by (n, 4), either side may be one row (1, 4): (n, 4)."""
    n = max(p.shape[0], q.shape[0])
    out = np.empty((n, 4))
    ip, iq = p.shape[0] > 1, q.shape[0] > 1
    for k in range(n):
        a, b = k if ip else 0, k if iq else 0
        pw, px, py, pz = p[a, 0], p[a, 1], p[a, 2], p[a, 3]
        qw, qx, qy, qz = q[b, 0], q[b, 1], q[b, 2], q[b, 3]
        out[k, 0] = pw * qw - px * qx - py * qy - pz * qz
        out[k, 1] = pw * qx + px * qw + py * qz - pz * qy
        out[k, 2] = pw * qy - px * qz + py * qw + pz * qx
        out[k, 3] = pw * qz + px * qy - py * qx + pz * qw
    return out


@jit
def quat_to_matrix(q):
    """quaternion.to_matrix of (n, 4): (n, 3, 3)."""
    n = q.shape[0]
    m = np.empty((n, 3, 3))
    for k in range(n):
        w, x, y, z = q[k, 0], q[k, 1], q[k, 2], q[k, 3]
        m[k, 0, 0] = 1 - 2 * (y * y + z * z)
        m[k, 0, 1] = 2 * (x * y - w * z)
        m[k, 0, 2] = 2 * (x * z + w * y)
        m[k, 1, 0] = 2 * (x * y + w * z)
        m[k, 1, 1] = 1 - 2 * (x * x + z * z)
        m[k, 1, 2] = 2 * (y * z - w * x)
        m[k, 2, 0] = 2 * (x * z - w * y)
        m[k, 2, 1] = 2 * (y * z + w * x)
        m[k, 2, 2] = 1 - 2 * (x * x + y * y)
    return m


@jit
def rotate_rows(rot, v):
    """np.einsum("nij,nj->ni", rot, v) of C-contiguous (n, 3, 3) and (n, 3): (n, 3). The terms
    are added as numpy 2.4's einsum adds them for that layout, (0 + 2) + 1: bit for bit."""
    n = rot.shape[0]
    out = np.empty((n, 3))
    for k in range(n):
        v0, v1, v2 = v[k, 0], v[k, 1], v[k, 2]
        for i in range(3):
            out[k, i] = (rot[k, i, 0] * v0 + rot[k, i, 2] * v2) + rot[k, i, 1] * v1
    return out


@jit
def rotate_rows_many(rot, v):
    """np.einsum("nij,knj->kni", rot, v) of C-contiguous (n, 3, 3) and (k, n, 3), in
    rotate_rows' order: (k, n, 3), bit for bit."""
    out = np.empty(v.shape)
    for c in range(v.shape[0]):
        for k in range(v.shape[1]):
            v0, v1, v2 = v[c, k, 0], v[c, k, 1], v[c, k, 2]
            for i in range(3):
                out[c, k, i] = (rot[k, i, 0] * v0 + rot[k, i, 2] * v2) + rot[k, i, 1] * v1
    return out


@jit
def weighted_impulse(w, rot_axis, sign, basis):
    """np.einsum("k,ki,k,km->im", w, rot_axis, sign, basis) (clip_smooth.axis_fit): each term
    ((w rot) sign) basis, summed over k in order from zero, as numpy's einsum does: bit for bit."""
    out = np.zeros((3, basis.shape[1]))
    for k in range(len(w)):
        for i in range(3):
            f = (w[k] * rot_axis[k, i]) * sign[k]
            for m in range(basis.shape[1]):
                out[i, m] += f * basis[k, m]
    return out


@jit
def zupt_velocity(accel, time_s, still, moving_runs):
    """integration.zupt_velocity with its motion runs (r, 2) given: the same trapezoid
    increments, running sums from each run's first increment (as np.cumsum) and drift ramp."""
    n = len(time_s)
    inc = np.zeros((n, 3))
    for k in range(1, n):
        dt = time_s[k] - time_s[k - 1]
        for i in range(3):
            inc[k, i] = 0.5 * (accel[k, i] + accel[k - 1, i]) * dt
    velocity = np.zeros((n, 3))
    last = np.empty(3)
    for r in range(moving_runs.shape[0]):
        start, end = moving_runs[r, 0], moving_runs[r, 1]
        anchor = max(start - 1, 0)
        stop = min(end + 1, n - 1)
        if stop <= anchor:
            continue
        for i in range(3):
            velocity[anchor + 1, i] = inc[anchor + 1, i]
        for t in range(anchor + 2, stop + 1):
            for i in range(3):
                velocity[t, i] = velocity[t - 1, i] + inc[t, i]
        if end + 1 < n:
            span = time_s[stop] - time_s[anchor]
            for i in range(3):
                last[i] = velocity[stop, i]
            for t in range(anchor + 1, stop + 1):
                frac = (time_s[t] - time_s[anchor]) / span
                for i in range(3):
                    velocity[t, i] -= frac * last[i]
            for i in range(3):
                velocity[stop, i] = 0.0
    for k in range(n):
        if still[k]:
            for i in range(3):
                velocity[k, i] = 0.0
    return velocity


@jit
def integrate_position(velocity, time_s):
    """integration.integrate_position: trapezoid increments summed from the first (np.cumsum)."""
    n = len(time_s)
    position = np.zeros((n, 3))
    for k in range(1, n):
        dt = time_s[k] - time_s[k - 1]
        for i in range(3):
            step = 0.5 * (velocity[k, i] + velocity[k - 1, i]) * dt
            position[k, i] = step if k == 1 else position[k - 1, i] + step
    return position


def warm_up() -> None:
    """Compile (or load from the cache) every kernel with the types the fit passes, so the
    cost lands at start-up and not in a request."""
    n, m, p, w = 40, 4, 6, 15
    rng = np.random.default_rng(0)
    design = rng.normal(size=(n, 3, p))
    normal_equations(design, rng.normal(size=(n, 3)), np.ones((2, n, 3), bool), 3, 1e-3, 1e-9, 0.02, 320.0)
    rms_residual(design[:, 0, :].copy(), np.zeros(n), np.zeros(p))
    prefix_product(*(np.ones(5) for _ in range(4)))
    quat_multiply(np.ones((1, 4)), np.ones((n, 4)))
    rotate_rows(quat_to_matrix(np.ones((n, 4))), np.ones((n, 3)))
    rotate_rows_many(np.ones((n, 3, 3)), np.ones((2, n, 3)))
    weighted_impulse(np.ones(n), np.ones((n, 3)), np.ones(n), np.ones((n, p)))
    integrate_position(zupt_velocity(np.ones((n, 3)), np.arange(n, dtype=float), np.zeros(n, np.bool_),
                                     np.array([[0, n - 1]], np.int64)), np.arange(n, dtype=float))
    clip = np.zeros((m, 3), bool)
    clip[1:3, 0] = True
    normal_w = np.tile(np.eye(w), (2, 1, 1))
    active_set_fits(normal_w, np.zeros((2, w)), np.zeros(2, np.int64), np.array([p], np.int64), np.zeros((2, 3)),
                    np.zeros(3), np.zeros((1, m, 3, w)), np.zeros((m, 3)), np.zeros((m, 3, 3)), np.ones((m, 3)),
                    clip, np.ones((m, 3)), np.zeros((m, 3)), 0.09, 1e-9, 3)
