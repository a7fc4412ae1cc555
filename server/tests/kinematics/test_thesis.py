import math

import numpy as np

from moladis.kinematics import process_imu, simulate_throw
from moladis.kinematics.thesis import highpass, highpass_coefficients


def test_libfilter_highpass_blocks_dc_and_passes_nyquist():
    j0, j1, j2, k1, k2 = highpass_coefficients()
    assert abs(j0 + j1 + j2) < 1e-12  # zero gain at DC
    # Gain at z = -1 (Nyquist): (j0 - j1 + j2) / (1 + k1 - k2)
    assert abs((j0 - j1 + j2) / (1 + k1 - k2) - 1.0) < 1e-3
    # 50 Hz designed at ts = 1e-5 s: at 476 Hz the corner is 50 * 1e-5 * 476 = 0.238 Hz.
    step = highpass(np.ones((4000, 1)))[:, 0]
    assert step[0] > 0.99 and abs(step[-1]) < 1e-3


def test_thesis_chain_underestimates_a_clipped_throw():
    samples, truth = simulate_throw(3)
    result = process_imu(samples, method="thesis")
    assert result.peak_speed_mps < 0.95 * truth.peak_speed_mps
    assert result.method == "thesis"
    assert math.isfinite(result.release_angle_deg)
