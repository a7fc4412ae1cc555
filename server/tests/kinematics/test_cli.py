import json

import pytest

from moladis.cli import main


def test_simulate_then_process(tmp_path, capsys):
    cap, truth, traj = tmp_path / "cap.csv", tmp_path / "truth.csv", tmp_path / "traj.csv"
    assert main(["simulate", "--seed", "3", "--out", str(cap), "--truth", str(truth)]) == 0
    sim = json.loads(capsys.readouterr().out)
    assert main(["process", str(cap), "--out", str(traj)]) == 0
    summary = json.loads(capsys.readouterr().out)
    for key in ("peak_speed_mps", "peak_time_s", "release_height_m", "release_angle_deg",
                "clipped_ms", "flags", "samples", "peak_speed_low_mps", "peak_speed_high_mps",
                "peak_speed_reconstructed"):
        assert key in summary
    assert summary["peak_speed_low_mps"] < summary["peak_speed_mps"] < summary["peak_speed_high_mps"]
    assert summary["peak_speed_reconstructed"] is True  # seed 3 clips for ~200 ms
    assert summary["pipeline_version"] == "moladis-1.11"
    assert summary["samples"] == sim["samples"] == 2856
    assert abs(summary["peak_speed_mps"] / sim["peak_speed_mps"] - 1) < 0.03
    lines = traj.read_text().splitlines()
    assert lines[0] == "time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,speed_mps"
    assert len(lines) == 2857
    assert lines[1].split(",")[1:4] == ["0", "0", "0"]  # starts at the origin


def test_malformed_capture_exits_2_with_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n0,1,0,0,0,0,0\n0.1,1,0,zz,0,0,0\n")
    assert main(["process", str(bad), "--out", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "line 3, column 4 (az_g)" in err


@pytest.mark.parametrize(("body", "where"), [
    ("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n0,1,0,0,0,0,0\n0.1,1,0,0,0,0\n", "line 3, column 7 (gz_dps)"),
    ("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps\n0,1,0,0,0,0\n", "line 1, column 7"),
    ("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n" + "".join(f"{k},0,0,1,0,0,0\n" for k in range(3)),
     "line 5, column 1 (time_s): need at least 16 samples, got 3"),
])
def test_every_malformed_capture_names_line_and_column(tmp_path, capsys, body, where):
    bad = tmp_path / "bad.csv"
    bad.write_text(body)
    out = tmp_path / "t.csv"
    assert main(["process", str(bad), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and where in captured.err
    assert captured.out == "" and not out.exists()  # nothing half-written


def test_missing_capture_file_exits_2(tmp_path, capsys):
    assert main(["process", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope.csv: cannot read: No such file or directory" in err


def test_process_subprocess_contract(tmp_path):
    """The installed command as other checks call it: exit status 2 and one stderr line."""
    import subprocess
    import sys

    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n0,1,0,0,0,0,0\n0.1,1,0,zz,0,0,0\n")
    run = subprocess.run([sys.executable, "-m", "moladis.cli", "process", str(bad), "--out", str(tmp_path / "t.csv")],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.splitlines() == [f"moladis process: {bad}: line 3, column 4 (az_g): expected a number, got 'zz'"]


def test_simulate_help_lists_sensor_models(capsys):
    import pytest

    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    help_text = capsys.readouterr().out
    for name in ("lsm9ds1_8g", "lsm9ds1_16g", "bmi270", "lsm6dso32", "highg"):
        assert name in help_text


def test_exact_duplicate_rows_are_dropped_and_flagged(tmp_path, capsys):
    """x-io's short walk repeats rows exactly: drop them, say so, keep going."""
    cap, traj = tmp_path / "cap.csv", tmp_path / "traj.csv"
    assert main(["simulate", "--seed", "3", "--out", str(cap), "--truth", str(tmp_path / "truth.csv")]) == 0
    capsys.readouterr()
    lines = cap.read_text().splitlines()
    doubled = lines[:1] + [row for k, row in enumerate(lines[1:]) for _ in range(2 if k % 50 == 7 else 1)]
    dup = tmp_path / "dup.csv"
    dup.write_text("\n".join(doubled) + "\n")
    assert main(["process", str(cap), "--out", str(traj)]) == 0
    clean = json.loads(capsys.readouterr().out)
    assert main(["process", str(dup), "--out", str(traj)]) == 0
    dropped = json.loads(capsys.readouterr().out)
    assert dropped["samples"] == clean["samples"]
    assert dropped["flags"] == ["duplicate_samples"] + clean["flags"]
    assert dropped["peak_speed_mps"] == clean["peak_speed_mps"]


def test_same_time_different_values_is_still_an_error(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n0,1,0,0,0,0,0\n0.1,1,0,0,0,0,0\n"
                   "0.1,1,0,0,0,0,0\n0.1,1,0.5,0,0,0,0\n")
    assert main(["process", str(bad), "--out", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err
    assert "line 5, column 1 (time_s): time must increase, got 0.1 after 0.1" in err


def test_highg_columns_measure_through_the_clip(tmp_path, capsys):
    """Issue 14: hx_g,hy_g,hz_g after the magnetometer; the add-on measured the peak."""
    cap, truth, traj = tmp_path / "cap.csv", tmp_path / "truth.csv", tmp_path / "traj.csv"
    assert main(["simulate", "--seed", "3", "--sensor", "lsm9ds1_16g+adxl375", "--out", str(cap),
                 "--truth", str(truth)]) == 0
    sim = json.loads(capsys.readouterr().out)
    assert cap.read_text().splitlines()[0].endswith(",mx_uT,my_uT,mz_uT,hx_g,hy_g,hz_g")
    assert main(["process", str(cap), "--out", str(traj)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert sim["clipped_ms"] > 100 and summary["clipped_ms"] > 100  # the IMU clipped...
    assert summary["accel_source"] == "highg"  # ...and the add-on measured there
    assert summary["peak_speed_reconstructed"] is False
    assert "accel_clipped" not in summary["flags"] and "highg_misaligned" not in summary["flags"]
    assert 0.0 < summary["highg_residual_g"] < 0.15  # ADXL375 noise ~0.1 g
    assert abs(summary["peak_speed_mps"] / sim["peak_speed_mps"] - 1) < 0.01
    # The interval is the fused measurement's, with the add-on class's floors (about 1.7 % a side,
    # the IMU's field offset included: interval_calibration.py): far narrower than a +-16 g
    # reconstruction's.
    width = summary["peak_speed_high_mps"] - summary["peak_speed_low_mps"]
    assert 0.0 < width < 0.04 * summary["peak_speed_mps"]
    # Without the columns the same capture is an IMU-only reconstruction.
    assert main(["process", str(cap), "--out", str(traj), "--highg-range-g", "10"]) == 0
    capped = json.loads(capsys.readouterr().out)
    assert capped["accel_source"] == "imu"  # the add-on "clipped" at 10 g where the IMU did: not used
    assert capped["peak_speed_high_mps"] - capped["peak_speed_low_mps"] > width


def test_imu_only_summary_says_imu(tmp_path, capsys):
    cap, truth, traj = tmp_path / "cap.csv", tmp_path / "truth.csv", tmp_path / "traj.csv"
    assert main(["simulate", "--seed", "3", "--out", str(cap), "--truth", str(truth)]) == 0
    capsys.readouterr()
    assert main(["process", str(cap), "--out", str(traj)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["accel_source"] == "imu" and "highg_residual_g" not in summary


def test_malformed_highg_column_names_line_and_column(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    rows = "".join(f"{k * 0.01},0,0,1,0,0,0,0,0,1\n" for k in range(20))
    bad.write_text("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,hx_g,hy_g,hz_g\n" + rows + "0.3,0,0,1,0,0,0,0,,1\n")
    assert main(["process", str(bad), "--out", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "line 22, column 9 (hy_g): expected a number, got ''" in err


@pytest.mark.parametrize("argv", [["bench", "accuracy", "--quick"],
                                  ["simulate", "--seed", "1", "--generator", "torque_chain", "--out", "x", "--truth", "y"]])
def test_without_the_bench_package_the_bench_commands_say_how_to_install_it(argv, monkeypatch, capsys):
    """The product installs and serves without bench/moladis_bench (issue 22)."""
    import sys

    monkeypatch.setitem(sys.modules, "moladis_bench", None)  # import fails as if not installed
    assert main(argv) == 2
    assert "needs the benchmark package moladis_bench, which is not installed (make setup-test" in capsys.readouterr().err


def test_the_product_never_imports_the_bench_package():
    """Only the CLI's lazy imports name it; nothing the server runs does."""
    import re
    from pathlib import Path

    import moladis

    root = Path(moladis.__file__).parent
    users = sorted(str(p.relative_to(root)) for p in root.rglob("*.py")
                   if re.search(r"^\s*(import|from) moladis_bench", p.read_text(), re.M))
    assert users == ["kinematics/cli.py"]
    deps = (root.parent / "pyproject.toml").read_text()
    assert '"scipy"' not in deps and '"imufusion"' not in deps


def test_the_server_imports_and_processes_a_throw_without_scipy_imufusion_or_the_bench(tmp_path):
    """What serving needs, nothing more: with those three imports made to fail, the app module
    loads and a simulated throw is processed."""
    import subprocess
    import sys

    code = (
        "import sys, importlib.abc\n"
        "class Block(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path, target=None):\n"
        "        if name.split('.')[0] in ('scipy', 'imufusion', 'moladis_bench'):\n"
        "            raise ImportError('blocked: ' + name)\n"
        "sys.meta_path.insert(0, Block())\n"
        "import moladis.app.main\n"
        "from moladis.kinematics import process_imu, simulate_throw\n"
        "samples, truth = simulate_throw(3)\n"
        "r = process_imu(samples)\n"
        "print(round(abs(r.peak_speed_mps / truth.peak_speed_mps - 1), 3) < 0.05)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "True"
