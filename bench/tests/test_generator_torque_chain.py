"""torque_chain (the torque-driven chain generator) against the physics brief.

Measured here with this file's own numerics, like the caller: speed by central differences,
specific force from second differences, body rate from the angle of R[k-1]^T R[k+1], the
high-frequency share from an FFT of the second differences. Joint angles and rates exist only
inside the generator, so the joint-limit and whip checks read its params.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from moladis_bench.generators import GENERATORS, Motion, torque_chain
from moladis_bench.generators.torque_chain_dynamics import Chain, integrate

GRID_S = np.arange(0.0, 6.0 + 1e-9, 1.0 / (476.0 * 8))  # the caller's fine grid
DT_S = float(GRID_S[1] - GRID_S[0])
SEEDS = range(8)
SPEEDS_MPS = (14.0, 20.0, 25.0)
G_MPS2 = 9.80665
CASES = [(seed, speed) for seed in SEEDS for speed in SPEEDS_MPS]


@functools.cache
def generated(seed: int, speed_mps: float) -> Motion:
    return torque_chain.motion(np.random.default_rng(seed), GRID_S, speed_mps)


def speed_mps(m: Motion) -> np.ndarray:
    p = m.hand_position_m
    v = np.empty_like(p)
    v[1:-1] = (p[2:] - p[:-2]) / (2 * DT_S)
    v[0], v[-1] = v[1], v[-2]
    return np.linalg.norm(v, axis=1)


def second_differences(m: Motion) -> np.ndarray:
    p = m.hand_position_m
    return (p[2:] - 2 * p[1:-1] + p[:-2]) / DT_S**2


def specific_force_g(m: Motion) -> np.ndarray:
    return np.linalg.norm(second_differences(m) + [0.0, 0.0, G_MPS2], axis=1) / G_MPS2


def body_rate_dps(m: Motion) -> np.ndarray:
    r = m.sensor_to_world
    cos_angle = (np.einsum("nji,nji->n", r[:-2], r[2:]) - 1) / 2
    return np.degrees(np.arccos(np.clip(cos_angle, -1, 1)) / (2 * DT_S))


def high_frequency_share(m: Motion, above_hz: float = 50.0) -> float:
    t = GRID_S[1:-1]
    moving = (t > 0.8) & (t < GRID_S[-1] - 0.8)
    a = second_differences(m)[moving]
    a = a - a.mean(axis=0)
    power = (np.abs(np.fft.rfft(a, axis=0)) ** 2).sum(axis=1)
    freq_hz = np.fft.rfftfreq(len(a), DT_S)
    return float(power[freq_hz > above_hz].sum() / power.sum())


def at_release(m: Motion) -> int:
    return int(np.argmin(np.abs(GRID_S - m.release_time_s)))


def test_registered():
    assert GENERATORS["torque_chain"] is torque_chain.motion


@pytest.mark.parametrize("seed,speed", CASES)
def test_throw_meets_the_brief(seed: int, speed: float):
    m = generated(seed, speed)
    n = len(GRID_S)
    assert m.hand_position_m.shape == (n, 3) and m.sensor_to_world.shape == (n, 3, 3)
    assert np.all(np.isfinite(m.hand_position_m)) and np.all(np.isfinite(m.sensor_to_world))
    r = m.sensor_to_world
    assert np.max(np.abs(np.einsum("nji,njk->nik", r, r) - np.eye(3))) < 1e-9
    assert np.max(np.abs(np.linalg.det(r) - 1)) < 1e-9

    v = speed_mps(m)
    assert abs(v.max() / speed - 1) <= 0.005, f"peak {v.max():.3f} m/s for {speed} m/s"
    i = at_release(m)
    assert abs(GRID_S[int(np.argmax(v))] - m.release_time_s) < 0.005, "release is not at the speed peak"

    p = m.hand_position_m
    vel = (p[i + 1] - p[i - 1]) / (2 * DT_S)
    angle_deg = np.degrees(np.arctan2(vel[2], np.hypot(vel[0], vel[1])))
    assert 28.0 <= angle_deg <= 44.0, f"release angle {angle_deg:.1f} deg"
    assert abs(np.degrees(np.arctan2(vel[1], vel[0]))) < 2.0, "release not along +x"
    assert 1.3 <= p[i, 2] <= 2.0, f"release height {p[i, 2]:.2f} m"
    back_of_turn = (GRID_S > m.release_time_s - 0.6) & (GRID_S < m.release_time_s)
    low_m = p[back_of_turn, 2].min()
    assert 0.75 <= low_m <= 1.25, f"low point {low_m:.2f} m"
    assert p[0, 0] < 0.0, "the thrower should start at the back of the circle"

    assert v[GRID_S < 0.8].max() < 0.05, "not still for the first 0.8 s"
    assert v[GRID_S > GRID_S[-1] - 0.8].max() < 0.05, "not still for the last 0.8 s"
    assert np.ptp(p[GRID_S < 0.8], axis=0).max() < 0.005, "sway at rest over 5 mm"

    assert body_rate_dps(m).max() < 2000.0
    share = high_frequency_share(m)
    assert share <= 1e-7, f"{share:.2e} of the specific-force energy above 50 Hz"


@pytest.mark.parametrize("seed,speed", [c for c in CASES if c[1] >= 20])
def test_accelerometer_clips_around_release_on_fast_throws(seed: int, speed: float):
    m = generated(seed, speed)
    over = specific_force_g(m) > 16.0
    clipped_s = over.sum() * DT_S
    assert 0.15 <= clipped_s <= 0.8, f"{clipped_s:.3f} s above 16 g"
    t_over = GRID_S[1:-1][over]
    assert t_over.min() > m.release_time_s - 0.5 and t_over.max() < m.release_time_s + 0.5


@pytest.mark.parametrize("seed,speed", CASES)
def test_speed_is_gained_late_and_the_arm_overtakes_the_trunk(seed: int, speed: float):
    """Most of the release speed comes in the last 0.3 s, with the arm still turning forward
    relative to the trunk at release (the shoulder's horizontal adduction)."""
    m = generated(seed, speed)
    v = speed_mps(m)
    i = at_release(m)
    before = v[i - int(0.3 / DT_S)]
    assert before < 0.6 * v[i], f"{before:.1f} m/s 0.3 s before a {v[i]:.1f} m/s release"
    assert m.params["shoulder_horizontal_rate_release_dps"] > 100.0
    assert m.params["trunk_rate_peak_s"] <= m.release_time_s


def test_the_trunk_is_slowing_at_release_in_most_throws():
    """Proximal-to-distal: the blocking side brakes the trunk while the arm whips through. In a
    few fast throws the trunk's rate only levels off (measured: 2 of the 24 here)."""
    ratios = [generated(seed, speed).params["trunk_rate_release_dps"]
              / generated(seed, speed).params["trunk_rate_peak_dps"] for seed, speed in CASES]
    assert np.mean(np.array(ratios) < 0.97) >= 0.75, np.round(ratios, 2)
    assert np.median(ratios) < 0.9


@pytest.mark.parametrize("seed,speed", CASES)
def test_joint_angles_stay_within_their_limits(seed: int, speed: float):
    """Past a limit the passive spring stiffens over LIMIT_WIDTH_DEG: no joint goes further."""
    params = generated(seed, speed).params
    for name, (low, high) in torque_chain.LIMITS_DEG.items():
        slack = torque_chain.LIMIT_WIDTH_DEG[name]
        assert params[f"{name}_min_deg"] >= low - slack, name
        assert params[f"{name}_max_deg"] <= high + slack, name


def test_same_seed_same_throw():
    a = torque_chain.motion(np.random.default_rng(7), GRID_S, 22.0)
    b = torque_chain.motion(np.random.default_rng(7), GRID_S, 22.0)
    assert np.array_equal(a.hand_position_m, b.hand_position_m)
    assert np.array_equal(a.sensor_to_world, b.sensor_to_world)
    assert a.release_time_s == b.release_time_s and a.params == b.params


def test_different_seeds_differ():
    throws = [generated(seed, 20.0) for seed in SEEDS]
    assert len({m.release_time_s for m in throws}) == len(throws)
    for a, b in zip(throws, throws[1:]):
        assert np.max(np.abs(a.hand_position_m - b.hand_position_m)) > 0.1
        assert np.max(np.abs(a.sensor_to_world - b.sensor_to_world)) > 0.1


def test_params_are_plain_floats():
    params = generated(0, 20.0).params
    assert params and all(isinstance(v, float) for v in params.values())


def test_bad_speed_is_refused_with_what_arrived():
    with pytest.raises(ValueError, match="release speed must be 5-30 m/s, got 40.0"):
        torque_chain.motion(np.random.default_rng(0), GRID_S, 40.0)


# --- the equations of motion themselves ------------------------------------------------------


def _quiet_schedule(n: int, gravity_mps2: float) -> dict:
    zero3 = [(0.0, 0.0, 0.0)] * n
    g = [(0.0, 0.0, -gravity_mps2)] * n
    return {"omega": zero3, "domega": zero3, "g_eff": g, "g_true": [(0.0, 0.0, 0.0)] * n,
            "gravity_hold": [0.0] * n, "ref": [[0.0] * n] * 4, "stiff": [[0.0] * n] * 4,
            "damp": [[0.0] * n] * 4, "bump": [[0.0] * n for _ in range(4)]}


def _energy(chain: Chain, body, y, gravity_mps2: float) -> float:
    """Kinetic + potential energy from finite differences of the bodies' own geometry."""
    q, qd = np.array(y[:4]), np.array(y[4:])
    eps = 1e-6

    def points(qq):
        k = chain.kinematics(tuple(qq), body.disc_mass_kg)
        s, u, f = np.array(k["S"]), np.array(k["u"]), np.array(k["f"])
        return s + body.upper_com_m * u, s + body.upper_arm_m * u + k["x2"] * f, k, u, f

    p1a, p2a, k, u, f = points(q + eps * qd)
    p1b, p2b, _, ub, fb = points(q - eps * qd)
    m2 = k["m2"]
    v1, v2 = (p1a - p1b) / (2 * eps), (p2a - p2b) / (2 * eps)
    # rotational energy: omega from the frames' change (both bodies are axisymmetric up to the
    # transverse inertias the EOM uses), compared through the same model numbers
    kinetic = 0.5 * body.upper_mass_kg * v1 @ v1 + 0.5 * m2 * v2 @ v2
    kinetic += 0.5 * body.trunk_inertia_kgm2 * qd[0] ** 2
    _, _, k0, u0, f0 = points(q)
    w0 = np.array(k0["w"])
    h0 = np.array(k0["h"])
    g0 = np.array(k0["g"])
    dpsi = qd[0] + qd[1]
    om1 = dpsi * np.array([0.0, 0.0, 1.0]) - qd[2] * h0
    om2 = om1 + qd[3] * w0
    i1 = body.upper_inertia
    kinetic += 0.5 * (i1[0] * (om1 @ u0) ** 2 + i1[1] * (om1 @ h0) ** 2 + i1[2] * (om1 @ w0) ** 2)
    it2 = (body.fore_second_kgm2 + body.disc_mass_kg * (body.disc_x_m**2 + body.disc_transverse_kgm2)
           - m2 * k0["x2"] ** 2)
    il2 = body.fore_long_kgm2 + body.disc_mass_kg * body.disc_axial_kgm2
    kinetic += 0.5 * (il2 * (om2 @ f0) ** 2 + it2 * (om2 @ g0) ** 2 + it2 * (om2 @ w0) ** 2)
    p1, p2, *_ = points(q)
    potential = gravity_mps2 * (body.upper_mass_kg * p1[2] + m2 * p2[2])
    return float(kinetic + potential)


@pytest.mark.parametrize("gravity_mps2", [0.0, G_MPS2])
def test_equations_of_motion_conserve_energy_when_nothing_acts(gravity_mps2: float):
    """A free, undamped chain (no torques, no limits): RK4 at 2 ms keeps its energy to 1e-6."""
    d = torque_chain._draw(np.random.default_rng(3), GRID_S, 20.0)
    body = torque_chain._body(d)
    n = 2001
    chain = Chain(body, _quiet_schedule(n, gravity_mps2), [None] * 4, 0.002)
    y0 = (0.3, -0.4, 0.2, 0.5, 8.0, 3.0, -2.0, 5.0)
    states, _ = integrate(chain, y0, 0, 1000)
    energies = [_energy(chain, body, y, gravity_mps2) for y in states[::100]]
    assert max(energies) - min(energies) < 1e-6 * max(abs(e) for e in energies) + 1e-6
    assert np.ptp([y[3] for y in states]) > 1.0  # it did move: the elbow swung through > 57 deg


def test_rest_pose_is_an_equilibrium_with_gravity_held():
    d = torque_chain._draw(np.random.default_rng(5), GRID_S, 20.0)
    sim = torque_chain._Simulation(d, GRID_S)
    accel = sim._chain().accel(list(sim._rest_state()), 0)
    assert np.max(np.abs(accel)) < 1e-4  # rad/s^2: the capture starts still
