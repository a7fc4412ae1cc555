"""Practice swings (the wind-up alone, no turn) are a pendulum: each sweep reverses the last. A
throw's delivery ends in a follow-through that keeps the turn's sense (machine.py, the
counter-swing rule; round 7, blind2's false detections). These streams would each pass the old
core test: sweeps of 11 m/s on a 1 m lever (630 dps, 12 g) last 0.7 s one way."""

from __future__ import annotations

import numpy as np

from moladis.detect import detect_throws, detect_windows
from moladis.detect.machine import reverses

from . import streams as st


def test_hard_swings_answered_by_a_counter_sweep_are_not_a_throw():
    """Two cycles at 11 m/s, then a gentler cycle (6 m/s: hot, but no core) before the arm
    hangs: every fast sweep is answered by a sweep the other way. The old machine armed on the
    first and extended it through the rest (one window)."""
    parts = [st.still(3.0), st.swings(2, 0.7, 11.0, radius_m=1.0), st.swings(1, 0.7, 6.0, radius_m=1.0),
             st.still(3.0)]
    samples = st.stitch(parts)
    windows = detect_windows(samples)
    found = detect_throws(samples)
    assert windows == [], f"expected no window for swings, got {windows}"
    assert found == [], f"expected no throw, got {[t.line() for t in found]}"


def _turn_the_other_way():
    """The turn after a back-sweep: 1.3 s the opposite sense, rising to 1100 dps, on a 0.9 m lever."""
    n = int(round(1.3 * st.ODR_HZ))
    u = np.arange(n) / st.ODR_HZ / 1.3
    rate = -np.radians(1100.0) * np.sin(np.pi * u) ** 2 * (0.4 + 0.6 * u)
    wdot = np.gradient(rate, 1.0 / st.ODR_HZ)
    accel = np.stack((-0.9 * rate ** 2 / st.G, 0.9 * wdot / st.G, np.ones(n)), -1)
    gyro = np.stack((np.zeros(n), np.zeros(n), np.degrees(rate)), -1)
    return accel, gyro


def test_a_wind_up_sweep_fast_enough_to_be_a_core_then_the_turn_is_one_throw():
    """A fast back-swing (a core by itself) then the turn the other way: the counter-swing
    re-arms on the turn, so the throw is found, with its core at the turn."""
    back = st.swings(1, 0.7, 11.0, radius_m=1.0)
    half = len(back[0]) // 2  # the first half-cycle: one sweep, one sense
    samples = st.stitch([st.still(3.0), (back[0][:half], back[1][:half]), _turn_the_other_way(), st.still(3.0)])
    windows = detect_windows(samples)
    assert len(windows) == 1, f"expected one window (the turn), got {windows}"
    turn_start = int(round((3.0 * st.ODR_HZ) + half))
    assert windows[0].core_start >= turn_start, (
        f"expected the core to start at the turn (sample {turn_start} or later), got {windows[0].core_start}")


def test_reverses_is_more_than_120_degrees():
    a = (1000, 0, 0)
    assert reverses(a, 200, (-1000, 0, 0), 200)
    assert reverses(a, 200, (-1000, 1700, 0), 200)  # 120.5 deg
    assert not reverses(a, 200, (-1000, 1800, 0), 200)  # 119 deg
    assert not reverses(a, 200, (0, 1000, 0), 200)
    assert not reverses(a, 200, (-1000, 0, 0), 9000)  # over REVERSAL_MAX_N: never compared


def _sweep_then_turn(walk_s: float):
    """Still, `walk_s` of walking, one fast back-sweep (a core), the turn the other way, a still.
    With walk_s about 4 s the opening still reaches the end of the 6 s buffer during the turn,
    while the machine is armed on the sweep: the reach cut keeps a candidate for the sweep."""
    back = st.swings(1, 0.7, 11.0, radius_m=1.0)
    half = len(back[0]) // 2
    parts = [st.still(3.0), st.walk(walk_s), (back[0][:half], back[1][:half]), _turn_the_other_way(), st.still(3.0)]
    turn_start = sum(len(p[0]) for p in parts[:3])
    return st.stitch(parts), turn_start


def test_a_counter_swing_core_drops_the_reach_candidate_of_the_sweep():
    """Round 13 (blind seeds 15 and 21 at core_peak_dps 400): the machine armed on a wind-up
    sweep, the reach cut kept a candidate around it, then the turn the other way re-armed the
    machine. The candidate used to stand: the throw came out twice, the first window ending in
    the follow-through and reading 12.7 m/s as 18.1. Now the turn's window is the only one."""
    samples, turn_start = _sweep_then_turn(4.2)
    windows = detect_windows(samples)
    assert len(windows) == 1, f"expected one window (the turn's), got {windows}"
    (w,) = windows
    assert w.core_start >= turn_start, f"expected the core at the turn (>= {turn_start}), got {w.core_start}"
    assert w.closed_by_still and w.reversed  # its opening still left the buffer: run from its closing one


def test_the_sweep_alone_at_the_reach_is_still_cut_there():
    """The premise of the test above: the same sweep with no turn after it (the arm hangs) is
    armed at the reach, so the reach cut does keep a candidate for it; the time-out gives it."""
    back = st.swings(1, 0.7, 11.0, radius_m=1.0)
    half = len(back[0]) // 2
    # a walk after the sweep keeps a still from closing it, so the reach comes first
    samples = st.stitch([st.still(3.0), st.walk(4.2), (back[0][:half], back[1][:half]), st.walk(4.0), st.still(3.0)])
    windows = detect_windows(samples)
    assert len(windows) == 1, f"expected the sweep's window, got {windows}"
    assert not windows[0].reversed and not windows[0].closed_by_still  # the reach candidate, forward
