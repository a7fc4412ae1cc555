"""`moladis bench` and `moladis simulate --generator`: the product's CLI handing over to this package."""

import json

from moladis.cli import main


def test_bench_accuracy_quick_writes_the_table(tmp_path, capsys):
    out = tmp_path / "accuracy.md"
    assert main(["bench", "accuracy", "--quick", "--out", str(out)]) == 0
    text = out.read_text()
    assert "| **all +-16 g (lsm9ds1_16g, bmi270)** | moladis | 10 |" in text
    assert "| lsm9ds1_16g | thesis | 5 |" in text
    assert "short_walk" in text  # the x-io walks are part of the benchmark


def test_simulate_with_a_held_out_generator_and_an_unknown_one(tmp_path, capsys):
    cap, truth = tmp_path / "cap.csv", tmp_path / "truth.csv"
    assert main(["simulate", "--seed", "4", "--generator", "perturbed_turn", "--sensor", "bmi270",
                 "--release-speed-mps", "22", "--out", str(cap), "--truth", str(truth)]) == 0
    sim = json.loads(capsys.readouterr().out)
    assert sim["generator"] == "perturbed_turn" and abs(sim["peak_speed_mps"] - 22.0) < 0.2
    assert sim["clipped_ms"] > 100  # a +-16 g part clips on this throw
    assert main(["simulate", "--seed", "4", "--generator", "kalman", "--out", str(cap), "--truth", str(truth)]) == 2
    assert "unknown generator 'kalman': expected one of simulator, segment_chain, perturbed_turn" in capsys.readouterr().err
