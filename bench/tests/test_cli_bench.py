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


def test_bench_speed_quick_reports_measured_numbers_and_the_load(tmp_path, monkeypatch):
    """The speed bench prints what it measured and the load; it estimates nothing from another
    run, and on a loaded machine it judges no target."""
    from moladis_bench import bench_speed

    loads = iter([7.5, 8.0])
    monkeypatch.setattr(bench_speed, "_load", lambda: next(loads))
    out = tmp_path / "speed.md"
    assert main(["bench", "speed", "--quick", "--out", str(out)]) == 0
    text = out.read_text()
    assert "| moladis |" in text and "| thesis |" in text
    assert "Estimated" not in text and "THESIS_QUIET" not in text
    assert "NOT JUDGED: this run is not valid for the target" in text
    assert "load average 7.5 before and 8.0 after" in text


def test_the_speed_target_is_judged_only_on_a_quiet_machine():
    from moladis_bench.bench_speed import target_verdict

    assert target_verdict(18.2, 0.3, 0.4).endswith("met (measured median 18.20 ms, wall clock, this run).")
    assert "MISSED by 2.5 ms" in target_verdict(32.5, 0.3, 0.3)
    assert "NOT JUDGED" in target_verdict(18.2, 0.3, 1.6)
    assert "NOT JUDGED" in target_verdict(18.2, float("nan"), float("nan"))


def test_the_speed_comparison_runs_another_commit_beside_this_tree(tmp_path):
    """`python -m moladis_bench.bench_speed --against REV` imports REV's server package under its
    own name: none of its absolute imports may still reach this tree's `moladis`."""
    import importlib
    import re
    import sys

    from moladis_bench.bench_speed import _package_of

    name = _package_of("HEAD", tmp_path)
    sources = [p.read_text(encoding="utf-8") for p in (tmp_path / name).rglob("*.py")]
    assert sources and not any(re.search(r"^\s*(from|import) moladis(\.| )", s, re.M) for s in sources)
    sys.path.insert(0, str(tmp_path))
    try:
        kinematics = importlib.import_module(f"{name}.kinematics")
    finally:
        sys.path.remove(str(tmp_path))
    assert kinematics.__file__.startswith(str(tmp_path)) and kinematics.PIPELINE_VERSION.startswith("moladis-")
