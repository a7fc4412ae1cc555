"""The detector's state machine, one call per sample index, in the order the streaming port
runs it (firmware/lib/core/src/detect.cpp mirrors it line for line).

It looks at index j once everything j needs is known (the still flag needs 0.1 s ahead):
  - still runs: the last one of at least `open_min_n` samples is remembered as the opening
    still of the next throw;
  - turn runs: where the 0.2 s vector-averaged gyro magnitude stays above `hot_dps` (dips
    shorter than `hot_gap_n` bridged). A run is a throw's core if it lasts `core_min_n`, peaks
    at `core_peak_dps` (a `whip` sample in it) and |f| reaches `core_accel_g` (a `load` sample)
    in it or in the `hot_gap_n` after it;
  - a core arms the machine; the window is cut when the still after it has lasted `close_n`
    (or `after_n` after the core's end without one). A core seen while armed extends it;
  - a COUNTER-SWING disarms it: a hot run, while armed, turning the opposite way to the core
    that armed it (their summed rotations more than 120 deg apart). A throw's delivery ends in
    a follow-through that keeps the turn's sense and dies out; a practice swing (the wind-up
    alone) is a pendulum whose sweeps reverse, each as hot as the last. A counter-swing that is
    itself a core re-arms the machine on it (a wind-up sweep fast enough to be a core, then the
    turn the other way: the turn is the throw).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .settings import DetectSettings

# Hot runs longer than this (17.2 s at 476 Hz) are never compared for a counter-swing: no
# discus turn or swing lasts that long, and the device's 64-bit dot products are exact up to it.
REVERSAL_MAX_N = 8192


def reverses(a: tuple[int, int, int], na: int, b: tuple[int, int, int], nb: int) -> bool:
    """The summed gyro counts a (a run of na samples) and b point more than 120 deg apart:
    a.b < 0 and 4 (a.b)^2 >= |a|^2 |b|^2. The dot products are exact integers; the last
    comparison is in doubles, the same operations in the same order as detect.cpp."""
    if not (0 < na <= REVERSAL_MAX_N and 0 < nb <= REVERSAL_MAX_N):
        return False
    dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    if dot >= 0:
        return False
    d = float(dot)
    aa = float(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    bb = float(b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
    return 4.0 * d * d >= aa * bb


@dataclass(frozen=True)
class Window:
    start: int  # first sample index of the capture window
    end: int  # last sample index (inclusive)
    core_start: int  # the turn run that armed the machine
    core_end: int
    opening_still: tuple[int, int] | None  # the still the window opens in (None: none in reach)
    closed_by_still: bool  # False: the time-out cut it

    @property
    def reversed(self) -> bool:
        """No opening still in the window: the pipeline runs it from its closing still back."""
        return self.opening_still is None


class DetectMachine:
    def __init__(self, s: DetectSettings) -> None:
        self.s = s
        self.in_still = False
        self.still_start = 0
        self.last_still: tuple[int, int] | None = None
        self.in_hot = False
        self.hot_start = 0
        self.last_hot = 0
        self.hot_whip = False
        self.hot_load = False
        self.hot_sum = [0, 0, 0]  # gyro counts summed from the run's start (dips included)
        self.hot_sum_at_last = (0, 0, 0)  # ... up to its last hot sample
        self.armed = False
        self.core_sum = (0, 0, 0)  # the arming core's summed counts (its sense of rotation)
        self.core_n = 0
        self.core_start = 0
        self.core_end = 0
        self.opening: tuple[int, int] | None = None
        self.candidate: Window | None = None  # reach_defer: the forward window cut at the reach

    def step(self, j: int, still: bool, hot: bool, whip: bool, load: bool,
             gyro: Sequence[int]) -> Window | None:
        """`gyro`: sample j's gyro counts (summed over each hot run for the counter-swing test)."""
        s = self.s
        out = None
        # Still runs.
        if still:
            if not self.in_still:
                self.in_still = True
                self.still_start = j
            if (self.armed and self.still_start > self.core_end
                    and j - self.still_start + 1 == s.close_n):
                out = self._emit(j, True)
        elif self.in_still:
            self.in_still = False
            if j - self.still_start >= s.open_min_n:
                self.last_still = (self.still_start, j - 1)
        # Turn runs (a run stays open through dips shorter than hot_gap_n).
        if hot:
            if not self.in_hot:
                self.in_hot = True
                self.hot_start = j
                self.hot_whip = False
                self.hot_load = False
                self.hot_sum = [0, 0, 0]
            self.last_hot = j
            self.hot_whip = self.hot_whip or whip
        if self.in_hot:
            hs = self.hot_sum
            hs[0] += gyro[0]
            hs[1] += gyro[1]
            hs[2] += gyro[2]
            if hot:
                self.hot_sum_at_last = (hs[0], hs[1], hs[2])
            self.hot_load = self.hot_load or load
            if j - self.last_hot == s.hot_gap_n:
                self.in_hot = False
                n = self.last_hot - self.hot_start + 1
                core = n >= s.core_min_n and self.hot_whip and self.hot_load
                if self.armed and reverses(self.hot_sum_at_last, n, self.core_sum, self.core_n):
                    # A counter-swing: no delivery, the arm swings back. A deferred reach
                    # candidate is the window the reach cut would have given by now: it stands,
                    # unless the counter-swing is itself a core. Then the machine re-arms on it
                    # (the turn is the throw, the first core was a wind-up sweep), and the
                    # candidate, cut around the wind-up, would be the same throw twice with a
                    # wrong reading (bench/detection.md, round 13: 12.7 m/s read 18.1).
                    if self.candidate is not None and out is None:
                        if core:
                            self.candidate = None
                        else:
                            out = self._take_candidate()
                    self.armed = False
                if core:
                    if not self.armed:
                        self.armed = True
                        self.core_start = self.hot_start
                        self.opening = self.last_still
                        self.core_sum = self.hot_sum_at_last
                        self.core_n = n
                    self.core_end = self.last_hot
        if out is None and self.armed and j - self.core_end == s.after_n:
            out = self._take_candidate() if self.candidate is not None else self._emit(j, False)
        if out is None and self.armed and self.candidate is None and self._reach_ends(j):
            if s.reach_defer:
                # THE DEFERRED CHOICE (README.md): keep the forward window and wait. A closing
                # still before the time-out gives the reversed window it closes (the reading
                # before the reach cut, which a still at its end anchors); the time-out, a
                # counter-swing or the stream's end gives this one.
                self.candidate = self._window(j, False)
            else:
                out = self._emit(j, False)
        return out

    def _reach_ends(self, j: int) -> bool:
        """The REACH CUT: a window of max_window_n ending at j holds at most reach_keep_n of
        the opening still (and at least open_min_n), and no still has begun since the core.
        Waiting longer would lose the opening still AND leave a window the time-out cuts
        without a closing still: no still at either end, a reversed run that starts in motion
        (README.md, "The reach cut"). Cut forward now, while the still is in the buffer."""
        s = self.s
        if self.opening is None or (self.in_still and self.still_start > self.core_end):
            return False
        o_end = self.opening[1]
        return o_end - s.reach_keep_n + s.max_window_n <= j <= o_end - s.open_min_n + s.max_window_n

    def finish(self, j_last: int) -> Window | None:
        """The stream ends: an armed throw is cut at the last index seen (a deferred reach
        candidate, if one waits: no still came)."""
        if not self.armed:
            return None
        return self._take_candidate() if self.candidate is not None else self._emit(j_last, False)

    def _take_candidate(self) -> Window:
        w = self.candidate
        assert w is not None
        self.candidate = None
        self.armed = False
        return w

    def _emit(self, end: int, closed: bool) -> Window:
        self.armed = False
        self.candidate = None  # a closing still: the window it closes replaces the candidate
        return self._window(end, closed)

    def _window(self, end: int, closed: bool) -> Window:
        s = self.s
        start = max(0, end - s.max_window_n + 1)
        if self.opening is not None:
            o_start, o_end = self.opening
            start = max(start, o_start, o_end - s.open_n + 1)
        # The window opens in a still only if at least open_min_n of it is inside.
        opening = self.opening
        if opening is not None and opening[1] - start + 1 < s.open_min_n:
            opening = None
        if opening is None:
            start = max(start, self.core_start - s.reverse_pre_n)
        return Window(start=start, end=end, core_start=self.core_start, core_end=self.core_end,
                      opening_still=opening, closed_by_still=closed)
