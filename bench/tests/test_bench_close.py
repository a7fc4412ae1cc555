"""bench_close's helpers: the extra closing still, the later window, the matching, and the claim
the round-12 table rests on: where the extra still is there, raising close_n cuts exactly the
default window ended that much later."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from moladis.detect import DEFAULT_SETTINGS, Window, detect_windows
from moladis.detect.features import compute_features
from moladis.detect.settings import samples
from moladis_bench.bench_close import (close_settings, extended, extra_still_holds, match_inside,
                                       match_release, parse_seeds, rerun_row)


def _w(start: int, end: int) -> Window:
    return Window(start=start, end=end, core_start=start + 10, core_end=start + 20,
                  opening_still=(start, start + 5), closed_by_still=True)


def test_the_extra_still_is_every_sample_after_the_end_and_no_more():
    still = np.ones(100, dtype=bool)
    assert extra_still_holds(still, 50, 10)
    assert extra_still_holds(still, 50, 0)
    moved = still.copy()
    moved[60] = False  # the last sample of (50, 60]
    assert not extra_still_holds(moved, 50, 10)
    moved = still.copy()
    moved[51] = False  # the first
    assert not extra_still_holds(moved, 50, 10)
    outside = still.copy()
    outside[50] = False  # the window's own last sample and the one after the extra are not in it
    outside[61] = False
    assert extra_still_holds(outside, 50, 10)
    assert not extra_still_holds(still, 90, 10), "the stream ends at 99: (90, 100] is not there"
    assert extra_still_holds(still, 89, 10)


def test_the_later_window_moves_only_its_end_and_stops_at_the_stream():
    w = _w(100, 500)
    assert extended(w, 119, 10_000) == Window(100, 619, 110, 120, (100, 105), True)
    assert extended(w, 119, 600).end == 599
    assert extended(w, 0, 600) == w


def test_close_settings_add_the_extra_to_close_n_only():
    s = close_settings(0.5)
    assert s.close_n == DEFAULT_SETTINGS.close_n + 238
    assert s.max_window_n == DEFAULT_SETTINGS.max_window_n and s.after_n == DEFAULT_SETTINGS.after_n


def test_matching_by_window_and_by_release():
    truths = [dict(release_s=10.0), dict(release_s=20.0)]
    d = lambda a, b, r: SimpleNamespace(start_s=a, end_s=b, release_s=r)  # noqa: E731
    got, false = match_inside(truths, [d(8, 12, 10.1), d(9, 11, 10.0), d(14, 16, 15.0)])
    assert (got, false) == ({0: 0}, 1), "the first window holding a release is the throw's; one holding none is false"
    got, false = match_release(truths, [d(0, 0, 10.4), d(0, 0, 10.1), d(0, 0, 19.0)])
    assert (got, false) == ({0: 1}, 2), "nearest release within 0.5 s; 19.0 is 1 s off"


def test_parse_seeds():
    assert parse_seeds("5-8") == [5, 6, 7, 8]
    assert parse_seeds("0,1,2") == [0, 1, 2]
    assert parse_seeds("3-4,9") == [3, 4, 9]


def test_rerun_row_counts_the_windows_whose_extra_still_is_not_there():
    row = lambda truth, det, holds, closed=True: dict(truth=truth, det=det, btn=1.0, kind="both stills",  # noqa: E731
                                                      window_n=2000, closed=closed, holds=holds)
    res = dict(rerun={"0.0": [row(0, 1.5, True), row(1, 2.0, True), row(2, 3.0, True)],
                      "1.0": [row(0, 1.2, True), row(1, 2.5, False), row(2, 3.5, False, closed=False)]})
    cells = [c.strip() for c in rerun_row("x", 1.0, [res]).split("|")[1:-1]]
    assert cells[2] == "3", cells
    assert cells[7] == "2 (1)", f"2 windows without the extra still, 1 of them time-out cut; got {cells[7]}"
    assert cells[9].startswith("1: +0.20"), cells[9]


@pytest.fixture(scope="module")
def own_session():
    from moladis_bench.sessions.own import generate_session

    return generate_session(3, 2.0, throws=2, hand="right").samples


@pytest.mark.parametrize("extra_s", [0.25, 1.0])
def test_a_longer_close_n_cuts_the_re_runs_window_where_the_still_is_there(own_session, extra_s):
    s = own_session
    still = compute_features(s.accel_g, s.gyro_dps, DEFAULT_SETTINGS).still
    xn = samples(extra_s)
    later = detect_windows(s, close_settings(extra_s))
    checked = 0
    for w in detect_windows(s, DEFAULT_SETTINGS):
        w2 = extended(w, xn, len(s))
        if w.closed_by_still and extra_still_holds(still, w.end, xn) and w2.end - w2.start < DEFAULT_SETTINGS.max_window_n:
            assert w2 in later, f"expected the window {w.start}-{w.end} + {xn} among close_n's, got {later}"
            checked += 1
    assert checked >= 2, f"expected at least 2 windows with the extra still there, got {checked}"


def test_latency_rows_add_the_wait_and_the_added_samples_cost():
    from moladis_bench.bench_close import latency_rows

    today, one = latency_rows([0.0, 1.0])
    cells = [c.strip() for c in today.split("|")[1:-1]]
    assert cells[5] == "1.93 - 1.93", f"today's (a0) at CPI 1.3 is device-latency.md's 1.93 s, got {cells[5]}"
    cells = [c.strip() for c in one.split("|")[1:-1]]
    # 1.93 + 1 s of wait + 476 samples at 0.15 s / 2430 (low) or 1.42 s / 2313 (high)
    assert cells[5] == "2.96 - 3.22", cells
    assert cells[7] == "low end only", cells


def test_close_row_counts_found_false_differing_and_time_out_windows():
    from moladis_bench.bench_close import close_row

    row = lambda truth, det, same, closed, kind="reversed": dict(  # noqa: E731
        truth=truth, det=det, btn=1.0, kind=kind, window_n=2000, closed=closed, same=same, rel_ms=2.0)
    res = dict(quiet_min=60.0, big=3, close={"1.0": dict(false=1, found_big=2, rows=[
        row(0, 1.1, True, True), row(1, 4.0, False, False, "opening only"), row(2, 1.3, True, True, "both stills")])})
    cells = [c.strip() for c in close_row("x", 1.0, [res]).split("|")[1:-1]]
    assert cells[1] == "1.40 (+1)" and cells[2] == "2/3" and cells[3] == "1 (0.50)", cells
    assert cells[8] == "2/3" and cells[9].startswith("1: +3.00"), cells
    assert cells[10] == "1 / 1 / 1" and cells[11] == "1", cells
