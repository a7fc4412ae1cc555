"""x-io Fusion AHRS as an orientation for `process_moladis(orientation=...)`: the alternative
the accuracy benchmark measures the pipeline's own smoother against (ablation rows, x-io walks).
Only the bench needs imufusion."""

from __future__ import annotations

import numpy as np


def fusion_orientation(q0, gyro_dps, accel_g, dt_s, gyro_range_dps) -> np.ndarray:
    """x-io Fusion AHRS (gain 0.5, 10 degree acceleration rejection), started at q0.

    The alternative we measured against the smoother (bench/accuracy.md, ablation rows)."""
    import imufusion

    rate_hz = 1.0 / float(np.median(dt_s))
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(imufusion.AhrsSettings(
        sample_rate=rate_hz, convention=imufusion.CONVENTION_NWU, gain=0.5,
        gyroscope_range=gyro_range_dps, acceleration_rejection=10.0, magnetic_rejection=0.0,
        rejection_timeout=5.0 * rate_hz))
    ahrs.set_quaternion(np.asarray(q0, dtype=float))
    ahrs.skip_startup()
    out = np.empty((len(dt_s), 4))
    out[0] = q0
    for k in range(1, len(dt_s)):
        ahrs.set_sample_period(float(dt_s[k]))
        ahrs.update_no_magnetometer(gyro_dps[k].copy(), accel_g[k].copy())
        out[k] = ahrs.get_quaternion()
    return out
