"""Value types shared by the simulator, the pipelines and the CSV readers."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

PIPELINE_VERSION = "moladis-1.11"
STANDARD_GRAVITY_MPS2 = 9.80665

# User-visible quality flags. The codes are stable API (the web and the database store them);
# the sentences are what a coach reads. `{clipped_ms}` is filled in by `flag_message`.
FLAG_MESSAGES: dict[str, str] = {
    "accel_clipped": "accelerometer clipped for {clipped_ms:.0f} ms: the pull of the turn went past what the sensor reads, so the speed in that stretch is estimated and shown as a range",
    "clip_fit_poor": "the clipped stretch could not be reconstructed reliably: throws of quite different speeds give this same recording — trust the speed range, not the single number",
    "gyro_over_range": "gyroscope went over range — orientation and speed are unreliable",
    "no_still_start": "no still period at the start — hold the device still for 1 s before the throw",
    "no_still_end": "no still period at the end — velocity drift could not be removed",
    "mag_disturbed": "magnetic field disturbed — heading taken from the gyroscope only",
    "capture_too_short": "capture is too short to analyse",
    "duplicate_samples": "the recorder repeated some rows exactly — the repeats were dropped",
    "highg_misaligned": "the high-g add-on moved on its mounting during the capture — its samples were not used",
}


def flag_message(code: str, *, clipped_ms: float = 0.0) -> str:
    return FLAG_MESSAGES[code].format(clipped_ms=clipped_ms)


@dataclass
class ImuSamples:
    """One capture in calibrated units, in one right-handed sensor frame."""

    time_s: np.ndarray  # (N,)
    accel_g: np.ndarray  # (N, 3) specific force
    gyro_dps: np.ndarray  # (N, 3)
    mag_uT: np.ndarray | None = None  # (N, 3) or None
    duplicates_dropped: int = 0  # exact repeated rows the reader dropped
    highg_g: np.ndarray | None = None  # (N, 3) second accelerometer, IMU frame, g

    def __post_init__(self) -> None:
        self.time_s = np.asarray(self.time_s, dtype=float)
        self.accel_g = np.asarray(self.accel_g, dtype=float).reshape(-1, 3)
        self.gyro_dps = np.asarray(self.gyro_dps, dtype=float).reshape(-1, 3)
        if self.mag_uT is not None:
            self.mag_uT = np.asarray(self.mag_uT, dtype=float).reshape(-1, 3)
        if self.highg_g is not None:
            self.highg_g = np.asarray(self.highg_g, dtype=float).reshape(-1, 3)
        n = len(self.time_s)
        shapes_ok = len(self.accel_g) == n and len(self.gyro_dps) == n
        if self.mag_uT is not None:
            shapes_ok = shapes_ok and len(self.mag_uT) == n
        if not shapes_ok:
            raise ValueError("time, accelerometer, gyroscope and magnetometer lengths differ")
        if self.highg_g is not None and len(self.highg_g) != n:
            raise ValueError(f"high-g accelerometer has {len(self.highg_g)} samples, expected {n} "
                             "(one per IMU sample, same timestamps)")

    def __len__(self) -> int:
        return len(self.time_s)


@dataclass(frozen=True)
class Calibration:
    """Applied before anything else: corrected = slope * (raw - offset); mag = soft @ (raw - hard)."""

    accel_offset_g: tuple[float, float, float] = (0.0, 0.0, 0.0)
    accel_slope: tuple[float, float, float] = (1.0, 1.0, 1.0)
    gyro_offset_dps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_slope: tuple[float, float, float] = (1.0, 1.0, 1.0)
    mag_hard_iron_uT: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mag_soft_iron: tuple[tuple[float, float, float], ...] = (
        (1.0, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (0.0, 0.0, 1.0),
    )

    def apply(self, samples: ImuSamples) -> ImuSamples:
        accel = (samples.accel_g - np.asarray(self.accel_offset_g)) * np.asarray(self.accel_slope)
        gyro = (samples.gyro_dps - np.asarray(self.gyro_offset_dps)) * np.asarray(self.gyro_slope)
        mag = None
        if samples.mag_uT is not None:
            soft = np.asarray(self.mag_soft_iron, dtype=float)
            mag = (samples.mag_uT - np.asarray(self.mag_hard_iron_uT)) @ soft.T
        # The high-g part has its own offsets, estimated by the pipeline's alignment (highg.py).
        return ImuSamples(samples.time_s, accel, gyro, mag, samples.duplicates_dropped, samples.highg_g)


@dataclass
class KinematicsResult:
    time_s: np.ndarray
    position_m: np.ndarray  # (N, 3) earth frame, z up, starts at the origin
    velocity_mps: np.ndarray  # (N, 3)
    speed_mps: np.ndarray  # (N,)
    peak_speed_mps: float
    peak_time_s: float
    release_height_m: float  # above the start position
    release_angle_deg: float  # of the velocity to the horizontal, positive upwards
    clipped_ms: float
    flags: list[str] = field(default_factory=list)
    method: str = "moladis"
    peak_index: int = 0
    quaternion_wxyz: np.ndarray | None = None  # (N, 4) body -> earth, for diagnostics and views
    # Where the true peak may lie (interval.py); = peak -+ sensor noise when nothing clipped.
    peak_speed_low_mps: float = float("nan")
    peak_speed_high_mps: float = float("nan")
    peak_speed_reconstructed: bool = False  # clipped samples were replaced by a fitted model
    # "highg": the add-on measured where the IMU clipped; "imu": the IMU alone (or nothing clipped).
    accel_source: str = "imu"
    highg_residual_g: float | None = None  # the add-on's alignment residual, RMS g (None: no add-on)
    clipped_axes: int = 0  # accelerometer axes the IMU clipped on (the interval's class)
    highg_fused: bool = False  # the add-on's samples were used (the interval's class)
    # The pipeline's own (low, high) before the class calibration (interval_calibration.py).
    own_interval_mps: tuple[float, float] | None = None
    # The rest of the interval's class (interval_calibration.interval_ends): "closed" (a still
    # closes the capture), "short_open" / "long_open" (none; the peak within / beyond
    # SHORT_OPEN_MAX_S of the anchoring still, `anchor_to_peak_s`).
    interval_ends: str = "closed"
    anchor_to_peak_s: float = float("nan")
    # The reconstruction strategy that gave the number (policy.py): highg_fusion, smooth_refit,
    # constrained_fit, lever_arm_fit, or none (nothing was modelled). Diagnostics, not stored.
    number_from: str = "none"

    def __post_init__(self) -> None:
        # A method without an interval (the thesis chain) reports a zero-width one, never NaN.
        if not math.isfinite(self.peak_speed_low_mps):
            self.peak_speed_low_mps = self.peak_speed_mps
        if not math.isfinite(self.peak_speed_high_mps):
            self.peak_speed_high_mps = self.peak_speed_mps

    def summary(self) -> dict:
        """The JSON object printed by `moladis process`."""
        return {
            "pipeline_version": PIPELINE_VERSION,
            "method": self.method,
            "samples": int(len(self.time_s)),
            "duration_s": round(float(self.time_s[-1] - self.time_s[0]), 6) if len(self.time_s) else 0.0,
            "peak_speed_mps": round(self.peak_speed_mps, 4),
            "peak_speed_low_mps": round(self.peak_speed_low_mps, 4),
            "peak_speed_high_mps": round(self.peak_speed_high_mps, 4),
            "peak_speed_reconstructed": bool(self.peak_speed_reconstructed),
            "peak_time_s": round(self.peak_time_s, 6),
            "release_height_m": round(self.release_height_m, 4),
            "release_angle_deg": round(self.release_angle_deg, 3),
            "release_position_m": [round(float(x), 4) for x in self.position_m[self.peak_index]],
            "clipped_ms": round(self.clipped_ms, 3),
            "accel_source": self.accel_source,
            **({} if self.highg_residual_g is None else {"highg_residual_g": round(self.highg_residual_g, 4)}),
            "flags": list(self.flags),
            "messages": [flag_message(code, clipped_ms=self.clipped_ms) for code in self.flags],
        }


@dataclass
class Truth:
    """Ground truth of a simulated throw, at the true sample instants."""

    time_s: np.ndarray
    position_m: np.ndarray  # (N, 3) relative to the start, z up
    velocity_mps: np.ndarray
    speed_mps: np.ndarray
    peak_speed_mps: float
    peak_time_s: float
    peak_index: int
    release_position_m: np.ndarray  # (3,)
    release_height_m: float
    release_angle_deg: float
    clipped_ms: float  # how long at least one accelerometer axis was saturated
    quaternion_wxyz: np.ndarray  # (N, 4) body -> earth
    params: dict = field(default_factory=dict)
