"""Per-sample features of the stream, vectorised, in exact integer arithmetic on the sensor's
counts; each is a causal quantity the streaming port computes sample by sample (still flags with
a 0.1 s lookahead, which the port gets by deciding 48 samples late).

Why integers: the port runs on a Cortex-M4F, whose FPU is single precision, so double features
cost it ~7,500 instructions a sample in software (bench/device-latency.md, round 5), and float
features would round differently from this reference near a threshold, moving a window by a
sample. In counts every feature is a sum of products of int16s and every threshold a count
computed once from the settings, so both sides decide on exactly the same samples:
  - |w| > still_gyro_dps   <=>  gx^2 + gy^2 + gz^2 > floor((still_gyro_dps / lsb)^2);
  - |f| in the still rule  is  round(sqrt(ax^2 + ay^2 + az^2)), an exact integer square root,
    summed over the trailing still_smooth_n samples and compared with floor/ceil of
    n (1 +- still_accel_g) / lsb;
  - the 0.2 s vector mean  is  the integer box sum B of the gyro counts: hot <=> |B|^2 >=
    ceil((hot_dps * turn_box_n / lsb)^2), and the same for core_peak_dps ("whip");
  - |f| >= core_accel_g    <=>  ax^2 + ay^2 + az^2 >= ceil((core_accel_g / lsb)^2) ("load").
The counts are the sensor's own on the device; here they are the CSV's values over the sensor's
scale, rounded to the nearest (ties to even) and saturated to int16, exactly as
`moladis-devsim` turns a capture CSV into counts (firmware/tools/capture_csv.cpp)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from moladis.frames.spec_constants import SENSOR_SCALES

from .settings import DetectSettings

# The sensor names of `moladis simulate` / `moladis-devsim --sensor` (core/sensor.cpp), with the
# spec's scale factors (SPEC 4.1, generated from spec.json).
DETECT_SENSORS: dict[str, tuple[str, int, int]] = {
    "lsm9ds1_16g": ("LSM9DS1", 16, 2000),
    "lsm9ds1_8g": ("LSM9DS1", 8, 2000),
    "bmi270": ("BMI270_BMM150", 16, 2000),
}
DEFAULT_SENSOR = "lsm9ds1_16g"


@dataclass(frozen=True)
class CountScales:
    accel_g_per_count: float
    gyro_dps_per_count: float


def sensor_scales(sensor: str) -> CountScales:
    if sensor not in DETECT_SENSORS:
        raise ValueError(f"sensor: expected one of {', '.join(DETECT_SENSORS)}, got {sensor!r}")
    model, accel_range_g, gyro_range_dps = DETECT_SENSORS[sensor]
    scales = SENSOR_SCALES[model]
    return CountScales(accel_g_per_count=scales["accel_scale_ng"][accel_range_g] * 1e-9,
                       gyro_dps_per_count=scales["gyro_scale_udps"][gyro_range_dps] * 1e-6)


@dataclass(frozen=True)
class Thresholds:
    """The settings in counts (detect.cpp's constructor computes the same numbers)."""

    still_gyro_sq: int  # |w|^2 above this is motion
    hot_sq: int  # |box sum|^2 at or above this is turning
    whip_sq: int  # ... and this is the delivery's rate (core_peak_dps)
    load_sq: int  # |f|^2 at or above this is a throw's load (core_accel_g)


def thresholds(s: DetectSettings, c: CountScales) -> Thresholds:
    w = s.still_gyro_dps / c.gyro_dps_per_count
    hot = s.hot_dps * s.turn_box_n / c.gyro_dps_per_count
    whip = s.core_peak_dps * s.turn_box_n / c.gyro_dps_per_count
    load = s.core_accel_g / c.accel_g_per_count
    return Thresholds(still_gyro_sq=math.floor(w * w), hot_sq=math.ceil(hot * hot),
                      whip_sq=math.ceil(whip * whip), load_sq=math.ceil(load * load))


def accel_sum_bounds(s: DetectSettings, c: CountScales, have: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A sum of `have` rounded |f| counts is motion above the first or below the second:
    the mean |f| more than still_accel_g from 1 g."""
    h = have.astype(np.float64)
    hi = np.floor(h * (1.0 + s.still_accel_g) / c.accel_g_per_count).astype(np.int64)
    lo = np.ceil(h * (1.0 - s.still_accel_g) / c.accel_g_per_count).astype(np.int64)
    return hi, lo


def to_counts(values: np.ndarray, per_count: float) -> np.ndarray:
    """As moladis-devsim converts a CSV column: nearbyint(value / scale), saturated to int16."""
    return np.clip(np.rint(np.asarray(values, dtype=np.float64) / per_count), -32768, 32767).astype(np.int64)


def round_sqrt(x: np.ndarray) -> np.ndarray:
    """round(sqrt(x)) for non-negative int64 x < 2**52, exactly: the integer square root r, plus
    one when x - r^2 > r (x > (r + 1/2)^2 - 1/4, i.e. sqrt(x) >= r + 1/2 cannot tie for integers)."""
    r = np.floor(np.sqrt(x.astype(np.float64))).astype(np.int64)
    r = np.where(r * r > x, r - 1, r)
    r = np.where((r + 1) * (r + 1) <= x, r + 1, r)
    return np.where(x - r * r > r, r + 1, r)


@dataclass
class Features:
    still: np.ndarray  # (N,) bool: no motion within [k - still_after_n, k + still_before_n]
    hot: np.ndarray  # (N,) bool: 0.2 s vector-averaged gyro magnitude >= hot_dps
    whip: np.ndarray  # (N,) bool: ... >= core_peak_dps
    load: np.ndarray  # (N,) bool: |f| >= core_accel_g
    turn_dps: np.ndarray  # (N,) that averaged magnitude (diagnostics; the decisions use counts)
    gyro_counts: np.ndarray  # (N, 3) int64: the counts (the machine sums them over each hot run)


def _trailing_sum(x: np.ndarray, n: int) -> np.ndarray:
    """sum of x[max(0, k - n + 1) .. k] along axis 0 (int64: exact)."""
    c = np.concatenate((np.zeros((1,) + x.shape[1:], dtype=np.int64), np.cumsum(x, axis=0)))
    k = np.arange(len(x))
    lo = np.maximum(0, k - n + 1)
    return c[k + 1] - c[lo]


def compute_features(accel_g: np.ndarray, gyro_dps: np.ndarray, s: DetectSettings,
                     sensor: str = DEFAULT_SENSOR) -> Features:
    c = sensor_scales(sensor)
    th = thresholds(s, c)
    a = to_counts(accel_g, c.accel_g_per_count)
    g = to_counts(gyro_dps, c.gyro_dps_per_count)
    n = len(a)
    gyro_sq = np.sum(g * g, axis=1)
    accel_sq = np.sum(a * a, axis=1)
    count = np.minimum(np.arange(n) + 1, s.still_smooth_n)
    accel_sum = _trailing_sum(round_sqrt(accel_sq), s.still_smooth_n)
    hi, lo = accel_sum_bounds(s, c, count)
    moving = (gyro_sq > th.still_gyro_sq) | (accel_sum > hi) | (accel_sum < lo)
    # still[k]: no moving sample in [k - after, k + before] (clipped to the stream).
    cm = np.concatenate(([0], np.cumsum(moving.astype(np.int64))))
    k = np.arange(n)
    lo_k = np.maximum(0, k - s.still_after_n)
    hi_k = np.minimum(n, k + s.still_before_n + 1)
    still = (cm[hi_k] - cm[lo_k]) == 0
    box = _trailing_sum(g, s.turn_box_n)
    turn_sq = np.sum(box * box, axis=1)
    return Features(still=still, hot=turn_sq >= th.hot_sq, whip=turn_sq >= th.whip_sq,
                    load=accel_sq >= th.load_sq, gyro_counts=g,
                    turn_dps=np.sqrt(turn_sq.astype(np.float64)) * c.gyro_dps_per_count / s.turn_box_n)


def whip_peak(gyro_dps: np.ndarray, first: int, last: int, s: DetectSettings, sensor: str = DEFAULT_SENSOR) -> int:
    """The sample in [first, last] (stream indices) of the highest 0.2 s vector-averaged turn rate:
    the largest |box sum|^2 of the gyro counts, the first on a tie (detect.cpp detectWhipPeak, the
    same integers). Its box reaches turn_box_n - 1 samples before `first`."""
    c = sensor_scales(sensor)
    lo = max(0, first - s.turn_box_n + 1)
    g = to_counts(gyro_dps[lo:last + 1], c.gyro_dps_per_count)
    box = _trailing_sum(g, s.turn_box_n)[first - lo:]  # the stream's own box sums from `first` on
    return first + int(np.argmax(np.sum(box * box, axis=1)))
