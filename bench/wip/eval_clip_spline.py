"""The unlanded "smoothest excess" reconstruction (clip_spline.py here) on every generator.

    PYTHONPATH=server:bench/wip .venv/bin/python bench/wip/eval_clip_spline.py simulator,segment_chain

Runs the moladis pipeline with `reconstruct_constrained` (moladis-1.6) swapped for
`clip_spline.reconstruct_spline`, on the bench's clipped +-16 g throws (24 per generator, release
speeds 12-26 m/s, both IMUs), and prints |peak speed error| median / p90 / max and the coverage
and median width of a +-Z posterior-sd interval (Z from the environment, default 1).
"""

import os
import sys

import numpy as np

import clip_spline
from moladis.kinematics import generator_bench as bench
from moladis.kinematics import pipeline
from moladis.kinematics.sensors import split_sensor

Z = float(os.environ.get("Z", "1.0"))


def run(generator: str, seed: int, sensor: str, speed_mps: float):
    samples, truth = bench.throw_capture(generator, bench.available_generators()[generator], seed, sensor, speed_mps)
    seen = {}

    def spline(accel, clip, t, gyro_rps, rot, still):
        seen.update(clip=clip, t=t, rot=rot, still=still)
        return clip_spline.reconstruct_spline(accel, clip, t, rot, still)

    original = pipeline.reconstruct_constrained
    pipeline.reconstruct_constrained = spline
    try:
        result = pipeline.process_moladis(samples, accel_range_g=split_sensor(sensor)[0].accel_range_g)
    finally:
        pipeline.reconstruct_constrained = original
    return truth, result, seen


def main(generators: list[str]) -> None:
    for generator in generators:
        errors, covered, widths = [], [], []
        for seed, speed in enumerate(np.linspace(12.0, 26.0, 24)):
            for sensor in bench.SIXTEEN_G:
                truth, result, seen = run(generator, seed, sensor, float(speed))
                if not seen["clip"].mask.any():
                    continue
                down, up = clip_spline.peak_doubt_mps(seen["clip"], seen["rot"], seen["t"], seen["still"],
                                                      result.velocity_mps, result.peak_index)
                peak, true_peak = result.peak_speed_mps, truth.peak_speed_mps
                errors.append(100.0 * (peak / true_peak - 1.0))
                covered.append(peak - Z * down <= true_peak <= peak + Z * up)
                widths.append(100.0 * Z * (down + up) / peak)
        e = np.abs(errors)
        print(f"{generator}: {len(e)} clipped throws, |error| median {np.median(e):.2f} % p90 "
              f"{np.percentile(e, 90):.2f} % max {e.max():.2f} %; +-{Z:g} sd covers {np.mean(covered):.0%}, "
              f"median width {np.median(widths):.2f} %", flush=True)


if __name__ == "__main__":
    main(sys.argv[1].split(",") if len(sys.argv) > 1 else list(bench.available_generators()))
