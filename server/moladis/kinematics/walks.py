"""The real-data check: x-io's foot-mounted walks, which end where they started."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .pipeline import process_moladis
from .stationary import StationarySettings
from .types import ImuSamples

XIO_PUBLISHED_M = {"short_walk": 0.082, "long_walk": 0.421}

# A foot in stance still rolls a little and the NGIMU is noisier than a wrist at rest; these are
# the only settings that differ from a throw (x-io's own detector is a 3 m/s^2 threshold).
WALK_STATIONARY = StationarySettings(
    gyro_threshold_dps=60.0, accel_threshold_g=0.15, smooth_s=0.02,
    margin_before_s=0.1, margin_after_s=0.2, min_still_s=0.05,
)


def default_walk_dir() -> Path:
    # server/moladis/kinematics -> repo root -> ../shared/data/xio-gait
    return Path(__file__).resolve().parents[3].parent / "shared" / "data" / "xio-gait"


def read_xio_csv(path: Path) -> ImuSamples:
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return ImuSamples(data[:, 0], data[:, 4:7], data[:, 1:4], None)


@dataclass
class WalkResult:
    name: str
    samples: int
    duration_s: float
    path_length_m: float
    final_error_m: float
    published_m: float


def run_walk(path: Path, settings: StationarySettings = WALK_STATIONARY) -> WalkResult:
    samples = read_xio_csv(path)
    result = process_moladis(samples, accel_range_g=16.0, gyro_range_dps=2000.0, stationary=settings)
    steps = np.diff(result.position_m[:, :2], axis=0)
    return WalkResult(
        name=path.stem,
        samples=len(samples),
        duration_s=float(samples.time_s[-1] - samples.time_s[0]),
        path_length_m=float(np.sum(np.linalg.norm(steps, axis=1))),
        final_error_m=float(np.linalg.norm(result.position_m[-1])),
        published_m=XIO_PUBLISHED_M.get(path.stem, float("nan")),
    )
