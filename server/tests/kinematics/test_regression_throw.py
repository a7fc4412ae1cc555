"""One small regression throw: seed 3 on the default sensor (19.5 m/s, clips for about 200 ms)."""

from moladis.kinematics import process_imu, simulate_throw


def test_regression_throw_moladis_and_thesis():
    samples, truth = simulate_throw(3)
    assert 150 < truth.clipped_ms < 250
    ours = process_imu(samples)
    thesis = process_imu(samples, method="thesis")
    ours_err = abs(ours.peak_speed_mps / truth.peak_speed_mps - 1)
    thesis_err = abs(thesis.peak_speed_mps / truth.peak_speed_mps - 1)
    assert ours_err < 0.02
    assert thesis_err > 3 * ours_err  # the point of the project
    assert "accel_clipped" in ours.flags
    assert abs(ours.clipped_ms - truth.clipped_ms) < 5
    assert abs(ours.peak_time_s - truth.peak_time_s) < 0.02
    assert abs(ours.release_angle_deg - truth.release_angle_deg) < 3


def test_uneven_time_steps_a_fifth_of_the_samples_dropped():
    import numpy as np

    from moladis.kinematics import ImuSamples

    samples, truth = simulate_throw(3)
    keep = np.sort(np.random.default_rng(1).choice(len(samples), int(0.8 * len(samples)), replace=False))
    keep[0] = 0
    gappy = ImuSamples(samples.time_s[keep], samples.accel_g[keep], samples.gyro_dps[keep], samples.mag_uT[keep])
    assert np.diff(gappy.time_s).max() > 4 * np.median(np.diff(gappy.time_s))  # really uneven
    result = process_imu(gappy)
    assert abs(result.peak_speed_mps / truth.peak_speed_mps - 1) < 0.02
    assert result.flags == ["accel_clipped"]
