"""Release metrics and the benchmark's error measures, on answers known in closed form."""

import math

import numpy as np

from moladis_bench.metrics import heading_alignment
from moladis.kinematics.pipeline import release_metrics


def test_release_metrics_at_the_speed_peak():
    t = np.linspace(0.0, 1.0, 11)
    velocity = np.zeros((11, 3))
    velocity[4] = [3.0, 4.0, 5.0]  # |v| = sqrt(50); horizontal 5, vertical 5 -> 45 degrees up
    velocity[7] = [1.0, 0.0, -1.0]
    position = np.column_stack([t, 2 * t, 0.1 * np.arange(11)])
    speed = np.linalg.norm(velocity, axis=1)
    k, peak, peak_t, height, angle = release_metrics(t, position, velocity, speed)
    assert k == 4 and peak == math.sqrt(50.0) and peak_t == t[4]
    assert height == position[4, 2] and math.isclose(angle, 45.0)
    velocity[4] = [0.0, -2.0, -2.0 * math.sqrt(3.0)]  # 60 degrees down
    k, *_, angle = release_metrics(t, position, velocity, np.linalg.norm(velocity, axis=1))
    assert k == 4 and math.isclose(angle, -60.0)


def test_motionless_release_angle_is_zero():
    t = np.linspace(0.0, 1.0, 5)
    zeros = np.zeros((5, 3))
    assert release_metrics(t, zeros, zeros, np.zeros(5))[1:] == (0.0, 0.0, 0.0, 0.0)


def test_heading_alignment_undoes_a_rotation_about_z():
    rng = np.random.default_rng(2)
    truth = np.cumsum(rng.normal(size=(300, 3)), axis=0)
    truth -= truth[0]
    angle = math.radians(127.0)
    c, s = math.cos(angle), math.sin(angle)
    rotated = truth @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T
    rot = heading_alignment(rotated, truth)
    assert np.allclose(rotated @ rot.T, truth, atol=1e-9)
    assert math.isclose(math.degrees(math.atan2(rot[1, 0], rot[0, 0])), -127.0)
