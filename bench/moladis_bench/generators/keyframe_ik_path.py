"""keyframe_ik's space spline walked by arc length and the Hermite progress along it (split from
keyframe_ik.py unchanged, to keep files under 800 lines)."""

from __future__ import annotations

import numpy as np

GL_NODES, GL_WEIGHTS = np.polynomial.legendre.leggauss(5)


# --- a spline in space, walked by arc length --------------------------------------------------


class SpacePath:
    """Natural cubic spline through 3-D keys (chord-length parameter) with arc length S(u)."""

    def __init__(self, keys_m: np.ndarray):
        self.keys = np.asarray(keys_m, dtype=float)
        chord = np.linalg.norm(np.diff(self.keys, axis=0), axis=1)
        if np.any(chord < 1e-6):
            raise ValueError(f"two consecutive keys coincide: chords {chord.round(4).tolist()} m")
        self.u = np.concatenate([[0.0], np.cumsum(chord)])
        self.m = self._second_derivatives()
        self._segment_coeffs()
        seg_len = self._arc_in_segment(np.arange(len(self.u) - 1), self.u[1:])
        self.key_s = np.concatenate([[0.0], np.cumsum(seg_len)])
        self.length = float(self.key_s[-1])
        dense_u = np.linspace(0.0, self.u[-1], 8000)
        self._table_u, self._table_s = dense_u, self.arc_length(dense_u)

    def _second_derivatives(self) -> np.ndarray:
        k, h, p = len(self.u), np.diff(self.u), self.keys
        m = np.zeros_like(p)
        if k > 2:
            a = np.zeros((k - 2, k - 2))
            rhs = 6 * ((p[2:] - p[1:-1]) / h[1:, None] - (p[1:-1] - p[:-2]) / h[:-1, None])
            for i in range(k - 2):
                a[i, i] = 2 * (h[i] + h[i + 1])
                if i > 0:
                    a[i, i - 1] = h[i]
                if i < k - 3:
                    a[i, i + 1] = h[i + 1]
            m[1:-1] = np.linalg.solve(a, rhs)
        return m

    def _segment(self, u: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.u, u, side="right") - 1, 0, len(self.u) - 2)

    def _segment_coeffs(self) -> None:
        h = np.diff(self.u)[:, None]
        p0, p1, m0, m1 = self.keys[:-1], self.keys[1:], self.m[:-1], self.m[1:]
        self._b = (p1 - p0) / h - h * (2 * m0 + m1) / 6
        self._c3 = (m1 - m0) / (6 * h)

    def _coeffs(self, i: np.ndarray):
        return self.keys[i], self._b[i], self.m[i], self._c3[i]

    def point(self, u: np.ndarray) -> np.ndarray:
        i = self._segment(u)
        p0, b, c2, c3 = self._coeffs(i)
        t = (u - self.u[i])[:, None]
        return p0 + t * (b + t * (c2 / 2 + t * c3))

    def tangent(self, u: np.ndarray, i: np.ndarray | None = None) -> np.ndarray:
        i = self._segment(u) if i is None else i
        _, b, c2, c3 = self._coeffs(i)
        t = (u - self.u[i])[:, None]
        return b + t * (c2 + 3 * t * c3)

    def _arc_in_segment(self, i: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Arc length from the start of segment i to u (5-point Gauss-Legendre: smooth in u)."""
        half = 0.5 * (u - self.u[i])
        nodes = self.u[i][:, None] + half[:, None] * (GL_NODES + 1)
        speed = np.linalg.norm(self.tangent(nodes.ravel(), np.repeat(i, len(GL_NODES))), axis=1)
        return half * (speed.reshape(nodes.shape) @ GL_WEIGHTS)

    def arc_length(self, u: np.ndarray) -> np.ndarray:
        i = self._segment(u)
        return self.key_s[i] + self._arc_in_segment(i, u)

    def at_arc_length(self, s: np.ndarray) -> np.ndarray:
        """Points at arc lengths s: table guess, then Newton on the smooth S(u) (exact root)."""
        u = np.interp(s, self._table_s, self._table_u)
        for _ in range(2):  # Newton from the dense table's guess (~1e-7 m off): ~1e-13 m after 2
            u = u - (self.arc_length(u) - s) / np.linalg.norm(self.tangent(u), axis=1)
            u = np.clip(u, 0.0, self.u[-1])
        return self.point(u)


def hermite_progress(time_s, key_t, key_s, key_v) -> np.ndarray:
    """s(t) through (key_t, key_s) with slopes key_v, constant outside; C1 (blurred later)."""
    t = np.clip(time_s, key_t[0], key_t[-1])
    i = np.clip(np.searchsorted(key_t, t, side="right") - 1, 0, len(key_t) - 2)
    h = key_t[i + 1] - key_t[i]
    x = (t - key_t[i]) / h
    return (
        (1 + 2 * x) * (1 - x) ** 2 * key_s[i]
        + x * (1 - x) ** 2 * h * key_v[i]
        + x * x * (3 - 2 * x) * key_s[i + 1]
        + x * x * (x - 1) * h * key_v[i + 1]
    )


def key_speeds(key_t, key_s, wanted_v) -> np.ndarray:
    """Hand speed at each key: wanted where given (not NaN), else the Fritsch-Carlson harmonic
    mean of the neighbouring secants; 0 at both ends; then limited so s(t) stays monotone."""
    secant = np.diff(key_s) / np.diff(key_t)
    v = np.zeros(len(key_t))
    for k in range(1, len(key_t) - 1):
        a, b = secant[k - 1], secant[k]
        v[k] = wanted_v[k] if np.isfinite(wanted_v[k]) else 2 * a * b / (a + b)
    for k in range(len(secant)):  # Fritsch-Carlson: alpha^2 + beta^2 <= 9 keeps s(t) monotone
        alpha, beta = v[k] / secant[k], v[k + 1] / secant[k]
        r = np.hypot(alpha, beta)
        if r > 3.0:
            v[k] *= 3.0 / r
            v[k + 1] *= 3.0 / r
    return v
