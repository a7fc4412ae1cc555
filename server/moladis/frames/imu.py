"""Between raw counts and calibrated physical units (SPEC 4.1), via numpy.

`session_to_imu` feeds the kinematics pipeline; `capture_log_from_imu` turns simulated or recorded
calibrated samples back into a capture log, as the named sensor would have quantised them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .errors import FrameError
from .model import Calibration, Session, SessionHeader, Transport
from .stream import CHUNK_BYTES_MAX, chunk_bytes_for_mtu, encode_capture_log
from .spec_constants import SENSOR_MAG
from .spec_constants import SENSOR_SCALES as GENERATED_SCALES

if TYPE_CHECKING:
    from moladis.kinematics import ImuSamples


@dataclass(frozen=True)
class SensorScales:
    """Per-LSB scale factors of one sensor model: full-scale range -> scale."""

    accel_ng: dict[int, int]  # accel_range_g -> nano-g per LSB
    gyro_udps: dict[int, int]  # gyro_range_dps -> micro-deg/s per LSB
    mag: tuple[int, int] | None  # (mag_range_uT, pico-tesla per LSB), None without magnetometer


# Datasheet sensitivities (BMI270 gyroscope: 16.4 LSB/dps at 2000 dps, not 2000/32768): the table is
# spec.json's sensor_scales (SPEC 4.1), generated into spec_constants.
SENSOR_SCALES: dict[str, SensorScales] = {
    name: SensorScales(dict(s["accel_scale_ng"]), dict(s["gyro_scale_udps"]),
                       SENSOR_MAG[name] if SENSOR_MAG[name][1] else None)
    for name, s in GENERATED_SCALES.items()
}


def raw_counts(session: Session):
    """(N, 7) or (N, 10) int64: dt_us, then the int16 counts, of `session.raw`. Straight from the
    wire bytes when the decoder kept them and raw is still what it decoded (frames.model.DecodedRaw);
    that array is made once and is read-only (copy it to change it)."""
    import numpy as np

    has_mag = session.header.has_mag
    cols = 10 if has_mag else 7
    decoded = session.decoded_raw
    if decoded is not None and decoded.has_mag == has_mag and decoded.holds(session.raw):
        if not decoded.counts:  # made once per decoded session, shared read-only
            wire = np.frombuffer(decoded.sample_bytes, dtype=np.dtype([("dt_us", "<u2"), ("counts", "<i2", (cols - 1,))]))
            out = np.empty((len(wire), cols), dtype=np.int64)
            out[:, 0] = wire["dt_us"]
            out[:, 1:] = wire["counts"]
            out.flags.writeable = False
            decoded.counts.append(out)
        return decoded.counts[0]
    return np.asarray(session.raw, dtype=np.int64).reshape(len(session.raw), cols)


def session_to_imu(session: Session) -> ImuSamples:
    """Calibrated samples of a decoded session: time_s from cumulative dt_us, accel_g, gyro_dps, mag_uT."""
    import numpy as np

    from moladis.kinematics import ImuSamples

    h = session.header
    c = h.calibration
    raw = raw_counts(session)
    time_s = np.cumsum(raw[:, 0]) * 1e-6
    accel_g = ((raw[:, 1:4] - np.asarray(c.accel_bias)) * (h.accel_scale_ng * 1e-9)
               * (1.0 + np.asarray(c.accel_gain_ppm) * 1e-6))
    gyro_dps = ((raw[:, 4:7] - np.asarray(c.gyro_bias)) * (h.gyro_scale_udps * 1e-6)
                * (1.0 + np.asarray(c.gyro_gain_ppm) * 1e-6))
    mag_uT = None
    if h.has_mag:
        soft = np.asarray(c.mag_soft_iron_ppm, dtype=np.float64).reshape(3, 3) * 1e-6
        mag_uT = ((raw[:, 7:10] - np.asarray(c.mag_hard_iron)) * (h.mag_scale_pT * 1e-6)) @ soft.T
    from .highg import highg_on_imu_times

    # The add-on's samples, rotated into this frame and resampled to these times (SPEC 4.5).
    highg_g = highg_on_imu_times(session, time_s - time_s[0]) if h.highg is not None else None
    return ImuSamples(time_s=time_s, accel_g=accel_g, gyro_dps=gyro_dps, mag_uT=mag_uT, highg_g=highg_g)


def _counts(values: Any, scale: float, n: int, what: str):
    import numpy as np

    arr = np.asarray(values, dtype=np.float64).reshape(n, 3)
    if not np.all(np.isfinite(arr)):
        raise FrameError("value_out_of_range", 0, f"{what}: need finite values, got NaN or infinity")
    # A real sensor saturates at its full scale, so clip rather than refuse.
    return np.clip(np.rint(arr / scale), -32768, 32767).astype(np.int64)


def capture_log_from_imu(
    samples: Any,
    *,
    sensor_model: str = "LSM9DS1",
    accel_range_g: int = 16,
    gyro_range_dps: int = 2000,
    mtu: int = 247,
    capture_id: int = 1,
    device_id: bytes = bytes(6),
    trajectory: Any = None,
    traj_stride: int = 0,
    start_unix_ms: int = 0,
    start_uptime_ms: int = 0,
    firmware: str = "1.0.0",
    odr_mhz: int | None = None,
    raw_per_frame: int | None = None,
    traj_per_frame: int | None = None,
    highg: dict | None = None,
) -> bytes:
    """A canonical capture log of calibrated `samples` (ImuSamples-like), quantised by the sensor.

    `trajectory`: rows of x, y, z (m), vx, vy, vz (m/s) and speed (m/s), one per `traj_stride` raw
    samples, or None. Per-frame counts default to 16 (11 with magnetometer) samples per frame.
    """
    import numpy as np

    if sensor_model not in SENSOR_SCALES:
        raise FrameError("value_out_of_range", 0, f"sensor_model: need one of {sorted(SENSOR_SCALES)}, got {sensor_model!r}")
    scales = SENSOR_SCALES[sensor_model]
    if accel_range_g not in scales.accel_ng or gyro_range_dps not in scales.gyro_udps:
        raise FrameError("value_out_of_range", 0,
                         f"{sensor_model} ranges: need accel {sorted(scales.accel_ng)} g and gyro "
                         f"{sorted(scales.gyro_udps)} dps, got {accel_range_g} g and {gyro_range_dps} dps")
    time_s = np.asarray(samples.time_s, dtype=np.float64)
    n = len(time_s)
    if n < 1:
        raise FrameError("value_out_of_range", 0, "capture: need at least 1 sample, got 0")
    # Round the cumulative time, not each step, so timing error never accumulates.
    t_us = np.rint((time_s - time_s[0]) * 1e6).astype(np.int64)
    dt_us = np.diff(t_us, prepend=t_us[0])
    if np.any(dt_us < 0) or np.any(dt_us > 0xFFFF):
        raise FrameError("value_out_of_range", 0,
                         f"sample steps: need 0..65535 us, got {int(dt_us.min())}..{int(dt_us.max())} us")
    accel_scale_ng = scales.accel_ng[accel_range_g]
    gyro_scale_udps = scales.gyro_udps[gyro_range_dps]
    columns = [dt_us[:, None], _counts(samples.accel_g, accel_scale_ng * 1e-9, n, "accel_g"),
               _counts(samples.gyro_dps, gyro_scale_udps * 1e-6, n, "gyro_dps")]
    mag = getattr(samples, "mag_uT", None)
    has_mag = mag is not None
    mag_range_ut = mag_scale_pt = 0
    if has_mag:
        if scales.mag is None:
            raise FrameError("value_out_of_range", 0, f"{sensor_model} has no magnetometer, got mag_uT samples")
        mag_range_ut, mag_scale_pt = scales.mag
        columns.append(_counts(mag, mag_scale_pt * 1e-6, n, "mag_uT"))
    raw = [tuple(int(v) for v in row) for row in np.hstack(columns)]
    if odr_mhz is None:
        duration_s = float(time_s[-1] - time_s[0])
        odr_mhz = int(round(1000.0 * (n - 1) / duration_s)) if n > 1 and duration_s > 0 else 476000

    chunk = chunk_bytes_for_mtu(mtu)
    # A frame of 16 samples (11 with magnetometer) fills one 242-byte notification; frames span
    # notifications at smaller MTUs, so the same framing serves every MTU.
    raw_fill = (CHUNK_BYTES_MAX - 8) // (20 if has_mag else 14)
    traj_fill = (CHUNK_BYTES_MAX - 8) // 14
    traj_rows: list[tuple[int, ...]] = []
    if traj_stride:
        if trajectory is None:
            raise FrameError("value_out_of_range", 0, f"traj_stride {traj_stride}: need trajectory rows, got None")
        t = np.asarray(trajectory, dtype=np.float64).reshape(-1, 7)
        if not np.all(np.isfinite(t)):
            raise FrameError("value_out_of_range", 0, "trajectory: need finite values, got NaN or infinity")
        mm = np.rint(t * 1000.0)
        mm[:, :6] = np.clip(mm[:, :6], -32768, 32767)
        mm[:, 6] = np.clip(mm[:, 6], 0, 65535)
        traj_rows = [tuple(int(v) for v in row) for row in mm.astype(np.int64)]
    header = SessionHeader(
        sensor_model=sensor_model, device_id=bytes(device_id).hex(), firmware=firmware, has_mag=has_mag,
        capture_id=capture_id, sample_count=n, odr_mhz=odr_mhz, accel_range_g=accel_range_g,
        gyro_range_dps=gyro_range_dps, mag_range_uT=mag_range_ut, accel_scale_ng=accel_scale_ng,
        gyro_scale_udps=gyro_scale_udps, mag_scale_pT=mag_scale_pt, start_unix_ms=start_unix_ms,
        start_uptime_ms=start_uptime_ms,
        raw_per_frame=raw_per_frame or raw_fill, traj_per_frame=traj_per_frame or traj_fill,
        traj_stride=traj_stride, calibration=Calibration(),
    )
    session = Session(header=header, raw=raw, trajectory=traj_rows, transport=Transport(chunk, 0))
    if highg is not None:
        # {"highg_g": (M, 3) g in the add-on's axes, "time_s": (M,) on this capture's clock, plus
        # add_highg's keyword arguments}: a spec_version 2 capture.
        from .highg import add_highg

        opts = dict(highg)
        add_highg(session, opts.pop("highg_g"), opts.pop("time_s"), imu_t0_s=float(time_s[0]), **opts)
    return encode_capture_log(session)
