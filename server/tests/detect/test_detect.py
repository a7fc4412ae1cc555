"""The throw detector on closed-form streams around simulated throws (streams.py): every throw
found once, at its release, with the peak of a button capture; swings, spins, shake-outs and
walking found never; the window choice (opening still, reversed, time-out) as documented."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from moladis.cli import main
from moladis.detect import DEFAULT_SETTINGS, detect_throws, detect_windows
from moladis.kinematics import process_imu, write_capture_csv

from . import streams as st


def _up(accel: np.ndarray, first: bool) -> np.ndarray:
    part = accel[:40] if first else accel[-40:]
    v = part.mean(axis=0)
    return v / np.linalg.norm(v)


@pytest.fixture(scope="module")
def session():
    """Two throws (17 and 23 m/s) among dry swings, shake-outs, walking and a spin."""
    a1, g1, t1, _, cap1 = st.throw(11, 17.0)
    a2, g2, t2, _, cap2 = st.throw(12, 23.0)
    parts = [st.still(3.0), st.walk(20.0), st.still(2.0), st.swings(3, 0.7, 6.5), st.still(2.0),
             st.shake(4.0, 5.0, 30.0), st.still(2.0), st.still(2.0, _up(a1, True)), (a1, g1, False),
             st.still(3.0, _up(a1, False)), st.walk(15.0), st.still(2.0), st.shake(3.0, 3.0, 35.0),
             st.still(2.0, _up(a2, True)), (a2, g2, False), st.still(3.0, _up(a2, False)),
             st.spin(2.0, 400.0), st.still(2.0), st.swings(2, 0.5, 7.0), st.still(3.0)]
    starts = np.cumsum([0] + [len(p[0]) for p in parts])
    samples = st.stitch(parts)
    truth = []
    for idx, (tr, cap) in ((8, (t1, cap1)), (14, (t2, cap2))):
        k = starts[idx] + tr.peak_index
        truth.append(dict(release_s=float(samples.time_s[k]), peak=tr.peak_speed_mps,
                          button=process_imu(cap).peak_speed_mps))
    return samples, truth


def test_every_throw_found_once_at_its_release(session):
    samples, truth = session
    found = detect_throws(samples)
    assert len(found) == len(truth), (
        f"expected {len(truth)} throws at {[round(t['release_s'], 3) for t in truth]} s, "
        f"detected {[round(d.release_s, 3) for d in found]}")
    for d, t in zip(found, truth):
        assert d.start_s < t["release_s"] < d.end_s
        assert abs(d.release_s - t["release_s"]) < 0.030, (d.release_s, t["release_s"])
        assert not d.window.reversed  # both throws have a still before the wind-up
        assert d.window.closed_by_still
        assert d.window.end - d.window.start + 1 <= DEFAULT_SETTINGS.max_window_n


def test_detected_peak_as_accurate_as_the_button_capture(session):
    samples, truth = session
    for d, t in zip(detect_throws(samples), truth):
        det_err = abs(d.result.peak_speed_mps - t["peak"])
        button_err = abs(t["button"] - t["peak"])
        assert det_err <= button_err + 0.01 * t["peak"], (d.result.peak_speed_mps, t["button"], t["peak"])


def test_hard_dry_swings_are_cut_but_the_speed_gate_drops_them():
    # 7 m/s on a 0.7 m radius is 7 g: the turn test passes, the pipeline's peak does not.
    samples = st.stitch([st.still(2.0), st.swings(3, 0.7, 7.0), st.still(1.0), st.swings(4, 0.9, 5.0),
                         st.still(3.0)])
    assert detect_throws(samples) == []
    cut = detect_throws(samples, keep_rejected=True)
    assert cut, "expected the 7 m/s swings to be cut into a window (and dropped by the gate)"
    assert all(not d.accepted and d.result.peak_speed_mps < DEFAULT_SETTINGS.min_peak_speed_mps
               for d in cut)


def test_spins_shakeouts_and_walking_cut_no_window():
    parts = [st.still(2.0), st.shake(5.0, 3.0, 35.0), st.shake(5.0, 7.0, 35.0), st.still(2.0),
             st.walk(30.0), st.still(2.0), st.spin(3.0, 450.0), st.still(3.0)]
    # The spin is a sustained turn without the release's force; a shake-out reverses within a
    # cycle and averages out of the 0.2 s vector mean.
    assert detect_windows(st.stitch(parts)) == []


def test_swings_straight_into_the_turn_run_reversed_from_the_closing_still():
    # The opening still is 6 s before the closing one: the window cannot reach it.
    a, g, tr, skip, _ = st.throw(13, 20.0, skip_still_s=0.85)
    parts = [st.still(3.0), st.swings(2, 0.5, 6.0), (a, g, False), st.still(3.0, _up(a, False))]
    samples = st.stitch(parts)
    k = len(parts[0][0]) + len(parts[1][0]) + tr.peak_index - skip
    (d,) = detect_throws(samples)
    assert d.window.reversed and d.window.opening_still is None
    assert "no_still_start" not in d.result.flags  # the reversed window opens in a still
    assert abs(d.release_s - samples.time_s[k]) < 0.010
    assert abs(d.result.peak_speed_mps - tr.peak_speed_mps) < 0.05 * tr.peak_speed_mps


def test_no_still_after_the_throw_the_window_times_out():
    a, g, tr, _, _ = st.throw(14, 18.0)
    cut = tr.peak_index + int(0.6 * st.ODR_HZ)  # the follow-through, then straight into a walk
    parts = [st.still(2.0, _up(a, True)), (a[:cut], g[:cut], False), st.walk(20.0)]
    samples = st.stitch(parts)
    (w,) = detect_windows(samples)
    assert not w.closed_by_still
    # The simulated wind-up is 3 s long, so the opening still would leave the 6 s buffer before
    # the time-out: the reach cut comes first (before it, this window ran reversed with no still
    # at either end).
    s = DEFAULT_SETTINGS
    assert not w.reversed
    assert w.end == min(w.core_end + s.after_n, w.opening_still[1] + s.max_window_n - s.reach_keep_n)
    k = len(parts[0][0]) + tr.peak_index
    assert w.start < k < w.end


def test_cli_prints_one_json_line_per_throw(session, tmp_path, capsys):
    samples, truth = session
    path = tmp_path / "session.csv"
    write_capture_csv(path, samples)
    assert main(["detect", str(path)]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert len(lines) == len(truth)
    for line, t in zip(lines, truth):
        assert {"start_s", "end_s", "release_s", "peak_speed_mps", "peak_speed_low_mps",
                "peak_speed_high_mps"} <= set(line)
        assert line["peak_speed_low_mps"] <= line["peak_speed_mps"] <= line["peak_speed_high_mps"]
        assert abs(line["release_s"] - t["release_s"]) < 0.030


def test_cli_bad_file_names_line_and_column(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n0,0,0,1,0,0,0\n0.002,0,x,1,0,0,0\n")
    assert main(["detect", str(path)]) == 2
    assert "line 3, column 3 (ay_g): expected a number, got 'x'" in capsys.readouterr().err


def test_opening_still_leaving_the_buffer_and_no_still_after_cuts_forward():
    # Still, 1 s of walking, the wind-up and turn (another 2.3 s), then straight into a walk: the
    # time-out (core end + 3 s) would come after the opening still has left the 6 s buffer, leaving a window with no
    # still at either end. The reach cut keeps reach_keep_n of the opening still instead.
    a, g, tr, skip, _ = st.throw(15, 18.0, skip_still_s=0.85)
    cut = tr.peak_index - skip + int(0.6 * st.ODR_HZ)
    parts = [st.still(2.0, _up(a, True)), st.walk(1.0), (a[:cut], g[:cut], False), st.walk(20.0)]
    samples = st.stitch(parts)
    k = len(parts[0][0]) + len(parts[1][0]) + tr.peak_index - skip
    (d,) = detect_throws(samples)
    w = d.window
    assert not w.reversed and not w.closed_by_still
    # The premise: a window cut at the time-out would hold less than open_min_n of the still.
    s = DEFAULT_SETTINGS
    assert w.core_end + s.after_n > w.opening_still[1] + s.max_window_n - s.open_min_n
    assert w.end < w.core_end + DEFAULT_SETTINGS.after_n  # cut before the time-out
    assert w.end - w.start + 1 == DEFAULT_SETTINGS.max_window_n
    assert w.opening_still[1] - w.start + 1 == DEFAULT_SETTINGS.reach_keep_n
    assert "no_still_start" not in d.result.flags  # the pipeline finds the still it opens in
    assert w.start < k < w.end
    # No accuracy assert here: the closed-form walk is stitched on 0.6 s after the release with
    # a jump in the arm's velocity, and neither rule reads it right (bench/blind2 measures it).


def _late_still_stream(walk_s: float):
    """Still, 1 s of walking, the wind-up and turn, 0.6 s of follow-through, `walk_s` of walking,
    then a still: the opening still reaches the end of the 6 s buffer during that walk."""
    a, g, tr, skip, _ = st.throw(15, 18.0, skip_still_s=0.85)
    cut = tr.peak_index - skip + int(0.6 * st.ODR_HZ)
    parts = [st.still(2.0, _up(a, True)), st.walk(1.0), (a[:cut], g[:cut], False), st.walk(walk_s),
             st.still(3.0, _up(a, False)), st.walk(5.0)]
    return st.stitch(parts)


DEFER = dataclasses.replace(DEFAULT_SETTINGS, reach_defer=True)
ROUND_9 = dataclasses.replace(DEFAULT_SETTINGS, reach_defer=False)  # the reach cut, not deferred
ROUND_8 = dataclasses.replace(ROUND_9, reach_keep_n=0)  # no reach cut at all


def test_the_deferred_choice_is_the_default():
    assert DEFAULT_SETTINGS.reach_defer  # detect.cpp's kDefaultDetectSettings says the same


def test_deferred_choice_a_still_after_the_reach_gives_the_reversed_closed_window():
    samples = _late_still_stream(1.0)
    (now,) = detect_windows(samples, ROUND_9)
    # The premise: the reach cut (reach_defer off) fires before the still and cuts forward.
    assert not now.reversed and not now.closed_by_still
    (w,) = detect_windows(samples, DEFER)
    assert w.reversed and w.closed_by_still
    assert w.end > now.end  # it waited for the still
    (old,) = detect_windows(samples, ROUND_8)
    assert w == old  # the window the still closes: exactly the one before the reach cut


def test_deferred_choice_the_time_out_first_gives_the_reach_candidate():
    samples = _late_still_stream(2.5)  # the still begins after core end + after_n
    (now,) = detect_windows(samples, ROUND_9)
    assert not now.reversed and not now.closed_by_still
    assert now.end < now.core_end + DEFAULT_SETTINGS.after_n  # cut at the reach, not the time-out
    (w,) = detect_windows(samples, DEFER)
    assert w == now  # the candidate, given out at the time-out
    (old,) = detect_windows(samples, ROUND_8)
    assert old.reversed and not old.closed_by_still  # what the reach cut was built to avoid
