"""A Python port of the gyroscope bias the device tracks through a session (firmware
lib/core/src/continuous.cpp StillBias), for bench_peak_parity only: what a detected window could
take from it. Not cross-checked against the device (the product does not use it).

Still = every axis's rate, minus the current bias, within `still_rate_dps` and |accel| within
`still_accel_g` of 1 g; after `still_seconds` of it in a row, every still sample moves the bias
by `gain` toward the sample (a low-pass, as x-io Fusion's FusionOffset), in float32 as on the
device.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StillBiasSettings:
    still_rate_dps: float = 3.0
    still_accel_g: float = 0.1
    still_seconds: float = 1.0
    gain: float = 1.0 / 128.0


DEFAULT_STILL_BIAS = StillBiasSettings()


def tracked_bias_counts(gyro_counts: np.ndarray, accel_counts: np.ndarray, *, gyro_dps_per_count: float,
                        accel_g_per_count: float, odr_hz: float, at: list[int],
                        settings: StillBiasSettings = DEFAULT_STILL_BIAS) -> list[np.ndarray]:
    """The tracker's bias (3, counts) just after sample `at[k]` for each k (`at` ascending)."""
    f32 = np.float32
    dps, gpc = f32(gyro_dps_per_count), f32(accel_g_per_count)
    rate, acc_tol, gain = f32(settings.still_rate_dps), f32(settings.still_accel_g), f32(settings.gain)
    needed = int(settings.still_seconds * odr_hz + 0.5)
    g = np.asarray(gyro_counts, dtype=np.float32)
    a = np.asarray(accel_counts, dtype=np.float32) * gpc
    # |accel| - 1 g per sample does not depend on the bias: computed at once, in float32.
    a_ok = (np.abs(np.sqrt((a * a).sum(axis=1, dtype=np.float32)) - f32(1.0)) <= acc_tol).tolist()
    gl = g.tolist()
    b0 = b1 = b2 = f32(0.0)
    run = 0
    out: list[np.ndarray] = []
    k = 0
    want = list(at)
    for i in range(len(gl) if not want else want[-1] + 1):
        x0, x1, x2 = gl[i]
        calm = (a_ok[i] and abs((f32(x0) - b0) * dps) <= rate and abs((f32(x1) - b1) * dps) <= rate
                and abs((f32(x2) - b2) * dps) <= rate)
        if not calm:
            run = 0
        else:
            if run < needed:
                run += 1
            if run >= needed:
                b0 = b0 + gain * (f32(x0) - b0)
                b1 = b1 + gain * (f32(x1) - b1)
                b2 = b2 + gain * (f32(x2) - b2)
        while k < len(want) and want[k] == i:
            out.append(np.array([b0, b1, b2], dtype=np.float64))
            k += 1
    return out


__all__ = ["DEFAULT_STILL_BIAS", "StillBiasSettings", "tracked_bias_counts"]
