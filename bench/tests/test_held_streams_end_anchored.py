"""Over the wire: a session from the blind generator (every detected window there has no still
before the wind-up, so the device runs each from its closing still: end-anchored, SPEC 4.7)
through the device core (`moladis-devsim --continuous ... --held-streams`), each held stream
decoded and processed by the server as an upload is (crud/throws.py decode_and_process).

The server must say the same as the device (peak within 1 %), and everything must run forward:
the header flag set where devsim says "reversed", the samples in measured order, the server's
and the device's fastest sample at the release devsim prints (counted from the window's start),
the velocity pointing the way the path moves. Needs the firmware host build (make setup-test /
COMMON.md's cmake line): the devsim binary is build/firmware/moladis-devsim or $MOLADIS_DEVSIM.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from moladis.app.crud.throws import decode_and_process
from moladis.frames import decode_capture_log, decode_throw_summary

REPO = Path(__file__).resolve().parents[2]
DEVSIM = Path(os.environ.get("MOLADIS_DEVSIM", REPO / "build" / "firmware" / "moladis-devsim"))
ODR_HZ = 476.0


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    if not DEVSIM.exists():
        pytest.fail(f"expected the device simulator at {DEVSIM} (build firmware/ first: cmake -S firmware -B "
                    "build/firmware && cmake --build build/firmware), found nothing")
    out = tmp_path_factory.mktemp("held")
    env = dict(os.environ, PYTHONPATH=str(REPO / "bench"))
    subprocess.run([sys.executable, "-m", "moladis_bench.sessions.blind", "--seed", "5", "--minutes", "2",
                    "--throws", "2", "--out", str(out)], check=True, env=env, capture_output=True)
    csv = out / "blind_seed5.csv"
    streams = out / "streams"
    streams.mkdir()
    run = subprocess.run([str(DEVSIM), "--continuous", str(csv), "--held-streams", str(streams)],
                         check=True, capture_output=True, text=True)
    lines = [json.loads(line) for line in run.stdout.splitlines() if '"start_s"' in line]
    index = json.loads((streams / "held.json").read_text())
    assert len(index["held"]) == len(lines) >= 2, (run.stdout, index)
    return [(line, (streams / h["log"]).read_bytes(), bytes.fromhex(h["summary_hex"]))
            for line, h in zip(lines, index["held"], strict=True)]


def test_the_blind_sessions_windows_are_end_anchored_and_flagged(held):
    for line, log, _ in held:
        assert line["reversed"], line
        assert decode_capture_log(log).header.end_anchored, f"header flags bit 2 clear for {line}"


def test_the_server_gives_the_devices_peak_at_the_release_in_forward_time(held):
    for line, log, summary in held:
        processed = decode_and_process(log)
        r = processed.result
        device_peak = decode_throw_summary(summary).peak_speed_cmps / 100.0
        assert r.peak_speed_mps == pytest.approx(device_peak, rel=0.01), line
        assert r.peak_speed_mps == pytest.approx(line["peak_speed_mps"], rel=0.01), line
        t = decode_throw_summary(summary)
        assert t.has_interval, line
        assert (r.peak_speed_low_mps, r.peak_speed_high_mps) == pytest.approx(
            (t.peak_speed_low_cmps / 100.0, t.peak_speed_high_cmps / 100.0), rel=0.01), "the device's interval"
        release_in_window_s = line["release_s"] - line["start_s"]
        print(f"held {processed.session.header.capture_id}: device {device_peak:.2f} m/s, server "
              f"{r.peak_speed_mps:.4f} m/s ({100 * (r.peak_speed_mps / device_peak - 1):+.2f} %), release "
              f"devsim {release_in_window_s:.4f} s / server {r.peak_time_s:.4f} s into the window")
        assert np.all(np.diff(r.time_s) > 0)
        assert abs(r.peak_time_s - release_in_window_s) <= 2.5 / ODR_HZ, (r.peak_time_s, line)
        assert r.time_s[r.peak_index] == pytest.approx(r.peak_time_s)
        # Forward velocity: the path moves the way the velocity points at the release.
        k = r.peak_index
        assert float(np.dot(r.position_m[k + 2] - r.position_m[k - 2], r.velocity_mps[k])) > 0, line
        # Anchored at the closing still: the path ends there.
        np.testing.assert_allclose(r.position_m[-1], 0.0, atol=1e-9)


def test_the_devices_trajectory_frames_run_forward_too(held):
    for line, log, _ in held:
        s = decode_capture_log(log)
        stride = s.header.traj_stride
        traj = np.asarray(s.trajectory, dtype=np.float64)
        assert stride > 0 and len(traj) == -(-len(s.raw) // stride)
        time_s = np.cumsum([row[0] for row in s.raw]) * 1e-6
        k = int(np.argmax(traj[:, 6]))
        assert abs(time_s[k * stride] - (line["release_s"] - line["start_s"])) <= (stride + 1) / ODR_HZ, line
        assert traj[k, 6] / 1000.0 == pytest.approx(line["peak_speed_mps"], rel=0.01), line
        step = traj[min(k + 2, len(traj) - 1), :3] - traj[max(k - 2, 0), :3]
        assert float(np.dot(step, traj[k, 3:6])) > 0, f"device velocity against its path for {line}"
        assert np.all(np.abs(traj[-1, :3]) <= 2), "the device's path ends at the closing still (within 2 mm)"
