"""The windows `moladis bench interval` cuts from one bench throw: the whole capture, a forward
window cut in the follow-through (no closing still), and the window the device's detector cuts
when no opening still is in reach, run backwards from its closing still (end-anchored).

Every window is one the pipeline meets in the field; the interval is calibrated per class of what
the pipeline sees (interval_calibration.interval_ends), and checked per kind of window here.
"""

from __future__ import annotations

import dataclasses

from moladis.detect import DEFAULT_SETTINGS, detect_windows, window_samples
from moladis.kinematics.types import ImuSamples

WINDOWS = ("whole", "forward cut", "end-anchored")
# A forward window ends somewhere in the follow-through: this long after the release, spread by
# the seed over the range (the ablation's 0.5 s is inside it; the detector's time-out is later).
CUT_AFTER_RELEASE_S = (0.3, 1.5)
# The detector with no still long enough to open a window: every window it cuts is reversed, from
# the device's own rule (0.5 s before the turn to 0.4 s into the closing still, detect/settings.py).
NO_OPENING_STILL = dataclasses.replace(DEFAULT_SETTINGS, open_min_n=10**9)


def cut_after_release_s(seed: int) -> float:
    lo, hi = CUT_AFTER_RELEASE_S
    return lo + (hi - lo) * ((seed * 0.7548776662 + 0.31) % 1.0)


def cut_after(samples: ImuSamples, end_s: float) -> ImuSamples:
    keep = samples.time_s <= end_s
    return dataclasses.replace(
        samples, time_s=samples.time_s[keep], accel_g=samples.accel_g[keep], gyro_dps=samples.gyro_dps[keep],
        mag_uT=None if samples.mag_uT is None else samples.mag_uT[keep],
        highg_g=None if samples.highg_g is None else samples.highg_g[keep])


def end_anchored(samples: ImuSamples, release_s: float) -> ImuSamples | None:
    """The detector's reversed window holding the release, played backwards (None: the detector
    cut no window around it, which the bench counts)."""
    for w in detect_windows(samples, NO_OPENING_STILL):
        if samples.time_s[w.start] <= release_s <= samples.time_s[w.end]:
            return window_samples(samples, w, reverse=True)
    return None


def windows_of(samples: ImuSamples, release_s: float, seed: int) -> dict[str, ImuSamples | None]:
    return {"whole": samples, "forward cut": cut_after(samples, release_s + cut_after_release_s(seed)),
            "end-anchored": end_anchored(samples, release_s)}
