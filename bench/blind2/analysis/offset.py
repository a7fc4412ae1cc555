"""Round 16's cause check: is a blind2 reading's error the accelerometer's zero-g offset?

    PYTHONPATH=bench .venv/bin/python bench/blind2/analysis/offset.py DIR SEED [SEED ...]

blind2 writes each session's accelerometer offset in its truth file (`accel_bias_g`). For every
unclipped detected throw (no `accel_clipped` flag) the session is read twice: as generated, and
with that offset taken off every sample the IMU did not clip. Printed per throw: the truth, both
readings and both calibrated intervals. If the offset is the error, the second reading sits on the
truth (bench/offset.md, bench/detection.md "Round 16").
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from moladis.detect import detect_throws
from moladis.kinematics import read_capture_csv
from moladis_bench.bench_offset import with_offset

MATCH_S = 0.5  # score.py's matching: a detection within 0.5 s of a true release
ACCEL_RANGE_G = 16.0  # blind2's IMU (RESULTS.md: clipped at +-21857 counts)


def rows(directory: Path, seed: int) -> list[str]:
    base = directory / f"blind2-{seed}"
    truth = json.loads(base.with_suffix(".truth.json").read_text())
    samples = read_capture_csv(base.with_suffix(".csv"))
    as_made = detect_throws(samples)
    fixed = detect_throws(with_offset(samples, -np.array(truth["accel_bias_g"]), ACCEL_RANGE_G))
    out = []
    for d in as_made:
        if "accel_clipped" in d.result.flags:
            continue
        true = [t for t in truth["throws"] if abs(t["release_s"] - d.release_s) <= MATCH_S]
        other = [e for e in fixed if abs(e.release_s - d.release_s) <= MATCH_S]
        if not true or not other:
            continue
        a, b = d.result, other[0].result
        out.append(f"| {seed} | {d.release_s:.3f} | {true[0]['peak_speed_mps']:.3f} | {a.peak_speed_mps:.3f} "
                   f"[{a.peak_speed_low_mps:.2f}, {a.peak_speed_high_mps:.2f}] | {b.peak_speed_mps:.3f} "
                   f"[{b.peak_speed_low_mps:.2f}, {b.peak_speed_high_mps:.2f}] | {a.interval_ends} |")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("directory", type=Path)
    p.add_argument("seeds", type=int, nargs="+")
    a = p.parse_args(argv)
    print("| seed | release s | truth m/s | as generated [interval] | offset removed [interval] | ends |")
    print("|---|---|---|---|---|---|")
    for seed in a.seeds:
        for line in rows(a.directory, seed):
            print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
