"""Sub-command `detect` of the `moladis` command."""

from __future__ import annotations

import argparse
import json
import sys

EXIT_BAD_INPUT = 2


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "detect",
        help="find the throws in a continuous session stream",
        description="Session CSV (the capture columns, any length) -> one JSON line per detected "
        "throw: start_s, end_s (the capture window), release_s, peak_speed_mps and its interval, "
        "each window processed by the same pipeline as a single capture.",
    )
    p.add_argument("session", help="capture CSV: time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps[,...]")
    p.add_argument("--accel-range-g", type=float, default=16.0, help="accelerometer full scale (default 16)")
    p.add_argument("--gyro-range-dps", type=float, default=2000.0, help="gyroscope full scale (default 2000)")
    p.add_argument("--sensor", default="lsm9ds1_16g", choices=("lsm9ds1_16g", "lsm9ds1_8g", "bmi270"),
                   help="whose counts the detector's features are computed in, as moladis-devsim "
                   "--continuous --sensor (default lsm9ds1_16g)")
    p.add_argument("--rejected", action="store_true",
                   help="also print the windows the speed gate dropped (\"accepted\": false)")
    p.add_argument("--no-reach-defer", action="store_true",
                   help="round 9's reach cut instead of the deferred choice (DetectSettings.reach_defer "
                   "False; moladis-devsim --continuous --no-reach-defer is the same rule)")
    p.set_defaults(func=_detect)


def _detect(args: argparse.Namespace) -> int:
    from moladis.kinematics import CaptureCsvError, read_capture_csv

    import dataclasses

    from . import DEFAULT_SETTINGS, detect_throws

    try:
        samples = read_capture_csv(args.session)
    except CaptureCsvError as exc:
        print(f"moladis detect: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"moladis detect: {args.session}: cannot read: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    settings = dataclasses.replace(DEFAULT_SETTINGS, reach_defer=not args.no_reach_defer)
    for t in detect_throws(samples, settings, accel_range_g=args.accel_range_g,
                           gyro_range_dps=args.gyro_range_dps, keep_rejected=args.rejected,
                           sensor=args.sensor):
        line = t.line()
        if args.rejected:
            line["accepted"] = t.accepted
        print(json.dumps(line))
    return 0
