"""Our own training-session generator, for tuning the detector (the blind one in ../blind is
for measuring it). Throws are the project's simulated throws (moladis.kinematics.simulate_throw,
12-26 m/s), stitched into a stream of what a thrower does between throws: standing still,
walking with the arm swinging, shaking out, dry swings, talking with gestures, bending down.
Half the throws are preceded by wind-up swings without a still, so the only still before the
turn is the one before the swings. Left-handed: the stream is mirrored (y -> -y)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from moladis.kinematics import ImuSamples, simulate_throw, write_capture_csv
from moladis.kinematics.sensors import split_sensor

from .motion import rigid, rotate_to

ODR_HZ = 476.0


@dataclass
class OwnSession:
    samples: ImuSamples
    throws: list[dict]  # start/end index of each throw segment, truth, its button capture
    non_throw_s: float  # seconds of stream outside every throw segment
    meta: dict = field(default_factory=dict)

    def write(self, out_dir: str | Path, name: str) -> tuple[Path, Path]:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        csv, js = out / f"{name}.csv", out / f"{name}.truth.json"
        write_capture_csv(csv, self.samples)
        js.write_text(json.dumps({**self.meta, "non_throw_s": self.non_throw_s,
                                  "throws": [{k: v for k, v in t.items() if k != "button"}
                                             for t in self.throws]}, indent=1) + "\n")
        return csv, js


class _Builder:
    def __init__(self, rng: np.random.Generator, dt_s: float) -> None:
        self.rng, self.dt = rng, dt_s
        self.up = np.array([0.0, -1.0, 0.2])  # arm hanging: forearm roughly vertical
        self.up /= np.linalg.norm(self.up)
        self.forearm = np.array([1.0, 0.0, 0.0])  # the sensor's x along the forearm
        self.acc: list[np.ndarray] = []
        self.gyr: list[np.ndarray] = []
        self.own: list[np.ndarray] = []  # True where our model (not the simulator) made the sample
        self.highg: dict[int, np.ndarray] = {}  # segment index -> the simulator's add-on samples
        self.n = 0

    def _add(self, accel, gyro, own=True):
        self.acc.append(accel)
        self.gyr.append(gyro)
        self.own.append(np.full(len(accel), own))
        self.n += len(accel)

    def _t(self, seconds: float) -> np.ndarray:
        return np.arange(int(round(seconds / self.dt))) * self.dt

    def motion(self, w_dps: np.ndarray, r_m: np.ndarray, a_up=None):
        a_up = np.zeros(len(w_dps)) if a_up is None else a_up
        accel, gyro, self.up = rigid(self.up, w_dps, r_m, a_up, self.dt)
        self._add(accel, gyro)

    def _perp(self) -> np.ndarray:
        v = np.cross(self.forearm, self.rng.normal(size=3))
        return v / np.linalg.norm(v)

    def still(self, seconds: float):
        t = self._t(seconds)
        w = 0.3 * np.sin(2 * np.pi * 0.4 * t)[:, None] * self._perp()[None, :]
        self.motion(w, np.zeros(3))

    def walk(self, seconds: float):
        r = self.rng
        t = self._t(seconds)
        amp, f = np.radians(r.uniform(15, 40)), r.uniform(0.85, 1.0)
        env = np.clip(t / 0.8, 0, 1) * np.clip((t[-1] - t) / 0.8, 0, 1)
        theta_dot = amp * 2 * np.pi * f * np.cos(2 * np.pi * f * t) * env
        w = np.degrees(theta_dot)[:, None] * self._perp()[None, :]
        w += r.uniform(-8, 8) * self.up[None, :]  # wandering heading
        self.motion(w, -0.6 * self.forearm, 2.5 * np.sin(2 * np.pi * 2 * f * t) * env)

    def shake(self, seconds: float):
        r = self.rng
        t = self._t(seconds)
        amp, f = np.radians(r.uniform(10, 35)), r.uniform(3, 7)
        env = np.clip(t / 0.3, 0, 1) * np.clip((t[-1] - t) / 0.3, 0, 1)
        w = np.degrees(amp * 2 * np.pi * f * np.cos(2 * np.pi * f * t) * env)[:, None] * self.forearm
        w += np.degrees(0.3 * amp * 2 * np.pi * f * np.sin(2 * np.pi * f * t) * env)[:, None] * self._perp()
        self.motion(w, -0.3 * self.forearm)

    def swings(self, cycles: int):
        """Dry / wind-up swings: the arm swung about the vertical, hand at 3-7 m/s."""
        r = self.rng
        f = r.uniform(0.5, 0.9)
        speed = r.uniform(3.0, 7.0)
        radius = 0.7
        amp = speed / (radius * 2 * np.pi * f)
        t = self._t(cycles / f)
        env = np.clip(np.sin(np.pi * t / t[-1]), 0.0, None) ** 0.5
        theta_dot = amp * 2 * np.pi * f * np.sin(2 * np.pi * f * t) * env
        self.motion(np.degrees(theta_dot)[:, None] * self.up[None, :], -radius * self.forearm)

    def gestures(self, seconds: float):
        r = self.rng
        t = self._t(seconds)
        w = np.zeros((len(t), 3))
        for _ in range(4):
            axis = r.normal(size=3)
            axis /= np.linalg.norm(axis)
            w += r.uniform(20, 120) * np.sin(2 * np.pi * r.uniform(0.3, 2.0) * t + r.uniform(0, 6))[:, None] * axis
        env = np.clip(t / 0.5, 0, 1) * np.clip((t[-1] - t) / 0.5, 0, 1)
        self.motion(w * env[:, None], -0.3 * self.forearm)

    def pick_up(self):
        target = self.up + 1.2 * self._perp()
        back = self.up.copy()
        self.motion(rotate_to(self.up, target, int(1.2 / self.dt), self.dt), np.zeros(3))
        self.still(0.6)
        self.motion(rotate_to(self.up, back, int(1.2 / self.dt), self.dt), np.zeros(3))

    def turn_to(self, up_target: np.ndarray, seconds: float = 1.0):
        self.motion(rotate_to(self.up, up_target, int(seconds / self.dt), self.dt), np.zeros(3))

    def throw(self, sim: ImuSamples, skip_still_n: int = 0):
        a, g = sim.accel_g[skip_still_n:], sim.gyro_dps[skip_still_n:]
        self._add(a, g, own=False)
        if sim.highg_g is not None:  # the simulator's add-on (its own mounting, errors, lever arm)
            self.highg[len(self.acc) - 1] = sim.highg_g[skip_still_n:]
        self.up = a[-200:].mean(axis=0)
        self.up /= np.linalg.norm(self.up)


def generate_session(seed: int, minutes: float = 30.0, throws: int = 12, hand: str = "right",
                     sensor: str = "lsm9ds1_16g") -> OwnSession:
    if hand not in ("left", "right"):
        raise ValueError(f"hand: expected 'left' or 'right', got {hand!r}")
    model, addon = split_sensor(sensor)  # "lsm9ds1_16g+adxl375": the high-g add-on's columns too
    rng = np.random.default_rng([seed, 0x0D37])
    dt = 1.0 / (ODR_HZ * (1 + rng.normal(0, 0.003)))
    b = _Builder(rng, dt)
    gap_s = minutes * 60.0 / throws
    specs = []
    for i in range(throws):
        budget = gap_s * rng.uniform(0.6, 1.4) - 8.0
        b.still(rng.uniform(1.5, 4.0))  # watching the throw
        while budget > 0:
            kind = rng.choice(["walk", "shake", "swings", "gestures", "still", "pick_up"],
                              p=[0.35, 0.15, 0.12, 0.15, 0.15, 0.08])
            n0 = b.n
            if kind == "walk":
                b.walk(rng.uniform(10, 45))
            elif kind == "shake":
                b.shake(rng.uniform(2, 6))
            elif kind == "swings":
                b.swings(int(rng.integers(1, 4)))
            elif kind == "gestures":
                b.gestures(rng.uniform(5, 30))
            elif kind == "still":
                b.still(rng.uniform(1, 8))
            else:
                b.pick_up()
            budget -= (b.n - n0) * dt
        speed = float(rng.uniform(12.0, 26.0))
        sim, truth = simulate_throw(seed * 1000 + i, sensor, speed)
        pre_swings = rng.uniform() < 0.5
        b.still(rng.uniform(1.0, 3.0))  # stance
        skip = 0
        if pre_swings:  # swings straight into the wind-up: the simulator's still cut to 0.15 s
            b.swings(int(rng.integers(1, 3)))
            skip = max(0, int(truth.params["still_start_s"] / dt) - int(0.15 / dt))
        b.turn_to(sim.accel_g[:50].mean(axis=0), 0.8 if pre_swings else 1.0)
        start = b.n
        b.throw(sim, skip)
        specs.append(dict(index=i, start=start, end=b.n - 1, skip=skip, sim=sim, truth=truth,
                          speed=speed, pre_swings=pre_swings))
    b.still(rng.uniform(3, 6))

    accel = np.concatenate(b.acc)
    gyro = np.concatenate(b.gyr)
    own = np.concatenate(b.own)
    n = len(accel)
    highg = None
    if addon is not None:
        # Between throws the add-on reads our segments' true force (mounted parallel, at the IMU's
        # point) with its own noise, from a stream of its own so the IMU columns stay the same.
        addon_rng = np.random.default_rng([seed, 0x0D37, 0x4847])
        parts = [b.highg.get(i, seg + addon_rng.normal(0, addon.accel_noise_g, seg.shape))
                 for i, seg in enumerate(b.acc)]
        highg = np.concatenate(parts)
    # Our segments' sensor: bias, noise; the simulator's throws carry their own.
    bias = rng.normal(0, 0.8, 3)
    gyro = gyro + own[:, None] * (bias + rng.normal(0, model.gyro_noise_dps, (n, 3)))
    accel = accel + own[:, None] * rng.normal(0, model.accel_noise_g, (n, 3))
    if hand == "left":  # the mirror image: y flips, and so do the x and z rates (a pseudo-vector)
        accel = accel * np.array([1.0, -1.0, 1.0])
        gyro = gyro * np.array([-1.0, 1.0, -1.0])
        highg = None if highg is None else highg * np.array([1.0, -1.0, 1.0])
    if highg is not None:
        lsb, clip_g = addon.accel_g_per_lsb, addon.accel_clip_g
        highg = np.clip(np.round(highg / lsb) * lsb, -clip_g, clip_g)
    clip_a = model.accel_clip_counts
    accel = np.clip(np.round(accel / model.accel_g_per_lsb), -clip_a, clip_a) * model.accel_g_per_lsb
    gyro = np.clip(np.round(gyro / model.gyro_dps_per_lsb), -32767, 32767) * model.gyro_dps_per_lsb
    time_s = np.round(np.arange(n) * dt * 1e6) / 1e6
    samples = ImuSamples(time_s, accel, gyro, highg_g=highg)

    out = []
    throw_n = 0
    for sp in specs:
        tr = sp["truth"]
        rel_index = sp["start"] + tr.peak_index - sp["skip"]
        sim = sp["sim"]
        if hand == "left":
            sim = ImuSamples(sim.time_s, sim.accel_g * np.array([1.0, -1.0, 1.0]),
                             sim.gyro_dps * np.array([-1.0, 1.0, -1.0]))
        throw_n += sp["end"] - sp["start"] + 1
        out.append(dict(index=sp["index"], start_s=float(time_s[sp["start"]]),
                        end_s=float(time_s[sp["end"]]), release_s=float(time_s[rel_index]),
                        peak_speed_mps=float(tr.peak_speed_mps), pre_swings=bool(sp["pre_swings"]),
                        button=sim))
    meta = dict(generator="moladis_bench.sessions.own", seed=seed, minutes=minutes, hand=hand,
                sensor=sensor, duration_s=float(time_s[-1]))
    return OwnSession(samples=samples, throws=out, non_throw_s=(n - throw_n) * dt, meta=meta)
