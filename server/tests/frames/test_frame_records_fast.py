"""The capture log's records read at once (stream._Records._in_order) against the record loop."""

from __future__ import annotations

import pytest

from moladis.frames import FrameError, capture_log_from_imu, decode_capture_log
from moladis.frames import stream
from moladis.kinematics import simulate_throw


class _LoopOnly(stream._Records):
    def _in_order(self, data: bytes) -> bool:  # noqa: ARG002 - the record loop, always
        return False


def _records(log: bytes) -> list[tuple[int, int]]:
    """(record offset, record length) in log order."""
    out, o = [], 0
    while o < len(log):
        length = log[o] | log[o + 1] << 8
        out.append((o, length))
        o += 2 + length
    return out


@pytest.mark.parametrize("mtu", [23, 185, 247])
def test_an_in_order_log_is_read_at_once_and_the_same_as_by_the_loop(mtu: int) -> None:
    samples, _ = simulate_throw(5)
    log = capture_log_from_imu(samples, mtu=mtu)
    fast, loop = stream._Records(log), _LoopOnly(log)
    assert stream._Records._in_order(stream._Records.__new__(stream._Records), log)  # the short path ran
    assert (fast.offsets, fast.chunk_bytes, fast.stream, fast.log_length) == (
        loop.offsets, loop.chunk_bytes, loop.stream, loop.log_length)


def test_records_out_of_order_are_read_by_the_loop_and_a_gap_still_named() -> None:
    samples, _ = simulate_throw(5)
    log = capture_log_from_imu(samples)
    recs = _records(log)
    (a, la), (b, lb) = recs[0], recs[1]
    swapped = log[b:b + 2 + lb] + log[a:a + 2 + la] + log[b + 2 + lb:]
    assert not stream._Records._in_order(stream._Records.__new__(stream._Records), swapped)
    assert decode_capture_log(swapped).raw == decode_capture_log(log).raw  # reassembled by seq
    c, lc = recs[2]
    gap = log[:c] + log[c + 2 + lc:]
    with pytest.raises(FrameError) as err:
        decode_capture_log(gap)
    assert err.value.code == "sequence_gap" and "notifications 2 missing" in err.value.detail
