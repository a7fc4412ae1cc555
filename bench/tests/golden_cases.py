"""The fixed captures of the reconstruction golden test, and what is recorded of each result.

Recorded once from main 7abe0e4 (before the reconstruction was restructured, issue 22 step 1):
`python bench/tests/golden_cases.py record` writes bench/tests/golden/reconstruction.json.
The captures cover every path of the reconstruction: each generator (ours and the blind ones),
+-16 g parts that clip 0-3 axes, the ADXL375 add-on fused, the add-on moved on its mounting
(misaligned, so the IMU alone), a capture cut before the closing still (moladis-1.5's unconstrained
fit), and the ablation rows (no reconstruction, no add-on, no class calibration).
"""

from __future__ import annotations

import json
import os
import pickle
import sys
from pathlib import Path

import numpy as np

from moladis.kinematics import process_imu
from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.sensors import split_sensor
from moladis.kinematics.types import ImuSamples

GOLDEN = Path(__file__).resolve().parent / "golden" / "reconstruction.json"
GENERATORS = ("simulator", "segment_chain", "perturbed_turn", "keyframe_ik", "torque_chain")
SENSORS = ("lsm9ds1_16g", "bmi270", "lsm9ds1_16g+adxl375", "lsm9ds1_8g")
SPEEDS = ((0, 15.0), (1, 25.0))
TRAJECTORY_STRIDE = 97  # samples between the speeds recorded of the trajectory


def _cut_before_closing_still(samples: ImuSamples, peak_time_s: float) -> ImuSamples:
    """The capture ends 0.4 s after the peak, in motion: no closing still."""
    keep = samples.time_s <= peak_time_s + 0.4
    return ImuSamples(samples.time_s[keep], samples.accel_g[keep], samples.gyro_dps[keep],
                      None if samples.mag_uT is None else samples.mag_uT[keep],
                      samples.duplicates_dropped, None if samples.highg_g is None else samples.highg_g[keep])


def _moved_mounting(samples: ImuSamples) -> ImuSamples:
    """The add-on turned 8 degrees about z half-way through the capture."""
    h = samples.highg_g.copy()
    a = np.radians(8.0)
    rz = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    half = len(h) // 2
    h[half:] = h[half:] @ rz.T
    return ImuSamples(samples.time_s, samples.accel_g, samples.gyro_dps, samples.mag_uT,
                      samples.duplicates_dropped, h)


def captures() -> dict[str, tuple[ImuSamples, float]]:
    """{case name: (capture, accelerometer range g)}. `GOLDEN_CAPTURE_CACHE=<file>` keeps them
    between runs (a pickle; delete it to regenerate)."""
    cache = os.environ.get("GOLDEN_CAPTURE_CACHE")
    if cache and Path(cache).exists():
        return pickle.loads(Path(cache).read_bytes())
    from moladis_bench.generator_bench import available_generators, throw_capture

    makers = available_generators()
    missing = [g for g in GENERATORS if g not in makers]
    if missing:
        raise RuntimeError(f"golden captures: need generators {GENERATORS}, missing {missing}")
    out = {}
    for gen in GENERATORS:
        for seed, speed in SPEEDS:
            for sensor in SENSORS:
                samples, truth = throw_capture(gen, makers[gen], seed, sensor, speed)
                rng = split_sensor(sensor)[0].accel_range_g
                out[f"{gen} seed {seed} {sensor}"] = (samples, rng)
                if sensor == "lsm9ds1_16g":
                    out[f"{gen} seed {seed} {sensor} cut"] = (_cut_before_closing_still(samples, truth.peak_time_s), rng)
                if sensor.endswith("+adxl375") and seed == 0:
                    out[f"{gen} seed {seed} {sensor} moved"] = (_moved_mounting(samples), rng)
    if cache:
        Path(cache).write_bytes(pickle.dumps(out))
    return out


VARIANTS = {
    "": {},
    " no reconstruction": dict(reconstruct=False),
    " no add-on": dict(use_highg=False),
    " uncalibrated": dict(calibrate_interval=False),
}


def variants_for(name: str) -> list[str]:
    if name.endswith("lsm9ds1_16g") and "seed 0" in name:
        return ["", " no reconstruction", " uncalibrated"]
    if name.endswith("+adxl375") and "seed 1" in name:
        return ["", " no add-on"]
    return [""]


def outputs(samples: ImuSamples, accel_range_g: float, variant: str) -> dict:
    """Every output a reconstruction change could move, at full precision."""
    options = VARIANTS[variant]
    r = (process_moladis(samples, accel_range_g=accel_range_g, **options) if options
         else process_imu(samples, accel_range_g=accel_range_g))
    summary = r.summary()
    summary.pop("messages")
    exact = dict(
        peak_speed_mps=r.peak_speed_mps, peak_speed_low_mps=r.peak_speed_low_mps,
        peak_speed_high_mps=r.peak_speed_high_mps, peak_time_s=r.peak_time_s,
        release_height_m=r.release_height_m, release_angle_deg=r.release_angle_deg,
        own_interval_mps=list(r.own_interval_mps), clipped_axes=r.clipped_axes, highg_fused=r.highg_fused,
        highg_residual_g=r.highg_residual_g, peak_index=r.peak_index,
        speed_every_97=[float(x) for x in r.speed_mps[::TRAJECTORY_STRIDE]],
        final_position_m=[float(x) for x in r.position_m[-1]],
        quaternion_sum=[float(x) for x in r.quaternion_wxyz.sum(axis=0)],
    )
    return dict(summary=summary, exact=exact)


def record_all() -> dict:
    result = {}
    for name, (samples, rng) in captures().items():
        for variant in variants_for(name):
            result[name + variant] = outputs(samples, rng, variant)
    return result


if __name__ == "__main__":
    if sys.argv[1:] != ["record"]:
        raise SystemExit("usage: golden_cases.py record")
    recorded = record_all()
    GOLDEN.parent.mkdir(exist_ok=True)
    GOLDEN.write_text(json.dumps(recorded, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    classes = {}
    for name, o in recorded.items():
        key = (o["exact"]["clipped_axes"], o["exact"]["highg_fused"], tuple(o["summary"]["flags"]))
        classes.setdefault(key, []).append(name)
    for key, names in sorted(classes.items()):
        print(key, len(names), names[:2])
    print(f"{len(recorded)} cases -> {GOLDEN}")
