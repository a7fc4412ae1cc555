"""Round 11, the device side sized: how long a ring fits in today's ring bytes if the ring is
held compressed with the session vault's lossless codec (firmware/lib/core/src/window_codec.cpp).

    PYTHONPATH=bench .venv/bin/python -m moladis_bench.bench_ring_codec --seeds 0,1,2 \\
        --minutes 20 [--blind2 DIR] [--check-cpp]

Each session stream is packed as the device packs it (PackedSample, 20 B: dt_us, accel, gyro, mag
counts of the LSM9DS1 at 16 g / 2000 dps, as score.py runs devsim; mag 0 when the CSV has none)
and cut into ring blocks of B samples, each block encoded on its own (windowEncode of B samples:
prediction restarts at the block, so any block decodes alone: the random access the detector's
copy-out needs). The encoded size is computed by a numpy twin of windowEncode's bit count;
--check-cpp builds the device's codec for the host (window_codec_shim.cpp, g++) and asserts the
twin's byte count equals windowEncode's on every block.

Ring: today's ring holds ContinuousSampler::ringSamplesNeeded() = 2,905 samples (6 s window +
48 look-ahead + 1) of 20 B = 58,100 B. A compressed ring in the same bytes keeps one raw block
being filled (B x 20 B) and, per compressed block, INDEX_BYTES of index (its byte offset and its
first sample's time stamp: the time a window starts at without decoding the ring). Held seconds
at each moment = the whole compressed blocks that fit behind the raw one; "worst" is the least
over every moment of every stream, and bytes needed for a reach is the most over every moment."""

from __future__ import annotations

import argparse
import ctypes
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from moladis.detect.features import sensor_scales, to_counts
from moladis.kinematics import ImuSamples, read_capture_csv

from .bench_detection import generate

ROOT = Path(__file__).resolve().parents[2]
ODR_HZ = 476
SAMPLE_BYTES = 20  # sizeof(PackedSample)
RING_SAMPLES_TODAY = 2856 + 48 + 1  # ringSamplesNeeded(): kCaptureSamples + kDetectLookahead + 1
RING_BYTES_TODAY = RING_SAMPLES_TODAY * SAMPLE_BYTES
INDEX_BYTES = 8
RICE_BLOCK = 32  # kWindowCodecBlock
ESCAPE_ONES, RAW_BITS = 16, 17
LSM9DS1_MAG_UT_PER_COUNT = 0.014  # server/moladis/kinematics/sensors.py, the LSM9DS1 at 4 gauss


def packed(s: ImuSamples, sensor: str = "lsm9ds1_16g") -> np.ndarray:
    """(n, 10) int64: dt_us (uint16, 0 first), accel xyz, gyro xyz, mag xyz counts."""
    c = sensor_scales(sensor)
    t_us = np.rint(np.asarray(s.time_s, dtype=np.float64) * 1e6).astype(np.int64)
    dt = np.concatenate([[0], np.minimum(np.diff(t_us), 0xFFFF)])
    a = to_counts(s.accel_g, c.accel_g_per_count)
    g = to_counts(s.gyro_dps, c.gyro_dps_per_count)
    m = (np.zeros_like(a) if s.mag_uT is None else to_counts(s.mag_uT, LSM9DS1_MAG_UT_PER_COUNT))
    return np.column_stack([dt, a, g, m])


def block_bytes(x: np.ndarray, b: int) -> np.ndarray:
    """windowEncode's length for each whole block of b samples of x (numpy twin)."""
    nb = len(x) // b
    blk = x[: nb * b].reshape(nb, b, 10)
    p1 = np.zeros_like(blk)
    p2 = np.zeros_like(blk)
    p1[:, 1:] = blk[:, :-1]
    p2[:, 2:] = blk[:, :-2]
    pred = 2 * p1 - p2
    pred[:, :, 0] = p1[:, :, 0]  # dt: the previous value
    pred[:, 1] = p1[:, 1]
    pred[:, 0] = 0
    r = blk - pred
    r = ((r + 32768) % 65536) - 32768  # modulo 2^16, recentred (int16)
    z = np.where(r >= 0, 2 * r, -2 * r - 1)
    bits = np.zeros(nb, dtype=np.int64)
    for s0 in range(0, b, RICE_BLOCK):
        zz = z[:, s0:s0 + RICE_BLOCK, :]  # (nb, <=32, 10)
        best = None
        for k in range(16):
            q = zz >> k
            cost = np.where(q >= ESCAPE_ONES, ESCAPE_ONES + RAW_BITS, q + 1 + k).sum(axis=1)  # (nb, 10)
            best = cost if best is None else np.minimum(best, cost)
        bits += (best + 4).sum(axis=1)
    return (bits + 7) // 8


class CppCodec:
    """The device's windowEncode, built for the host from the committed shim."""

    def __init__(self, workdir: Path) -> None:
        so = workdir / "window_codec.so"
        cmd = ["g++", "-O2", "-shared", "-fPIC", f"-I{ROOT}/firmware/lib/core/src",
               f"-I{ROOT}/firmware/lib/frame_spec/src", str(ROOT / "bench/moladis_bench/window_codec_shim.cpp"),
               str(ROOT / "firmware/lib/core/src/window_codec.cpp"), "-o", str(so)]
        subprocess.run(cmd, check=True)
        self.lib = ctypes.CDLL(str(so))
        self.lib.moladis_window_encode.restype = ctypes.c_uint32
        self.lib.moladis_window_encode.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_char_p, ctypes.c_uint32]
        self.lib.moladis_window_encoded_bytes_max.argtypes = [ctypes.c_uint32]
        self.lib.moladis_window_encoded_bytes_max.restype = ctypes.c_uint32
        got = self.lib.moladis_packed_sample_bytes()
        if got != SAMPLE_BYTES:
            raise RuntimeError(f"PackedSample: expected {SAMPLE_BYTES} bytes, the host build has {got}")

    def encode_len(self, block: np.ndarray) -> int:
        raw = np.zeros(len(block), dtype=[("dt", "<u2"), ("v", "<i2", (9,))])
        raw["dt"] = block[:, 0]
        raw["v"] = block[:, 1:]
        cap = self.lib.moladis_window_encoded_bytes_max(len(block))
        out = ctypes.create_string_buffer(cap)
        return self.lib.moladis_window_encode(raw.ctypes.data, len(block), out, cap)


def ring_reach(sizes: np.ndarray, b: int, ring_bytes: int) -> np.ndarray:
    """Seconds held at each block boundary: the whole compressed blocks (with their index) that
    fit behind one raw block being filled."""
    room = ring_bytes - b * SAMPLE_BYTES
    c = np.concatenate([[0], np.cumsum(sizes + INDEX_BYTES)])
    # For each end i (blocks 0..i-1 done), the smallest start s with c[i] - c[s] <= room.
    ends = np.arange(1, len(c))
    starts = np.searchsorted(c, c[ends] - room, side="left")
    full = starts > 0  # only moments where the ring is full (older blocks already dropped)
    return (ends[full] - starts[full]) * b / ODR_HZ


def bytes_for_reach(sizes: np.ndarray, b: int, reach_s: float) -> int:
    """Ring bytes that hold reach_s at every moment of the stream: the raw block plus the most
    the last ceil(reach_s / block) compressed blocks and their index ever took."""
    k = int(np.ceil(reach_s * ODR_HZ / b))
    c = np.concatenate([[0], np.cumsum(sizes + INDEX_BYTES)])
    if len(c) <= k:
        return -1
    return int((c[k:] - c[:-k]).max()) + b * SAMPLE_BYTES


def streams(args) -> list[tuple[str, np.ndarray]]:
    out = []
    for gen in [g for g in args.generators.split(",") if g]:
        for seed in map(int, args.seeds.split(",")):
            samples, _, _ = generate(gen, seed, args.minutes, "right")
            out.append((f"{gen} {seed}", packed(samples)))
    if args.blind2:
        for csv in sorted(args.blind2.glob("*.csv")):
            out.append((csv.stem, packed(read_capture_csv(csv))))
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_ring_codec", description=__doc__.splitlines()[0])
    p.add_argument("--generators", default="own,blind")
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--minutes", type=float, default=20.0)
    p.add_argument("--blind2", type=Path)
    p.add_argument("--blocks", default="32,119,238,476,952", help="ring block sizes, samples")
    p.add_argument("--reaches", default="6,8,10,12")
    p.add_argument("--check-cpp", action="store_true", help="assert the twin against the device's windowEncode")
    args = p.parse_args(argv)
    blocks = [int(x) for x in args.blocks.split(",")]
    reaches = [float(x) for x in args.reaches.split(",")]
    data = streams(args)
    cpp = None
    checked = 0
    tmp = tempfile.TemporaryDirectory()
    if args.check_cpp:
        cpp = CppCodec(Path(tmp.name))
    head = ("| block samples (s) | sessions | samples | compressed / raw, all | worst block | blocks over 40 % "
            "| held in 58,100 B: worst s | median s | " + " | ".join(f"bytes for {r:g} s (worst moment)" for r in reaches) + " |")
    lines = [head, "|" + "---|" * (8 + len(reaches))]
    for b in blocks:
        sizes_all, held_all, need = [], [], {r: 0 for r in reaches}
        for name, x in data:
            sizes = block_bytes(x, b)
            if cpp is not None:
                for i in range(len(sizes)):
                    got = cpp.encode_len(x[i * b:(i + 1) * b])
                    if got != sizes[i]:
                        raise AssertionError(f"{name} block {i} of {b}: twin {sizes[i]} B, windowEncode {got} B")
                    checked += 1
            sizes_all.append(sizes)
            held_all.append(ring_reach(sizes, b, RING_BYTES_TODAY))
            for r in reaches:
                need[r] = max(need[r], bytes_for_reach(sizes, b, r))
        s = np.concatenate(sizes_all)
        h = np.concatenate(held_all)
        raw = b * SAMPLE_BYTES
        lines.append(f"| {b} ({b / ODR_HZ:.2f}) | {len(data)} | {len(s) * b:,} | {100 * s.sum() / (len(s) * raw):.1f} % "
                     f"| {100 * s.max() / raw:.1f} % | {int((s > 0.4 * raw).sum())} of {len(s):,} "
                     f"| {h.min() if len(h) else float('nan'):.2f} | {np.median(h) if len(h) else float('nan'):.2f} | "
                     + " | ".join(f"{need[r]:,}" for r in reaches) + " |")
    print("\n".join(lines))
    if cpp is not None:
        print(f"\nThe twin equals the device's windowEncode on all {checked:,} blocks.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
