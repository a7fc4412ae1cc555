"""The pipeline's optional gyro-bias prior (pipeline.py `gyro_bias_prior_dps`, used by
bench_peak_parity): the opening still's mean and a bias known from outside, weighted by their
variances; absent, the pipeline is what it was (the golden tests hold that)."""

from __future__ import annotations

import numpy as np
import pytest

from moladis.kinematics import ImuSamples, process_imu, simulate_throw
from moladis.kinematics.pipeline import STILL_MEAN_SIGMA_FLOOR_DPS, combined_gyro_bias, process_moladis


def _still(n: int, bias, sigma: float, seed: int = 3) -> np.ndarray:
    return np.asarray(bias) + np.random.default_rng(seed).normal(0.0, sigma, (n, 3))


def test_weights_are_the_inverse_variances():
    g = _still(400, (0.5, -0.2, 0.1), 0.1)
    mean = g.mean(axis=0)
    var_mean = g.var(axis=0, ddof=1) / len(g)
    prior, sigma = np.array([0.0, 0.3, -0.4]), 0.01
    expected = (mean / var_mean + prior / sigma**2) / (1 / var_mean + 1 / sigma**2)
    np.testing.assert_allclose(combined_gyro_bias(g, prior, sigma), expected, rtol=1e-12)


def test_a_sure_prior_wins_and_a_vague_one_leaves_the_mean():
    g = _still(150, (0.5, -0.2, 0.1), 0.1)
    prior = np.array([0.45, -0.25, 0.05])
    np.testing.assert_allclose(combined_gyro_bias(g, prior, 1e-7), prior, atol=1e-8)
    np.testing.assert_allclose(combined_gyro_bias(g, prior, 1e3), g.mean(axis=0), atol=1e-8)


def test_identical_samples_do_not_make_the_mean_certain():
    g = np.full((200, 3), 0.07)  # one count of every sample the same: variance 0
    out = combined_gyro_bias(g, np.zeros(3), STILL_MEAN_SIGMA_FLOOR_DPS)
    np.testing.assert_allclose(out, 0.035, rtol=1e-9)  # equal weights, not the still's 0.07


def test_no_still_samples_give_the_prior():
    np.testing.assert_allclose(combined_gyro_bias(np.zeros((0, 3)), (1.0, 2.0, 3.0), 0.1), [1.0, 2.0, 3.0])


def test_prior_absent_is_the_pipeline_unchanged_and_present_moves_it():
    sim, _ = simulate_throw(5)
    base = process_imu(sim)
    assert process_moladis(sim).peak_speed_mps == base.peak_speed_mps
    # A sure prior 0.5 dps off the still's own estimate turns the whole capture's orientation.
    still_mean = sim.gyro_dps[:300].mean(axis=0)
    moved = process_moladis(sim, gyro_bias_prior_dps=(still_mean + 0.5, 1e-6))
    assert abs(moved.peak_speed_mps - base.peak_speed_mps) > 1e-3
    # The prior at the still's own mean, surely: the same capture to far below a mm/s.
    same = process_moladis(sim, gyro_bias_prior_dps=(sim.gyro_dps[:_first_still_end(sim)].mean(axis=0), 1e-9))
    assert same.peak_speed_mps == pytest.approx(base.peak_speed_mps, abs=1e-6)


def _first_still_end(sim: ImuSamples) -> int:
    from moladis.kinematics.stationary import detect_stationary, runs

    period_s = float(np.median(np.diff(sim.time_s)))
    return runs(detect_stationary(sim.accel_g, sim.gyro_dps, period_s))[0][1] + 1
