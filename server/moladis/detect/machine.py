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
    (or `after_n` after the core's end without one). A core seen while armed extends it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .settings import DetectSettings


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
        self.armed = False
        self.core_start = 0
        self.core_end = 0
        self.opening: tuple[int, int] | None = None

    def step(self, j: int, still: bool, hot: bool, whip: bool, load: bool) -> Window | None:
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
            self.last_hot = j
            self.hot_whip = self.hot_whip or whip
        if self.in_hot:
            self.hot_load = self.hot_load or load
            if j - self.last_hot == s.hot_gap_n:
                self.in_hot = False
                if self.last_hot - self.hot_start + 1 >= s.core_min_n and self.hot_whip and self.hot_load:
                    if not self.armed:
                        self.armed = True
                        self.core_start = self.hot_start
                        self.opening = self.last_still
                    self.core_end = self.last_hot
        if out is None and self.armed and j - self.core_end == s.after_n:
            out = self._emit(j, False)
        return out

    def finish(self, j_last: int) -> Window | None:
        """The stream ends: an armed throw is cut at the last index seen."""
        return self._emit(j_last, False) if self.armed else None

    def _emit(self, end: int, closed: bool) -> Window:
        s = self.s
        start = max(0, end - s.max_window_n + 1)
        if self.opening is not None:
            o_start, o_end = self.opening
            start = max(start, o_start, o_end - s.open_n + 1)
        self.armed = False
        # The window opens in a still only if at least open_min_n of it is inside.
        opening = self.opening
        if opening is not None and opening[1] - start + 1 < s.open_min_n:
            opening = None
        if opening is None:
            start = max(start, self.core_start - s.reverse_pre_n)
        return Window(start=start, end=end, core_start=self.core_start, core_end=self.core_end,
                      opening_still=opening, closed_by_still=closed)
