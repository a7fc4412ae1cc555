import numpy as np
import pytest

from moladis.kinematics import (
    SENSOR_MODELS,
    CaptureCsvError,
    read_capture_csv,
    simulate_throw,
    write_capture_csv,
)

HEADER = "time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps"


def test_round_trip_keeps_int16_counts(tmp_path):
    samples, _ = simulate_throw(5, "bmi270")
    path = tmp_path / "capture.csv"
    write_capture_csv(path, samples)
    back = read_capture_csv(path)
    model = SENSOR_MODELS["bmi270"]
    counts = back.accel_g / model.accel_g_per_lsb
    assert np.array_equal(counts, np.rint(counts))  # exact multiples of the LSB after text
    assert np.all(np.abs(counts) <= 32767)
    assert np.array_equal(back.gyro_dps, samples.gyro_dps)
    assert back.mag_uT is not None and np.array_equal(back.mag_uT, samples.mag_uT)
    assert np.array_equal(back.time_s, samples.time_s)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (f"{HEADER}\n0,1,0,0,0,0,0\n0.1,1,abc,0,0,0,0\n",
         "line 3, column 3 (ay_g): expected a number, got 'abc'"),
        (f"{HEADER}\n0,1,0,0,0,0,0\n0.1,1,0,0,0,0\n", "line 3, column 7 (gz_dps): expected 7 columns, got 6"),
        (f"{HEADER}\n0,1,0,0,0,0,0\n0.1,1,0,0,0,0,0,5\n", "line 3, column 8: expected 7 columns, got 8"),
        ("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps\n0,1,0,0,0,0\n",
         "line 1, column 7: expected header 'gz_dps', the header ends after 6 columns (expected 7, 10 or 13)"),
        (f"{HEADER},mx_uT\n0,1,0,0,0,0,0,1\n",
         "line 1, column 9: expected header 'my_uT', the header ends after 8 columns (expected 7, 10 or 13)"),
        (f"{HEADER},mx_uT,my_uT,mz_uT,t_C\n", "line 1, column 11: expected header 'hx_g', got 't_C'"),
        (f"{HEADER},mx_uT,my_uT,mz_uT,hx_g,hy_g,hz_g,t_C\n", "line 1, column 14: expected 7, 10 or 13 columns, got 14"),
        (f"{HEADER},hx_g,hy_g\n0,1,0,0,0,0,0,1,0\n",
         "line 1, column 10: expected header 'hz_g', the header ends after 9 columns (expected 7, 10 or 13)"),
        (f"{HEADER},hx_g,hy_g,hz_g\n0,1,0,0,0,0,0,1,0,0\n0.1,1,0,0,0,0,0,1,x,0\n",
         "line 3, column 9 (hy_g): expected a number, got 'x'"),
        (f"{HEADER},hx_g,hy_g,hz_g\n0,1,0,0,0,0,0,1,0,0\n0.1,1,0,0,0,0,0,1,0\n",
         "line 3, column 10 (hz_g): expected 10 columns, got 9"),
        ("", "line 1, column 1: empty file, expected header " + HEADER),
        (f"{HEADER}\n0,1,0,0,0,0,0\n\n", "line 3, column 1 (time_s): need at least 2 samples, got 1"),
        ("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz\n0,1,0,0,0,0,0\n",
         "line 1, column 7: expected header 'gz_dps', got 'gz'"),
        (f"{HEADER}\n0,1,0,0,0,0,0\n0,1,0,0,0,0,0.5\n",
         "line 3, column 1 (time_s): time must increase, got 0.0 after 0.0"),
        (f"{HEADER}\n0,1,0,0,0,0,0\n0.1,1,0,nan,0,0,0\n",
         "line 3, column 4 (az_g): expected a finite number, got 'nan'"),
    ],
)
def test_malformed_file_names_line_and_column(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(CaptureCsvError) as info:
        read_capture_csv(path)
    assert str(info.value) == f"{path}: {message}"


def test_minimum_sample_count_names_the_line_after_the_last_sample(tmp_path):
    path = tmp_path / "short.csv"
    path.write_text(HEADER + "\n" + "".join(f"{k / 476},0,0,1,0,0,0\n" for k in range(5)))
    assert len(read_capture_csv(path)) == 5
    with pytest.raises(CaptureCsvError) as info:
        read_capture_csv(path, min_samples=16)
    assert str(info.value) == f"{path}: line 7, column 1 (time_s): need at least 16 samples, got 5"
