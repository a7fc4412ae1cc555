"""The README's table for torque_chain: measured ranges over seeds, as the caller would see them.

cd server && python -m moladis.kinematics.generators.torque_chain_report [first_seed last_seed]

Speed by central differences, specific force from second differences, body rate from the angle
of R[k-1]^T R[k+1], the high-frequency share from an FFT of the second differences over the
moving part (0.8 s from either end, mean removed); generation time is wall clock on this machine.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from . import torque_chain
from .base import GRAVITY_MPS2

GRID_S = np.arange(0.0, 6.0 + 1e-9, 1.0 / (476.0 * 8))
COLUMNS = {  # key: (header, format)
    "err": ("peak speed error %", "{:+.2f}"), "clip": ("> 16 g s", "{:.2f}"),
    "g": ("peak g", "{:.0f}"), "ang": ("release angle deg", "{:.1f}"),
    "h": ("release height m", "{:.2f}"), "low": ("low point m", "{:.2f}"),
    "w": ("max rate dps", "{:.0f}"), "hf": ("energy > 50 Hz", "{:.0e}"),
    "mid": ("mid-turn speed m/s", "{:.1f}"), "turn": ("trunk turn deg", "{:.0f}"),
    "sec": ("generation s", "{:.2f}"),
}


def measure(m, speed_mps: float, seconds: float) -> dict[str, float]:
    t, p = m.time_s, m.hand_position_m
    dt = float(t[1] - t[0])
    v = np.linalg.norm(np.gradient(p, dt, axis=0), axis=1)
    accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / dt**2
    force_g = np.linalg.norm(accel + [0.0, 0.0, GRAVITY_MPS2], axis=1) / GRAVITY_MPS2
    i = int(np.argmin(np.abs(t - m.release_time_s)))
    vel = (p[i + 1] - p[i - 1]) / (2 * dt)
    r = m.sensor_to_world
    cos_angle = (np.einsum("nji,nji->n", r[:-2], r[2:]) - 1) / 2
    rate = np.degrees(np.arccos(np.clip(cos_angle, -1, 1)) / (2 * dt))
    moving = (t[1:-1] > 0.8) & (t[1:-1] < t[-1] - 0.8)
    a = accel[moving] - accel[moving].mean(axis=0)
    power = (np.abs(np.fft.rfft(a, axis=0)) ** 2).sum(axis=1)
    freq = np.fft.rfftfreq(len(a), dt)
    back = (t > m.release_time_s - 0.6) & (t < m.release_time_s)
    mid_s = 0.5 * (m.params["t_windup_s"] + m.params["t_release_s"])
    return {
        "err": 100 * (v.max() / speed_mps - 1), "clip": (force_g > 16.0).sum() * dt,
        "g": force_g.max(), "ang": float(np.degrees(np.arctan2(vel[2], np.hypot(vel[0], vel[1])))),
        "h": p[i, 2], "low": p[back, 2].min(), "w": rate.max(),
        "hf": power[freq > 50.0].sum() / power.sum(),
        "mid": float(np.mean(v[np.abs(t - mid_s) < 0.1])), "turn": m.params["trunk_turn_deg"],
        "sec": seconds,
    }


def table(seeds=range(10), speeds_mps=(14.0, 20.0, 25.0)) -> str:
    rows = ["| target m/s | " + " | ".join(h for h, _ in COLUMNS.values()) + " |",
            "|---|" + "---|" * len(COLUMNS)]
    for speed in speeds_mps:
        cols: dict[str, list[float]] = {k: [] for k in COLUMNS}
        for seed in seeds:
            start = time.perf_counter()
            m = torque_chain.motion(np.random.default_rng(seed), GRID_S, speed)
            for k, value in measure(m, speed, time.perf_counter() - start).items():
                cols[k].append(float(value))
        cells = [f"{COLUMNS[k][1].format(min(v))} .. {COLUMNS[k][1].format(max(v))}"
                 for k, v in cols.items()]
        rows.append(f"| {speed:.0f} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


if __name__ == "__main__":
    first, last = (int(a) for a in sys.argv[1:3]) if len(sys.argv) > 2 else (0, 9)
    print(table(range(first, last + 1)))
