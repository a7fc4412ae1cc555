"""keyframe_ik (key-framed wrist path + arm IK) against the physics brief.

Everything is measured here from the Motion (and, for the IK checks, the joint centres the
generator exposes) with this file's own code: speed by central differences, specific force by
second differences, body rate from the angle of R[k-1]^T R[k+1] (arccos of the trace).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from moladis_bench.generators import GENERATORS, keyframe_ik

GRID_S = np.arange(0.0, 6.0 + 1e-9, 1.0 / (476.0 * 8))  # the caller's fine grid
DT_S = float(GRID_S[1] - GRID_S[0])
SEEDS = range(10)
SPEEDS_MPS = (14.0, 20.0, 25.0)
G_MPS2 = 9.80665
CASES = [(seed, speed) for seed in SEEDS for speed in SPEEDS_MPS]


@functools.cache
def generated(seed: int, speed_mps: float):
    return keyframe_ik.motion_and_arm(np.random.default_rng(seed), GRID_S, speed_mps)


def velocity_mps(p: np.ndarray) -> np.ndarray:
    out = np.empty_like(p)
    out[1:-1] = (p[2:] - p[:-2]) / (2 * DT_S)
    out[0], out[-1] = out[1], out[-2]
    return out


def specific_force_g(p: np.ndarray) -> np.ndarray:
    accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / DT_S**2
    return np.linalg.norm(accel + [0.0, 0.0, G_MPS2], axis=1) / G_MPS2


def body_rate_dps(r: np.ndarray) -> np.ndarray:
    trace = np.einsum("nji,nji->n", r[:-2], r[2:])
    return np.degrees(np.arccos(np.clip((trace - 1) / 2, -1, 1)) / (2 * DT_S))


def release_index(m) -> int:
    return int(np.argmin(np.abs(GRID_S - m.release_time_s)))


def test_registered_under_its_key():
    assert GENERATORS["keyframe_ik"] is keyframe_ik.motion


@pytest.mark.parametrize("seed,speed", CASES)
def test_throw_meets_the_brief(seed: int, speed: float):
    m, _ = generated(seed, speed)
    n = len(GRID_S)
    assert m.hand_position_m.shape == (n, 3) and m.sensor_to_world.shape == (n, 3, 3)
    assert np.all(np.isfinite(m.hand_position_m)) and np.all(np.isfinite(m.sensor_to_world))
    r = m.sensor_to_world
    assert np.max(np.abs(np.einsum("nji,njk->nik", r, r) - np.eye(3))) < 1e-9, "not orthonormal"
    assert np.max(np.abs(np.linalg.det(r) - 1)) < 1e-9, "not a proper rotation"

    v = np.linalg.norm(velocity_mps(m.hand_position_m), axis=1)
    assert abs(v.max() / speed - 1) < 0.005, f"peak {v.max():.3f} m/s for a {speed} m/s target"
    i = release_index(m)
    assert abs(int(np.argmax(v)) - i) * DT_S < 0.005, "release is not at the speed peak"

    vel = velocity_mps(m.hand_position_m)[i]
    angle_deg = np.degrees(np.arctan2(vel[2], np.hypot(vel[0], vel[1])))
    assert 28 <= angle_deg <= 44, f"release angle {angle_deg:.1f} deg"
    assert vel[0] > 0.8 * np.hypot(vel[0], vel[1]), "release velocity not roughly along +x"
    assert 1.3 <= m.hand_position_m[i, 2] <= 2.0, f"release height {m.hand_position_m[i, 2]:.2f} m"
    assert m.hand_position_m[0, 0] < 0.0, "the thrower should start at the back of the circle"
    assert m.hand_position_m[:, 2].min() > 0.0, "below the ground"

    assert v[GRID_S < 0.8].max() < 0.05, "not still for the first 0.8 s"
    assert v[GRID_S > GRID_S[-1] - 0.8].max() < 0.05, "not still for the last 0.8 s"
    rate = body_rate_dps(r)
    assert rate.max() < 2000.0, f"body rate {rate.max():.0f} dps"
    assert specific_force_g(m.hand_position_m).max() < 100.0, "a kink: > 100 g"


@pytest.mark.parametrize("seed,speed", [c for c in CASES if c[1] >= 20])
def test_accelerometer_saturates_around_release(seed: int, speed: float):
    m, _ = generated(seed, speed)
    over = specific_force_g(m.hand_position_m) > 16.0
    clipped_s = over.sum() * DT_S
    assert 0.15 <= clipped_s <= 0.8, f"{clipped_s:.3f} s above 16 g"
    t_over = GRID_S[1:-1][over]
    assert t_over.min() > m.release_time_s - 1.0 and t_over.max() < m.release_time_s + 0.8


@pytest.mark.parametrize("seed,speed", CASES)
def test_arm_is_a_reachable_two_link_chain(seed: int, speed: float):
    m, arm = generated(seed, speed)
    upper = np.linalg.norm(arm.elbow_m - arm.shoulder_m, axis=1)
    fore = np.linalg.norm(arm.wrist_m - arm.elbow_m, axis=1)
    assert np.allclose(upper, arm.upper_arm_m, atol=1e-9) and np.allclose(fore, arm.forearm_m, atol=1e-9)
    reach = np.linalg.norm(arm.wrist_m - arm.shoulder_m, axis=1)
    assert reach.max() < arm.upper_arm_m + arm.forearm_m, "wrist out of reach"
    u = (arm.elbow_m - arm.shoulder_m) / upper[:, None]
    f = (arm.wrist_m - arm.elbow_m) / fore[:, None]
    flexion_deg = np.degrees(np.arccos(np.clip(np.sum(u * f, axis=1), -1, 1)))
    assert flexion_deg.min() > 3.0, "elbow locked straight / hyper-extended"
    assert flexion_deg.max() < 150.0, "elbow folded shut"
    i = release_index(m)
    assert flexion_deg[i] < 35.0, f"elbow bent {flexion_deg[i]:.0f} deg at release"
    # the sensor sits on the forearm, a few cm from the wrist, its x axis near the forearm's
    to_sensor = np.linalg.norm(m.hand_position_m - arm.wrist_m, axis=1)
    assert 0.02 <= to_sensor.min() and to_sensor.max() <= 0.05
    x_dot = np.sum(m.sensor_to_world[:, :, 0] * f, axis=1)
    assert x_dot.min() > np.cos(np.radians(40.0)), "sensor x far from the forearm"
    # the body's rotation axis: the hand circles it 1.0-1.6 m out... at release it is ~1 m
    assert 0.85 <= m.params["release_radius_m"] <= 1.6


SPECTRAL_CASES = [(seed, float(speed)) for seed, speed in zip(range(30), np.linspace(12.0, 26.0, 30))]


def energy_above(signal: np.ndarray, cutoff_hz: float) -> float:
    """Share of the energy of (signal - mean), summed over its columns, above cutoff_hz."""
    spectrum = np.abs(np.fft.rfft(signal - signal.mean(axis=0), axis=0)) ** 2
    freq_hz = np.fft.rfftfreq(len(signal), DT_S)
    per_bin = spectrum.sum(axis=1)
    return float(per_bin[freq_hz > cutoff_hz].sum() / per_bin.sum())


def angular_rate_vector(r: np.ndarray) -> np.ndarray:
    """log(R[k-1]^T R[k+1]) / (2 dt) as a body-frame vector (rad/s), exact for any angle < pi."""
    rel = np.einsum("nji,njk->nik", r[:-2], r[2:])
    angle = np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1) / 2, -1, 1))
    vee = 0.5 * np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0], rel[:, 1, 0] - rel[:, 0, 1]], -1)
    sin = np.sin(angle)
    scale = np.where(sin > 1e-12, angle / np.maximum(sin, 1e-300), 1.0)
    return vee * scale[:, None] / (2 * DT_S)


@pytest.mark.parametrize("seed,speed", SPECTRAL_CASES)
def test_motion_has_no_content_an_imu_cannot_carry(seed: int, speed: float):
    """Human hand motion has essentially nothing above ~20 Hz: a kink in the path or the frame
    shows up as energy above 50 Hz in the second differences / the angular rate."""
    m = keyframe_ik.motion(np.random.default_rng(seed), GRID_S, speed)
    p = m.hand_position_m
    accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / DT_S**2
    assert energy_above(accel, 50.0) < 1e-6, f"acceleration: {energy_above(accel, 50.0):.2e} above 50 Hz"
    rate = angular_rate_vector(m.sensor_to_world)
    assert energy_above(rate, 50.0) < 1e-6, f"angular rate: {energy_above(rate, 50.0):.2e} above 50 Hz"


def test_spectral_check_sees_a_kink():
    """The measure above must be able to fail: a 1 mm step in a smooth path trips it."""
    m, _ = generated(0, 20.0)
    p = m.hand_position_m.copy()
    accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / DT_S**2
    assert energy_above(accel, 50.0) < 1e-6
    p[len(p) // 2 :, 0] += 0.001
    kinked = (p[2:] - 2 * p[1:-1] + p[:-2]) / DT_S**2
    assert energy_above(kinked, 50.0) > 1e-3


def test_same_seed_same_throw():
    a = keyframe_ik.motion(np.random.default_rng(7), GRID_S, 22.0)
    b = keyframe_ik.motion(np.random.default_rng(7), GRID_S, 22.0)
    assert np.array_equal(a.hand_position_m, b.hand_position_m)
    assert np.array_equal(a.sensor_to_world, b.sensor_to_world)
    assert a.release_time_s == b.release_time_s and a.params == b.params


def test_seeds_differ():
    throws = [generated(seed, 20.0)[0] for seed in SEEDS]
    assert len({m.release_time_s for m in throws}) == len(throws)
    for a, b in zip(throws, throws[1:]):
        assert np.max(np.abs(a.hand_position_m - b.hand_position_m)) > 0.1
        assert np.max(np.abs(a.sensor_to_world - b.sensor_to_world)) > 0.1


def test_params_are_plain_floats():
    params = generated(0, 20.0)[0].params
    assert params and all(isinstance(v, float) for v in params.values())


def test_bad_input_is_refused_with_what_arrived():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match=r"span >= 5.5 s .* got 3.00 s"):
        keyframe_ik.motion(rng, np.arange(0.0, 3.0 + 1e-9, 1e-3), 20.0)
    with pytest.raises(ValueError, match="release speed must be 5-30 m/s, got 40.0"):
        keyframe_ik.motion(rng, GRID_S, 40.0)
