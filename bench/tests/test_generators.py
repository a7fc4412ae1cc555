"""The two discus-throw motion generators against the physics brief.

The measurements here are written independently of the generators' own helpers: speed by
central differences, specific force by second differences, body rate from the angle of
R[k-1]^T R[k+1] (arccos of the trace, where the generators use the skew part).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from moladis_bench.generators import GENERATORS, Motion

GRID_S = np.arange(0.0, 6.0 + 1e-9, 1.0 / (476.0 * 8))  # the caller's fine grid
SEEDS = range(10)
SPEEDS_MPS = (14.0, 20.0, 25.0)
G_MPS2 = 9.80665
CASES = [(name, seed, speed) for name in sorted(GENERATORS) for seed in SEEDS for speed in SPEEDS_MPS]


@functools.cache
def generated(name: str, seed: int, speed_mps: float) -> Motion:
    return GENERATORS[name](np.random.default_rng(seed), GRID_S, speed_mps)


def speed_mps(m: Motion) -> np.ndarray:
    return np.linalg.norm(np.gradient(m.hand_position_m, m.time_s, axis=0), axis=1)


def specific_force_g(m: Motion) -> np.ndarray:
    dt = m.time_s[1] - m.time_s[0]
    p = m.hand_position_m
    accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / dt**2
    return np.linalg.norm(accel + [0.0, 0.0, G_MPS2], axis=1) / G_MPS2


def body_rate_dps(m: Motion) -> np.ndarray:
    dt = m.time_s[1] - m.time_s[0]
    r = m.sensor_to_world
    trace = np.einsum("nji,nji->n", r[:-2], r[2:])  # trace(R[k-1]^T R[k+1])
    angle = np.arccos(np.clip((trace - 1) / 2, -1, 1))
    return np.degrees(angle / (2 * dt))


def at_release(m: Motion) -> int:
    return int(np.argmin(np.abs(m.time_s - m.release_time_s)))


def test_both_generators_are_registered():
    assert set(GENERATORS) == {"segment_chain", "perturbed_turn", "keyframe_ik", "torque_chain"}


@pytest.mark.parametrize("name,seed,speed", CASES)
def test_throw_meets_the_brief(name: str, seed: int, speed: float):
    m = generated(name, seed, speed)
    n = len(GRID_S)
    assert m.time_s is GRID_S or np.array_equal(m.time_s, GRID_S)
    assert m.hand_position_m.shape == (n, 3) and m.sensor_to_world.shape == (n, 3, 3)
    assert np.all(np.isfinite(m.hand_position_m)) and np.all(np.isfinite(m.sensor_to_world))

    r = m.sensor_to_world
    gram = np.einsum("nji,njk->nik", r, r)
    assert np.max(np.abs(gram - np.eye(3))) < 1e-9
    assert np.max(np.abs(np.linalg.det(r) - 1)) < 1e-9

    v = speed_mps(m)
    assert abs(v.max() / speed - 1) < 0.03, f"peak {v.max():.2f} m/s for a {speed} m/s target"

    i = at_release(m)
    vel = np.gradient(m.hand_position_m, m.time_s, axis=0)[i]
    angle_deg = np.degrees(np.arctan2(vel[2], np.hypot(vel[0], vel[1])))
    assert 25 <= angle_deg <= 45, f"release angle {angle_deg:.1f} deg"
    assert 1.3 <= m.hand_position_m[i, 2] <= 2.0, f"release height {m.hand_position_m[i, 2]:.2f} m"
    assert 0.0 < m.hand_position_m[:, 2].min(), "the hand went below the ground"

    assert v[GRID_S < 0.8].max() < 0.05, "not still for the first 0.8 s"
    assert v[GRID_S > GRID_S[-1] - 0.8].max() < 0.05, "not still for the last 0.8 s"

    assert body_rate_dps(m).max() < 2000.0
    # no kinks: a velocity jump of even 0.1 m/s would show as > 40 g on this grid
    assert specific_force_g(m).max() < 100.0


@pytest.mark.parametrize("name,seed,speed", [c for c in CASES if c[2] >= 20])
def test_accelerometer_clips_around_release_on_fast_throws(name: str, seed: int, speed: float):
    m = generated(name, seed, speed)
    dt = GRID_S[1] - GRID_S[0]
    over = specific_force_g(m) > 16.0
    clipped_s = over.sum() * dt
    assert 0.15 <= clipped_s <= 0.8, f"{clipped_s:.3f} s above 16 g"
    # and the clipping is around release, not somewhere in the wind-up
    t_over = GRID_S[1:-1][over]
    assert t_over.min() > m.release_time_s - 1.0 and t_over.max() < m.release_time_s + 0.8


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_same_seed_same_throw(name: str):
    a = GENERATORS[name](np.random.default_rng(7), GRID_S, 22.0)
    b = GENERATORS[name](np.random.default_rng(7), GRID_S, 22.0)
    assert np.array_equal(a.hand_position_m, b.hand_position_m)
    assert np.array_equal(a.sensor_to_world, b.sensor_to_world)
    assert a.release_time_s == b.release_time_s and a.params == b.params


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_different_seeds_differ(name: str):
    throws = [generated(name, seed, 20.0) for seed in SEEDS]
    release_times = {m.release_time_s for m in throws}
    assert len(release_times) == len(throws)
    for a, b in zip(throws, throws[1:]):
        assert np.max(np.abs(a.hand_position_m - b.hand_position_m)) > 0.1
        assert np.max(np.abs(a.sensor_to_world - b.sensor_to_world)) > 0.1


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_the_two_generators_are_different_motions(name: str):
    other = next(n for n in GENERATORS if n != name)
    a, b = generated(name, 3, 20.0), generated(other, 3, 20.0)
    assert np.max(np.abs(a.hand_position_m - b.hand_position_m)) > 0.1


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_params_are_plain_floats(name: str):
    params = generated(name, 0, 20.0).params
    assert params and all(isinstance(v, float) for v in params.values())
    assert all(not k.startswith("_") for k in params)


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_bad_grid_or_speed_is_refused_with_what_arrived(name: str):
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match=r"span >= 5.5 s .* got 3.00 s"):
        GENERATORS[name](rng, np.arange(0.0, 3.0 + 1e-9, 1e-3), 20.0)
    with pytest.raises(ValueError, match="uniform from 0 s, got start 1.0 s"):
        GENERATORS[name](rng, GRID_S + 1.0, 20.0)
    with pytest.raises(ValueError, match="release speed must be 5-30 m/s, got 40.0"):
        GENERATORS[name](rng, GRID_S, 40.0)
