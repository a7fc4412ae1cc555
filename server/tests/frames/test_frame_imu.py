"""Counts <-> calibrated units (SPEC 4.1) on a simulated throw from moladis.kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from moladis.frames import (
    Calibration,
    FrameError,
    Session,
    SessionHeader,
    capture_log_from_imu,
    decode_capture_log,
    session_to_imu,
)
from moladis.kinematics import ImuSamples, simulate_throw


def test_simulated_throw_survives_quantisation() -> None:
    samples, _ = simulate_throw(7, sensor="lsm9ds1_16g")
    n = len(samples.time_s)
    traj = np.zeros((-(-n // 4), 7))
    traj[:, 6] = 21.5
    log = capture_log_from_imu(samples, mtu=23, trajectory=traj, traj_stride=4, start_unix_ms=1765584000000)
    session = decode_capture_log(log)
    h = session.header
    assert (h.sample_count, h.accel_scale_ng, h.gyro_scale_udps, h.mag_scale_pT) == (n, 732000, 70000, 14000)
    assert h.has_mag and session.transport.chunk_bytes == 18
    assert abs(h.odr_mhz - 476000) < 476000 * 0.02
    assert session.trajectory[0][6] == 21500
    back = session_to_imu(session)
    assert isinstance(back, ImuSamples)
    np.testing.assert_allclose(back.time_s, samples.time_s - samples.time_s[0], atol=0.6e-6)
    np.testing.assert_allclose(back.accel_g, samples.accel_g, atol=0.000732 / 2 + 1e-12)
    np.testing.assert_allclose(back.gyro_dps, samples.gyro_dps, atol=0.070 / 2 + 1e-12)
    np.testing.assert_allclose(back.mag_uT, samples.mag_uT, atol=0.014 / 2 + 1e-12)


def test_calibration_is_applied_as_the_spec_says() -> None:
    cal = Calibration(id=3, accel_bias=(10, -10, 0), accel_gain_ppm=(1000, 0, -1000), gyro_bias=(1, 2, 3),
                      gyro_gain_ppm=(0, 500000, 0), mag_hard_iron=(100, 0, 0),
                      mag_soft_iron_ppm=(2000000, 0, 0, 0, 1000000, 500000, 0, 0, 1000000))
    h = SessionHeader(sample_count=2, has_mag=True, mag_scale_pT=14000, calibration=cal)
    raw = [(0, 1010, -10, 1000, 11, 2, 3, 200, 10, 20), (2100, 10, -10, 0, 1, 2, 3, 100, 0, 0)]
    imu = session_to_imu(Session(h, raw))
    np.testing.assert_allclose(imu.time_s, [0.0, 0.0021])
    np.testing.assert_allclose(imu.accel_g[0], [1000 * 0.000732 * 1.001, 0.0, 1000 * 0.000732 * 0.999])
    np.testing.assert_allclose(imu.gyro_dps[0], [10 * 0.07, 0.0, 0.0])
    # mag = S @ ((count - hard_iron) * scale): x doubled, y gets half of z
    np.testing.assert_allclose(imu.mag_uT[0], [2 * 100 * 0.014, 10 * 0.014 + 0.5 * 20 * 0.014, 20 * 0.014])
    np.testing.assert_allclose(imu.accel_g[1], [0.0, 0.0, 0.0])


def test_every_sensor_model_round_trips() -> None:
    rng = np.random.default_rng(11)
    t = np.arange(50) / 476.0
    for model, accel_range, gyro_range, has_mag in (("LSM9DS1", 8, 2000, True), ("BMI270_BMM150", 16, 2000, True),
                                                   ("LSM6DSO32", 32, 2000, False), ("HIGH_G", 200, 2000, False)):
        samples = ImuSamples(time_s=t, accel_g=rng.normal(0, 3, (50, 3)), gyro_dps=rng.normal(0, 500, (50, 3)),
                             mag_uT=rng.normal(0, 40, (50, 3)) if has_mag else None)
        session = decode_capture_log(capture_log_from_imu(samples, sensor_model=model, accel_range_g=accel_range,
                                                          gyro_range_dps=gyro_range))
        assert session.header.sensor_model == model and session.header.has_mag == has_mag
        back = session_to_imu(session)
        lsb = session.header.accel_scale_ng * 1e-9
        np.testing.assert_allclose(back.accel_g, samples.accel_g, atol=lsb / 2 + 1e-12)


def test_capture_log_from_imu_refuses_what_it_cannot_encode() -> None:
    t = np.array([0.0, 0.1])  # a 100 ms step does not fit dt_us's u16
    samples = ImuSamples(time_s=t, accel_g=np.zeros((2, 3)), gyro_dps=np.zeros((2, 3)))
    with pytest.raises(FrameError, match=r"need 0..65535 us, got 0..100000 us") as err:
        capture_log_from_imu(samples)
    assert err.value.code == "value_out_of_range"
    with pytest.raises(FrameError, match="has no magnetometer"):
        capture_log_from_imu(ImuSamples(time_s=[0.0], accel_g=np.zeros((1, 3)), gyro_dps=np.zeros((1, 3)),
                                        mag_uT=np.zeros((1, 3))), sensor_model="LSM6DSO32", accel_range_g=32)
    with pytest.raises(FrameError, match="ranges"):
        capture_log_from_imu(ImuSamples(time_s=[0.0], accel_g=np.zeros((1, 3)), gyro_dps=np.zeros((1, 3))),
                             accel_range_g=3)


def test_accel_saturates_at_int16() -> None:
    samples = ImuSamples(time_s=[0.0], accel_g=[[100.0, -100.0, 0.0]], gyro_dps=np.zeros((1, 3)))
    session = decode_capture_log(capture_log_from_imu(samples))
    assert session.raw[0][1:4] == (32767, -32768, 0)


@pytest.mark.parametrize("with_mag", [True, False])
def test_counts_from_the_wire_bytes_are_the_decoded_tuples(with_mag: bool) -> None:
    """session_to_imu reads a freshly decoded session's counts from the wire bytes the decoder
    kept (frames.model.DecodedRaw); they are exactly the tuples in session.raw, and a session whose
    raw was edited after decoding is converted from what it holds now, never from the stale bytes."""
    from dataclasses import replace

    from moladis.frames.imu import raw_counts

    samples, _ = simulate_throw(11)
    if not with_mag:
        samples = ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps)
    session = decode_capture_log(capture_log_from_imu(samples))
    assert session.header.has_mag == with_mag
    assert session.decoded_raw is not None and session.decoded_raw.holds(session.raw)
    counts = raw_counts(session)
    assert counts.dtype == np.int64 and counts.shape == (len(session.raw), 10 if session.header.has_mag else 7)
    assert counts.tolist() == [list(row) for row in session.raw]
    # Made once and shared: read-only, so no caller can change what the next one reads.
    assert raw_counts(session) is counts and not counts.flags.writeable
    with pytest.raises(ValueError):
        counts[0, 1] = 7
    before = session_to_imu(session).accel_g[5].copy()
    session.raw[5] = (session.raw[5][0], 1000, *session.raw[5][2:])  # edited in place
    assert not session.decoded_raw.holds(session.raw)
    assert raw_counts(session)[5, 1] == 1000
    assert session_to_imu(session).accel_g[5, 0] != before[0]
    assert replace(session).decoded_raw is None  # a copy does not carry the decoder's bytes


def test_decoded_raw_rows_are_unpacked_only_when_read() -> None:
    """The decoder keeps the samples' wire bytes (frames.model.RawRows): an upload reads the
    counts from them and never builds the 2,856 tuples; anything that reads session.raw sees the
    same list of tuples as before, and a write makes the bytes stale for raw_counts."""
    from moladis.frames import stream
    from moladis.frames.imu import raw_counts
    from moladis.frames.model import RawRows

    samples, _ = simulate_throw(12)
    log = capture_log_from_imu(samples)
    session = decode_capture_log(log)
    assert isinstance(session.raw, RawRows) and session.raw._rows is None
    assert len(session.raw) == session.header.sample_count == 2856
    session_to_imu(session)
    assert session.raw._rows is None, "the pipeline's input must come from the wire bytes"
    expected = list(stream._RAW_MAG_FMT.iter_unpack(session.decoded_raw.sample_bytes))
    assert session.raw == expected and expected == session.raw and session.raw != expected[:-1]
    assert session.raw[3] == expected[3] and session.raw[-2:] == expected[-2:] and list(session.raw) == expected
    assert decode_capture_log(log).raw == session.raw and session.decoded_raw.holds(session.raw)
    assert raw_counts(session).tolist() == [list(row) for row in expected]
    import pickle

    copied = pickle.loads(pickle.dumps(decode_capture_log(log)))  # a Struct would not pickle
    assert copied.raw == expected and copied.decoded_raw.holds(copied.raw)
    session.raw.append((2100, 1, 2, 3, 4, 5, 6, 7, 8, 9))
    assert len(session.raw) == 2857 and not session.decoded_raw.holds(session.raw)
    del session.raw[-1]
    assert session.raw == expected and not session.decoded_raw.holds(session.raw), "once edited, always re-read"
