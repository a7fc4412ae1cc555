"""The real-data check: x-io's foot-mounted walks, which end where they started."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .fusion import fusion_orientation
from moladis.kinematics.pipeline import MIN_STILL_START_S, process_moladis
from moladis.kinematics.stationary import EarthStillSettings, StationarySettings
from moladis.kinematics.types import ImuSamples

XIO_PUBLISHED_M = {"short_walk": 0.082, "long_walk": 0.421}
# Issue 22 dropped the published figures as targets (x-io's own script gives 0.730 m on the short
# walk with today's imufusion): the walks are regression guards at the reported configuration's
# figures when the target was dropped (0.168 / 0.133 m), plus 5 mm for float-level noise.
WALK_GUARD_M = {"short_walk": 0.168 + 0.005, "long_walk": 0.133 + 0.005}

# A foot in stance still rolls (up to ~45 dps at heel-off) and a stance lasts only 0.2-0.3 s;
# these are the only settings that differ from a throw. Margins are x-io's (0.1 s each side).
WALK_STATIONARY = StationarySettings(
    gyro_threshold_dps=45.0, accel_threshold_g=0.05, smooth_s=0.02,
    margin_before_s=0.1, margin_after_s=0.1, min_still_s=0.05,
)


@dataclass(frozen=True)
class WalkSettings:
    """A parameter set for the same machinery on a foot (throws use the defaults)."""

    label: str
    stationary: StationarySettings = WALK_STATIONARY  # opening still; ZUPTs too unless zupt_still
    orientation: object = "smoother"  # or fusion.fusion_orientation (x-io Fusion AHRS)
    zupt_still: EarthStillSettings | None = None
    level_min_still_s: float = 0.0  # smoother re-levels only at still runs this long


# Why a foot stance is not used to re-level: the sensor sits on a foot that rolls at 20-40 dps
# through a 0.15-0.3 s stance and is still decelerating or already lifting, so the mean specific
# force there is off vertical by ~0.5-1 degree, the same way at every stride; re-levelling at each
# stance turns that into a steady climb (~1.6 cm per 1.5 m stride). The gyroscope drifts far less
# over a minute. So only still runs as long as the opening still we trust (0.3 s, the pipeline's
# MIN_STILL_START_S: standing, not a stance) re-level; every stance still gets its ZUPT.
WALK_SETTINGS = WalkSettings(
    "moladis: foot thresholds, re-level only when standing (>= 0.3 s)",
    level_min_still_s=MIN_STILL_START_S,
)
# The previous walk configuration: re-levels at every stance (as a throw does at its stills).
WALK_SETTINGS_EVERY_STANCE = WalkSettings("moladis: foot thresholds, re-level at every stance")
# x-io's reference choices inside our machinery: Fusion AHRS (gain 0.5, 10 deg rejection) for
# orientation, and ZUPTs where |earth acceleration| <= 3 m/s^2, margins 0.1 s.
WALK_SETTINGS_XIO_RULES = WalkSettings(
    "moladis: x-io's still rule + Fusion orientation", orientation=fusion_orientation,
    zupt_still=EarthStillSettings(accel_threshold_mps2=3.0, margin_before_s=0.1, margin_after_s=0.1),
)
WALK_CONFIGS = (WALK_SETTINGS, WALK_SETTINGS_EVERY_STANCE, WALK_SETTINGS_XIO_RULES)


def default_walk_dir() -> Path:
    # A copy (MIT, with its licence) ships in bench/data so a bare clone can run the tests;
    # the workplace's ../shared/data/xio-gait is the same two files.
    repo = Path(__file__).resolve().parents[2]
    shipped = repo / "bench" / "data" / "xio-gait"
    return shipped if shipped.is_dir() else repo.parent / "shared" / "data" / "xio-gait"


def read_xio_csv(path: Path, *, keep_duplicates: bool = False) -> ImuSamples:
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    # The recorder repeats rows exactly (205 in the short walk): dropped, as read_capture_csv does
    # (x-io's own script reads them all: keep_duplicates, for its re-run column).
    keep = np.concatenate(([True], np.any(data[1:] != data[:-1], axis=1) | keep_duplicates))
    data = data[keep]
    return ImuSamples(data[:, 0], data[:, 4:7], data[:, 1:4], None, int(np.count_nonzero(~keep)))


@dataclass
class WalkResult:
    name: str
    config: str
    samples: int
    duration_s: float
    path_length_m: float
    final_error_m: float
    final_horizontal_m: float
    final_vertical_m: float  # signed
    published_m: float
    xio_rerun_m: float  # x-io's Gait-Tracking script re-run here with the installed imufusion


def run_walk(path: Path, settings: WalkSettings = WALK_SETTINGS, xio_rerun_m: float | None = None) -> WalkResult:
    samples = read_xio_csv(path)
    result = process_moladis(
        samples, accel_range_g=16.0, gyro_range_dps=2000.0, stationary=settings.stationary,
        orientation=settings.orientation, zupt_still=settings.zupt_still,
        level_min_still_s=settings.level_min_still_s,
    )
    steps = np.diff(result.position_m[:, :2], axis=0)
    return WalkResult(
        name=path.stem,
        config=settings.label,
        samples=len(samples),
        duration_s=float(samples.time_s[-1] - samples.time_s[0]),
        path_length_m=float(np.sum(np.linalg.norm(steps, axis=1))),
        final_error_m=float(np.linalg.norm(result.position_m[-1])),
        final_horizontal_m=float(np.linalg.norm(result.position_m[-1, :2])),
        final_vertical_m=float(result.position_m[-1, 2]),
        published_m=XIO_PUBLISHED_M.get(path.stem, float("nan")),
        xio_rerun_m=(xio_gait_tracking(read_xio_csv(path, keep_duplicates=True)) if xio_rerun_m is None
                     else xio_rerun_m),
    )


def xio_gait_tracking(samples: ImuSamples, sample_rate_hz: float = 400.0) -> float:
    """Final error of x-io's Gait-Tracking process.py, ported to imufusion 1.3's API.

    Fusion AHRS (NWU, gain 0.5, 2000 dps, acceleration rejection 10 deg, rejection timeout 5 s)
    with gyro bias tracking; moving where |earth acceleration| > 3 m/s^2, widened by 0.1 s on
    both sides; rectangle integration, linear drift removal per moving period. Context only:
    the published 82 mm / 421 mm came from imufusion 1.0.9 (the original script with that
    version, run in a scratch environment, gives exactly those; with 1.3.3 it does not).
    """
    import imufusion

    t = samples.time_s
    n = len(t)
    dt = np.diff(t, prepend=t[0])
    bias = imufusion.Bias()
    bias.set_settings(imufusion.BiasSettings(sample_rate=sample_rate_hz))
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(imufusion.AhrsSettings(
        sample_rate=sample_rate_hz, convention=imufusion.CONVENTION_NWU, gain=0.5,
        gyroscope_range=2000.0, acceleration_rejection=10.0, magnetic_rejection=0.0,
        rejection_timeout=5.0 * sample_rate_hz))
    accel = np.empty((n, 3))
    for i in range(n):
        gyro = bias.update(samples.gyro_dps[i].copy())
        ahrs.set_sample_period(dt[i] if dt[i] > 0 else 1.0 / sample_rate_hz)
        ahrs.update_no_magnetometer(gyro, samples.accel_g[i].copy())
        accel[i] = 9.81 * ahrs.get_earth_acceleration()
    raw = np.linalg.norm(accel, axis=1) > 3.0
    margin = int(0.1 * sample_rate_hz)
    moving = raw.copy()
    for i in range(n - margin):
        moving[i] = raw[i : i + margin].any()
    lead = moving.copy()
    for i in range(n - 1, margin, -1):
        moving[i] = lead[i - margin : i].any()
    velocity = np.zeros((n, 3))
    for i in range(1, n):
        if moving[i]:
            velocity[i] = velocity[i - 1] + dt[i] * accel[i]
    edges = np.diff(moving.astype(np.int8))
    starts = list(np.flatnonzero(edges == 1) + 1)
    stops = list(np.flatnonzero(edges == -1))
    if moving[0]:
        starts.insert(0, 0)
    if moving[-1]:
        stops.append(n - 1)
    for a, b in zip(starts, stops):
        if b > a:
            frac = (t[a : b + 1] - t[a]) / (t[b] - t[a])
            velocity[a : b + 1] -= velocity[a] + frac[:, None] * (velocity[b] - velocity[a])
    position = np.cumsum(dt[:, None] * velocity, axis=0)
    return float(np.linalg.norm(position[-1]))

