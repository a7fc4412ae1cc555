"""Quaternions (w, x, y, z), unit, rotating body vectors into the earth frame: v_e = q v_b q*.

Array functions take (..., 4) and (..., 3) and broadcast; the integrator is a plain loop because
the firmware runs the same recursion sample by sample.
"""

from __future__ import annotations

import math

import numpy as np

from . import fit_kernels

# The prefix product runs in fit_kernels (compiled, bit for bit these passes); False: numpy.
COMPILED = True
# `multiply`, `to_matrix` and `rotate` of whole tracks and the per-row rotations likewise.
COMPILED_ROTATIONS = True


def _rows(a: np.ndarray) -> np.ndarray | None:
    """`a` as a C-contiguous (n, 4) float array for the kernels, or None (numpy takes it)."""
    if a.ndim == 1 and a.shape == (4,):
        return a.reshape(1, 4)
    if a.ndim == 2 and a.shape[1] == 4 and len(a):
        return np.ascontiguousarray(a)
    return None


def multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    if COMPILED_ROTATIONS and max(p.ndim, q.ndim) == 2:
        pr, qr = _rows(p), _rows(q)
        if pr is not None and qr is not None and (len(pr) == len(qr) or 1 in (len(pr), len(qr))):
            return fit_kernels.quat_multiply(pr, qr)
    return multiply_reference(p, q)


def multiply_reference(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """numpy, any broadcastable shapes: the reference of fit_kernels.quat_multiply."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    pw, px, py, pz = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    qw, qx, qy, qz = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty(np.broadcast_shapes(p.shape, q.shape))
    out[..., 0] = pw * qw - px * qx - py * qy - pz * qz
    out[..., 1] = pw * qx + px * qw + py * qz - pz * qy
    out[..., 2] = pw * qy - px * qz + py * qw + pz * qx
    out[..., 3] = pw * qz + px * qy - py * qx + pz * qw
    return out


def conjugate(q: np.ndarray) -> np.ndarray:
    return np.asarray(q, dtype=float) * np.array([1.0, -1.0, -1.0, -1.0])


def to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3), body -> earth."""
    q = np.asarray(q, dtype=float)
    if COMPILED_ROTATIONS and q.ndim == 2 and q.shape[1] == 4 and len(q):
        return fit_kernels.quat_to_matrix(np.ascontiguousarray(q))
    return to_matrix_reference(q)


def to_matrix_reference(q: np.ndarray) -> np.ndarray:
    """numpy, any (..., 4): the reference of fit_kernels.quat_to_matrix."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - w * z)
    m[..., 0, 2] = 2 * (x * z + w * y)
    m[..., 1, 0] = 2 * (x * y + w * z)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - w * x)
    m[..., 2, 0] = 2 * (x * z - w * y)
    m[..., 2, 1] = 2 * (y * z + w * x)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def rotate_rows(rot: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Each (3, 3) matrix of rot (n, 3, 3) times its row of v (n, 3): (n, 3)."""
    if COMPILED_ROTATIONS and rot.ndim == 3 and rot.shape[1:] == (3, 3) and v.shape == (len(rot), 3):
        return fit_kernels.rotate_rows(np.ascontiguousarray(rot, dtype=float), np.ascontiguousarray(v, dtype=float))
    return np.einsum("nij,nj->ni", rot, v)


def rotate_rows_many(rot: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Each (3, 3) matrix of rot (n, 3, 3) times its row of every stack of v (k, n, 3): (k, n, 3)."""
    if COMPILED_ROTATIONS and rot.ndim == 3 and rot.shape[1:] == (3, 3) and v.ndim == 3 and v.shape[1:] == (len(rot), 3):
        return fit_kernels.rotate_rows_many(np.ascontiguousarray(rot, dtype=float),
                                            np.ascontiguousarray(v, dtype=float))
    return np.einsum("nij,knj->kni", rot, v)


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Body -> earth: R(q) v."""
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    if COMPILED_ROTATIONS and q.ndim == 2 and v.shape == (len(q), 3):
        return rotate_rows(to_matrix(q), v)  # numpy's einsum adds in the same order here (test)
    return np.einsum("...ij,...j->...i", to_matrix(q), v)


def rotate_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Earth -> body: R(q)^T v."""
    return np.einsum("...ji,...j->...i", to_matrix(q), v)


def from_rotation_vector(rv: np.ndarray) -> np.ndarray:
    rv = np.asarray(rv, dtype=float)
    angle = np.linalg.norm(rv, axis=-1)
    half = 0.5 * angle
    # sin(half)/angle -> 1/2 as angle -> 0
    scale = np.where(angle > 1e-12, np.sin(half) / np.where(angle > 1e-12, angle, 1.0), 0.5)
    return np.concatenate((np.cos(half)[..., None], rv * scale[..., None]), axis=-1)


def to_rotation_vector(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    q = np.where(q[..., :1] < 0, -q, q)  # shortest rotation
    vec = q[..., 1:]
    s = np.linalg.norm(vec, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    scale = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0)
    return vec * scale[..., None]


def from_two_vectors(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Shortest rotation taking direction a onto direction b (single vectors)."""
    a = np.asarray(a, dtype=float) / np.linalg.norm(a)
    b = np.asarray(b, dtype=float) / np.linalg.norm(b)
    axis = np.cross(a, b)
    s = np.linalg.norm(axis)
    c = float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.array([1.0, 0.0, 0.0, 0.0])
        ortho = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(ortho) < 1e-6:
            ortho = np.cross(a, [0.0, 1.0, 0.0])
        ortho /= np.linalg.norm(ortho)
        return np.array([0.0, *ortho])
    return from_rotation_vector(axis / s * math.atan2(s, c))


def about_z(angle_rad: float) -> np.ndarray:
    return np.array([math.cos(angle_rad / 2), 0.0, 0.0, math.sin(angle_rad / 2)])


def integrate_gyro(q0: np.ndarray, gyro_rps: np.ndarray, dt_s: np.ndarray) -> np.ndarray:
    """Orientation at every sample from the body rate, q[0] = q0.

    Step k rotates by the mean of the rates at k-1 and k over dt_s[k] (exact exponential map of
    that mean rate), which is second-order accurate and has no normalisation drift:
        q[k] = q[k-1] * Exp((w[k-1] + w[k]) / 2 * dt[k])
    The firmware runs that loop; here the same product is formed as a parallel prefix product
    (log2 N vectorised multiplications; the product is associative, only rounding differs),
    because a Python loop was 60 % of the processing time.
    """
    n = len(gyro_rps)
    steps = np.empty((n, 4))
    steps[0] = q0
    steps[1:] = from_rotation_vector(0.5 * (gyro_rps[1:] + gyro_rps[:-1]) * dt_s[1:, None])
    # One contiguous array per component: each pass is `multiply`'s arithmetic, term for term,
    # without the strided (n, 4) layout.
    w, x, y, z = (np.ascontiguousarray(steps[:, i]) for i in range(4))
    if COMPILED:
        fit_kernels.prefix_product(w, x, y, z)
    offset = 1
    while offset < n and not COMPILED:
        pw, px, py, pz = w[:-offset], x[:-offset], y[:-offset], z[:-offset]
        qw, qx, qy, qz = w[offset:], x[offset:], y[offset:], z[offset:]
        product = (
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        )
        for component, value in zip((w, x, y, z), product):
            component[offset:] = value
        offset *= 2
    steps = np.stack((w, x, y, z), axis=-1)
    return steps / np.linalg.norm(steps, axis=1, keepdims=True)


def integrate_gyro_loop(q0: np.ndarray, gyro_rps: np.ndarray, dt_s: np.ndarray) -> np.ndarray:
    """The sequential form of `integrate_gyro`, as the firmware runs it (kept for the tests)."""
    n = len(gyro_rps)
    out = np.empty((n, 4))
    w, x, y, z = (float(v) for v in q0)
    out[0] = (w, x, y, z)
    g = gyro_rps.tolist()
    dts = dt_s.tolist()
    sin, cos, sqrt = math.sin, math.cos, math.sqrt
    for k in range(1, n):
        a, b = g[k - 1], g[k]
        h = 0.5 * dts[k]
        rx, ry, rz = (a[0] + b[0]) * h, (a[1] + b[1]) * h, (a[2] + b[2]) * h  # rotation vector
        angle = sqrt(rx * rx + ry * ry + rz * rz)
        if angle > 1e-9:
            s = sin(0.5 * angle) / angle
            dw, dx, dy, dz = cos(0.5 * angle), rx * s, ry * s, rz * s
        else:
            dw, dx, dy, dz = 1.0, 0.5 * rx, 0.5 * ry, 0.5 * rz
        # q <- q * dq (the increment is in the body frame)
        w, x, y, z = (
            w * dw - x * dx - y * dy - z * dz,
            w * dx + x * dw + y * dz - z * dy,
            w * dy - x * dz + y * dw + z * dx,
            w * dz + x * dy - y * dx + z * dw,
        )
        out[k] = (w, x, y, z)
    return out
