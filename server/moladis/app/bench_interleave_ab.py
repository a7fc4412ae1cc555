"""Does interleaving the sizes make the flatness check pass by itself? (issue 25 round 11)

    .venv/bin/python -m moladis.app.bench_interleave_ab [--pg] [--rounds 2]

bench.py times both sizes of a backend interleaved (`_timed_interleaved`). A reader may ask
whether alternating between two apps and two databases slows the small one (caches shared with
the large one) and so flattens the ratio. Both stands open in one process, this times the
trend 120 times on each alone, then 120 times interleaved, `--rounds` times over, and prints
p50 / p95 of each phase: if interleaving manufactured flatness, the ratio alone would differ.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile

import numpy as np

SIZES = (1000, 10_000)


def main(argv: list[str] | None = None) -> int:
    from moladis.app import bench, pgcluster

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pg", action="store_true", help="PostgreSQL (two test clusters) instead of SQLite")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("-n", type=int, default=120, help="requests per stand and phase")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp, contextlib.ExitStack() as exits:
        if args.pg:
            clusters = [pgcluster.start_cluster() for _ in SIZES]
            for c in clusters:
                exits.callback(c.stop)
            urls = [c.url for c in clusters]
        else:
            urls = [f"sqlite:///{tmp}/ab-{n}.db" for n in SIZES]
        stands = [bench.open_stand(u, n) for u, n in zip(urls, SIZES, strict=True)]
        clients = [(exits.enter_context(bench.InProcessClient(s.app)), s.headers) for s in stands]
        pick = np.random.default_rng(7).choice(stands[0].athlete_ids, 400)

        def url(i: int) -> str:
            return f"/api/athletes/{pick[i % len(pick)]}/trends"

        bench._timed_interleaved(clients, "GET", url, 20)  # warm-up
        print(f"trend, {'postgresql' if args.pg else 'sqlite'}\n")
        print("| round | phase | p95 1,000 (ms) | p95 10,000 (ms) | ratio | p50 1,000 | p50 10,000 |")
        print("|---:|---|---:|---:|---:|---:|---:|")
        for r in range(args.rounds):
            alone = [bench._timed(c, "GET", url, h, args.n) for c, h in clients]
            both = bench._timed_interleaved(clients, "GET", url, args.n)
            for phase, (small, large) in (("each alone", alone), ("interleaved", both)):
                p95s = np.percentile(small, 95)
                print(f"| {r + 1} | {phase} | {p95s:.1f} | {np.percentile(large, 95):.1f} | "
                      f"{np.percentile(large, 95) / p95s:.2f} | {np.percentile(small, 50):.1f} | "
                      f"{np.percentile(large, 50):.1f} |")
        for s in stands:
            s.app.state.engine.dispose()
    return 0


if __name__ == "__main__":
    sys.exit(main())
