"""`PYTHONPATH=bench python -m moladis_bench.sessions.own --seed N --minutes M --throws K
--hand left|right --out DIR` writes DIR/own_seedN.csv (capture CSV columns) and
DIR/own_seedN.truth.json (each throw's segment, release_s, peak_speed_mps)."""

from __future__ import annotations

import argparse
import sys

from .session import generate_session


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="moladis_bench.sessions.own", description=__doc__)
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--minutes", type=float, default=20.0)
    p.add_argument("--throws", type=int, default=10)
    p.add_argument("--hand", choices=("left", "right"), default="right")
    p.add_argument("--sensor", default="lsm9ds1_16g")
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)
    if args.throws < 1 or args.minutes * 60 < args.throws * 20:
        print(f"moladis_bench.sessions.own: {args.throws} throws need at least "
              f"{args.throws * 20 / 60:.1f} minutes (20 s each), got {args.minutes} minutes", file=sys.stderr)
        return 2
    s = generate_session(args.seed, args.minutes, args.throws, args.hand, args.sensor)
    csv, js = s.write(args.out, f"own_seed{args.seed}")
    print(f"{csv} {js} {len(s.samples)} samples, {len(s.throws)} throws")
    return 0


if __name__ == "__main__":
    sys.exit(main())
