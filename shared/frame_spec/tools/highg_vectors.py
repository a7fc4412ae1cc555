"""Vectors of the high-g add-on (spec_version 2, SPEC 4.5): valid dual captures and their errors.

Imported by make_vectors.py, which owns the vector table (`add`) and the v1 building blocks.
"""

from __future__ import annotations

import random
import struct
from collections.abc import Callable

from moladis.frames import Session
from moladis.frames.model import HighGHeader
from moladis.frames.stream import (
    HEADER_BODY_BYTES,
    T_HEADER,
    T_HIGHG,
    T_RAW,
    T_TRAJ,
    frame,
    header_body,
    highg_body,
)

# A 90-degree turn about z (the add-on mounted rotated on the strap): x_imu = -y_highg, y_imu = x_highg.
ROT_Z90_PPM = (0, -1000000, 0, 1000000, 0, 0, 0, 0, 1000000)


def dual(session: Callable[..., Session], n_raw: int, n_highg: int, *, per_frame: int = 8,
         part: str = "ADXL375", range_g: int = 200, scale_ng: int = 49000000, odr_mhz: int = 800000,
         rotation=None, t0_us: int = 0, seed: int = 11, **kw) -> Session:
    """A v1 test session plus the high-g block and `n_highg` samples at `odr_mhz`."""
    s = session(n_raw, seed=seed, **kw)
    rng = random.Random(seed)
    s.header.spec_version = 2
    s.header.highg = HighGHeader(part=part, per_frame=per_frame, range_g=range_g, scale_ng=scale_ng,
                                 odr_mhz=odr_mhz, sample_count=n_highg,
                                 rotation_ppm=rotation or HighGHeader().rotation_ppm)
    s.highg = [(rng.randint(-4000, 4000), rng.randint(-4000, 4000), rng.randint(-4000, 4000))
               for _ in range(n_highg)]
    period_us = 1e9 / odr_mhz
    s.highg_frame_t_us = [t0_us + round(i * period_us) for i in range(0, n_highg, per_frame)]
    return s


def valid(add, session, log_of) -> None:
    add("log_dual_adxl375_mtu247", "log",
        log_of(dual(session, 6, 20, traj_stride=2, rpf=4, tpf=2)),
        "spec_version 2: an ADXL375 add-on (+-200 g, 49 mg/LSB, 800 Hz, axes parallel), 20 high-g samples "
        "in frames of 8 between the RawSamples and the Trajectory frames, MTU 247.")
    add("log_dual_h3lis331dl_mtu23", "log",
        log_of(dual(session, 7, 17, per_frame=5, part="H3LIS331DL", range_g=400, scale_ng=12187500,
                    odr_mhz=1000000, rotation=ROT_Z90_PPM, has_mag=True, rpf=3), 18),
        "spec_version 2: an H3LIS331DL at +-400 g (195 mg/digit, left-justified: 12187500 ng per 16-bit LSB), "
        "1000 Hz, mounted turned 90 degrees about z, magnetometer, MTU 23.")
    s = dual(session, 3, 4, per_frame=255, t0_us=-800, seed=12)
    s.highg[0] = (32767, -32768, 0)
    s.highg_frame_t_us = [-(2**31)]
    add("log_dual_extremes", "log", log_of(s),
        "spec_version 2 extremes: the first high-g frame starts before raw sample 0 (t_first_us -2^31), "
        "int16 extremes, per_frame 255.")


def invalid(add, session, stream_log, with_end) -> None:
    s = dual(session, 4, 10, per_frame=4, traj_stride=2, rpf=4, tpf=2)
    h = header_body(s.header)
    hdr = frame(T_HEADER, h)
    raw = frame(T_RAW, _raw(s))
    g = s.highg
    hg = [frame(T_HIGHG, highg_body(i, s.highg_frame_t_us[k], g[i:i + 4])) for k, i in enumerate(range(0, 10, 4))]
    traj = frame(T_TRAJ, struct.pack("<IB", 0, 2) + struct.pack("<6hH", 1, 2, 3, 4, 5, 6, 7) * 2)
    def at(p: int) -> int:  # log offset of stream position p in 242-byte chunks
        return (p // 242) * 246 + 4 + p % 242

    p_hg = len(hdr) + len(raw)  # stream position of the first frame after the RawSamples
    body_of = lambda b: stream_log(frame(T_HEADER, bytes(b)) + raw + b"".join(hg) + traj, 242)  # noqa: E731

    add("log_v2_header_v1_length", "log", stream_log(frame(T_HEADER, h[:HEADER_BODY_BYTES]) + raw, 242),
        "A spec_version 2 header of 138 bytes (the v1 length): the high-g block is missing.",
        error="bad_length", offset=4)
    for name, off, value, what in (
        ("part", 138, 3, "high-g part 3"), ("part_zero", 138, 0, "high-g part 0"),
        ("per_frame", 139, 0, "high-g per_frame 0"), ("odr", 146, 0, "high-g odr_mhz 0"),
        ("sample_count", 150, 0, "high-g sample_count 0"),
    ):
        b = bytearray(h)
        if off >= 146:
            b[off:off + 4] = struct.pack("<I", value)
        else:
            b[off] = value
        add(f"log_v2_bad_field_highg_{name}", "log", body_of(b), f"A spec_version 2 header with {what}.",
            error="bad_field", offset=4)
    v1 = session(4, traj_stride=2, rpf=4, tpf=2, seed=11)
    v1_hdr = frame(T_HEADER, header_body(v1.header))
    add("log_v1_meets_highg_frame", "log", stream_log(v1_hdr + frame(T_RAW, _raw(v1)) + hg[0], 242),
        "A version-1 session carrying a HighGSamples frame: what a v1 decoder answers for the add-on's frame.",
        error="unknown_frame_type", offset=at(len(v1_hdr) + len(frame(T_RAW, _raw(v1)))))
    add("log_v2_unknown_frame_type_6", "log", stream_log(hdr + raw + frame(6, bytes(9)), 242),
        "A frame of type 6 in a spec_version 2 session.", error="unknown_frame_type", offset=at(p_hg))
    add("log_highg_short_body", "log", stream_log(hdr + raw + frame(T_HIGHG, bytes(8)), 242),
        "A HighGSamples body of 8 bytes, shorter than its 9-byte prefix.", error="bad_length", offset=at(p_hg))
    add("log_highg_count_zero", "log", stream_log(hdr + raw + frame(T_HIGHG, struct.pack("<IBi", 0, 0, 0)), 242),
        "A HighGSamples frame with count 0.", error="bad_field", offset=at(p_hg))
    add("log_highg_count_above_per_frame", "log",
        stream_log(hdr + raw + frame(T_HIGHG, highg_body(0, 0, g[:5])), 242),
        "A HighGSamples frame of 5 samples while highg.per_frame is 4.", error="bad_field", offset=at(p_hg))
    add("log_highg_length_mismatch", "log",
        stream_log(hdr + raw + frame(T_HIGHG, highg_body(0, 0, g[:2]) + b"\x00"), 242),
        "A HighGSamples frame of count 2 with one byte too many.", error="bad_length", offset=at(p_hg))
    add("log_highg_index_mismatch", "log",
        stream_log(hdr + raw + hg[0] + frame(T_HIGHG, highg_body(5, 0, g[4:8])), 242),
        "The second HighGSamples frame says first_index 5 after 4 samples.", error="sample_index_mismatch",
        offset=at(p_hg + len(hg[0])))
    add("log_highg_too_many", "log",
        stream_log(hdr + raw + hg[0] + hg[1] + frame(T_HIGHG, highg_body(8, 0, g[:4])), 242),
        "Twelve high-g samples arrive for a highg.sample_count of 10.", error="count_mismatch",
        offset=at(p_hg + len(hg[0]) + len(hg[1])))
    add("log_highg_missing_at_end", "log", stream_log(with_end(hdr + raw + hg[0] + hg[1] + traj, 4, 2), 242),
        "The SessionEnd arrives after 8 of 10 high-g samples (CRC and v1 counts right).", error="count_mismatch",
        offset=at(p_hg + len(hg[0]) + len(hg[1]) + len(traj)))
    add("log_raw_after_highg", "log", stream_log(hdr + hg[0] + raw, 242),
        "A RawSamples frame after a HighGSamples frame.", error="unexpected_frame", offset=at(len(hdr) + len(hg[0])))
    add("log_highg_after_trajectory", "log", stream_log(hdr + raw + hg[0] + traj + hg[1], 242),
        "A HighGSamples frame after a Trajectory frame.", error="unexpected_frame",
        offset=at(p_hg + len(hg[0]) + len(traj)))


def _raw(s: Session) -> bytes:
    from moladis.frames.stream import raw_body

    return raw_body(0, s.raw, s.header.has_mag)
