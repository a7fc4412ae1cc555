"""Shared pieces of the discus-throw motion generators.

Everything here is plain numpy: smooth time profiles (monotone cubic through knots, then a
Gaussian blur so the caller's second differences see no kinks), band-limited noise, rotation
matrices over time, the throw timeline drawn from the phase durations of the discus literature,
and the measurements the generators calibrate against (peak speed, release angle).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

GRAVITY_MPS2 = 9.80665
PROFILE_SIGMA_S = 0.025  # Gaussian blur of every knot profile; >= 20 ms keeps them C2-smooth


@dataclass
class Motion:
    time_s: np.ndarray  # (n,) the grid the caller gave
    hand_position_m: np.ndarray  # (n, 3) sensor position, world frame, z up, ground at z = 0
    sensor_to_world: np.ndarray  # (n, 3, 3) world_vector = R @ sensor_vector
    release_time_s: float  # the instant the discus leaves the hand
    params: dict[str, float] = field(default_factory=dict)  # drawn parameters, for reports


# --- smooth profiles -------------------------------------------------------------------------


def _pchip_slopes(knot_t: np.ndarray, knot_v: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slopes: zero at local extrema, so a profile never overshoots its knots."""
    h = np.diff(knot_t)
    delta = np.diff(knot_v) / h
    slopes = np.zeros_like(knot_v)
    for i in range(1, len(knot_v) - 1):
        if delta[i - 1] * delta[i] > 0:
            w1 = 2 * h[i] + h[i - 1]
            w2 = h[i] + 2 * h[i - 1]
            slopes[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i])
    return slopes  # end slopes 0: every profile starts and ends at rest


def knot_profile(
    time_s: np.ndarray, knot_t, knot_v, sigma_s: float = PROFILE_SIGMA_S
) -> np.ndarray:
    """Monotone cubic through (knot_t, knot_v), constant outside, blurred by a Gaussian."""
    knot_t = np.asarray(knot_t, dtype=float)
    knot_v = np.asarray(knot_v, dtype=float)
    if np.any(np.diff(knot_t) <= 0):
        raise ValueError(f"knot times must increase strictly, got {knot_t.tolist()}")
    slopes = _pchip_slopes(knot_t, knot_v)
    t = np.clip(time_s, knot_t[0], knot_t[-1])
    i = np.clip(np.searchsorted(knot_t, t, side="right") - 1, 0, len(knot_t) - 2)
    h = knot_t[i + 1] - knot_t[i]
    s = (t - knot_t[i]) / h
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    values = (
        h00 * knot_v[i] + h10 * h * slopes[i] + h01 * knot_v[i + 1] + h11 * h * slopes[i + 1]
    )
    return gaussian_blur(time_s, values, sigma_s)


def cached_profile(cache: dict, time_s: np.ndarray, knot_t, knot_v) -> np.ndarray:
    """knot_profile, memoised on the knots: calibration loops rebuild only what they change."""
    key = (tuple(np.ravel(knot_t).tolist()), tuple(np.ravel(knot_v).tolist()))
    if key not in cache:
        cache[key] = knot_profile(time_s, knot_t, knot_v)
    return cache[key]


def gaussian_blur(time_s: np.ndarray, values: np.ndarray, sigma_s: float) -> np.ndarray:
    """Gaussian smoothing through the FFT, edges padded with the end values (rest stays rest)."""
    dt = float(time_s[1] - time_s[0])
    pad = int(np.ceil(6 * sigma_s / dt))
    size = 1 << int(np.ceil(np.log2(len(values) + 2 * pad)))  # a power of two: fast FFT
    tail = size - len(values) - pad
    padded = np.concatenate([np.full(pad, values[0]), values, np.full(tail, values[-1])])
    freq_hz = np.fft.rfftfreq(len(padded), dt)
    response = np.exp(-0.5 * (2 * np.pi * freq_hz * sigma_s) ** 2)
    smoothed = np.fft.irfft(np.fft.rfft(padded) * response, n=len(padded))
    return smoothed[pad : pad + len(values)]


def progress_profile(time_s: np.ndarray, knot_t, speed_knots, total: float) -> np.ndarray:
    """0 -> total along a speed profile (knots, zero at both ends): moves on, never at constant pace."""
    speed = knot_profile(time_s, knot_t, speed_knots)
    travelled = cumulative_integral(time_s, speed)
    return travelled * (total / travelled[-1])


def cumulative_integral(time_s: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """Trapezoidal running integral, starting at 0."""
    dt = float(time_s[1] - time_s[0])
    out = np.zeros_like(rate)
    out[1:] = np.cumsum(0.5 * (rate[1:] + rate[:-1])) * dt
    return out


def smooth_window(time_s: np.ndarray, t_on: float, t_off: float, ramp_s: float) -> np.ndarray:
    """0 outside [t_on, t_off], 1 inside after quintic (C2) ramps of ramp_s."""

    def ramp(x: np.ndarray) -> np.ndarray:
        x = np.clip(x, 0.0, 1.0)
        return x**3 * (10 - 15 * x + 6 * x * x)

    return ramp((time_s - t_on) / ramp_s) * ramp((t_off - time_s) / ramp_s)


def band_limited_noise(
    rng: np.random.Generator,
    time_s: np.ndarray,
    low_hz: float = 0.5,
    high_hz: float = 4.0,
    components: int = 8,
) -> np.ndarray:
    """Sum of sinusoids in [low_hz, high_hz], amplitude ~ 1/f (pink, like body sway), scaled so
    its largest excursion over time_s is exactly 1: "a 10 % perturbation" then means at most 10 %.

    A 1/f spectrum keeps the fast components small, so a 10 % wobble of a metre-sized quantity
    does not turn into tens of g of fake acceleration at 4 Hz.
    """
    freq_hz = np.exp(rng.uniform(np.log(low_hz), np.log(high_hz), components))
    phase = rng.uniform(0, 2 * np.pi, components)
    amp = (low_hz / freq_hz) * rng.uniform(0.5, 1.0, components)
    signal = (amp[:, None] * np.sin(2 * np.pi * freq_hz[:, None] * time_s + phase[:, None])).sum(0)
    return signal / np.max(np.abs(signal))


# --- rotations -------------------------------------------------------------------------------


def rot_x(angle_rad: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    o, i = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([i, o, o], -1), np.stack([o, c, -s], -1), np.stack([o, s, c], -1)], -2)


def rot_y(angle_rad: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    o, i = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, o, s], -1), np.stack([o, i, o], -1), np.stack([-s, o, c], -1)], -2)


def rot_z(angle_rad: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    o, i = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, -s, o], -1), np.stack([s, c, o], -1), np.stack([o, o, i], -1)], -2)


def rot_axis(axis: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """Rodrigues rotation about a fixed unit axis by an angle per sample."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    a = np.asarray(angle_rad, dtype=float)[..., None, None]
    return np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * (k @ k)


def mounting_rotation(rng: np.random.Generator, strap_roll_deg: float) -> tuple[np.ndarray, dict]:
    """Sensor-to-forearm rotation: up to 15 deg misalignment per axis, then the strap's roll.

    The strap roll is the whole unit sitting further round the wrist (about the forearm's long
    axis, the sensor's x); the misalignment is the board not lying flat in its case or the case
    not flat on the skin.
    """
    mis_deg = rng.uniform(-15.0, 15.0, 3)
    mis = rot_z(np.radians(mis_deg[2])) @ rot_y(np.radians(mis_deg[1])) @ rot_x(np.radians(mis_deg[0]))
    strap = rot_x(np.radians(strap_roll_deg))
    info = {
        "mount_misalign_x_deg": float(mis_deg[0]),
        "mount_misalign_y_deg": float(mis_deg[1]),
        "mount_misalign_z_deg": float(mis_deg[2]),
        "mount_strap_roll_deg": float(strap_roll_deg),
    }
    return strap @ mis, info


# --- measurements the generators calibrate against (same numerics as the caller) -------------


def velocity_mps(time_s: np.ndarray, position_m: np.ndarray) -> np.ndarray:
    return np.gradient(position_m, time_s, axis=0)


def peak_speed_mps(time_s: np.ndarray, position_m: np.ndarray) -> float:
    return float(np.max(np.linalg.norm(velocity_mps(time_s, position_m), axis=1)))


def release_angle_deg(time_s: np.ndarray, position_m: np.ndarray, release_time_s: float) -> float:
    v = velocity_mps(time_s, position_m)[int(np.argmin(np.abs(time_s - release_time_s)))]
    return float(np.degrees(np.arctan2(v[2], np.hypot(v[0], v[1]))))


def body_rate_dps(time_s: np.ndarray, sensor_to_world: np.ndarray) -> np.ndarray:
    """|omega| from R[k-1]^T R[k+1] over 2 dt (small-angle vee of the skew part)."""
    dt = float(time_s[1] - time_s[0])
    rel = np.einsum("nji,njk->nik", sensor_to_world[:-2], sensor_to_world[2:])
    vee = 0.5 * np.stack(
        [rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0], rel[:, 1, 0] - rel[:, 0, 1]], -1
    )
    return np.degrees(np.arcsin(np.clip(np.linalg.norm(vee, axis=1), 0, 1)) / (2 * dt))


# --- the throw timeline ----------------------------------------------------------------------

END_STILL_S = 0.8  # the capture must end with this much stillness
EDGE_MARGIN_S = 0.15  # > 5 blur sigmas: the Gaussian tails stay out of the still windows


@dataclass
class Timeline:
    """Instants of one throw, seconds from the start of the capture."""

    move_s: float  # first movement after standing still
    swing_extremes_s: list[float]  # ends of the preliminary half swings; the last is the wind-up
    entry_end_s: float  # end of the first double support (right foot leaves the ground)
    single1_end_s: float  # end of the first single support (left foot leaves)
    flight_end_s: float  # right foot lands
    single2_end_s: float  # left foot lands: power position, delivery starts
    release_s: float
    follow_end_s: float  # arm and trunk stopped after the follow-through
    rest_s: float  # hand back at rest, still until the end

    @property
    def windup_s(self) -> float:
        return self.swing_extremes_s[-1]

    def as_params(self) -> dict[str, float]:
        return {
            "t_move_s": self.move_s,
            "n_swings": len(self.swing_extremes_s) / 2,
            "t_windup_s": self.windup_s,
            "t_entry_end_s": self.entry_end_s,
            "t_single1_end_s": self.single1_end_s,
            "t_flight_end_s": self.flight_end_s,
            "t_single2_end_s": self.single2_end_s,
            "t_release_s": self.release_s,
            "t_follow_end_s": self.follow_end_s,
            "t_rest_s": self.rest_s,
            "turn_duration_s": self.release_s - self.windup_s,
        }


def check_grid(time_s: np.ndarray) -> None:
    """The generators assume a uniform grid from 0 s, long enough for a whole throw."""
    time_s = np.asarray(time_s)
    if time_s.ndim != 1 or len(time_s) < 1000:
        raise ValueError(f"time grid must be 1-D with >= 1000 samples, got shape {time_s.shape}")
    steps = np.diff(time_s)
    if abs(time_s[0]) > 1e-12 or np.ptp(steps) > 1e-6 * steps.mean():
        raise ValueError(
            f"time grid must be uniform from 0 s, got start {time_s[0]} s, "
            f"steps {steps.min():.3e}-{steps.max():.3e} s")
    if time_s[-1] < 5.5:
        raise ValueError(f"time grid must span >= 5.5 s for a whole throw, got {time_s[-1]:.2f} s")


def draw_timeline(rng: np.random.Generator, capture_s: float) -> Timeline:
    """Phase durations from the brief's ranges (typical values from the discus literature)."""
    move = rng.uniform(0.8 + EDGE_MARGIN_S, 1.3)
    phases = np.array(
        [
            rng.uniform(0.25, 0.45),  # entry / first double support
            rng.uniform(0.25, 0.40),  # first single support
            rng.uniform(0.05, 0.15),  # flight
            rng.uniform(0.15, 0.30),  # second single support
            rng.uniform(0.15, 0.25),  # delivery / second double support
        ]
    )
    turn = float(np.clip(phases.sum(), 1.0, 1.4))
    phases *= turn / phases.sum()
    follow = rng.uniform(0.4, 0.8)
    back_to_rest = rng.uniform(0.3, 0.5)
    n_swings = int(rng.integers(1, 3))
    half_swings = rng.uniform(0.45, 0.7, 4) if n_swings == 2 else rng.uniform(0.55, 0.85, 2)

    budget = capture_s - END_STILL_S - EDGE_MARGIN_S - move - turn - follow - back_to_rest
    if half_swings.sum() > budget and n_swings == 2:
        half_swings = half_swings[2:]  # no time for a second swing
    if half_swings.sum() > budget:
        half_swings *= budget / half_swings.sum()
    if half_swings.min() < 0.3:
        raise ValueError(f"capture of {capture_s} s too short for a throw")

    extremes = list(move + np.cumsum(half_swings))
    bounds = extremes[-1] + np.cumsum(phases)
    release = float(bounds[4])
    return Timeline(
        move_s=float(move),
        swing_extremes_s=[float(t) for t in extremes],
        entry_end_s=float(bounds[0]),
        single1_end_s=float(bounds[1]),
        flight_end_s=float(bounds[2]),
        single2_end_s=float(bounds[3]),
        release_s=release,
        follow_end_s=release + follow,
        rest_s=release + follow + back_to_rest,
    )


# --- a summary table over seeds (README numbers come from here) -----------------------------


def summary_table(generators: dict, seeds=range(10), speeds_mps=(14.0, 20.0, 25.0)) -> str:
    """Markdown table: per generator and speed, min-max over seeds of what the tests check."""
    time_s = np.arange(0.0, 6.0 + 1e-9, 1.0 / (476.0 * 8))
    dt = float(time_s[1] - time_s[0])
    rows = ["| generator | target m/s | peak speed error % | release angle deg | release height m "
            "| low point m | > 16 g s | peak g | max rate dps |", "|" + "---|" * 9]
    for name, generate in generators.items():
        for speed in speeds_mps:
            cols: dict[str, list[float]] = {k: [] for k in ("err", "ang", "h", "low", "clip", "g", "w")}
            for seed in seeds:
                m = generate(np.random.default_rng(seed), time_s, speed)
                p = m.hand_position_m
                accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / dt**2
                force_g = np.linalg.norm(accel + [0.0, 0.0, GRAVITY_MPS2], axis=1) / GRAVITY_MPS2
                i = int(np.argmin(np.abs(time_s - m.release_time_s)))
                cols["err"].append(100 * (peak_speed_mps(time_s, p) / speed - 1))
                cols["ang"].append(release_angle_deg(time_s, p, m.release_time_s))
                cols["h"].append(p[i, 2])
                cols["low"].append(m.params["low_point_height_m"])
                cols["clip"].append((force_g > 16.0).sum() * dt)
                cols["g"].append(force_g.max())
                cols["w"].append(body_rate_dps(time_s, m.sensor_to_world).max())
            fmt = {"err": "{:+.2f}", "ang": "{:.1f}", "h": "{:.2f}", "low": "{:.2f}", "clip": "{:.2f}",
                   "g": "{:.0f}", "w": "{:.0f}"}
            cells = [f"{fmt[k].format(min(v))} .. {fmt[k].format(max(v))}" for k, v in cols.items()]
            rows.append(f"| {name} | {speed:.0f} | " + " | ".join(cells) + " |")
    return "\n".join(rows)
