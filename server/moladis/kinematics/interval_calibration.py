"""The peak-speed interval, calibrated by class of throw (issue 22; captures with no closing still: round 4).

The pipeline's own interval (interval.py: the reconstruction alternatives' spread, sensor noise,
the add-on's scale doubt) says what the capture leaves open *within the pipeline's priors*. It
misses the pipeline's own error: on unclipped throws it is sensor noise only (0.1 % wide, while
the peak is off by 0.3-1 %), and a one-axis stretch's alternatives share one prior. This is the
step that makes the interval honest: per class of throw (which ends of the capture are still,
how many accelerometer axes clipped, and whether the high-g add-on measured through the
clipping), each side becomes

    down = max(SCALE * (peak - low), FLOOR * peak),   up = max(SCALE * (high - peak), FLOOR * peak)

with SCALE and FLOOR chosen so the true peak lies inside at least 90 % of the time on every
generator the calibration saw (`moladis bench interval`, bench/interval.md, which also reports
the generators it held out). A floor is never below the class's median identifiability half-range
(bench/identifiability.md: the spread of throws that give the same recording), where one exists.

The ends ("closed", "short_open", "long_open"): with no still after the peak nothing removes the
velocity drift, and what is left of it at the peak grows with the time integrated from the
anchoring still (the opening one: the capture's first still, or its first 0.1 s) to the peak.
A forward window cut in the follow-through integrates the wind-up and the turn (seconds); a
detected window run backwards from its closing still (server/moladis/detect, "Which still")
integrates only the follow-through. The pipeline knows both facts at run time (its `no_still_end`
flag and the peak's time), not how the window was cut, so those are the key.

"unanchored" (issue 20 round 14): no still at either end (the pipeline's no_still_start and
no_still_end), so its anchor is not still either: a detected window cut by the time-out with no
still in reach of the 6 s buffer (the wind-up ran longer than it; the athlete walked off after),
run back from a time-out in the walk. Its reading rests on a moving anchor's velocity and tilt,
and such windows read 0.73-4.0 times the truth on the choosing sets (bench_unanchored.py,
bench/detection.md "Round 14"): the speed is not identifiable, and the interval says so (it spans
every such window of the choosing sets, from a quarter of the reading to 1.38 times it).

A small pure function on purpose: the firmware runs the same one with the same table
(firmware/lib/core/src/interval_calibration.{h,cpp}; a server test compares the two tables).
"""

from __future__ import annotations

from dataclasses import dataclass

ENDS = ("closed", "short_open", "long_open", "unanchored")
# No closing still and the peak at most this long after the anchoring still: "short_open". Set
# once from the simulator's two kinds (about 1.0 s end-anchored, 2.4 s forward cut), not fitted.
# On every generator no forward cut falls below 1.99 s; 82 % of the end-anchored windows fall
# under it, the rest (long follow-throughs, or drift that moved the peak into the turn) go to the
# wider long class and are judged there (bench/interval.md, "Anchoring still to peak").
SHORT_OPEN_MAX_S = 1.5


@dataclass(frozen=True)
class ClassCalibration:
    scale_down: float  # times the pipeline's own spread below the peak
    scale_up: float
    floor_down: float  # fraction of the peak speed, at least
    floor_up: float


# (ends, clipped accelerometer axes, add-on fused) -> calibration. Written by `moladis bench interval`;
# the rows with no clipped axis and the add-on's are then raised by bench_offset.py (round 16).
CALIBRATION: dict[tuple[str, int, bool], ClassCalibration] = {
    # Nothing clipped (IMU alone or with the add-on: the same samples), every ends: floors raised
    # to what the accelerometer's field zero-g offset (+-30 mg per axis) moves the peak
    # (bench_offset.py, bench/offset.md; issue 20 round 16). With 6 mg they were 1.19 / 1.31 %
    # (closed and short) and 3.05 / 2.89 % (long), and held 21 of blind2's 28 unclipped throws.
    # A closing still. IMU alone. Clipped: floors at the class's median twins' half-range
    # (2.76 / 22.14 / 34.33 %): one axis holds the peak to a few %, two or three do not
    # (bench/identifiability.md).
    ("closed", 0, False): ClassCalibration(1.0, 1.0, 0.0194, 0.0213),
    ("closed", 1, False): ClassCalibration(1.25, 2.5, 0.0276, 0.0276),
    ("closed", 2, False): ClassCalibration(1.0, 1.0, 0.2214, 0.2214),
    ("closed", 3, False): ClassCalibration(1.0, 1.0, 0.3433, 0.3433),
    # The add-on fused: it measured through the clip, whatever the axes (one pool, one row each).
    # Its rows also carry the IMU's field offset (bench_offset.py step 4; they were 0.69 / 1.25 %
    # closed, 1.05 / 1.81 % short, 2.80 / 2.88 % long).
    ("closed", 0, True): ClassCalibration(1.0, 1.0, 0.0194, 0.0213),
    ("closed", 1, True): ClassCalibration(1.0, 1.0, 0.0163, 0.0181),
    ("closed", 2, True): ClassCalibration(1.0, 1.0, 0.0163, 0.0181),
    ("closed", 3, True): ClassCalibration(1.0, 1.0, 0.0163, 0.0181),
    # No closing still, the peak <= SHORT_OPEN_MAX_S after the anchoring still (an end-anchored
    # detected window: only the follow-through integrated). Never tighter than the closed row.
    ("short_open", 0, False): ClassCalibration(1.0, 1.0, 0.0250, 0.0256),
    ("short_open", 1, False): ClassCalibration(1.0, 3.0, 0.1651, 0.2101),
    ("short_open", 2, False): ClassCalibration(1.0, 4.0, 0.2214, 0.3524),
    ("short_open", 3, False): ClassCalibration(1.0, 1.0, 0.3433, 0.3433),
    ("short_open", 0, True): ClassCalibration(1.0, 1.0, 0.0250, 0.0256),
    ("short_open", 1, True): ClassCalibration(1.0, 1.0, 0.0331, 0.0313),
    ("short_open", 2, True): ClassCalibration(1.0, 1.0, 0.0331, 0.0313),
    ("short_open", 3, True): ClassCalibration(1.0, 1.0, 0.0331, 0.0313),
    # No closing still, the peak later (a forward window cut in the follow-through: the wind-up and
    # the turn integrated with nothing to remove the drift). Clipped, IMU alone: very wide, and
    # that is the honest answer (bench/interval.md): the drift is not observable without a still.
    ("long_open", 0, False): ClassCalibration(1.0, 1.0, 0.0550, 0.0800),
    ("long_open", 1, False): ClassCalibration(1.0, 2.5, 0.2876, 0.3976),
    ("long_open", 2, False): ClassCalibration(1.0, 2.5, 0.2214, 0.4843),
    ("long_open", 3, False): ClassCalibration(1.0, 1.0, 0.3433, 0.6316),
    ("long_open", 0, True): ClassCalibration(1.0, 1.0, 0.0550, 0.0800),
    ("long_open", 1, True): ClassCalibration(1.0, 1.0, 0.0556, 0.0550),
    ("long_open", 2, True): ClassCalibration(1.0, 1.0, 0.0556, 0.0550),
    ("long_open", 3, True): ClassCalibration(1.0, 1.0, 0.0556, 0.0550),
}
# No still at either end: the floors span every unanchored window of the choosing sets (432 windows
# of own 15-24, blind 0-4 and blind2 6200-6215, reading over truth 0.726-4.023, bench_unanchored.py):
# down 1 - 1/4.023 = 0.7515 (a reading four times the truth still holds it), up 1/0.726 - 1 =
# 0.3783; never tighter than the long_open row of the same clipping.
UNANCHORED_FLOOR_DOWN, UNANCHORED_FLOOR_UP = 0.7515, 0.3783
for (_ends, _axes, _fused), _c in list(CALIBRATION.items()):
    if _ends == "long_open":
        CALIBRATION[("unanchored", _axes, _fused)] = ClassCalibration(
            _c.scale_down, _c.scale_up, max(_c.floor_down, UNANCHORED_FLOOR_DOWN), max(_c.floor_up, UNANCHORED_FLOOR_UP))


def interval_ends(has_closing_still: bool, anchor_to_peak_s: float, has_opening_still: bool = True) -> str:
    """The ends part of the class, from what the pipeline knows at run time."""
    if has_closing_still:
        return "closed"
    if not has_opening_still:
        return "unanchored"
    return "short_open" if anchor_to_peak_s <= SHORT_OPEN_MAX_S else "long_open"


def class_calibration(clipped_axes: int, highg_fused: bool, table: dict | None = None, *,
                      ends: str = "closed") -> ClassCalibration:
    if not 0 <= clipped_axes <= 3:
        raise ValueError(f"clipped axes: need 0..3, got {clipped_axes}")
    if ends not in ENDS:
        raise ValueError(f"interval ends: need one of {', '.join(ENDS)}, got {ends!r}")
    return (CALIBRATION if table is None else table)[(ends, clipped_axes, bool(highg_fused))]


def calibrated_interval(peak_mps: float, low_mps: float, high_mps: float, clipped_axes: int,
                        highg_fused: bool, table: dict | None = None, *, ends: str = "closed") -> tuple[float, float]:
    """(low, high) m/s: the pipeline's own interval widened by its class's calibration."""
    c = class_calibration(clipped_axes, highg_fused, table, ends=ends)
    down = max(c.scale_down * max(peak_mps - low_mps, 0.0), c.floor_down * peak_mps)
    up = max(c.scale_up * max(high_mps - peak_mps, 0.0), c.floor_up * peak_mps)
    return max(0.0, peak_mps - down), peak_mps + up
