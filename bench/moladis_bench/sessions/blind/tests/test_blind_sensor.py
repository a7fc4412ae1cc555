"""The recorded stream: saturation where the load exceeds the range, counts at the spec's
scales, the CSV readable by the project's own reader, determinism, the CLI."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest
from conftest import cached_session

from moladis.kinematics.capture_csv import read_capture_csv
from moladis_bench.sessions.blind.__main__ import main
from moladis_bench.sessions.blind.body import true_signals


def test_saturation_happens_where_the_load_exceeds_16_g(physics_session):
    s = physics_session
    rec = s.recording
    t = rec.time_us * 1e-6
    lsb = s.sensor.accel_lsb_g
    full_scale = np.floor(16.0 / lsb + 1e-9)  # counts; an int16 holds -32768..32767
    top, bottom = min(full_scale, 32767), -min(full_scale, 32768)
    clipped_throws = 0
    for tr in s.truth.throws:
        sel = np.nonzero((t >= tr["windup_start_s"]) & (t <= tr["rest_start_s"]))[0]
        f = true_signals(s.body, t[sel]).specific_force_g
        counts = rec.accel_counts[sel]
        at_limit = (counts >= top) | (counts <= bottom)
        # The band either side of 16 g that offset, gain error and 6 sigma of noise can cross.
        margin = np.abs(s.sensor.accel_offset_g) + 16.0 * np.abs(s.sensor.accel_gain - 1) + 0.03
        over = np.abs(f) > 16.0 + margin
        under = np.abs(f) < 16.0 - margin
        assert at_limit[over].all(), "a true load above 16 g was not clipped"
        assert not at_limit[under].any(), "a true load below 16 g was clipped"
        if over.any():
            clipped_throws += 1
        if tr["peak_speed_mps"] >= 15:
            assert over.any(), f"{tr['peak_speed_mps']} m/s throw never exceeds 16 g on an axis"
    assert ((rec.accel_counts <= top) & (rec.accel_counts >= bottom)).all()
    assert (np.abs(rec.gyro_counts) <= np.floor(2000.0 / s.sensor.gyro_lsb_dps + 1e-9) + 1).all()
    assert clipped_throws >= 1


def test_counts_are_the_true_signal_at_the_spec_scale(physics_session):
    """Away from throws, count * LSB is the true specific force within gain, offset and noise."""
    s = physics_session
    rec = s.recording
    st = max(s.truth.stills, key=lambda x: x["end_s"] - x["start_s"])
    t = rec.time_us * 1e-6
    sel = (t >= st["start_s"]) & (t <= st["end_s"])
    f = true_signals(s.body, t[sel]).specific_force_g
    meas = rec.accel_counts[sel] * s.sensor.accel_lsb_g
    resid = (meas - f * s.sensor.accel_gain - s.sensor.accel_offset_g).mean(axis=0)
    assert np.abs(resid).max() < 0.002, f"mean residual {resid} g"
    gyro = (rec.gyro_counts[sel] * s.sensor.gyro_lsb_dps).mean(axis=0)
    bias = s.sensor.gyro_bias_dps(t[sel]).mean(axis=0)
    assert np.abs(gyro - bias).max() < 0.3, f"still gyro {gyro} dps, bias {bias} dps"
    dt = np.diff(rec.time_us)
    assert abs(dt.mean() - 1e6 / 476) < 0.006 * 1e6 / 476
    assert dt.std() > 3, "no jitter"


def test_gyro_bias_drifts_slowly(physics_session):
    sensor = physics_session.sensor
    t = np.linspace(0, 3600, 3601)
    b = sensor.gyro_bias_dps(t)
    assert np.abs(b[0] - sensor.gyro_bias0_dps).max() < 1e-9
    assert np.ptp(b, axis=0).max() > 0.1, "bias does not drift"
    step = np.abs(np.diff(b, axis=0)).max()
    assert step < 0.03, f"bias moves {step:.4f} dps in a second (expected < 0.03: a slow drift)"


@pytest.mark.parametrize("seed", range(10))
def test_every_seed_writes_a_csv_the_capture_reader_parses(seed, tmp_path):
    hand = "left" if seed % 2 else "right"
    mag = seed % 3 == 0
    s = cached_session(seed, 1.5, 2, hand, None, mag, "BMI270_BMM150" if seed == 9 else "LSM9DS1")
    csv_path, json_path = s.write(tmp_path, f"seed{seed}")
    samples = read_capture_csv(csv_path)
    rec = s.recording
    assert len(samples.time_s) == len(rec.time_us)
    assert samples.duplicates_dropped == 0
    np.testing.assert_array_equal(np.rint(samples.time_s * 1e6).astype(np.int64), rec.time_us)
    np.testing.assert_array_equal(np.rint(samples.accel_g / s.sensor.accel_lsb_g), rec.accel_counts)
    np.testing.assert_array_equal(np.rint(samples.gyro_dps / s.sensor.gyro_lsb_dps), rec.gyro_counts)
    assert (samples.mag_uT is not None) == mag
    truth = json.loads(json_path.read_text())
    assert truth["seed"] == seed and truth["hand"] == hand
    assert len(truth["throws"]) == 2
    for tr in truth["throws"]:
        assert tr["windup_start_s"] < tr["release_s"] < tr["follow_through_end_s"] <= tr["rest_start_s"]
        assert 0 <= tr["windup_start_s"] and tr["rest_start_s"] <= samples.time_s[-1]
    for a, b in zip(truth["activities"], truth["activities"][1:]):
        assert a["end_s"] <= b["start_s"] + 1e-6, f"activities overlap: {a} then {b}"


def _sha(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_same_seed_same_bytes_other_seed_other_bytes(tmp_path):
    a = main(["--seed", "21", "--minutes", "1.2", "--throws", "1", "--out", str(tmp_path / "a")])
    b = main(["--seed", "21", "--minutes", "1.2", "--throws", "1", "--out", str(tmp_path / "b")])
    c = main(["--seed", "22", "--minutes", "1.2", "--throws", "1", "--out", str(tmp_path / "c")])
    assert a == b == c == 0
    name = "blind_seed21.csv"
    assert _sha(tmp_path / "a" / name) == _sha(tmp_path / "b" / name)
    assert _sha(tmp_path / "a" / "blind_seed21.truth.json") == _sha(tmp_path / "b" / "blind_seed21.truth.json")
    assert _sha(tmp_path / "a" / name) != _sha(tmp_path / "c" / "blind_seed22.csv")


def test_cli_refuses_more_throws_than_fit(tmp_path, capsys):
    rc = main(["--seed", "1", "--minutes", "2", "--throws", "30", "--out", str(tmp_path)])
    assert rc == 2
    err = capsys.readouterr().err
    assert "30 throws need at least 13.3 minutes (26 s each), got 2.0 minutes" in err
    assert not list(tmp_path.iterdir())
