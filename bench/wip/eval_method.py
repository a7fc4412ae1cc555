"""Any clip reconstruction (module:function, same signature as reconstruct_constrained) on the
bench's clipped +-16 g throws of each generator: |peak error| median / p90 / max, and per throw.

    PYTHONPATH=server:bench/wip .venv/bin/python bench/wip/eval_method.py clip_bodyvel:reconstruct_bodyvel keyframe_ik
(method "baseline" = the pipeline as landed, moladis-1.7; V16=1 turns its step 7d off, and
any other method replaces 1.6's fit with step 7d off; SENSORS=lsm9ds1_8g for other sensors)
"""
import importlib
import json
import sys

import numpy as np

from moladis.kinematics import generator_bench as bench
from moladis.kinematics import pipeline
from moladis.kinematics.sensors import split_sensor


def run(method, generator, seed, sensor, speed):
    samples, truth = bench.throw_capture(generator, bench.available_generators()[generator], seed, sensor, speed)
    seen = {}
    original = pipeline.reconstruct_constrained

    def wrapped(accel, clip, t, gyro_rps, rot, still):
        seen.update(clip=clip, t=t, rot=rot, still=still)
        return (method or original)(accel, clip, t, gyro_rps, rot, still)

    pipeline.reconstruct_constrained = wrapped
    smooth = pipeline.reconstruct_smooth
    if V16 or method is not None:  # 1.6 as it was, or the method alone: no step 7d on top
        pipeline.reconstruct_smooth = lambda fixed, *a: (fixed, 0)
    try:
        result = pipeline.process_moladis(samples, accel_range_g=split_sensor(sensor)[0].accel_range_g)
    finally:
        pipeline.reconstruct_constrained = original
        pipeline.reconstruct_smooth = smooth
    if getattr(seen["clip"], "spline", None):
        import clip_spline
        seen["doubt"] = clip_spline.peak_doubt_mps(seen["clip"], seen["rot"], seen["t"], seen["still"],
                                                   result.velocity_mps, result.peak_index)
    return truth, result, seen["clip"], seen.get("doubt")


import os

V16 = os.environ.get("V16") == "1"
SENSORS = tuple(os.environ.get("SENSORS", ",".join(bench.SIXTEEN_G)).split(","))


def main():
    spec, generators = sys.argv[1], sys.argv[2].split(",")
    method = None
    if spec != "baseline":
        mod, fn = spec.split(":")
        method = getattr(importlib.import_module(mod), fn)
    seeds = int(sys.argv[3]) if len(sys.argv) > 3 else 24
    rows = []
    for generator in generators:
        errors = []
        for seed, speed in enumerate(np.linspace(12.0, 26.0, seeds)):
            for sensor in SENSORS:
                truth, result, clip, doubt = run(method, generator, seed, sensor, float(speed))
                if not clip.mask.any():
                    continue
                err = 100.0 * (result.peak_speed_mps / truth.peak_speed_mps - 1.0)
                naxes = int(clip.mask.any(axis=0).sum())
                errors.append(err)
                rows.append(dict(g=generator, seed=seed, sensor=sensor, speed=float(speed), err=err, axes=naxes,
                                 low=result.peak_speed_low_mps, high=result.peak_speed_high_mps,
                                 truth=truth.peak_speed_mps, peak=result.peak_speed_mps,
                                 sd=None if doubt is None else doubt[0]))
        e = np.abs(errors)
        print(f"{spec} {generator}: {len(e)} clipped, |err| median {np.median(e):.2f} p90 {np.percentile(e, 90):.2f} "
              f"max {e.max():.2f} %  signed median {np.median(errors):+.2f}", flush=True)
    out = f"/tmp/eval_{spec.replace(':', '_')}_{'_'.join(generators)}.json"
    json.dump(rows, open(out, "w"))


if __name__ == "__main__":
    main()
