"""Over the wire, with the high-g add-on: a session from our own generator with the add-on's
columns (`--sensor lsm9ds1_16g+adxl375`) through the device core in continuous mode with the
add-on attached (`moladis-devsim --continuous ... --highg adxl375 --held-streams`), each held
stream decoded and processed by the server as an upload is (crud/throws.py decode_and_process).

Every held throw carries the add-on (spec_version 2); the server gives the device's peak and
interval (within 1 %), end-anchored ones included: the server turns their add-on samples as the
device does (crud/end_anchored.py reversed_highg, firmware highg.cpp HighGWindow::reversed).
Before round 6 the device sent no add-on samples in continuous mode and the server refused an
end-anchored capture that had them (422). Needs the firmware host build, as
test_held_streams_end_anchored.py does.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from moladis.app.crud.throws import decode_and_process
from moladis.frames import decode_capture_log, decode_throw_summary

REPO = Path(__file__).resolve().parents[2]
DEVSIM = Path(os.environ.get("MOLADIS_DEVSIM", REPO / "build" / "firmware" / "moladis-devsim"))


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    if not DEVSIM.exists():
        pytest.fail(f"expected the device simulator at {DEVSIM} (build firmware/ first: cmake -S firmware -B "
                    "build/firmware && cmake --build build/firmware), found nothing")
    out = tmp_path_factory.mktemp("held_highg")
    env = dict(os.environ, PYTHONPATH=str(REPO / "bench"))
    subprocess.run([sys.executable, "-m", "moladis_bench.sessions.own", "--seed", "21", "--minutes", "4",
                    "--throws", "4", "--sensor", "lsm9ds1_16g+adxl375", "--out", str(out)],
                   check=True, env=env, capture_output=True)
    csv = out / "own_seed21.csv"
    streams = out / "streams"
    streams.mkdir()
    run = subprocess.run([str(DEVSIM), "--continuous", str(csv), "--highg", "adxl375", "--held-streams",
                          str(streams)], check=True, capture_output=True, text=True)
    lines = [json.loads(line) for line in run.stdout.splitlines() if '"start_s"' in line]
    index = json.loads((streams / "held.json").read_text())
    assert len(index["held"]) == len(lines) >= 3, (run.stdout, index)
    return [(line, (streams / h["log"]).read_bytes(), bytes.fromhex(h["summary_hex"]))
            for line, h in zip(lines, index["held"], strict=True)]


def test_every_held_throw_carries_the_add_on_of_its_window(held):
    for line, log, _ in held:
        s = decode_capture_log(log)
        assert s.header.highg is not None, f"no add-on in the held stream of {line}"
        assert len(s.highg) == line["highg_samples"] > 0, line
        assert s.header.end_anchored == line["reversed"], line


def test_the_server_gives_the_devices_fused_peak_and_interval_end_anchored_ones_too(held):
    end_anchored = 0
    for line, log, summary in held:
        processed = decode_and_process(log)
        r = processed.result
        t = decode_throw_summary(summary)
        device_peak = t.peak_speed_cmps / 100.0
        print(f"held {processed.session.header.capture_id}{' end-anchored' if line['reversed'] else ''}: device "
              f"{device_peak:.2f} [{t.peak_speed_low_cmps / 100:.2f}, {t.peak_speed_high_cmps / 100:.2f}], server "
              f"{r.peak_speed_mps:.4f} [{r.peak_speed_low_mps:.4f}, {r.peak_speed_high_mps:.4f}] m/s, "
              f"fused {r.highg_fused}, {len(processed.session.highg)} add-on samples")
        assert r.peak_speed_mps == pytest.approx(device_peak, rel=0.01), line
        assert t.has_interval, line
        assert (r.peak_speed_low_mps, r.peak_speed_high_mps) == pytest.approx(
            (t.peak_speed_low_cmps / 100.0, t.peak_speed_high_cmps / 100.0), rel=0.01), "the device's interval"
        if "accel_clipped" not in line["flags"] and r.clipped_ms > 0:
            assert r.highg_fused, f"a clipped throw the device fused is not fused on the server: {line}"
        end_anchored += bool(processed.session.header.end_anchored)
    assert end_anchored >= 1, "the session must have an end-anchored window with the add-on"
