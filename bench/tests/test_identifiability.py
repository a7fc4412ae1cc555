"""The identifiability benchmark's twins really are invisible to the recording."""

import numpy as np

from moladis.kinematics import quaternion as quat
from moladis_bench.bench_identifiability import ideal_and_recorded, peak_range
from moladis.kinematics.clipping import detect_clipping
from moladis.kinematics.types import STANDARD_GRAVITY_MPS2

# A fast bmi270 throw of segment_chain whose one clipped axis lasts ~0.3 s.
THROW = ("segment_chain", 5, "bmi270", 25.99)


def test_the_fastest_twin_reads_the_same_and_ends_at_rest():
    r = peak_range(*THROW)
    assert r is not None and r.truth_within_bound
    assert r.low_mps <= r.true_peak_mps <= r.high_mps
    # The twin exists and is not the throw itself.
    assert r.high_mps > 1.05 * r.true_peak_mps
    ideal, recorded, truth = ideal_and_recorded(*THROW)
    clip = detect_clipping(recorded.accel_g, 16.0)
    rot = quat.to_matrix(truth.quaternion_wxyz)
    force = STANDARD_GRAVITY_MPS2 * ideal.accel_g
    t = truth.time_s
    impulse = np.zeros(3)
    assert r.delta_high and any(np.abs(d).max() > 9.81 for _, _, d in r.delta_high)
    for axis, rows, delta in r.delta_high:
        sign = np.sign(recorded.accel_g[rows, axis])
        level = STANDARD_GRAVITY_MPS2 * np.abs(clip.level_g[axis, (sign > 0).astype(int)])
        # Every saturated reading stays saturated (or, where noise clipped a truth just below the
        # level, no lower than the truth): the recording is unchanged.
        floor = np.minimum(level, sign * force[rows, axis])
        assert np.all(sign * (force[rows, axis] + delta) >= floor - 1e-6)
        w = np.gradient(t)[rows]
        impulse += np.einsum("k,ki,k->i", w, rot[rows][:, :, axis], delta)
    # No velocity added over the capture: the closing still is unchanged (trapezoid vs gradient
    # weights differ only at the ends, where the excess is near zero).
    assert np.linalg.norm(impulse) < 0.05


def test_the_stricter_twin_also_ends_where_the_throw_ends():
    r = peak_range(*THROW, same_end_position=True)
    loose = peak_range(*THROW)
    # Fewer twins: the fastest can only be slower; the throw itself stays inside.
    assert r.low_mps <= r.true_peak_mps <= r.high_mps <= loose.high_mps + 1e-6
    assert r.low_mps < r.true_peak_mps  # a slower twin exists too
    _, _, truth = ideal_and_recorded(*THROW)
    rot = quat.to_matrix(truth.quaternion_wxyz)
    t = truth.time_s
    dv = np.zeros((len(t), 3))
    for axis, rows, delta in r.delta_high:
        dv[rows] += (np.gradient(t)[rows] * delta)[:, None] * rot[rows][:, :, axis]
    velocity_change = np.cumsum(dv, axis=0)
    assert np.linalg.norm(velocity_change[-1]) < 0.05
    assert np.linalg.norm((velocity_change * np.gradient(t)[:, None]).sum(axis=0)) < 0.02  # metres


def test_a_throw_that_clips_one_axis_briefly_is_pinned_down():
    # A slower throw: the range is narrow, so the bounds are not vacuous.
    r = peak_range("segment_chain", 2, "bmi270", 17.6)
    assert r is not None and r.clipped_axes == 1
    assert r.high_mps - r.low_mps < 0.1 * r.true_peak_mps
