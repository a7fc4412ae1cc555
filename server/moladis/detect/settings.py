"""The detector's settings, in samples at the capture rate (476 Hz), so the C++ port
(firmware/lib/core/src/detect.cpp) counts exactly the same samples."""

from __future__ import annotations

from dataclasses import dataclass

ODR_HZ = 476  # the capture rate; every count below assumes it (SPEC: 476 Hz on both IMUs)


def samples(seconds: float) -> int:
    return int(round(seconds * ODR_HZ))


@dataclass(frozen=True)
class DetectSettings:
    # Still: the pipeline's own rule (kinematics/stationary.py), so a window the detector opens
    # and closes on a still is one the pipeline finds still too.
    still_gyro_dps: float = 20.0  # |w| above this is motion
    still_accel_g: float = 0.08  # | mean |f| - 1 g | above this is motion
    still_smooth_n: int = 11  # trailing mean of |f| (0.02 s, the pipeline's smoothing)
    still_after_n: int = samples(0.20)  # motion settles 0.2 s after it stops showing (95)
    still_before_n: int = samples(0.10)  # and starts 0.1 s before it shows (48): the lookahead
    # Turn: the magnitude of the gyroscope VECTOR averaged over 0.2 s. A shake-out or a tremor
    # reverses within a cycle and averages out; a turn and a delivery keep one sense of rotation.
    turn_box_n: int = samples(0.20)  # 95 samples
    hot_dps: float = 250.0  # the averaged rate that counts as turning
    hot_gap_n: int = samples(0.10)  # dips shorter than this do not end a turn (48)
    core_min_n: int = samples(0.35)  # a throw turns for at least this long (167)
    # and its averaged rate reaches this (the delivery's whip). 400, not round 1-12's 500: a throw's
    # rate is its speed over its radius, and the slowest-turning throws measured (37.7 dps per m/s,
    # own seeds 15-24) put a 12 m/s throw at 452 dps; 500 missed one in each of own seeds 0-14,
    # 15-24 and 25-34 (bench/detection.md, round 13).
    core_peak_dps: float = 400.0
    core_accel_g: float = 7.0  # |f| some time in the turn or the 0.1 s after it (release)
    # Window: the closing still, the time-out when the athlete walks off, the opening still.
    close_n: int = samples(0.40)  # the window ends this far into the still after the throw
    after_n: int = samples(3.0)  # no still by then after the turn: the window ends there
    open_min_n: int = samples(0.30)  # a still shorter than this does not open a window
    open_n: int = samples(1.0)  # at most this much of the opening still is kept
    max_window_n: int = 2856  # the device's capture buffer: 6 s (core/capture_store.h)
    # No opening still in reach: the window runs reversed from its closing still and has no
    # still at its other end, so its velocity drift grows with its length; it starts this long
    # before the turn (the wind-up swings before it add nothing to the peak, only drift).
    reverse_pre_n: int = samples(0.50)
    # After the pipeline: a motion whose reconstructed peak hand speed is below this is a swing,
    min_peak_speed_mps: float = 9.0
    # and so is one whose calibrated interval's upper bound (peak_speed_high_mps) stays below
    # this: a practice swing (8-11 m/s) is measured within its interval, while every throw of
    # 12 m/s or more keeps its true speed under its bound (README.md: the margin, and what a
    # coach loses).
    min_peak_high_mps: float = 11.5
    # The reach cut (machine.py): armed, no still begun since the turn, and the opening still
    # about to leave the 6 s buffer: the window is cut forward while it holds this much of it.
    # More than open_min_n: the pipeline counts 0.30 s from the first stamp (143 samples span
    # 0.298 s) and finds the still's edge within a few samples of the detector.
    reach_keep_n: int = samples(0.40)
    # The deferred choice (machine.py, README.md "The deferred choice"): at the reach, keep the
    # forward window as a candidate; a closing still before the time-out gives the reversed
    # window it closes instead (the reading before the reach cut); the time-out gives the
    # candidate. False: round 9's reach cut, the window cut forward at the reach.
    reach_defer: bool = True
    # A still missing at one end of the processed window or both (the pipeline's no_still_start
    # or no_still_end; README.md "Unanchored windows"): the speed peak rests on a moving anchor at
    # that end. With no still at either end it fell 1.3 and 1.6 s before the release on blind2
    # (round 13's two misses); in clipped end-anchored windows with no still at their far end,
    # 0.21-0.51 s off (round 15). So the release is read from the turn instead: the sample of the core's
    # highest 0.2 s averaged rate, plus this. -36 (-0.076 s): the median of the three generators'
    # medians of release minus that sample on the choosing sets (own -0.053, blind2 -0.075, blind
    # -0.162 s; bench_unanchored.py, bench/detection.md "Round 14").
    whip_release_n: int = -36
    # ... unless the pipeline's own speed peak lies where a release can be: from this long before
    # the whip's sample to this long after it (0.35 s / 0.05 s; true release minus whip was
    # -0.175 to -0.046 s, 5th to 95th percentile, on the choosing sets): then it is kept, as in
    # any window (most such windows read their peak where it is, to a few ms).
    whip_peak_before_n: int = 167
    whip_peak_after_n: int = 24


DEFAULT_SETTINGS = DetectSettings()
