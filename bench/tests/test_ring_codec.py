"""bench_ring_codec's numpy twin of windowEncode's length against the device's codec built for
the host, and the ring arithmetic the round-11 sizing rests on."""

from __future__ import annotations

import numpy as np

from moladis_bench.bench_reach import median_ci
from moladis_bench.bench_ring_codec import (INDEX_BYTES, RING_BYTES_TODAY, SAMPLE_BYTES, CppCodec,
                                            block_bytes, bytes_for_reach, ring_reach)


def _stream(n: int, seed: int) -> np.ndarray:
    """Packed samples with the codec's hard cases: jittered dt, slow drifts, noise, jumps that
    escape (quotient >= 16 ones), int16 wrap-around, a constant channel."""
    rng = np.random.default_rng(seed)
    x = np.zeros((n, 10), dtype=np.int64)
    x[:, 0] = 2101 + rng.integers(-3, 4, n)
    x[0, 0] = 0
    for c in range(1, 7):
        x[:, c] = np.cumsum(rng.normal(0, 30, n)).astype(np.int64) + rng.integers(-5, 6, n)
    x[n // 3, 2] += 20000  # a jump: escaped residuals
    x[n // 2:, 4] = 32767  # saturated (clipped axis)
    x[:, 7:] = 0  # no magnetometer
    x[:, 1:] = np.clip(x[:, 1:], -32768, 32767)
    return x


def test_the_twin_equals_the_devices_window_encode(tmp_path):
    cpp = CppCodec(tmp_path)
    x = _stream(4000, seed=3)
    for b in (32, 50, 238, 476):
        twin = block_bytes(x, b)
        got = [cpp.encode_len(x[i * b:(i + 1) * b]) for i in range(len(twin))]
        assert twin.tolist() == got, f"block {b}: twin {twin.tolist()[:5]}..., windowEncode {got[:5]}..."


def test_a_still_block_compresses_and_noise_does_not():
    still = np.zeros((476, 10), dtype=np.int64)
    still[1:, 0] = 2101
    assert block_bytes(still, 476)[0] < 0.1 * 476 * SAMPLE_BYTES
    rng = np.random.default_rng(0)
    noise = rng.integers(-32768, 32768, (476, 10))
    noise[:, 0] = rng.integers(0, 65536, 476)
    assert block_bytes(noise, 476)[0] > 476 * SAMPLE_BYTES  # incompressible: escapes cost 33 bits


def test_ring_arithmetic_on_equal_blocks():
    b, size = 32, 100
    sizes = np.full(10_000, size)
    room = RING_BYTES_TODAY - b * SAMPLE_BYTES
    held = ring_reach(sizes, b, RING_BYTES_TODAY)
    assert set(held.tolist()) == {room // (size + INDEX_BYTES) * b / 476}
    k = int(np.ceil(8 * 476 / b))
    assert bytes_for_reach(sizes, b, 8.0) == k * (size + INDEX_BYTES) + b * SAMPLE_BYTES


def test_median_ci_holds_the_median_and_collapses_on_constant_data():
    rng = np.random.default_rng(1)
    m, lo, hi = median_ci(list(rng.normal(1.0, 1.0, 200)), rng)
    assert lo < m < hi and hi - lo < 0.6
    assert median_ci([0.3] * 20, rng) == (0.3, 0.3, 0.3)
