"""Our own session generator (bench/moladis_bench/sessions/own): deterministic, the left hand
the mirror of the right, the throws where the truth says with the requested speeds, and the
motion between them physically plausible (|f| near 1 g when still, no NaN, counts quantised)."""

from __future__ import annotations

import numpy as np
import pytest

from moladis.kinematics.sensors import SENSOR_MODELS
from moladis_bench.sessions.own import generate_session


@pytest.fixture(scope="module")
def pair():
    return generate_session(3, 2.0, throws=2, hand="right"), generate_session(3, 2.0, throws=2, hand="left")


def test_deterministic_and_finite(pair):
    right, _ = pair
    again = generate_session(3, 2.0, throws=2, hand="right")
    assert np.array_equal(right.samples.accel_g, again.samples.accel_g)
    assert np.all(np.isfinite(right.samples.accel_g)) and np.all(np.isfinite(right.samples.gyro_dps))
    lsb = SENSOR_MODELS["lsm9ds1_16g"].accel_g_per_lsb
    counts = right.samples.accel_g / lsb
    assert np.allclose(counts, np.round(counts), atol=1e-6)


def test_left_is_the_mirror_of_the_right(pair):
    right, left = pair
    assert np.allclose(left.samples.accel_g, right.samples.accel_g * [1, -1, 1])
    assert np.allclose(left.samples.gyro_dps, right.samples.gyro_dps * [-1, 1, -1])


def test_throws_where_the_truth_says(pair):
    right, _ = pair
    s = right.samples
    assert len(right.throws) == 2
    for t in right.throws:
        assert t["start_s"] < t["release_s"] < t["end_s"]
        assert 12.0 <= t["peak_speed_mps"] <= 26.5
        k = int(np.searchsorted(s.time_s, t["release_s"]))
        # Release is in the delivery: the fastest rotation and the largest load are near it.
        near = slice(k - 150, k + 150)
        assert np.linalg.norm(s.gyro_dps[near], axis=1).max() > 500
        assert np.linalg.norm(s.accel_g[near], axis=1).max() > 7


def test_stills_read_one_g(pair):
    right, _ = pair
    s = right.samples
    quiet = np.linalg.norm(s.gyro_dps, axis=1) < 2.0
    norm = np.linalg.norm(s.accel_g[quiet], axis=1)
    assert quiet.sum() > 476 * 10
    assert np.median(np.abs(norm - 1.0)) < 0.02
