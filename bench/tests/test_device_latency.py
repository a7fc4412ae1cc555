"""bench_device_latency's own arithmetic: session.bin holds the counts moladis-devsim reads from
the same CSV (tools/capture_csv.cpp: nearbyint, saturation, llround of microseconds), and the
radio time follows the stated connection interval, packets an event and LL payload."""

from __future__ import annotations

import struct

import pytest

from moladis_bench.bench_device_latency import link_s, packet_s, write_session_bin


def test_session_bin_holds_the_counts_devsim_would_read(tmp_path):
    csv = tmp_path / "s.csv"
    csv.write_text("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,mx_uT,my_uT,mz_uT\n"
                   "10.0,1.0,-0.000366,30.0,0.07,-0.105,2500.0,14.0,0.007,-0.021\n"
                   "10.0021,0,0,0,0,0,0,0,0,0\n")
    assert write_session_bin(csv, tmp_path / "s.bin") == 2
    b = (tmp_path / "s.bin").read_bytes()
    assert b[:4] == b"MLSS" and struct.unpack_from("<IB", b, 4) == (2, 1)
    first = struct.unpack_from("<I9h", b, 12)
    # 1 g / 0.732 mg = 1366.12 -> 1366; -0.5 count -> -0 (half to even); 30 g saturates at 32767;
    # 0.07 dps -> 1, -0.105 dps = -1.5 -> -2 (half to even); 2500 dps saturates; mag / 0.014 uT.
    # 0.007 uT / 0.014 is 0.5000000000000001 in doubles, as in C: 1.
    assert first == (0, 1366, 0, 32767, 1, -2, 32767, 1000, 1, -2)
    second = struct.unpack_from("<I9h", b, 12 + 22)
    assert second[0] == 2100  # (10.0021 - 10.0) s in us, rounded half away from zero


def test_session_bin_refuses_a_csv_without_the_capture_columns(tmp_path):
    csv = tmp_path / "bad.csv"
    csv.write_text("t,ax\n0,1\n")
    with pytest.raises(ValueError, match="expected time_s"):
        write_session_bin(csv, tmp_path / "bad.bin")


def test_radio_time_counts_events_at_the_stated_interval():
    # 158 notifications of 244 B in one 251 B PDU each, 2 an event at 15 ms: 79 events.
    assert link_s(158, 244, 0.015, 2, 251) == pytest.approx(79 * 0.015)
    # Without DLE each one is ceil(251 / 27) = 10 PDUs: ten times the events at 1 PDU an event.
    assert link_s(158, 244, 0.015, 1, 27) == pytest.approx(1580 * 0.015)
    # Air time caps an event: a 251 B PDU round is ~2.5 ms, so at most 3 fit 7.5 ms.
    assert int(0.0075 / packet_s(251)) == 2 or int(0.0075 / packet_s(251)) == 3
    assert link_s(158, 244, 0.0075, 6, 251) == link_s(158, 244, 0.0075, int(0.0075 / packet_s(251)), 251)
