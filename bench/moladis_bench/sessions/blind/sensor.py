"""The wrist IMU: sample instants with jitter, noise, gyroscope bias drift, accelerometer offset,
small gain errors, int16 counts at the spec's scales, saturation at the configured range."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .body import Body, true_signals

# shared/frame_spec/SPEC.md, section 4.1: scale factors at +-16 g and +-2000 dps.
SENSORS = {
    "LSM9DS1": {"accel_scale_ng": 732000, "gyro_scale_udps": 70000, "mag_scale_pT": 14000,
                "mag_rate_hz": 80.0, "mag_range_uT": 400.0, "accel_noise_g": 0.004, "gyro_noise_dps": 0.12,
                "mag_noise_uT": 0.3},
    "BMI270_BMM150": {"accel_scale_ng": 488281, "gyro_scale_udps": 60976, "mag_scale_pT": 312500,
                      "mag_rate_hz": 25.0, "mag_range_uT": 1300.0, "accel_noise_g": 0.002, "gyro_noise_dps": 0.10,
                      "mag_noise_uT": 0.5},
}
NOMINAL_RATE_HZ = 476.0


@dataclass
class SensorModel:
    model: str
    rate_hz: float  # the part's actual output rate (its oscillator is off by up to ~0.5 %)
    jitter_us: float  # rms of the time-stamping jitter
    accel_range_g: float
    gyro_range_dps: float
    accel_offset_g: np.ndarray  # (3,)
    accel_gain: np.ndarray  # (3,) 1 + error
    gyro_gain: np.ndarray  # (3,)
    gyro_bias0_dps: np.ndarray  # (3,)
    bias_drift: np.ndarray  # (3, k, 3): per axis k sinusoids of (amplitude dps, period s, phase)
    mag_hard_iron_uT: np.ndarray  # (3,)
    earth_field_uT: np.ndarray  # (3,) earth frame
    noise_seed: int
    extra: dict = field(default_factory=dict)

    @property
    def spec(self) -> dict:
        return SENSORS[self.model]

    @property
    def accel_lsb_g(self) -> float:
        return self.spec["accel_scale_ng"] * 1e-9

    @property
    def gyro_lsb_dps(self) -> float:
        return self.spec["gyro_scale_udps"] * 1e-6

    @property
    def mag_lsb_uT(self) -> float:
        return self.spec["mag_scale_pT"] * 1e-6

    def gyro_bias_dps(self, t: np.ndarray) -> np.ndarray:
        amp, period, phase = self.bias_drift[..., 0], self.bias_drift[..., 1], self.bias_drift[..., 2]
        arg = 2 * np.pi * t[:, None, None] / period[None] + phase[None]
        return self.gyro_bias0_dps + (amp[None] * (np.sin(arg) - np.sin(phase)[None])).sum(-1)

    def describe(self) -> dict:
        return {
            "model": self.model, "rate_hz": round(self.rate_hz, 4), "jitter_us": self.jitter_us,
            "accel_range_g": self.accel_range_g, "gyro_range_dps": self.gyro_range_dps,
            "accel_lsb_g": self.accel_lsb_g, "gyro_lsb_dps": self.gyro_lsb_dps,
            "accel_noise_g": self.spec["accel_noise_g"], "gyro_noise_dps": self.spec["gyro_noise_dps"],
            "accel_offset_g": np.round(self.accel_offset_g, 5).tolist(),
            "accel_gain": np.round(self.accel_gain, 6).tolist(),
            "gyro_gain": np.round(self.gyro_gain, 6).tolist(),
            "gyro_bias_at_start_dps": np.round(self.gyro_bias0_dps, 4).tolist(),
            "gyro_bias_drift": "per axis a sum of 3 sinusoids, periods 200-1500 s, "
                               "0.05-0.25 dps each, zero at t=0",
            **self.extra,
        }


def draw_sensor(rng: np.random.Generator, model: str, accel_clip_g: float = 16.0) -> SensorModel:
    if model not in SENSORS:
        raise ValueError(f"sensor must be one of {sorted(SENSORS)}, got {model!r}")
    drift = np.stack([rng.uniform(0.05, 0.25, (3, 3)), rng.uniform(200, 1500, (3, 3)),
                      rng.uniform(0, 2 * np.pi, (3, 3))], -1)
    incl = rng.uniform(50, 70) * math.pi / 180
    dec = rng.uniform(0, 2 * math.pi)
    strength = rng.uniform(40, 55)
    field_e = strength * np.array([math.cos(incl) * math.cos(dec), math.cos(incl) * math.sin(dec),
                                   -math.sin(incl)])
    return SensorModel(
        model=model, rate_hz=NOMINAL_RATE_HZ * (1 + rng.uniform(-0.005, 0.005)), jitter_us=12.0,
        accel_range_g=accel_clip_g, gyro_range_dps=2000.0,
        accel_offset_g=rng.uniform(-0.03, 0.03, 3), accel_gain=1 + rng.uniform(-0.005, 0.005, 3),
        gyro_gain=1 + rng.uniform(-0.005, 0.005, 3), gyro_bias0_dps=rng.normal(0, 0.8, 3),
        bias_drift=drift, mag_hard_iron_uT=rng.normal(0, 10, 3), earth_field_uT=field_e,
        noise_seed=int(rng.integers(2**31)))


def sample_times_us(sensor: SensorModel, duration_s: float, seed: int) -> np.ndarray:
    """Integer microsecond stamps of the samples from 0 to duration_s: the part's own rate plus
    jitter (each step within +-3.5 rms), as a device's micros() would stamp them."""
    rng = np.random.default_rng([seed, 7])
    n = int(duration_s * sensor.rate_hz) + 1
    step = 1e6 / sensor.rate_hz + np.clip(rng.normal(0, sensor.jitter_us, n - 1),
                                          -3.5 * sensor.jitter_us, 3.5 * sensor.jitter_us)
    return np.concatenate(([0], np.round(np.cumsum(step)))).astype(np.int64)


@dataclass
class Recording:
    time_us: np.ndarray  # (n,) int64
    accel_counts: np.ndarray  # (n, 3) int32
    gyro_counts: np.ndarray  # (n, 3) int32
    mag_counts: np.ndarray | None  # (n, 3) int32
    accel_clipped: np.ndarray  # (n,) bool: any axis at the range limit
    gyro_clipped: np.ndarray  # (n,) bool
    true_accel_over_range: np.ndarray  # (n,) bool: any true axis beyond the range
    true_gyro_over_range: np.ndarray  # (n,) bool


def _to_counts(value: np.ndarray, lsb: float, range_: float) -> tuple[np.ndarray, np.ndarray]:
    top = min(math.floor(range_ / lsb + 1e-9), 32767)
    bottom = max(-math.floor(range_ / lsb + 1e-9), -32768)
    counts = np.rint(value / lsb)
    clipped = (counts >= top) | (counts <= bottom)
    return np.clip(counts, bottom, top).astype(np.int32), clipped.any(axis=1)


def record(body: Body, sensor: SensorModel, time_us: np.ndarray, with_mag: bool,
           chunk: int = 30000) -> Recording:
    rng = np.random.default_rng(sensor.noise_seed)
    n = len(time_us)
    out = {k: [] for k in ("a", "g", "m", "ac", "gc", "ta", "tg")}
    spec = sensor.spec
    mag_period_us = 1e6 / spec["mag_rate_hz"]
    held = (None, None)  # (tick, reading) carried across chunks
    for i in range(0, n, chunk):
        t = time_us[i:i + chunk] * 1e-6
        sig = true_signals(body, t)
        f = sig.specific_force_g * sensor.accel_gain + sensor.accel_offset_g
        f += rng.normal(0, spec["accel_noise_g"], f.shape)
        w = sig.gyro_dps * sensor.gyro_gain + sensor.gyro_bias_dps(t)
        w += rng.normal(0, spec["gyro_noise_dps"], w.shape)
        a_c, a_clip = _to_counts(f, sensor.accel_lsb_g, sensor.accel_range_g)
        g_c, g_clip = _to_counts(w, sensor.gyro_lsb_dps, sensor.gyro_range_dps)
        out["a"].append(a_c)
        out["g"].append(g_c)
        out["ac"].append(a_clip)
        out["gc"].append(g_clip)
        out["ta"].append((np.abs(sig.specific_force_g) > sensor.accel_range_g).any(axis=1))
        out["tg"].append((np.abs(sig.gyro_dps) > sensor.gyro_range_dps).any(axis=1))
        if with_mag:
            # The magnetometer is slower: each IMU sample repeats its latest reading.
            tick = np.floor(time_us[i:i + chunk] / mag_period_us)
            m = np.einsum("nji,j->ni", sig.rotation, sensor.earth_field_uT) + sensor.mag_hard_iron_uT
            m += rng.normal(0, spec["mag_noise_uT"], m.shape)
            first = np.concatenate(([tick[0] != held[0]], tick[1:] != tick[:-1]))
            if not first[0]:
                m[0] = held[1]
                first[0] = True
            idx = np.maximum.accumulate(np.where(first, np.arange(len(t)), 0))
            m = m[idx]
            held = (tick[-1], m[-1].copy())
            m_c, _ = _to_counts(m, sensor.mag_lsb_uT, spec["mag_range_uT"])
            out["m"].append(m_c)
    cat = {k: (np.concatenate(v) if v else None) for k, v in out.items()}
    return Recording(time_us=time_us, accel_counts=cat["a"], gyro_counts=cat["g"],
                     mag_counts=cat["m"], accel_clipped=cat["ac"], gyro_clipped=cat["gc"],
                     true_accel_over_range=cat["ta"], true_gyro_over_range=cat["tg"])


def write_capture_csv(path, rec: Recording, sensor: SensorModel) -> None:
    """The capture CSV columns (server/moladis/kinematics/capture_csv.py): values are
    count * LSB in Python's shortest round-trip form, so round(value / LSB) is the count."""
    a_lsb, g_lsb, m_lsb = sensor.accel_lsb_g, sensor.gyro_lsb_dps, sensor.mag_lsb_uT
    cols = ["time_s", "ax_g", "ay_g", "az_g", "gx_dps", "gy_dps", "gz_dps"]
    if rec.mag_counts is not None:
        cols += ["mx_uT", "my_uT", "mz_uT"]
    a_tab = {}
    g_tab = {}
    m_tab = {}

    def fmt(tab: dict, c: int, lsb: float) -> str:
        s = tab.get(c)
        if s is None:
            s = tab[c] = repr(c * lsb)
        return s

    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(cols) + "\n")
        a_all, g_all = rec.accel_counts.tolist(), rec.gyro_counts.tolist()
        m_all = rec.mag_counts.tolist() if rec.mag_counts is not None else None
        t_all = rec.time_us.tolist()
        lines = []
        for k, us in enumerate(t_all):
            a, g = a_all[k], g_all[k]
            parts = [f"{us // 1000000}.{us % 1000000:06d}",
                     fmt(a_tab, a[0], a_lsb), fmt(a_tab, a[1], a_lsb), fmt(a_tab, a[2], a_lsb),
                     fmt(g_tab, g[0], g_lsb), fmt(g_tab, g[1], g_lsb), fmt(g_tab, g[2], g_lsb)]
            if m_all is not None:
                m = m_all[k]
                parts += [fmt(m_tab, m[0], m_lsb), fmt(m_tab, m[1], m_lsb), fmt(m_tab, m[2], m_lsb)]
            lines.append(",".join(parts))
            if len(lines) >= 50000:
                fh.write("\n".join(lines) + "\n")
                lines = []
        if lines:
            fh.write("\n".join(lines) + "\n")
