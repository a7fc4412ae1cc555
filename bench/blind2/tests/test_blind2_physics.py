"""The blind2 generator checks its own physics: rest reads gravity, the gyro and accelerometer
agree with the wrist path, the truth peak is the peak, clipping only where the load exceeds 16 g."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from blind2 import generate as gen  # noqa: E402
from blind2 import motions as mo  # noqa: E402
from blind2.kinematics import G_MPS2, FINE_HZ, Athlete, euler_xyz, ideal_signals  # noqa: E402


def athlete(handed: str = "right", flipped: bool = False) -> Athlete:
    strap = euler_xyz(0.3, -0.4, 0.5)
    if flipped:
        strap = euler_xyz(np.pi, 0.0, 0.0) @ strap
    return Athlete(handed, 0.40, 0.37, 0.2, 1.45, strap)


@pytest.fixture(scope="module")
def fast_throw():
    rng = np.random.default_rng(11)
    ath = athlete("left", flipped=True)
    tr, info = mo.throw(rng, ath, "turn", 24.0, 0.7)
    return ath, tr, info, ideal_signals(tr, ath, 0.7, np.zeros(3))


def test_still_reads_one_g_and_zero_rate_plus_bias():
    rng = np.random.default_rng(3)
    ath = athlete()
    ideal = ideal_signals(mo.still(rng, 2.0), ath, 1.1, np.zeros(3))
    assert np.allclose(np.linalg.norm(ideal.accel_sensor_g, axis=1), 1.0, atol=1e-9)
    assert np.allclose(ideal.gyro_sensor_dps, 0.0, atol=1e-9)
    # The reading is the reaction to gravity: world "up" seen in the sensor frame.
    up_sensor = ideal.r_sensor[0].T @ np.array([0.0, 0.0, 1.0])
    assert np.allclose(ideal.accel_sensor_g[0], up_sensor, atol=1e-9)
    t = gen.sample_times(rng, 2.0)
    acc = np.tile(ideal.accel_sensor_g[0], (len(t), 1))
    a, w, bias = gen.sensor_model(rng, t, acc, np.zeros((len(t), 3)))
    assert np.allclose(a.mean(0), acc[0] + bias["accel_bias_g"], atol=0.002)
    assert np.allclose(w.mean(0), bias["gyro_bias_dps"], atol=0.1)
    assert 0.002 < a[:, 0].std() < 0.004  # 0.003 g noise
    assert np.all(np.abs(np.array(bias["gyro_bias_dps"])) <= 3.0)


def _dead_reckon(ideal, step: int):
    """Speed from the sensor-frame signals alone: integrate the gyro for the orientation (from the
    known first one), rotate the specific force to the world, remove gravity, integrate."""
    dt = step / FINE_HZ
    w = np.radians(ideal.gyro_sensor_dps[::step])
    f = ideal.accel_sensor_g[::step] * G_MPS2
    r = ideal.r_sensor[0].copy()
    v = np.zeros(3)
    a_prev = r @ f[0] - np.array([0, 0, G_MPS2])
    speeds = [0.0]
    for k in range(1, len(w)):
        rv = (w[k - 1] + w[k]) / 2 * dt
        ang = np.linalg.norm(rv)
        if ang > 0:
            kx = np.array([[0, -rv[2], rv[1]], [rv[2], 0, -rv[0]], [-rv[1], rv[0], 0]]) / ang
            r = r @ (np.eye(3) + np.sin(ang) * kx + (1 - np.cos(ang)) * kx @ kx)
        a = r @ f[k] - np.array([0, 0, G_MPS2])
        v = v + (a + a_prev) / 2 * dt
        a_prev = a
        speeds.append(np.linalg.norm(v))
    return np.array(speeds)


def test_gyro_and_accel_integrate_to_the_truth_speed(fast_throw):
    ath, tr, info, ideal = fast_throw
    truth = np.linalg.norm(ideal.v_world_mps, axis=1)
    speed = _dead_reckon(ideal, step=1)  # on the 10 kHz grid
    assert abs(speed.max() / truth.max() - 1) < 0.005, (speed.max(), truth.max())
    # The hand is back at rest at the end: the integral of the sensor signals says so too.
    assert speed[-1] < 0.05 * truth.max()
    # World acceleration from the resampled ground-frame path integrates to the truth speed too.
    t = np.arange(0.0, tr.t_s[-1], 1 / 476.0)
    a = np.stack([np.interp(t, tr.t_s, ideal.a_world_mps2[:, j]) for j in range(3)], -1)
    v = np.concatenate([[np.zeros(3)], np.cumsum((a[1:] + a[:-1]) / 2 * np.diff(t)[:, None], 0)])
    assert abs(np.linalg.norm(v, axis=1).max() / truth.max() - 1) < 0.01


def test_truth_peak_is_the_release_and_speed_falls_after(fast_throw):
    ath, tr, info, ideal = fast_throw
    speed = np.linalg.norm(ideal.v_world_mps, axis=1)
    k = int(np.argmax(speed))
    assert abs(speed[k] - 24.0) < 0.5
    assert abs(tr.t_s[k] - info["designed_release_local_s"]) < 0.02
    assert speed[k + int(0.2 * FINE_HZ)] < 0.8 * speed[k]   # the discus is gone
    assert speed[k - int(0.25 * FINE_HZ)] < 0.6 * speed[k]  # the final rise
    assert 900 <= info["peak_heading_rate_dps"] <= 1600


def test_left_hander_turns_clockwise_right_hander_counter_clockwise():
    for handed, sign in (("right", 1.0), ("left", -1.0)):
        rng = np.random.default_rng(5)
        ath = athlete(handed)
        tr, info = mo.throw(rng, ath, "standing", 15.0, 0.0)
        ideal = ideal_signals(tr, ath, 0.0, np.zeros(3))
        k = int(round(info["designed_release_local_s"] * FINE_HZ))
        w_world = ideal.r_sensor[k] @ ideal.gyro_sensor_dps[k]
        assert sign * w_world[2] > 500, (handed, w_world)


def test_fast_throw_clips_the_accelerometer_walking_does_not(fast_throw):
    ath, tr, info, ideal = fast_throw
    rng = np.random.default_rng(8)
    t = gen.sample_times(rng, tr.t_s[-1])
    acc = gen._resample(tr.t_s, ideal.accel_sensor_g, t)
    gyr = gen._resample(tr.t_s, ideal.gyro_sensor_dps, t)
    a, w, _ = gen.sensor_model(rng, t, acc, gyr)
    top = gen.ACCEL_CLIP_COUNTS * gen.ACCEL_LSB_G
    assert np.abs(acc).max() > 20.0  # the load the wrist sees
    assert (np.abs(a) >= top).sum() >= 5
    assert np.abs(a).max() <= top + 1e-12
    walk = mo.walk(rng, 25.0)
    wi = ideal_signals(walk, ath, 0.0, np.zeros(3))
    assert np.abs(wi.accel_sensor_g).max() < 3.0
    swing_g = np.linalg.norm(wi.accel_sensor_g, axis=1)
    assert 0.2 < swing_g.max() - 1.0 < 0.9  # the wrist's +-0.3-0.6 g swing of the gait


def test_session_files(tmp_path):
    truth = gen.write_session(tmp_path, "s", 77, 1.0)
    csv = (tmp_path / "s.csv").read_text().splitlines()
    assert csv[0] == "time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps"
    data = np.array([[float(x) for x in line.split(",")] for line in csv[1:]])
    dt = np.diff(data[:, 0])
    assert dt.min() >= 0.99 / 476 - 1e-9 and dt.max() <= 1.01 / 476 + 1e-9
    counts = data[:, 1:4] / gen.ACCEL_LSB_G
    assert np.allclose(counts, np.round(counts), atol=1e-6)
    on_disk = json.loads((tmp_path / "s.truth.json").read_text())
    assert on_disk["throws"] == truth["throws"] and len(truth["throws"]) >= 3
    for th in truth["throws"]:
        assert 11.5 <= th["peak_speed_mps"] <= 26.5 and th["kind"] in ("turn", "standing")
        assert th["start_s"] < th["release_s"] < th["end_s"]
    kinds = {s["kind"] for s in truth["segments"]}
    assert "throw" in kinds and "still" in kinds
    thrown = sum(th["end_s"] - th["start_s"] for th in truth["throws"])
    assert abs(truth["non_throw_minutes"] * 60 + thrown - truth["duration_s"]) < 1.0


def test_gestures_end_hanging_after_an_unhurried_last_move():
    # Before the fix 1 seed in 200 ended off the hanging pose (a jump at the next segment) and
    # blind2-6210 had a last move squeezed into tens of ms (18 g, 1270 dps).
    for seed in range(200):
        rng = np.random.default_rng(seed)
        tr = mo.gestures(rng, rng.uniform(8, 30))
        for key, value in mo.NEUTRAL.items():
            assert abs(tr.ch[key][-1] - value) < 1e-12, (seed, key)
        moving = np.flatnonzero(np.any(np.abs(np.diff(np.stack([tr.ch[k] for k in ("h", "a", "f", "e", "roll")]), axis=1)) > 0, axis=0))
        last_rest = np.flatnonzero(np.all(np.diff(np.stack([tr.ch[k] for k in ("h", "a", "f", "e", "roll")]), axis=1) == 0, axis=0))
        # the final move (from the last rest before the end to the end of motion) lasts >= 0.6 s
        before = last_rest[last_rest < moving[-1]]
        assert (moving[-1] - before[-1]) / FINE_HZ >= 0.59, seed
