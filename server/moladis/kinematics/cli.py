"""Sub-commands `simulate`, `process` and `bench` of the `moladis` command."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .sensors import DEFAULT_SENSOR, SENSOR_MODELS, SENSOR_PAIRS

EXIT_BAD_INPUT = 2
MIN_PROCESS_SAMPLES = 16  # process_imu's minimum, checked while reading so the error names a line


def _sensor_help() -> str:
    return "; ".join(f"{name}: {m.description}" for name, m in SENSOR_MODELS.items())


def register(subparsers: argparse._SubParsersAction) -> None:
    sim = subparsers.add_parser(
        "simulate",
        help="write a synthetic discus throw capture and its ground truth",
        description="Synthetic discus throw (about 6 s at 476 Hz) with ground truth. The truth CSV "
        "has the trajectory header (time_s,x_m,...,speed_mps) at the true sample instants; the "
        "capture's time_s carries the MCU's timestamp jitter. Rows match one to one.",
    )
    sim.add_argument("--seed", type=int, required=True, help="random seed (same seed, same throw)")
    sim.add_argument("--out", required=True, help="capture CSV to write")
    sim.add_argument("--truth", required=True, help="ground-truth trajectory CSV to write")
    sim.add_argument("--sensor", default=DEFAULT_SENSOR, choices=list(SENSOR_MODELS) + list(SENSOR_PAIRS),
                     help=f"sensor model (default {DEFAULT_SENSOR}). {_sensor_help()} "
                     "'<imu>+adxl375': that IMU plus the high-g add-on (hx_g,hy_g,hz_g columns)")
    sim.add_argument("--release-speed-mps", type=float, default=None,
                     help="peak hand speed (default: drawn from 12-26 m/s by the seed)")
    sim.add_argument("--generator", default="simulator",
                     help="throw motion generator: simulator (default, ours) or one of the held-out "
                     "generators (bench/moladis_bench/generators: segment_chain, perturbed_turn, keyframe_ik, torque_chain; "
                     "needs the bench package); all share "
                     "the sensor models")
    sim.set_defaults(func=_simulate)

    proc = subparsers.add_parser(
        "process",
        help="reconstruct the trajectory of a capture",
        description="Capture CSV -> trajectory CSV; prints a JSON summary on stdout.",
    )
    proc.add_argument("capture", help="capture CSV: time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps[,mx_uT,my_uT,mz_uT]"
                      "[,hx_g,hy_g,hz_g] (the last three: a high-g accelerometer beside the IMU)")
    proc.add_argument("--out", required=True, help="trajectory CSV to write")
    proc.add_argument("--accel-range-g", type=float, default=16.0, help="accelerometer full scale (default 16)")
    proc.add_argument("--highg-range-g", type=float, default=200.0,
                      help="full scale of the high-g accelerometer in the hx_g,hy_g,hz_g columns (default 200)")
    proc.add_argument("--gyro-range-dps", type=float, default=2000.0, help="gyroscope full scale (default 2000)")
    proc.add_argument("--method", choices=("moladis", "thesis"), default="moladis",
                      help="moladis (default) or thesis (the original chain, for comparison)")
    proc.set_defaults(func=_process)

    bench = subparsers.add_parser("bench", help="accuracy and speed benchmarks (write bench/*.md)")
    bench.add_argument("which", choices=("accuracy", "ablation", "speed", "identifiability", "interval"))
    bench.add_argument("--out", default=None, help="markdown file (default bench/<which>.md)")
    bench.add_argument("--quick", action="store_true", help="fewer throws, for a smoke test")
    bench.set_defaults(func=_bench)


def _simulate(args: argparse.Namespace) -> int:
    from . import simulate_throw, write_capture_csv, write_trajectory_csv

    if args.generator == "simulator":
        samples, truth = simulate_throw(args.seed, args.sensor, args.release_speed_mps)
    else:
        bench = _bench_package("simulate --generator " + args.generator)
        if bench is None:
            return EXIT_BAD_INPUT
        from moladis_bench.generator_bench import available_generators, throw_capture

        generators = available_generators()
        if args.generator not in generators:
            print(f"moladis simulate: unknown generator {args.generator!r}: expected one of "
                  f"{', '.join(generators)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        speed = args.release_speed_mps
        if speed is None:  # the simulator's rule: drawn from 12-26 m/s by the seed
            speed = float(np.random.default_rng([args.seed, 0x4D4F4C41]).uniform(12.0, 26.0))
        samples, truth = throw_capture(args.generator, generators[args.generator], args.seed, args.sensor, speed)
    write_capture_csv(args.out, samples)
    write_trajectory_csv(args.truth, truth)
    print(json.dumps({
        "sensor": args.sensor, "seed": args.seed, "generator": args.generator, "samples": len(samples),
        "peak_speed_mps": round(truth.peak_speed_mps, 4), "peak_time_s": round(truth.peak_time_s, 6),
        "release_height_m": round(truth.release_height_m, 4),
        "release_angle_deg": round(truth.release_angle_deg, 3), "clipped_ms": round(truth.clipped_ms, 3),
    }))
    return 0


def _process(args: argparse.Namespace) -> int:
    from . import CaptureCsvError, process_imu, read_capture_csv, write_trajectory_csv

    try:
        samples = read_capture_csv(args.capture, min_samples=MIN_PROCESS_SAMPLES)
    except CaptureCsvError as exc:
        print(f"moladis process: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # no line or column to name: the file itself cannot be read
        print(f"moladis process: {args.capture}: cannot read: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    result = process_imu(samples, accel_range_g=args.accel_range_g,
                         gyro_range_dps=args.gyro_range_dps, method=args.method,
                         highg_range_g=args.highg_range_g)
    write_trajectory_csv(args.out, result)
    print(json.dumps(result.summary()))
    return 0


def _bench_package(what: str):
    """The benchmark package (bench/moladis_bench), or None after saying how to install it: the
    product installs and serves without it (make setup-test and the bench targets install it)."""
    try:
        import moladis_bench
    except ImportError:
        print(f"moladis {what}: needs the benchmark package moladis_bench, which is not installed "
              "(make setup-test, or: .venv/bin/python -m pip install -e bench)", file=sys.stderr)
        return None
    return moladis_bench


def _bench(args: argparse.Namespace) -> int:
    if _bench_package("bench " + args.which) is None:
        return EXIT_BAD_INPUT
    from moladis_bench.cli import run

    return run(args.which, out=args.out, quick=args.quick)
