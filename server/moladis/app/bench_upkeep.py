"""The summaries' upkeep of an upload: added without a recount against recounted, in ONE process.

    .venv/bin/python -m moladis.app.bench_upkeep [--backend sqlite|postgresql] [--throws 60]

The bench's database (bench.populate, `--throws-per-athlete`), then `--throws` single-throw
transactions into one athlete's training day, each later than the last (an upload's throw), as the
ORM writes them. They alternate between the two paths of crud/summaries.refresh: the throw added
to its cells (`_add_throw`) and the day recounted from its throws (`_add_throw` refused), so both
see the same day sizes and the same moments of the machine's load. The throws are measured (imu)
2 kg throws, like the bench's uploads, so their month and all-time cells hold the history's. Thread CPU of `refresh` per
transaction; p50 of each path. The summaries must then equal a rebuild (exit 1 otherwise).
"""

from __future__ import annotations

import argparse
import datetime as dt
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", choices=("sqlite", "postgresql"), default="sqlite")
    parser.add_argument("--throws-per-athlete", type=int, default=100)
    parser.add_argument("--throws", type=int, default=60, help="single-throw transactions into one day")
    args = parser.parse_args(argv)
    from sqlalchemy import select

    from moladis.app import bench
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.crud import summaries
    from moladis.app.models import Athlete, Throw

    cluster, tmp = None, tempfile.TemporaryDirectory()
    try:
        if args.backend == "postgresql":
            from moladis.app import pgcluster

            cluster = pgcluster.start_cluster()
            url = cluster.url
        else:
            url = f"sqlite:///{Path(tmp.name) / 'upkeep.db'}"
        run_migrations(url)
        bench.populate(url, args.throws_per_athlete)
        engine = make_engine(url)
        sessions = make_sessionmaker(engine)
        with sessions() as db:
            athlete_id = db.scalars(select(Athlete.id).order_by(Athlete.id)).first()
        spent: dict[bool, list[float]] = {True: [], False: []}
        added: list[bool] = []
        refresh, add_throw = summaries.refresh, summaries._add_throw
        fast = [True]

        def timed(*a, **k):  # noqa: ANN002, ANN003, ANN202
            c0 = time.thread_time()
            refresh(*a, **k)
            spent[fast[0]].append((time.thread_time() - c0) * 1000)

        def add_or_refuse(*a):  # noqa: ANN002, ANN202
            done = add_throw(*a) if fast[0] else False
            added.append(done)
            return done

        summaries.refresh, summaries._add_throw = timed, add_or_refuse
        try:
            day = dt.datetime.now(dt.UTC).replace(hour=9, minute=0, second=0, microsecond=0) + dt.timedelta(days=1)
            rng = np.random.default_rng(25)
            for i in range(args.throws):
                fast[0] = i % 2 == 0
                v = float(rng.uniform(18.0, 25.0))  # measured (imu), 2 kg: a pair the bench's history fills
                with sessions() as db:
                    db.add(Throw(id=uuid.uuid4(), athlete_id=athlete_id, captured_at=day + dt.timedelta(minutes=i),
                                 implement_kg=2.0, peak_speed_mps=v, peak_speed_low_mps=v - 0.01,
                                 peak_speed_high_mps=v + 0.01, peak_speed_reconstructed=False, accel_source="imu",
                                 flags=[]))
                    db.commit()
        finally:
            summaries.refresh, summaries._add_throw = refresh, add_throw
        with engine.begin() as conn:
            kept = summaries.read_all(conn)
            summaries.rebuild(conn)
            equal = kept == summaries.read_all(conn)
        engine.dispose()
    finally:
        if cluster is not None:
            cluster.stop()
        tmp.cleanup()
    f, r = np.median(spent[True]), np.median(spent[False])
    print("| backend | throws in the day | added: refresh CPU p50 ms | recounted: refresh CPU p50 ms | ratio | "
          "added without a recount | equal to a rebuild |")
    print("|---|---:|---:|---:|---:|---:|---|")
    print(f"| {args.backend} | {args.throws} | {f:.2f} | {r:.2f} | {f / r:.2f} | {sum(added)} of {len(spent[True])} "
          f"| {'yes' if equal else 'NO'} |")
    return 0 if equal and sum(added) == len(spent[True]) else 1


if __name__ == "__main__":
    sys.exit(main())
