"""The high-g add-on's samples (SPEC 4.5) between the wire and the pipeline.

`add_highg` puts a second accelerometer's readings into a session (spec_version 2);
`highg_on_imu_times` turns a decoded session's high-g counts into g, rotates them into the IMU's
sensor frame by the header's mounting rotation and resamples them linearly to the IMU's sample
times, which is the form `ImuSamples.highg_g` takes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import FrameError
from .model import HIGHG_PARTS, IDENTITY_PPM, HighGHeader, Session

# Datasheet sensitivities per 16-bit count. ADXL375: 49 mg/LSB. H3LIS331DL: 12-bit data
# left-justified in 16 bits, 49/98/195 mg per digit at +-100/200/400 g, so a 16-bit count is 1/16 of that.
HIGHG_SCALES: dict[str, dict[int, int]] = {
    "ADXL375": {200: 49000000},
    "H3LIS331DL": {100: 3062500, 200: 6125000, 400: 12187500},
}
HIGHG_PER_FRAME = 240  # the firmware's framing: 1449 bytes per frame, 12 of them overhead


def add_highg(session: Session, highg_g: Any, highg_time_s: Any, *, part: str = "ADXL375", range_g: int = 200,
              odr_mhz: int = 800000, rotation_ppm: tuple[int, ...] = IDENTITY_PPM,
              per_frame: int = HIGHG_PER_FRAME, imu_t0_s: float = 0.0) -> Session:
    """Make `session` a spec_version 2 session carrying `highg_g` ((M, 3) g in the add-on's own axes).

    `highg_time_s` are the add-on's sample times on the IMU's clock; `imu_t0_s` is the time of raw
    sample 0, so a frame's t_first_us is its first sample's time after it. The wire keeps one time
    per frame (SPEC 4.5): the samples inside a frame are taken as 1/odr apart.
    """
    if part not in HIGHG_PARTS or range_g not in HIGHG_SCALES[part]:
        raise FrameError("value_out_of_range", 0,
                         f"high-g part and range: need one of {HIGHG_SCALES}, got {part!r} at {range_g} g")
    values = np.asarray(highg_g, dtype=np.float64).reshape(-1, 3)
    times = np.asarray(highg_time_s, dtype=np.float64).reshape(-1)
    if len(values) < 1 or len(times) != len(values):
        raise FrameError("value_out_of_range", 0,
                         f"high-g samples: need >= 1 sample and one time each, got {len(values)} and {len(times)}")
    if not np.all(np.isfinite(values)) or not np.all(np.isfinite(times)):
        raise FrameError("value_out_of_range", 0, "high-g samples: need finite values, got NaN or infinity")
    scale_ng = HIGHG_SCALES[part][range_g]
    # The part saturates at its full scale, as the IMU's counts do in capture_log_from_imu.
    counts = np.clip(np.rint(values / (scale_ng * 1e-9)), -32768, 32767).astype(np.int64)
    starts = np.rint((times[::per_frame] - imu_t0_s) * 1e6).astype(np.int64)
    session.header.spec_version = 2
    session.header.highg = HighGHeader(part=part, per_frame=per_frame, range_g=range_g, scale_ng=scale_ng,
                                       odr_mhz=odr_mhz, sample_count=len(counts), rotation_ppm=tuple(rotation_ppm))
    session.highg = [tuple(int(v) for v in row) for row in counts]
    session.highg_frame_t_us = [int(t) for t in starts]
    return session


def highg_times_s(session: Session) -> np.ndarray:
    """Each high-g sample's time in seconds after raw sample 0: frame start + k / odr."""
    g = session.header.highg
    assert g is not None
    k = np.arange(len(session.highg))
    frame = k // g.per_frame
    starts_us = np.asarray(session.highg_frame_t_us, dtype=np.float64)
    return (starts_us[frame] + (k - frame * g.per_frame) * (1e9 / g.odr_mhz)) * 1e-6


def highg_on_imu_times(session: Session, imu_time_s: np.ndarray) -> np.ndarray | None:
    """(N, 3) high-g specific force in g, IMU sensor frame, at `imu_time_s` (seconds after raw sample 0).

    Linear interpolation. Outside the add-on's samples (the firmware keeps a window of them around
    the IMU's clipping, firmware/lib/core/src/moladis/core/highg.h) the rows are NaN, not the
    nearest sample held: a held value is no measurement, and the pipeline's alignment would fit
    it as one (kinematics/highg.py fuses only the rows the add-on recorded). Within one high-g
    period of either end the nearest sample is held (both parts start in the same loop).
    None for a session without the add-on.
    """
    g = session.header.highg
    if g is None:
        return None
    counts = np.asarray(session.highg, dtype=np.float64).reshape(-1, 3)
    rotation = np.asarray(g.rotation_ppm, dtype=np.float64).reshape(3, 3) * 1e-6
    in_imu_axes = (counts * (g.scale_ng * 1e-9)) @ rotation.T
    t = highg_times_s(session)
    order = np.argsort(t, kind="stable")  # frame times come from the device: do not trust their order
    t, in_imu_axes = t[order], in_imu_axes[order]
    out = np.column_stack([np.interp(imu_time_s, t, in_imu_axes[:, k]) for k in range(3)])
    period_s = 1e3 / g.odr_mhz
    outside = (imu_time_s < t[0] - period_s) | (imu_time_s > t[-1] + period_s) if len(t) else np.ones(len(out), bool)
    out[outside] = np.nan
    return out
