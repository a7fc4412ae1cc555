"""python -m moladis_bench.sessions.blind --seed N --minutes M --throws K --hand left|right --out DIR"""

from __future__ import annotations

import argparse
import sys

from .session import generate_session
from .sensor import SENSORS


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m moladis_bench.sessions.blind",
                                 description="Generate a discus training session (capture CSV "
                                             "+ ground-truth JSON), written blind.")
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--throws", type=int, default=None, help="default: 20-40 per hour")
    ap.add_argument("--hand", choices=("left", "right"), default="right")
    ap.add_argument("--sensor", choices=sorted(SENSORS), default="LSM9DS1")
    ap.add_argument("--standing-throws", type=int, default=None,
                    help="how many of the first throws are standing throws (default: drawn)")
    ap.add_argument("--mag", action="store_true", help="add magnetometer columns")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--name", default=None, help="file stem (default: blind_seed<N>)")
    args = ap.parse_args(argv)
    try:
        session = generate_session(seed=args.seed, minutes=args.minutes, throws=args.throws,
                                   hand=args.hand, sensor=args.sensor, mag=args.mag,
                                   standing_throws=args.standing_throws)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    csv_path, json_path = session.write(args.out, args.name or f"blind_seed{args.seed}")
    print(f"{csv_path} ({len(session.recording.time_us)} samples, {session.duration_s:.1f} s, "
          f"{len(session.truth.throws)} throws)")
    print(json_path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
