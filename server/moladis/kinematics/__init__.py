"""Kinematics: IMU capture -> hand trajectory, release speed, height and angle, quality flags.

Public API (used by the server and the firmware cross-check):
    process_imu, simulate_throw, read_capture_csv, write_capture_csv, write_trajectory_csv,
    ImuSamples, KinematicsResult, Truth, Calibration, SENSOR_MODELS, FLAG_MESSAGES,
    PIPELINE_VERSION, CaptureCsvError.
The algorithm is specified for porting in ALGORITHM.md next to this file.
"""

from __future__ import annotations

from .capture_csv import CaptureCsvError, read_capture_csv, write_capture_csv, write_trajectory_csv
from .sensors import DEFAULT_SENSOR, SENSOR_MODELS, SensorModel
from .simulator import simulate_throw
from .types import (
    FLAG_MESSAGES,
    PIPELINE_VERSION,
    Calibration,
    ImuSamples,
    KinematicsResult,
    Truth,
    flag_message,
)

METHODS = ("moladis", "thesis")


def process_imu(
    samples: ImuSamples,
    *,
    accel_range_g: float = 16.0,
    gyro_range_dps: float = 2000.0,
    method: str = "moladis",
    calibration: Calibration | None = None,
    highg_range_g: float = 200.0,
) -> KinematicsResult:
    """Trajectory and release metrics of one capture (calibrated units unless `calibration`)."""
    if calibration is not None:
        samples = calibration.apply(samples)
    if len(samples) < 16:
        raise ValueError(f"capture too short: need at least 16 samples, got {len(samples)}")
    if method == "moladis":
        from .pipeline import process_moladis

        return process_moladis(samples, accel_range_g=accel_range_g, gyro_range_dps=gyro_range_dps,
                               highg_range_g=highg_range_g)
    if method == "thesis":
        from .thesis import process_thesis

        return process_thesis(samples)
    raise ValueError(f"unknown method {method!r}: expected one of {', '.join(METHODS)}")


__all__ = [
    "CaptureCsvError", "Calibration", "DEFAULT_SENSOR", "FLAG_MESSAGES", "ImuSamples",
    "KinematicsResult", "METHODS", "PIPELINE_VERSION", "SENSOR_MODELS", "SensorModel", "Truth",
    "flag_message", "process_imu", "read_capture_csv", "simulate_throw", "write_capture_csv",
    "write_trajectory_csv",
]
