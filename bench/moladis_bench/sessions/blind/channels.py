"""Smooth scalar functions of time built from Gaussian-smoothed steps, ramps and wave packets.

Every joint angle and body coordinate of the session is one `Channel`: a constant plus
  steps   delta * Phi((t - tc) / s)            (a move from one value to another),
  ramps   dslope * s * IE((t - tc) / s)        (a change of rate: the integral of a step),
  waves   amp * [Phi((t-on)/s) - Phi((t-off)/s)] * sin(2 pi f (t - on) + phase)
where Phi is the standard normal CDF and IE(x) = x Phi(x) + phi(x) its integral.

Why Gaussian steps: they are infinitely differentiable, every derivative is closed form, and
their spectrum falls as exp(-(2 pi f s)^2 / 2): with s >= 8 ms nothing above 238 Hz (the Nyquist
frequency of 476 Hz) survives, so sampling the true signals does not alias. A channel is
evaluated anywhere (jittered sample instants, finite-difference neighbours) without a grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import ndtr

# Beyond this many sigmas a step is complete to within 1e-17: treated as done (or not begun).
WINDOW_SIGMAS = 8.5
MIN_SIGMA_S = 0.008  # keeps every term's spectrum below 1e-50 of its peak at 238 Hz
_INV_SQRT_2PI = 1.0 / np.sqrt(2.0 * np.pi)


def _phi(x: np.ndarray) -> np.ndarray:
    return _INV_SQRT_2PI * np.exp(-0.5 * x * x)


@dataclass
class Channel:
    """One smooth scalar signal. `end_value` is the value once every term so far has settled
    (valid when the net slope is zero, which every activity restores before it ends)."""

    name: str
    value0: float
    steps: list[tuple[float, float, float]] = field(default_factory=list)  # (tc, s, delta)
    ramps: list[tuple[float, float, float]] = field(default_factory=list)  # (tc, s, dslope)
    waves: list[tuple[float, float, float, float, float, float]] = field(default_factory=list)
    _sum_delta: float = 0.0
    _sum_dslope: float = 0.0
    _sum_dslope_tc: float = 0.0
    _cache: dict | None = None

    # -- building -------------------------------------------------------------------------
    @property
    def end_value(self) -> float:
        return self.value0 + self._sum_delta - self._sum_dslope_tc

    @property
    def end_slope(self) -> float:
        return self._sum_dslope

    def step(self, tc: float, delta: float, s: float) -> None:
        if s < MIN_SIGMA_S:
            raise ValueError(f"{self.name}: step sigma must be >= {MIN_SIGMA_S} s, got {s}")
        if delta != 0.0:
            self.steps.append((float(tc), float(s), float(delta)))
            self._sum_delta += delta
            self._cache = None

    def move_to(self, tc: float, target: float, s: float) -> None:
        """A smooth move from the settled value to `target`, half done at `tc`."""
        self.step(tc, target - self.end_value, s)

    def ramp(self, tc: float, dslope: float, s: float) -> None:
        if s < MIN_SIGMA_S:
            raise ValueError(f"{self.name}: ramp sigma must be >= {MIN_SIGMA_S} s, got {s}")
        if dslope != 0.0:
            self.ramps.append((float(tc), float(s), float(dslope)))
            self._sum_dslope += dslope
            self._sum_dslope_tc += dslope * tc
            self._cache = None

    def rate_pulse(self, t_on: float, s_on: float, t_off: float, s_off: float, rate: float) -> float:
        """Rate `rate` switched on at t_on and off at t_off; returns the distance it adds
        (exactly rate * (t_off - t_on), whatever the sigmas)."""
        self.ramp(t_on, rate, s_on)
        self.ramp(t_off, -rate, s_off)
        return rate * (t_off - t_on)

    def wave(self, t_on: float, t_off: float, s_env: float, amp: float, freq_hz: float,
             phase: float = 0.0) -> None:
        if s_env < MIN_SIGMA_S:
            raise ValueError(f"{self.name}: wave envelope sigma must be >= {MIN_SIGMA_S} s")
        # The envelope's spectrum is shifted by freq_hz: keep the carrier far below Nyquist.
        if freq_hz > 40.0:
            raise ValueError(f"{self.name}: wave frequency must be <= 40 Hz, got {freq_hz}")
        if amp != 0.0 and t_off > t_on:
            self.waves.append((float(t_on), float(t_off), float(s_env), float(amp),
                               float(freq_hz), float(phase)))
            self._cache = None

    def mark(self) -> tuple:
        return (len(self.steps), len(self.ramps), len(self.waves), self._sum_delta,
                self._sum_dslope, self._sum_dslope_tc)

    def rollback(self, mark: tuple) -> None:
        n_s, n_r, n_w, self._sum_delta, self._sum_dslope, self._sum_dslope_tc = mark
        del self.steps[n_s:], self.ramps[n_r:], self.waves[n_w:]
        self._cache = None

    # -- evaluation -----------------------------------------------------------------------
    def _arrays(self) -> dict:
        if self._cache is None:
            c: dict = {}
            for kind, terms in (("step", self.steps), ("ramp", self.ramps)):
                arr = np.array(terms, dtype=float).reshape(-1, 3)
                order = np.argsort(arr[:, 0] + WINDOW_SIGMAS * arr[:, 1], kind="stable")
                arr = arr[order]
                c[kind] = arr
                c[kind + "_end"] = arr[:, 0] + WINDOW_SIGMAS * arr[:, 1]  # sorted
                c[kind + "_start"] = arr[:, 0] - WINDOW_SIGMAS * arr[:, 1]
                c[kind + "_cum_d"] = np.concatenate(([0.0], np.cumsum(arr[:, 2])))
                c[kind + "_cum_dtc"] = np.concatenate(([0.0], np.cumsum(arr[:, 2] * arr[:, 0])))
            c["wave"] = np.array(self.waves, dtype=float).reshape(-1, 6)
            self._cache = c
        return self._cache

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Value at times t (any shape); exact to rounding."""
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        out = np.full(flat.shape, self.value0)
        if flat.size == 0:
            return out.reshape(t.shape)
        lo, hi = float(flat.min()), float(flat.max())
        c = self._arrays()
        for kind in ("step", "ramp"):
            arr = c[kind]
            if not len(arr):
                continue
            # Terms finished before the whole chunk: their settled contribution in closed form.
            n_done = int(np.searchsorted(c[kind + "_end"], lo, side="left"))
            if kind == "step":
                out += c["step_cum_d"][n_done]
            else:
                out += c["ramp_cum_d"][n_done] * flat - c["ramp_cum_dtc"][n_done]
            rest = arr[n_done:]
            live = rest[c[kind + "_start"][n_done:] <= hi]
            for tc, s, d in live:
                x = (flat - tc) / s
                if kind == "step":
                    out += d * ndtr(x)
                else:
                    out += d * s * (x * ndtr(x) + _phi(x))
        for t_on, t_off, s, amp, f, ph in c["wave"]:
            if t_off + WINDOW_SIGMAS * s < lo or t_on - WINDOW_SIGMAS * s > hi:
                continue
            env = ndtr((flat - t_on) / s) - ndtr((flat - t_off) / s)
            out += amp * env * np.sin(2.0 * np.pi * f * (flat - t_on) + ph)
        return out.reshape(t.shape)
