"""Throw detection in a continuous stream: find each throw and cut it into a capture window
that the kinematics pipeline processes exactly as a button capture. README.md says how it was
designed and what it keys on; the C++ port is firmware/lib/core/src/detect.cpp.

Public API: detect_windows (the windows), detect_throws (windows + pipeline, swings dropped),
DetectSettings, DEFAULT_SETTINGS, DetectedThrow, Window.
"""

from __future__ import annotations

from dataclasses import dataclass

from moladis.kinematics import ImuSamples, KinematicsResult, process_imu
from moladis.kinematics.end_anchored import reverse_samples

from .features import DEFAULT_SENSOR, DETECT_SENSORS, compute_features, whip_peak
from .machine import DetectMachine, Window
from .settings import DEFAULT_SETTINGS, DetectSettings


@dataclass
class DetectedThrow:
    window: Window
    start_s: float
    end_s: float
    result: KinematicsResult  # of the window as processed (reversed: on the reversed clock)
    accepted: bool  # False: `accepts` says a swing (peak or interval's upper bound too low)
    release_index: int  # the sample of the peak, in the stream
    release_s: float

    def line(self) -> dict:
        """The JSON object `moladis detect` prints (and `moladis-devsim --continuous`)."""
        r = self.result
        return {
            "start_s": round(self.start_s, 6), "end_s": round(self.end_s, 6),
            "release_s": round(self.release_s, 6),
            "peak_speed_mps": round(r.peak_speed_mps, 4),
            "peak_speed_low_mps": round(r.peak_speed_low_mps, 4),
            "peak_speed_high_mps": round(r.peak_speed_high_mps, 4),
            "samples": self.window.end - self.window.start + 1,
            "reversed": self.window.reversed,
            "flags": list(r.flags),
        }


def detect_windows(samples: ImuSamples, settings: DetectSettings = DEFAULT_SETTINGS, *,
                   sensor: str = DEFAULT_SENSOR) -> list[Window]:
    """Capture windows (sample indices), in the order the streaming machine cuts them; the
    features are computed on `sensor`'s counts (features.py), as the device computes them."""
    f = compute_features(samples.accel_g, samples.gyro_dps, settings, sensor)
    machine = DetectMachine(settings)
    windows: list[Window] = []
    last = len(samples) - 1 - settings.still_before_n  # the last index whose still flag is known
    still, hot = f.still.tolist(), f.hot.tolist()
    whip, load = f.whip.tolist(), f.load.tolist()
    gyro = f.gyro_counts.tolist()
    step = machine.step
    for j in range(last + 1):
        w = step(j, still[j], hot[j], whip[j], load[j], gyro[j])
        if w is not None:
            windows.append(w)
    if last >= 0:
        w = machine.finish(last)
        if w is not None:
            windows.append(w)
    return windows


def window_samples(samples: ImuSamples, w: Window, *, reverse: bool = False) -> ImuSamples:
    """The window's samples; `reverse`: played backwards in time (README.md, "Which still").

    Reversed, the motion is a rigid body's run backwards: the orientation retraces itself, so
    the body rate changes sign, while position, hence acceleration and specific force, are the
    same at each instant; the steps between stamps are the same ones in reverse order."""
    sl = slice(w.start, w.end + 1)
    t, a, g = samples.time_s[sl], samples.accel_g[sl], samples.gyro_dps[sl]
    m = None if samples.mag_uT is None else samples.mag_uT[sl]
    h = None if samples.highg_g is None else samples.highg_g[sl]
    forward = ImuSamples(t, a, g, m, highg_g=h)
    return reverse_samples(forward) if reverse else forward


def accepts(result: KinematicsResult, settings: DetectSettings = DEFAULT_SETTINGS) -> bool:
    """Is the processed window a throw? Its peak reaches min_peak_speed_mps and its calibrated
    interval's upper bound min_peak_high_mps (README.md, "The speed gate"; the device's
    detectAccepts, the same rule). A NaN fails both comparisons: no number, no throw."""
    return (result.peak_speed_mps >= settings.min_peak_speed_mps
            and result.peak_speed_high_mps >= settings.min_peak_high_mps)


def detect_throws(samples: ImuSamples, settings: DetectSettings = DEFAULT_SETTINGS, *,
                  accel_range_g: float = 16.0, gyro_range_dps: float = 2000.0,
                  keep_rejected: bool = False, sensor: str = DEFAULT_SENSOR) -> list[DetectedThrow]:
    """Every window through the single-capture pipeline (process_imu); windows `accepts` calls
    swings (too slow a peak, or too low an interval's upper bound) are dropped unless asked for."""
    out = []
    for w in detect_windows(samples, settings, sensor=sensor):
        d = process_window(samples, w, settings, accel_range_g=accel_range_g,
                           gyro_range_dps=gyro_range_dps, sensor=sensor)
        if d.accepted or keep_rejected:
            out.append(d)
    return out


def open_end(result: KinematicsResult) -> bool:
    """No still at one end of the processed window, or at both: a speed peak far from the turn may
    be drift (detect.cpp detectOpenEnd, the same rule)."""
    return "no_still_start" in result.flags or "no_still_end" in result.flags


def process_window(samples: ImuSamples, w: Window, settings: DetectSettings = DEFAULT_SETTINGS, *,
                   accel_range_g: float = 16.0, gyro_range_dps: float = 2000.0,
                   sensor: str = DEFAULT_SENSOR) -> DetectedThrow:
    """One window through the single-capture pipeline (reversed when no still opens it). The
    release is the speed peak's sample, or, in a window with a still missing at one end or both
    whose peak is not near the turn's whip, the whip's (settings.whip_release_n: a drifting speed
    peak is not the release; README.md "Unanchored windows", bench/detection.md rounds 14-15)."""
    result = process_imu(window_samples(samples, w, reverse=w.reversed),
                         accel_range_g=accel_range_g, gyro_range_dps=gyro_range_dps)
    k = w.start + (w.end - w.start - result.peak_index if w.reversed else result.peak_index)
    if open_end(result):
        whip = whip_peak(samples.gyro_dps, w.core_start, w.core_end, settings, sensor)
        if not whip - settings.whip_peak_before_n <= k <= whip + settings.whip_peak_after_n:
            k = min(max(whip + settings.whip_release_n, w.start), w.end)
    return DetectedThrow(window=w, start_s=float(samples.time_s[w.start]),
                         end_s=float(samples.time_s[w.end]), result=result,
                         accepted=accepts(result, settings), release_index=k,
                         release_s=float(samples.time_s[k]))


__all__ = ["DEFAULT_SENSOR", "accepts", "DEFAULT_SETTINGS", "DETECT_SENSORS", "DetectMachine", "DetectSettings", "DetectedThrow", "Window",
           "detect_throws", "detect_windows", "open_end", "process_window", "window_samples"]
